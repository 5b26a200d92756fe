"""The immutable domain model that a ``.ddl`` file is read into.

Everything here is a frozen dataclass over tuples, so a :class:`Domain` can be shared freely,
hashed and compared.  Source positions are kept on every element for error messages and
explanations, but they take no part in equality: reading a formatted domain gives an equal
model even though every position moved.

Values are opaque strings, exactly as written with the whitespace removed (``Kitchen()``,
``MoveTo(?from,?to)``, ``Bedroom``): parentheses and ``?x`` inside them have no meaning, as in
the original.  Unlike the original, values match *exactly* (the original tests substrings).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from smtplan.core.errors import Diagnostic, SourcePos
from smtplan.core.norms import Weight
from smtplan.core.refs import ActivityRef, Role

__all__ = [
    "ConstraintSpec",
    "CostDecl",
    "Domain",
    "Operator",
    "Pattern",
    "PropertyDecl",
    "Requirement",
    "Resource",
    "ResourceUse",
    "SocialNorm",
    "Variable",
]

Bound = tuple[int | None, int | None]


@dataclass(frozen=True)
class Variable:
    """A declared component: its role and, optionally, the values it may take."""

    name: str
    role: Role
    values: tuple[str, ...] | None = None
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class ConstraintSpec:
    """An Allen constraint as written: ``TYPE[lb,ub]...(A,B)`` or unary ``TYPE[..](A)``.

    ``bounds`` holds the bound groups as written (empty: the type's defaults); ``None`` is an
    infinite bound (``INF`` / ``-INF``).  ``args`` are ``Head`` or requirement keys in an
    operator, or ``Obliged`` / ``Context`` / ``Scope`` in a norm.
    """

    type: str
    bounds: tuple[Bound, ...]
    args: tuple[str, ...]
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    def __str__(self) -> str:
        groups = "".join(f"[{_b(lo, '-INF')},{_b(hi, 'INF')}]" for lo, hi in self.bounds)
        args = f"({','.join(self.args)})" if self.args else ""
        return f"{self.type}{groups}{args}"


def _b(value: int | None, inf: str) -> str:
    return inf if value is None else str(value)


@dataclass(frozen=True)
class Requirement:
    """``(RequiredState KEY Var::Value)``, or an effect ``(AchievedState KEY Var::Value)``.

    ``effect`` is true only for an ``AchievedState`` inside a ``PlanningOperator``; in other
    operators an ``AchievedState`` behaves as a requirement, as in the original.
    """

    key: str
    ref: ActivityRef
    effect: bool = False
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class ResourceUse:
    """``(RequiredResource NAME(AMOUNT))``: the head uses AMOUNT of NAME over its interval."""

    resource: str
    amount: int
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Operator:
    """An operator: its head is justified by its requirements under its constraints.

    ``kind`` is the keyword it was written with: ``SimpleOperator``, ``PlanningOperator`` or
    the paper's ``Operator`` (read as a ``SimpleOperator``).  ``index`` is its position among
    the domain's operators in file order (the original reverses it; smtplan keeps file order).
    """

    kind: str
    head: ActivityRef
    requirements: tuple[Requirement, ...] = ()
    constraints: tuple[ConstraintSpec, ...] = ()
    resources: tuple[ResourceUse, ...] = ()
    index: int = 0
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        """A readable name: the head, with the operator's index when heads repeat."""
        return str(self.head)

    def requirement(self, key: str) -> Requirement:
        for req in self.requirements:
            if req.key == key:
                return req
        raise KeyError(key)

    @property
    def effects(self) -> tuple[Requirement, ...]:
        return tuple(r for r in self.requirements if r.effect)

    @property
    def preconditions(self) -> tuple[Requirement, ...]:
        return tuple(r for r in self.requirements if not r.effect)


@dataclass(frozen=True)
class Resource:
    """``(Resource NAME CAPACITY)``: a reusable resource."""

    name: str
    capacity: int
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class PropertyDecl:
    """``(Property Var::Value (Attr Val)...)``: attributes of a value, matched by norms."""

    ref: ActivityRef
    attributes: tuple[tuple[str, str], ...]
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class CostDecl:
    """``(Cost Var::Value N)``: the preference cost of each activity with that value (an
    exact decimal: an int, or a Fraction for ``2.5``)."""

    ref: ActivityRef
    cost: Weight
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Pattern:
    """What a norm forbids or obliges: one value (``ref``) or a property (``attribute``)."""

    ref: ActivityRef | None = None
    attribute: tuple[str, str] | None = None
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if (self.ref is None) == (self.attribute is None):
            raise ValueError("a pattern is either a value or a property")

    def __str__(self) -> str:
        if self.ref is not None:
            return str(self.ref)
        assert self.attribute is not None
        return f"({self.attribute[0]} {self.attribute[1]})"


@dataclass(frozen=True)
class SocialNorm:
    """A first-class social norm (smtplan's extension of the domain language).

    The norm applies while an activity matching ``context`` holds (and, when ``scope`` is
    given, one matching ``scope`` holds at the same time).  Activities matching a
    ``forbidden`` pattern may not overlap that period; for every context activity an activity
    matching one of the ``obliged`` patterns must exist under ``constraints`` (whose arguments
    are ``Obliged``, ``Context`` and ``Scope``).  A norm with a ``weight`` (an exact decimal:
    an int, or a Fraction for ``2.5``) is soft (breaking it costs the weight); without one it
    is hard.
    """

    name: str
    context: ActivityRef
    scope: ActivityRef | None = None
    forbidden: tuple[Pattern, ...] = ()
    obliged: tuple[Pattern, ...] = ()
    constraints: tuple[ConstraintSpec, ...] = ()
    weight: Weight | None = None
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    @property
    def hard(self) -> bool:
        return self.weight is None


@dataclass(frozen=True)
class Domain:
    """A whole domain: variables with roles, operators, resources and the norm extensions.

    ``ignored`` lists the keywords read but without effect (``Controllable``, ``Observable``),
    with their positions; ``diagnostics`` holds the warnings found while reading.  Neither takes
    part in equality.
    """

    name: str
    variables: tuple[Variable, ...] = ()
    operators: tuple[Operator, ...] = ()
    resources: tuple[Resource, ...] = ()
    properties: tuple[PropertyDecl, ...] = ()
    costs: tuple[CostDecl, ...] = ()
    norms: tuple[SocialNorm, ...] = ()
    timelines_to_show: tuple[str, ...] = ()
    source: str = field(default="", compare=False)
    ignored: tuple[tuple[str, SourcePos | None], ...] = field(default=(), compare=False)
    diagnostics: tuple[Diagnostic, ...] = field(default=(), compare=False, repr=False)
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    # -- lookups (cached: the model is immutable) -------------------------------------------

    @cached_property
    def _variables(self) -> dict[str, Variable]:
        return {v.name: v for v in self.variables}

    @cached_property
    def _heads(self) -> dict[ActivityRef, tuple[Operator, ...]]:
        out: dict[ActivityRef, list[Operator]] = {}
        for op in self.operators:
            out.setdefault(op.head, []).append(op)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def _achievers(self) -> dict[ActivityRef, tuple[tuple[Operator, Requirement], ...]]:
        out: dict[ActivityRef, list[tuple[Operator, Requirement]]] = {}
        for op in self.operators:
            for req in op.effects:
                out.setdefault(req.ref, []).append((op, req))
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def _properties(self) -> dict[ActivityRef, dict[str, str]]:
        out: dict[ActivityRef, dict[str, str]] = {}
        for p in self.properties:
            out.setdefault(p.ref, {}).update(dict(p.attributes))
        return out

    @cached_property
    def _having(self) -> dict[tuple[str, str], frozenset[ActivityRef]]:
        out: dict[tuple[str, str], set[ActivityRef]] = {}
        for ref, attrs in self._properties.items():
            for attr in attrs.items():
                out.setdefault(attr, set()).add(ref)
        return {k: frozenset(v) for k, v in out.items()}

    @cached_property
    def _costs(self) -> dict[ActivityRef, Weight]:
        return {c.ref: c.cost for c in self.costs}

    def variable(self, name: str) -> Variable | None:
        """The declaration of ``name``, or None when it is undeclared."""
        return self._variables.get(name)

    def role(self, name: str) -> Role:
        """The role of a component (``UNDECLARED`` when it has no declaration)."""
        var = self._variables.get(name)
        return var.role if var is not None else Role.UNDECLARED

    def operators_with_head(self, ref: ActivityRef) -> tuple[Operator, ...]:
        """Operators whose head is exactly ``ref``, in file order."""
        return self._heads.get(ref, ())

    def achievers(self, ref: ActivityRef) -> tuple[tuple[Operator, Requirement], ...]:
        """``(operator, effect)`` pairs of PlanningOperators with an effect equal to ``ref``."""
        return self._achievers.get(ref, ())

    def attributes(self, ref: ActivityRef) -> dict[str, str]:
        """The properties declared for a value (empty when none)."""
        return dict(self._properties.get(ref, {}))

    def cost(self, ref: ActivityRef) -> Weight:
        """The behaviour cost of a value (0 when none is declared)."""
        return self._costs.get(ref, 0)

    def matches(self, pattern: Pattern, ref: ActivityRef) -> bool:
        """Whether an activity with value ``ref`` matches a norm pattern."""
        return ref in self.matching(pattern)

    def matching(self, pattern: Pattern) -> frozenset[ActivityRef]:
        """Every value that matches a norm pattern (as :meth:`matches` decides), at once."""
        if pattern.ref is not None:
            return frozenset((pattern.ref,))
        assert pattern.attribute is not None
        return self._having.get(pattern.attribute, frozenset())

    def resource(self, name: str) -> Resource | None:
        for r in self.resources:
            if r.name == name:
                return r
        return None

    def norm(self, name: str) -> SocialNorm | None:
        for n in self.norms:
            if n.name == name:
                return n
        return None

    @property
    def variable_names(self) -> tuple[str, ...]:
        """Every component the domain mentions, declared ones first, in order of appearance."""
        seen: dict[str, None] = {v.name: None for v in self.variables}
        for op in self.operators:
            seen.setdefault(op.head.variable, None)
            for req in op.requirements:
                seen.setdefault(req.ref.variable, None)
        return tuple(seen)

    def values_of(self, name: str) -> tuple[str, ...]:
        """Values of a component: declared ones, else those any operator mentions, in order."""
        var = self._variables.get(name)
        if var is not None and var.values is not None:
            return var.values
        seen: dict[str, None] = {}
        for op in self.operators:
            if op.head.variable == name:
                seen.setdefault(op.head.value, None)
            for req in op.requirements:
                if req.ref.variable == name:
                    seen.setdefault(req.ref.value, None)
        for n in self.norms:
            for ref in (n.context, n.scope):
                if ref is not None and ref.variable == name:
                    seen.setdefault(ref.value, None)
        return tuple(seen)
