"""What every planning step instantiates from a domain, compiled once per domain.

Unrolling and encoding a step place the same operator and norm constraints on new node ids,
with the same labels, step after step.  A :class:`Templates` holds them ready: each operator's
constraints with their labels and arity (:class:`Placing`), the labels of its requirements and
effect expansions and its position among the domain's operators; each norm's placements and
conditions and the values its obligations may be met with; the context values that may be
hypothesised.  :func:`templates` compiles them once per :class:`~smtplan.ddl.model.Domain`
object (a domain is immutable, so its templates never change and change no answer) and keeps
them while the domain lives.  Each operator's and norm's part is compiled when first used, so
a malformed operator or norm built in code fails where it did before: when it is placed.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

from smtplan.core.refs import ActivityRef, Role
from smtplan.core.relations import RELATIONS
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec, Domain, Operator, Requirement, SocialNorm
from smtplan.planning.violations import conditions, placements

__all__ = [
    "NormTemplate",
    "Obliged",
    "OperatorTemplate",
    "Placing",
    "Templates",
    "applies_while",
    "obligation_why",
    "templates",
]


@dataclass(frozen=True)
class Placing:
    """A constraint of an operator or a norm ready to be placed: its spec, whether it relates
    two of its arguments (a unary relation takes the first only) and its label."""

    spec: ConstraintSpec
    binary: bool
    why: Why


@dataclass(frozen=True)
class OperatorTemplate:
    """An operator compiled: its position among the domain's operators, its constraints, its
    requirements with their labels, and the label of its expansion for each effect key."""

    index: int
    constraints: tuple[Placing, ...]
    requirements: tuple[tuple[Requirement, Why], ...]
    achieving: dict[str, Why]


@dataclass(frozen=True)
class NormTemplate:
    """A norm compiled: the constraints that place an obliged activity and those that decide
    whether it applies (see :mod:`~smtplan.planning.violations`)."""

    placements: tuple[Placing, ...]
    conditions: tuple[Placing, ...]


@dataclass(frozen=True)
class Obliged:
    """What a norm's obligations may be met with: the values of its patterns (in order) with
    the label of each alternative, and the label of the whole obligation."""

    values: tuple[ActivityRef, ...]
    alternative_whys: tuple[Why, ...]
    why: Why


def _placing(spec: ConstraintSpec, why: Why) -> Placing:
    return Placing(spec, len(spec.args) > 1 and RELATIONS[spec.type].arity == 2, why)


def applies_while(norm: SocialNorm) -> str:
    """When a norm applies, in words: ``C holds`` or ``C and S hold``."""
    if norm.scope is not None:
        return f"{norm.context} and {norm.scope} hold"
    return f"{norm.context} holds"


def obligation_why(norm: SocialNorm, values: Sequence[ActivityRef]) -> Why:
    """The label of an obligation of ``norm`` to plan one of ``values``."""
    what = " or ".join(str(v) for v in values)
    return Why("norm", f"norm {norm.name} obliges {what} while {applies_while(norm)}", norm.pos)


class Templates:
    """The compiled templates of one domain (see the module docstring)."""

    def __init__(self, domain: Domain) -> None:
        # the domain itself is not kept: the cache of :func:`templates` lives as long as it
        # an operator's position is that of the first equal one (as ``operators.index``)
        first: dict[Operator, int] = {}
        for i, op in enumerate(domain.operators):
            first.setdefault(op, i)
        self._index = {id(op): first[op] for op in domain.operators}
        self._ops: dict[int, tuple[Operator, OperatorTemplate]] = {}
        self._norms: dict[int, tuple[SocialNorm, NormTemplate]] = {}
        self._obliged = {id(n): (n, _obliged(domain, n)) for n in domain.norms}
        seen: set[ActivityRef] = set()
        heads: list[tuple[ActivityRef, Why]] = []
        for op in domain.operators:
            ref = op.head
            if domain.role(ref.variable) is not Role.CONTEXT or ref in seen:
                continue
            seen.add(ref)
            heads.append((ref, Why("inference", f"{ref} may be inferred now", op.pos)))
        #: the context values an operator infers, in file order, each with its label
        self.context_heads: tuple[tuple[ActivityRef, Why], ...] = tuple(heads)

    def operator(self, op: Operator) -> OperatorTemplate:
        """The template of an operator (compiled when first asked; ``index`` is -1 for an
        operator of another domain)."""
        hit = self._ops.get(id(op))
        if hit is not None and hit[0] is op:
            return hit[1]
        tpl = OperatorTemplate(
            self._index.get(id(op), -1),
            tuple(
                _placing(spec, Why("domain", f"{spec} in operator {op.head}", spec.pos))
                for spec in op.constraints
            ),
            tuple(
                (req, Why("domain", f"{req.key} {req.ref} of operator {op.head}", req.pos))
                for req in op.requirements
            ),
            {
                req.key: Why("domain", f"operator {op.head} achieving {req.ref}", op.pos)
                for req in op.effects
            },
        )
        if id(op) in self._index:  # an operator of another domain is compiled every time
            self._ops[id(op)] = (op, tpl)
        return tpl

    def norm(self, norm: SocialNorm) -> NormTemplate:
        """The template of a norm (compiled when first asked)."""
        hit = self._norms.get(id(norm))
        if hit is not None and hit[0] is norm:
            return hit[1]
        tpl = NormTemplate(
            tuple(_placing(s, _norm_why(norm, s)) for s in placements(norm)),
            tuple(_placing(s, _norm_why(norm, s)) for s in conditions(norm)),
        )
        if id(norm) in self._obliged:  # a norm of another domain is compiled every time
            self._norms[id(norm)] = (norm, tpl)
        return tpl

    def obliged(self, norm: SocialNorm) -> Obliged:
        """What the obligations of a norm of the domain may be met with.

        Raises
        ------
        KeyError
            If ``norm`` is not one of the domain's norms.
        """
        hit = self._obliged.get(id(norm))
        if hit is None or hit[0] is not norm:
            raise KeyError(f"norm {norm.name} is not a norm of this domain")
        return hit[1]


def _obliged(domain: Domain, norm: SocialNorm) -> Obliged:
    """The values an obligation of a norm may be met with: those of its patterns, in order."""
    values: list[ActivityRef] = []
    for pat in norm.obliged:
        if pat.ref is not None:
            cands = [pat.ref]
        else:
            cands = [pd.ref for pd in domain.properties if domain.matches(pat, pd.ref)]
        for ref in cands:
            if ref not in values:
                values.append(ref)
    whys = tuple(obligation_why(norm, [ref]) for ref in values)
    return Obliged(tuple(values), whys, obligation_why(norm, values))


def _norm_why(norm: SocialNorm, spec: ConstraintSpec) -> Why:
    return Why("norm", f"{spec} of norm {norm.name}", spec.pos)


#: the templates of each live domain, by its id (an entry goes when its domain does)
_CACHE: dict[int, tuple[weakref.ref[Domain], Templates]] = {}


def templates(domain: Domain) -> Templates:
    """The templates of ``domain``, compiled on first use and kept while it lives."""
    key = id(domain)
    hit = _CACHE.get(key)
    if hit is not None and hit[0]() is domain:
        return hit[1]
    tpl = Templates(domain)

    def forget(_: weakref.ref[Domain]) -> None:
        _CACHE.pop(key, None)

    _CACHE[key] = (weakref.ref(domain, forget), tpl)
    return tpl
