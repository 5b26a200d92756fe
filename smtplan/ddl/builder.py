"""Build the immutable :class:`~smtplan.ddl.model.Domain` from the s-expressions of a ``.ddl`` file.

The builder works in two passes over the parsed forms (:mod:`smtplan.ddl.sexpr`):

1. **Forms.**  Each top-level form is read on its own, in file order, into model objects: the
   shape of every form, the relation types and their bounds, requirement keys and constraint
   arguments are checked here, and the first problem is raised at once.
2. **Cross-references.**  What needs the whole file (declarations may come after their use):
   resources named by ``RequiredResource``, declared value lists, the variables and properties
   that norms name, and the warnings (undeclared variables, operator heads on sensors, required
   values nothing produces).  The errors of this pass are collected and the one earliest in the
   file is raised, so the reported error does not depend on the order of the checks.

Deliberate differences from the original parser (``SimpleDomain.parseDomain``; they are
listed for users in ``docs/differences.md``), each of which the original gets wrong silently
or with a Java exception:

* ``#`` and ``;`` comments work anywhere on a line; forms, operators, requirements and
  constraints keep file order; several constraints on one pair are all kept.
* A missing or repeated ``(Domain ...)``, an unknown keyword or relation type, a malformed or
  inconsistent bound, an undefined or duplicate requirement key, a requirement equal to its head
  and an unknown resource are errors with a position; ``-INF`` is accepted; every unary relation
  may be written ``TYPE[..](X)`` (the original only allows it for ``Duration``), and the
  original's ``TYPE[..](X,X)`` spelling is read as the same constraint, on ``Head`` too.
* ``Controllable`` and ``Observable`` are read and reported as ignored (the original ignores
  them without a word).
* The paper's ``Operator`` keyword is read as a ``SimpleOperator``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NoReturn

from smtplan.core.errors import (
    DDLSemanticError,
    DDLSyntaxError,
    Diagnostic,
    Severity,
    SmtPlanError,
    SourcePos,
)
from smtplan.core.norms import Weight, exact
from smtplan.core.numbers import integer_text, spell
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.relations import RELATIONS, RelationSpec
from smtplan.core.words import suggest
from smtplan.ddl.model import (
    Bound,
    ConstraintSpec,
    CostDecl,
    Domain,
    Operator,
    Pattern,
    PropertyDecl,
    Requirement,
    Resource,
    ResourceUse,
    SocialNorm,
    Variable,
)
from smtplan.ddl.names import value_problem
from smtplan.ddl.sexpr import Atom, Node, Punct, SList, node_text, parse

__all__ = [
    "NORM_ARGS",
    "NORM_KEYWORDS",
    "OPERATOR_KEYWORDS",
    "ROLE_KEYWORDS",
    "TOP_KEYWORDS",
    "build_domain",
    "parse_domain",
    "parse_ref",
    "parse_unary_constraint",
    "read_constraint",
    "take_value",
]

#: Declaration keywords and the role they give (``Behavior`` is another spelling of ``Actuator``).
ROLE_KEYWORDS: dict[str, Role] = {
    "Sensor": Role.SENSOR,
    "ContextVariable": Role.CONTEXT,
    "Actuator": Role.ACTUATOR,
    "Behavior": Role.ACTUATOR,
}

#: Operator keywords; the paper's ``Operator`` has ``SimpleOperator`` semantics.
OPERATOR_KINDS = ("SimpleOperator", "PlanningOperator", "Operator")

#: Keywords the original ignores silently: read, then reported as ignored.
IGNORED_KEYWORDS = ("Controllable", "Observable")

#: Every keyword a top-level form may start with.
TOP_KEYWORDS: tuple[str, ...] = (
    "Domain",
    *ROLE_KEYWORDS,
    "Resource",
    *OPERATOR_KINDS,
    "TimelinesToShow",
    "Property",
    "Cost",
    "SocialNorm",
    *IGNORED_KEYWORDS,
)

#: The forms inside an operator.
OPERATOR_KEYWORDS = ("Head", "RequiredState", "AchievedState", "RequiredResource", "Constraint")

#: The forms inside a ``SocialNorm``.
NORM_KEYWORDS = ("Context", "Scope", "Forbidden", "Obliged", "Constraint", "Weight")

#: The interval names a norm's constraints may relate.
NORM_ARGS = ("Obliged", "Context", "Scope")


def _describe(node: Node) -> str:
    """Name a node in a message: ``'word'``, ``'['`` or ``'(Head ...)'``."""
    if isinstance(node, SList):
        return f"'({node.head} ...)'" if node.head is not None else "'(...)'"
    return f"'{node.text}'"


def _adjacent(atom: Atom, group: SList) -> bool:
    """Tell whether ``group`` starts right after ``atom`` (``Kitchen()``, not ``Kitchen ()``)."""
    return group.pos.line == atom.pos.line and group.pos.col == atom.end_col


def _int(text: str, pos: SourcePos | None) -> int | None:
    """Return the integer an atom spells, or None (``-?[0-9]+`` only: no ``+`` or ``_``).

    Raises
    ------
    DDLSemanticError
        At ``pos``, for an integer out of the range of every number (see
        :mod:`smtplan.core.numbers`).
    """
    return integer_text(text, pos, DDLSemanticError)


#: a weight or a cost: a non-negative decimal, at most 12 digits before the point and 6 after
_WEIGHT_RE = re.compile(r"[0-9]{1,12}(\.[0-9]{1,6})?")
_DIGITS_RE = re.compile(r"[0-9]+(\.[0-9]+)?")


def _weight(text: str, pos: SourcePos | None) -> Weight | None:
    """Return the exact non-negative decimal an atom spells (``3``, ``2.5``), or None.

    Raises
    ------
    DDLSemanticError
        At ``pos``, for a number out of the range of every number (see
        :mod:`smtplan.core.numbers`).
    """
    if _DIGITS_RE.fullmatch(text):
        integer_text(text.split(".")[0], pos, DDLSemanticError)
    return exact(text) if _WEIGHT_RE.fullmatch(text) else None


def _plural(n: int, word: str) -> str:
    """Return ``"1 word"`` or ``"n words"``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _syntax(message: str, pos: SourcePos) -> NoReturn:
    """Raise a :class:`DDLSyntaxError`: the shape of the text is wrong."""
    raise DDLSyntaxError(message, pos)


def _semantic(message: str, pos: SourcePos | None) -> NoReturn:
    """Raise a :class:`DDLSemanticError`: the text is well formed but says something wrong."""
    raise DDLSemanticError(message, pos)


def take_value(items: Sequence[Node], i: int, what: str, where: SourcePos) -> tuple[str, int]:
    """Read the value at ``items[i]``: an atom, joined with a parenthesised group right after it.

    Parameters
    ----------
    items:
        The items of a form.
    i:
        Where the value starts.
    what:
        What is expected, for the message (``"a value"``, ``"Variable::Value"``).
    where:
        The position to report when the form ends before the value.

    Returns
    -------
    tuple of (str, int)
        The value with whitespace removed, and the index just after it.

    Raises
    ------
    DDLSyntaxError
        If there is no atom at ``items[i]``.
    """
    if i >= len(items):
        _syntax(f"expected {what}, found the end of the form", where)
    node = items[i]
    if not isinstance(node, Atom):
        _syntax(f"expected {what}, found {_describe(node)}", node.pos)
    text = node.text
    nxt = items[i + 1] if i + 1 < len(items) else None
    if isinstance(nxt, SList) and _adjacent(node, nxt):
        return text + node_text(nxt), i + 2
    return text, i + 1


def parse_ref(items: Sequence[Node], i: int, where: SourcePos) -> tuple[ActivityRef, int]:
    """Read ``Variable::Value`` at ``items[i]`` (split at the first ``::``).

    Returns
    -------
    tuple of (ActivityRef, int)
        The reference and the index just after it.

    Raises
    ------
    DDLSyntaxError
        If the item is not an atom with a non-empty name before and after ``::``.
    """
    text, j = take_value(items, i, "Variable::Value", where)
    first = items[i]
    assert isinstance(first, Atom)
    var, sep, rest = first.text.partition("::")
    if not sep or not var or not rest:
        _syntax(f"expected Variable::Value, found '{text}'", first.pos)
    return ActivityRef(var, text[len(var) + 2 :]), j


def _name(form: SList, i: int, what: str) -> Atom:
    """Return the atom at ``form.items[i]``, which must be a plain name (no ``::``)."""
    if i >= len(form.items):
        _syntax(f"({form.head} ...) needs {what}", form.pos)
    node = form.items[i]
    if not isinstance(node, Atom):
        _syntax(f"expected {what}, found {_describe(node)}", node.pos)
    if "::" in node.text:
        _syntax(f"expected {what}, found '{node.text}' (a name has no '::')", node.pos)
    return node


def _expect_end(form: SList, i: int, shape: str) -> None:
    """Raise unless ``form`` ends at item ``i``; ``shape`` shows how the form is written."""
    if i < len(form.items):
        extra = form.items[i]
        _syntax(f"unexpected {_describe(extra)}: the form is written {shape}", extra.pos)


# --- constraints ----------------------------------------------------------------------------


def _non_strict_form(spec: RelationSpec) -> str | None:
    """Find a non-strict relation with the same difference constraints, for a did-you-mean.

    ``BeforeOrMeets`` for ``Before``, ``DuringOrEquals`` for ``During``; for ``Contains`` the
    match is ``DuringOrEquals`` with the arguments swapped.
    """
    swap = {"AS": "BS", "BS": "AS", "AE": "BE", "BE": "AE"}
    swapped = tuple(
        d.__class__(swap.get(d.x, d.x), swap.get(d.y, d.y), d.param, d.lo, d.hi) for d in spec.diffs
    )
    for other in RELATIONS.values():
        if other.alias_of is not None or any(other.strict) or other.arity != spec.arity:
            continue
        if other.diffs == spec.diffs:
            return other.name
        if other.diffs == swapped:
            return f"{other.name} with the arguments swapped"
    return None


def _bound_value(atom: Atom, lower: bool) -> int | None:
    """Return an integer bound, or None for ``-INF`` (lower) / ``INF`` (upper)."""
    text = atom.text
    if text == ("-INF" if lower else "INF"):
        return None
    if text in ("INF", "-INF"):
        side = "a lower" if lower else "an upper"
        _semantic(f"{side} bound cannot be {text}", atom.pos)
    value = _int(text, atom.pos)
    if value is None:
        _semantic(f"bound '{text}' is not an integer, INF or -INF", atom.pos)
    return value


def _is_punct(node: Node, *texts: str) -> bool:
    """Tell whether ``node`` is one of the punctuation tokens ``texts``."""
    return isinstance(node, Punct) and node.text in texts


def _bound_group(items: Sequence[Node], i: int) -> tuple[tuple[Atom, Atom], Punct, int]:
    """Read ``[lb,ub]`` starting at the ``[`` at ``items[i]``; return atoms, ``[``, next index."""
    opener = items[i]
    assert isinstance(opener, Punct)
    j = i + 1
    # The group runs to the next "]"; a list or another "[" on the way means it is unclosed.
    while j < len(items) and not _is_punct(items[j], "[", "]"):
        if isinstance(items[j], SList):
            break
        j += 1
    if j >= len(items) or not _is_punct(items[j], "]"):
        _syntax("unclosed '[' in a bound group: expected [lb,ub]", opener.pos)
    inner = items[i + 1 : j]
    if (
        len(inner) != 3
        or not isinstance(inner[0], Atom)
        or not (isinstance(inner[1], Punct) and inner[1].text == ",")
        or not isinstance(inner[2], Atom)
    ):
        _syntax("a bound group is written [lb,ub]", opener.pos)
    return (inner[0], inner[2]), opener, j + 1


def _arguments(group: SList, name: str) -> list[Atom]:
    """Return the atoms of ``(A)``, ``(A,B)``, ``(A,B,C)`` ... (commas between, nothing else)."""
    args: list[Atom] = []
    items = group.items
    for k, node in enumerate(items):
        want_atom = k % 2 == 0
        if want_atom and isinstance(node, Atom):
            args.append(node)
        elif not want_atom and isinstance(node, Punct) and node.text == ",":
            continue
        else:
            _syntax(f"the arguments of {name} are written (A) or (A,B)", group.pos)
    if not items or len(items) % 2 == 0:
        _syntax(f"the arguments of {name} are written (A) or (A,B)", group.pos)
    return args


_Group = tuple[tuple[Atom, Atom], Punct]


def _relation(type_atom: Atom) -> RelationSpec:
    """Return the relation an atom names (an unknown name is an error with a did-you-mean)."""
    spec = RELATIONS.get(type_atom.text)
    if spec is None:
        hint = suggest(type_atom.text, RELATIONS)
        _semantic(f"unknown relation type '{type_atom.text}'{hint}", type_atom.pos)
    return spec


def _bound_groups(items: Sequence[Node], i: int) -> tuple[list[_Group], int]:
    """Read the bound groups ``[lb,ub]...`` from ``items[i]`` on; return them and the next index."""
    groups: list[_Group] = []
    while i < len(items) and _is_punct(items[i], "["):
        atoms, opener, i = _bound_group(items, i)
        groups.append((atoms, opener))
    return groups, i


def _bounds(spec: RelationSpec, type_atom: Atom, groups: Sequence[_Group]) -> list[Bound]:
    """Check the number of bound groups of a relation and the bounds in them."""
    name = spec.name
    if groups and len(groups) != spec.params:
        if spec.params == 0:
            _semantic(f"{name} takes no bound groups, got {len(groups)}", type_atom.pos)
        _semantic(
            f"{name} takes {_plural(spec.params, 'bound group')} [lb,ub] (or none for the "
            f"defaults), got {len(groups)}",
            type_atom.pos,
        )
    bounds: list[Bound] = []
    for index, ((lo_atom, hi_atom), opener) in enumerate(groups):
        lo = _bound_value(lo_atom, lower=True)
        hi = _bound_value(hi_atom, lower=False)
        if lo is not None and hi is not None and lo > hi:
            _semantic(f"lower bound {lo} is above upper bound {hi}", opener.pos)
        if spec.strict[index] and (lo is None or lo < 1):
            which = "its bound group" if spec.params == 1 else f"its bound group {index + 1}"
            alt = _non_strict_form(spec)
            tip = f"; for a gap of 0 use {alt}" if alt else ""
            _semantic(
                f"{name} is strict: the lower bound of {which} must be at least 1, "
                f"got {lo_atom.text}{tip}",
                lo_atom.pos,
            )
        bounds.append((lo, hi))
    return bounds


def read_constraint(
    form: SList, *, example: str = "Head,req1"
) -> tuple[ConstraintSpec, list[Atom]]:
    """Read ``(Constraint TYPE[lb,ub]...(A,B))`` or the unary ``(Constraint TYPE[..](X))``.

    The argument names are not resolved here (an operator and a norm accept different ones);
    the atoms are returned so the caller can report an unknown name at its position.

    Parameters
    ----------
    form:
        The whole ``(Constraint ...)`` list.
    example:
        The arguments shown in the message for missing arguments.

    Returns
    -------
    tuple of (ConstraintSpec, list of Atom)
        The constraint (a unary one has one argument, also when written ``(X,X)``) and the
        atoms of its arguments.

    Raises
    ------
    DDLSyntaxError
        For a malformed form or bound group.
    DDLSemanticError
        For an unknown type, a wrong number of bound groups or arguments, or a bad bound.
    """
    items = form.items
    if len(items) < 2 or not isinstance(items[1], Atom):
        where = items[1].pos if len(items) >= 2 else form.pos
        _syntax("a constraint is written (Constraint TYPE[lb,ub](A,B))", where)
    type_atom = items[1]
    assert isinstance(type_atom, Atom)
    name = type_atom.text
    spec = _relation(type_atom)

    groups, i = _bound_groups(items, 2)
    if i >= len(items):
        args_text = example.split(",")[0] if spec.unary else example
        _syntax(f"{name} needs its arguments in parentheses, e.g. {name}({args_text})", form.pos)
    group = items[i]
    if not isinstance(group, SList):
        _syntax(
            f"expected a bound group [lb,ub] or the arguments (A,B) of {name}, "
            f"found {_describe(group)}",
            group.pos,
        )
    _expect_end(form, i + 1, f"(Constraint {name}[lb,ub](A,B))")

    bounds = _bounds(spec, type_atom, groups)

    args = _arguments(group, name)
    if spec.unary:
        # The original's only way to write most unary constraints is TYPE[..](X,X).
        if len(args) == 2 and args[0].text == args[1].text:
            args = args[:1]
        if len(args) != 1:
            _semantic(f"{name} takes one argument, got {len(args)}", group.pos)
    else:
        if len(args) != 2:
            _semantic(f"{name} takes two arguments (A,B), got {len(args)}", group.pos)
        if args[0].text == args[1].text:
            _semantic(f"{name} relates {args[0].text} to itself", args[1].pos)
    return ConstraintSpec(name, tuple(bounds), tuple(a.text for a in args), form.pos), args


def parse_unary_constraint(text: str, pos: SourcePos | None = None) -> ConstraintSpec:
    """Read a unary constraint on one activity, written without its argument: ``Deadline[0,60000]``.

    The text is read as the domain language reads ``(Constraint TYPE[lb,ub](X))`` (the same
    relation names, bound groups and messages), for the places that name the activity apart
    (a scenario's goals and facts).

    Parameters
    ----------
    text:
        ``TYPE`` followed by its bound groups (none: the relation's defaults).
    pos:
        Where the text is written; errors are placed there (None: at the column in ``text``).

    Raises
    ------
    DDLSyntaxError
        For text that is not ``TYPE[lb,ub]...``.
    DDLSemanticError
        For an unknown or binary relation, a wrong number of bound groups or a bad bound.
    """
    try:
        return _unary_constraint(text, pos)
    except (DDLSyntaxError, DDLSemanticError) as exc:
        if pos is None:
            raise
        raise type(exc)(exc.message, pos) from None


def _unary_constraint(text: str, pos: SourcePos | None) -> ConstraintSpec:
    items = parse(text, "<constraint>")
    shape = "TYPE[lb,ub], e.g. Deadline[0,60000]"
    if not items or not isinstance(items[0], Atom):
        where = items[0].pos if items else SourcePos("<constraint>", 1, 1)
        _syntax(f"a constraint on one activity is written {shape}", where)
    type_atom = items[0]
    spec = _relation(type_atom)
    if not spec.unary:
        unary = ", ".join(sorted(name for name, r in RELATIONS.items() if r.unary))
        _semantic(
            f"{spec.name} relates two activities; a constraint on one activity is one of {unary}",
            type_atom.pos,
        )
    groups, i = _bound_groups(items, 1)
    if i < len(items):
        _syntax(
            f"unexpected {_describe(items[i])}: a constraint on one activity is written "
            f"{spec.name}[lb,ub] (its activity is named apart)",
            items[i].pos,
        )
    return ConstraintSpec(spec.name, tuple(_bounds(spec, type_atom, groups)), (), pos)


# --- the builder ----------------------------------------------------------------------------


@dataclass(frozen=True)
class _OpUses:
    """An operator with the places of its head and resource names, for the second pass."""

    op: Operator
    head_pos: SourcePos
    ref_pos: dict[str, SourcePos]
    resource_atoms: list[Atom]


class _Builder:
    """One use: read a file's forms, then cross-check them (see the module docstring)."""

    def __init__(self, filename: str) -> None:
        self.filename = filename
        self.diagnostics: list[Diagnostic] = []
        self.domain_name: Atom | None = None
        self.domain_pos: SourcePos | None = None
        self.variables: dict[str, Variable] = {}
        self.resources: dict[str, Resource] = {}
        self.operators: list[_OpUses] = []
        self.properties: list[PropertyDecl] = []
        self.property_attrs: dict[tuple[ActivityRef, str], SourcePos] = {}
        self.costs: dict[ActivityRef, CostDecl] = {}
        self.norms: dict[str, SocialNorm] = {}
        self.timelines: list[Atom] = []
        self.ignored: list[tuple[str, SourcePos | None]] = []
        # Every activity reference in the file, with where it is and who names it.
        self.refs: list[tuple[ActivityRef, SourcePos, str | None]] = []
        self.errors: list[DDLSemanticError] = []

    # -- diagnostics -----------------------------------------------------------------------

    def warn(self, message: str, pos: SourcePos | None) -> None:
        """Record a warning (reported, but the domain is still read)."""
        self.diagnostics.append(Diagnostic(Severity.WARNING, message, pos))

    def note(self, message: str, pos: SourcePos | None) -> None:
        """Record a note (information about how a form is read)."""
        self.diagnostics.append(Diagnostic(Severity.NOTE, message, pos))

    def defer(self, message: str, pos: SourcePos | None) -> None:
        """Record a second-pass error; the earliest one in the file is raised at the end."""
        self.errors.append(DDLSemanticError(message, pos))

    # -- pass 1: forms ---------------------------------------------------------------------

    def read(self, nodes: Sequence[Node]) -> None:
        """Read every top-level form in file order (pass 1)."""
        handlers: dict[str, Callable[[SList], None]] = {
            "Domain": self.read_domain,
            "Resource": self.read_resource,
            "TimelinesToShow": self.read_timelines,
            "Property": self.read_property,
            "Cost": self.read_cost,
            "SocialNorm": self.read_norm,
        }
        for node in nodes:
            if not isinstance(node, SList):
                _syntax(f"expected a form such as (Domain NAME), found {_describe(node)}", node.pos)
            if not node.items:
                _syntax("empty form '()'", node.pos)
            keyword = node.head
            if keyword is None:
                _syntax(
                    f"expected a keyword after '(', found {_describe(node.items[0])}",
                    node.items[0].pos,
                )
            if keyword in ROLE_KEYWORDS:
                self.read_variable(node, ROLE_KEYWORDS[keyword])
            elif keyword in OPERATOR_KINDS:
                self.read_operator(node, keyword)
            elif keyword in IGNORED_KEYWORDS:
                self.read_ignored(node, keyword)
            elif keyword in handlers:
                handlers[keyword](node)
            else:
                hint = suggest(keyword, TOP_KEYWORDS)
                _syntax(f"unknown keyword '{keyword}'{hint}", node.items[0].pos)

    def read_domain(self, form: SList) -> None:
        """Read ``(Domain NAME)``; there must be exactly one."""
        if self.domain_pos is not None:
            _semantic(
                f"a second (Domain ...) form; the first is at line {self.domain_pos.line}",
                form.pos,
            )
        if len(form.items) != 2:
            _syntax("the form is written (Domain NAME)", form.pos)
        self.domain_name = _name(form, 1, "the domain's name")
        self.domain_pos = form.pos

    def read_variable(self, form: SList, role: Role) -> None:
        """Read ``(Sensor NAME (Values ...)?)`` and the other declarations of a role."""
        keyword = form.head
        name = _name(form, 1, "a variable name")
        values: tuple[str, ...] | None = None
        if len(form.items) > 2:
            spec = form.items[2]
            if isinstance(spec, Atom):
                _syntax(
                    f"({keyword} NAME) declares one variable; found a second name '{spec.text}'",
                    spec.pos,
                )
            if not (isinstance(spec, SList) and spec.head == "Values"):
                _syntax(f"expected (Values v1 v2 ...), found {_describe(spec)}", spec.pos)
            values = self.read_values(spec)
            _expect_end(form, 3, f"({keyword} NAME (Values v1 v2 ...))")
        previous = self.variables.get(name.text)
        if previous is not None:
            assert previous.pos is not None
            _semantic(
                f"variable {name.text} is declared twice (first as {previous.role.value} "
                f"at line {previous.pos.line})",
                name.pos,
            )
        self.variables[name.text] = Variable(name.text, role, values, form.pos)

    def read_values(self, spec: SList) -> tuple[str, ...]:
        """Read ``(Values v1 v2 ...)``: at least one value, none twice."""
        values: list[str] = []
        i = 1
        while i < len(spec.items):
            start = spec.items[i]
            value, i = take_value(spec.items, i, "a value", spec.pos)
            if value in values:
                _semantic(f"value {value} is listed twice", start.pos)
            values.append(value)
        if not values:
            _syntax("(Values ...) lists no value", spec.pos)
        return tuple(values)

    def read_resource(self, form: SList) -> None:
        """Read ``(Resource NAME CAPACITY)``."""
        shape = "(Resource NAME CAPACITY)"
        name = _name(form, 1, "a resource name")
        if len(form.items) < 3 or not isinstance(form.items[2], Atom):
            _syntax(f"the form is written {shape}", form.pos)
        cap_atom = form.items[2]
        _expect_end(form, 3, shape)
        capacity = _int(cap_atom.text, cap_atom.pos)
        if capacity is None or capacity < 0:
            _semantic(
                f"the capacity of {name.text} must be a non-negative integer, "
                f"got '{cap_atom.text}'",
                cap_atom.pos,
            )
        previous = self.resources.get(name.text)
        if previous is not None:
            assert previous.pos is not None
            _semantic(
                f"resource {name.text} is declared twice (first at line {previous.pos.line})",
                name.pos,
            )
        self.resources[name.text] = Resource(name.text, capacity, form.pos)

    def read_timelines(self, form: SList) -> None:
        """Read ``(TimelinesToShow C1 C2 ...)`` (kept for the timeline pictures)."""
        for node in form.items[1:]:
            if not isinstance(node, Atom):
                _syntax(f"expected a variable name, found {_describe(node)}", node.pos)
            self.timelines.append(node)

    def read_ignored(self, form: SList, keyword: str) -> None:
        """Record a ``Controllable`` / ``Observable`` form as ignored, with a note."""
        shown = " ".join(node_text(n) for n in form.items[1:])
        self.ignored.append((keyword, form.pos))
        self.note(f"({keyword} {shown}) has no effect and is ignored, as in the original", form.pos)

    def read_property(self, form: SList) -> None:
        """Read ``(Property Var::Value (Attr Val) ...)``; an attribute is given once per value."""
        ref, i = parse_ref(form.items, 1, form.pos)
        self.refs.append((ref, form.items[1].pos, None))
        attributes: list[tuple[str, str]] = []
        for node in form.items[i:]:
            attr, value = self.read_attribute(node, "(Attribute Value)")
            key = (ref, attr)
            if key in self.property_attrs:
                _semantic(
                    f"property {attr} of {ref} is declared twice "
                    f"(first at line {self.property_attrs[key].line})",
                    node.pos,
                )
            self.property_attrs[key] = node.pos
            attributes.append((attr, value))
        if not attributes:
            _syntax(
                "the form is written (Property Variable::Value (Attribute Value) ...)", form.pos
            )
        self.properties.append(PropertyDecl(ref, tuple(attributes), form.pos))

    @staticmethod
    def read_attribute(node: Node, shape: str) -> tuple[str, str]:
        """Read ``(Attr Val)``: a name and a value."""
        if not isinstance(node, SList) or len(node.items) < 2:
            _syntax(f"expected {shape}, found {_describe(node)}", node.pos)
        attr = node.items[0]
        if not isinstance(attr, Atom):
            _syntax(f"expected {shape}, found {_describe(attr)}", attr.pos)
        value, j = take_value(node.items, 1, "a value", node.pos)
        if j != len(node.items):
            _syntax(f"expected {shape}, found {_describe(node.items[j])}", node.items[j].pos)
        return attr.text, value

    def read_cost(self, form: SList) -> None:
        """Read ``(Cost Var::Value N)`` with a non-negative N, once per value."""
        shape = "(Cost Variable::Value N)"
        ref, i = parse_ref(form.items, 1, form.pos)
        self.refs.append((ref, form.items[1].pos, None))
        cost_atom = form.items[i] if i < len(form.items) else None
        if not isinstance(cost_atom, Atom):
            _syntax(f"the form is written {shape}", form.pos)
        _expect_end(form, i + 1, shape)
        cost = _weight(cost_atom.text, cost_atom.pos)
        if cost is None:
            _semantic(
                f"the cost of {ref} must be a non-negative number (at most 12 digits and 6 "
                f"decimals), got '{spell(cost_atom.text)}'",
                cost_atom.pos,
            )
        previous = self.costs.get(ref)
        if previous is not None:
            assert previous.pos is not None
            _semantic(
                f"the cost of {ref} is declared twice (first at line {previous.pos.line})",
                form.pos,
            )
        self.costs[ref] = CostDecl(ref, cost, form.pos)

    def read_operator(self, form: SList, kind: str) -> None:
        """Read a ``SimpleOperator``, ``PlanningOperator`` or ``Operator`` form.

        The parts may come in any order; constraint arguments are resolved once the whole
        body is read, so a constraint may name a key defined after it.
        """
        head: ActivityRef | None = None
        head_pos: SourcePos | None = None
        requirements: dict[str, Requirement] = {}
        ref_pos: dict[str, SourcePos] = {}
        resources: dict[str, ResourceUse] = {}
        resource_atoms: list[Atom] = []
        constraints: list[tuple[ConstraintSpec, list[Atom]]] = []
        for node in form.items[1:]:
            keyword = node.head if isinstance(node, SList) else None
            if not isinstance(node, SList) or keyword not in OPERATOR_KEYWORDS:
                if isinstance(node, SList) and keyword is not None:
                    hint = suggest(keyword, OPERATOR_KEYWORDS)
                    _syntax(f"unknown operator keyword '{keyword}'{hint}", node.items[0].pos)
                _syntax(
                    f"expected (Head ...), (RequiredState ...), (AchievedState ...), "
                    f"(RequiredResource ...) or (Constraint ...), found {_describe(node)}",
                    node.pos,
                )
            if keyword == "Head":
                if head_pos is not None:
                    _semantic(f"a second Head (the first is at line {head_pos.line})", node.pos)
                head, j = parse_ref(node.items, 1, node.pos)
                _expect_end(node, j, "(Head Variable::Value)")
                head_pos = node.items[1].pos
            elif keyword in ("RequiredState", "AchievedState"):
                req = self.read_requirement(node, kind, requirements)
                requirements[req.key] = req
                ref_pos[req.key] = node.items[2].pos
            elif keyword == "RequiredResource":
                use, atom = self.read_resource_use(node, resources)
                resources[use.resource] = use
                resource_atoms.append(atom)
            else:
                constraints.append(read_constraint(node))
        if head is None or head_pos is None:
            _semantic("the operator has no (Head Variable::Value)", form.pos)
        for req in requirements.values():
            if req.ref == head:
                _semantic(
                    f"requirement {req.key} is the operator's own head {head}", ref_pos[req.key]
                )
        known = ("Head", *requirements)
        for _, arg_atoms in constraints:
            for atom in arg_atoms:
                if atom.text not in known:
                    _semantic(
                        f"undefined requirement key '{atom.text}'; this operator has "
                        f"{', '.join(known)}",
                        atom.pos,
                    )
        for spec, _ in constraints:
            self.check_relation_use(spec)
        op = Operator(
            kind=kind,
            head=head,
            requirements=tuple(requirements.values()),
            constraints=tuple(spec for spec, _ in constraints),
            resources=tuple(resources.values()),
            index=len(self.operators),
            pos=form.pos,
        )
        self.operators.append(_OpUses(op, head_pos, ref_pos, resource_atoms))
        self.refs.append((head, head_pos, None))
        self.refs.extend((req.ref, ref_pos[key], None) for key, req in requirements.items())

    def read_requirement(self, node: SList, kind: str, seen: dict[str, Requirement]) -> Requirement:
        """Read ``(RequiredState KEY Var::Value)`` or ``(AchievedState KEY Var::Value)``."""
        keyword = node.head
        shape = f"({keyword} KEY Variable::Value)"
        if len(node.items) < 3:
            _syntax(f"the form is written {shape}", node.pos)
        key = _name(node, 1, "a requirement key")
        if key.text == "Head":
            _semantic("'Head' cannot be a requirement key", key.pos)
        ref, j = parse_ref(node.items, 2, node.pos)
        _expect_end(node, j, shape)
        if key.text in seen:
            first = seen[key.text].pos
            assert first is not None
            _semantic(
                f"duplicate requirement key '{key.text}' (first at line {first.line})", key.pos
            )
        effect = keyword == "AchievedState" and kind == "PlanningOperator"
        if keyword == "AchievedState" and not effect:
            self.note(
                f"AchievedState in a {kind} is a plain requirement (only a PlanningOperator "
                "has effects, as in the original)",
                node.pos,
            )
        return Requirement(key.text, ref, effect, node.pos)

    def read_resource_use(
        self, node: SList, seen: dict[str, ResourceUse]
    ) -> tuple[ResourceUse, Atom]:
        """Read ``(RequiredResource NAME(AMOUNT))``; return the use and the atom of NAME."""
        shape = "(RequiredResource NAME(AMOUNT))"
        name = _name(node, 1, "a resource name")
        if len(node.items) != 3 or not isinstance(node.items[2], SList):
            _syntax(f"the form is written {shape}", node.pos)
        amount_list = node.items[2]
        assert isinstance(amount_list, SList)
        if len(amount_list.items) != 1 or not isinstance(amount_list.items[0], Atom):
            _syntax(f"the form is written {shape}", amount_list.pos)
        amount_atom = amount_list.items[0]
        amount = _int(amount_atom.text, amount_atom.pos)
        if amount is None or amount < 0:
            _semantic(
                f"the amount of {name.text} must be a non-negative integer, "
                f"got '{amount_atom.text}'",
                amount_atom.pos,
            )
        if name.text in seen:
            first = seen[name.text].pos
            assert first is not None
            _semantic(
                f"resource {name.text} is already required by this operator "
                f"(first at line {first.line})",
                name.pos,
            )
        return ResourceUse(name.text, amount, node.pos), name

    def check_relation_use(self, spec: ConstraintSpec) -> None:
        """Report relation types that are deprecated, placeholders or differ from the original."""
        relation = RELATIONS[spec.type]
        if spec.type == "DisjunctionRelation":
            self.warn(
                "DisjunctionRelation has no effect (a placeholder in the original too)", spec.pos
            )
        elif relation.alias_of is not None:
            self.note(f"{spec.type} is a deprecated spelling of {relation.alias_of}", spec.pos)
        elif "original" in relation.note:
            self.note(f"{spec.type}: {relation.note}", spec.pos)

    def read_norm(self, form: SList) -> None:
        """Read a ``(SocialNorm NAME ...)`` form (smtplan's extension of the language)."""
        name = _name(form, 1, "the norm's name")
        context: ActivityRef | None = None
        clause_pos: dict[str, SourcePos] = {}
        scope: ActivityRef | None = None
        forbidden: list[Pattern] = []
        obliged: list[Pattern] = []
        constraints: list[tuple[ConstraintSpec, list[Atom]]] = []
        weight: Weight | None = None
        for node in form.items[2:]:
            keyword = node.head if isinstance(node, SList) else None
            if not isinstance(node, SList) or keyword not in NORM_KEYWORDS:
                if keyword is not None:
                    hint = suggest(keyword, NORM_KEYWORDS)
                    assert isinstance(node, SList)
                    _syntax(f"unknown norm keyword '{keyword}'{hint}", node.items[0].pos)
                _syntax(
                    "expected (Context ...), (Scope ...), (Forbidden ...), (Obliged ...), "
                    f"(Constraint ...) or (Weight N), found {_describe(node)}",
                    node.pos,
                )
            single = keyword in ("Context", "Scope", "Weight")
            if single and keyword in clause_pos:
                _semantic(
                    f"a second ({keyword} ...) in norm {name.text} "
                    f"(the first is at line {clause_pos[keyword].line})",
                    node.pos,
                )
            clause_pos.setdefault(keyword, node.pos)
            if keyword in ("Context", "Scope"):
                ref, j = parse_ref(node.items, 1, node.pos)
                _expect_end(node, j, f"({keyword} Variable::Value)")
                self.refs.append((ref, node.items[1].pos, name.text))
                if keyword == "Context":
                    context = ref
                else:
                    scope = ref
            elif keyword in ("Forbidden", "Obliged"):
                patterns = forbidden if keyword == "Forbidden" else obliged
                if len(node.items) < 2:
                    _syntax(f"({keyword} ...) lists no pattern", node.pos)
                j = 1
                while j < len(node.items):
                    pattern, j = self.read_pattern(node.items, j, node.pos, name.text)
                    patterns.append(pattern)
            elif keyword == "Weight":
                shape = "(Weight N)"
                if len(node.items) < 2 or not isinstance(node.items[1], Atom):
                    _syntax(f"the form is written {shape}", node.pos)
                _expect_end(node, 2, shape)
                weight_atom = node.items[1]
                weight = _weight(weight_atom.text, weight_atom.pos)
                if weight is None:
                    _semantic(
                        f"the weight of norm {name.text} must be a non-negative number (at "
                        f"most 12 digits and 6 decimals), got '{spell(weight_atom.text)}'",
                        weight_atom.pos,
                    )
            else:
                constraints.append(read_constraint(node, example="Obliged,Context"))
        if context is None:
            _semantic(f"norm {name.text} has no (Context Variable::Value)", form.pos)
        if not forbidden and not obliged:
            _semantic(
                f"norm {name.text} neither forbids nor obliges anything "
                "(add (Forbidden ...) or (Obliged ...))",
                form.pos,
            )
        present = {"Context": True, "Scope": scope is not None, "Obliged": bool(obliged)}
        for spec, arg_atoms in constraints:
            for atom in arg_atoms:
                if atom.text not in NORM_ARGS:
                    _semantic(
                        f"a norm constraint relates Obliged, Context or Scope, not '{atom.text}'",
                        atom.pos,
                    )
                if not present[atom.text]:
                    _semantic(
                        f"norm {name.text} has no ({atom.text} ...) for its constraint to relate",
                        atom.pos,
                    )
            self.check_relation_use(spec)
        if name.text in self.norms:
            first = self.norms[name.text].pos
            assert first is not None
            _semantic(f"norm {name.text} is declared twice (first at line {first.line})", name.pos)
        self.norms[name.text] = SocialNorm(
            name=name.text,
            context=context,
            scope=scope,
            forbidden=tuple(forbidden),
            obliged=tuple(obliged),
            constraints=tuple(spec for spec, _ in constraints),
            weight=weight,
            pos=form.pos,
        )

    def read_pattern(
        self, items: Sequence[Node], j: int, where: SourcePos, norm: str
    ) -> tuple[Pattern, int]:
        """Read one norm pattern: ``Variable::Value`` or ``(Attribute Value)``."""
        node = items[j]
        if isinstance(node, SList):
            attr, value = self.read_attribute(node, "Variable::Value or (Attribute Value)")
            return Pattern(attribute=(attr, value), pos=node.pos), j + 1
        ref, k = parse_ref(items, j, where)
        self.refs.append((ref, node.pos, norm))
        return Pattern(ref=ref, pos=node.pos), k

    # -- pass 2: cross-references ----------------------------------------------------------

    def check(self) -> None:
        """Cross-check the forms; raise the earliest error, collect the warnings."""
        self.check_refs()
        self.check_resources()
        self.check_norm_properties()
        self.check_production()
        known = {ref.variable for ref, _, _ in self.refs} | set(self.variables)
        for atom in self.timelines:
            if atom.text not in known:
                self.warn(
                    f"TimelinesToShow names {atom.text}, which the domain never uses"
                    f"{suggest(atom.text, known)}",
                    atom.pos,
                )
        if self.errors:
            raise min(self.errors, key=_error_order)

    def check_refs(self) -> None:
        """Check every activity reference against the declarations; warn about sensor heads."""
        warned: set[str] = set()
        # the values each variable is given outside norms, in file order
        used: dict[str, tuple[str, ...]] = {}
        for ref, _, norm in self.refs:
            if norm is None and ref.value not in used.get(ref.variable, ()):
                used[ref.variable] = (*used.get(ref.variable, ()), ref.value)
        for ref, pos, norm in sorted(self.refs, key=lambda r: r[1]):
            var = self.variables.get(ref.variable)
            if var is None:
                if norm is not None:
                    hint = suggest(ref.variable, self.variables)
                    self.defer(
                        f"norm {norm} names variable '{ref.variable}', which is not declared{hint}",
                        pos,
                    )
                elif ref.variable not in warned:
                    warned.add(ref.variable)
                    self.warn(
                        f"variable {ref.variable} is used but never declared (Sensor, "
                        "ContextVariable or Actuator): it is an ordinary state variable",
                        pos,
                    )
                continue
            if var.values is not None or norm is not None:
                # a norm's misspelt value would make the norm never apply
                problem = value_problem(
                    ref.variable, ref.value, var.values, used.get(ref.variable, ())
                )
                if problem is not None:
                    self.defer(problem, pos)
        for uses in self.operators:
            head = uses.op.head
            if self.role(head.variable) is Role.SENSOR:
                self.warn(
                    f"operator head on sensor {head.variable}: sensor values come only from "
                    f"readings, so this operator never justifies {head}",
                    uses.head_pos,
                )

    def check_resources(self) -> None:
        """Check that every used resource is declared; warn about uses above capacity."""
        for uses in self.operators:
            for use, atom in zip(uses.op.resources, uses.resource_atoms, strict=True):
                resource = self.resources.get(use.resource)
                if resource is None:
                    declared = ", ".join(self.resources) or "none"
                    hint = suggest(use.resource, self.resources)
                    self.defer(
                        f"unknown resource '{use.resource}' in RequiredResource{hint} "
                        f"(declared: {declared})",
                        atom.pos,
                    )
                elif use.amount > resource.capacity:
                    self.warn(
                        f"{uses.op.head} uses {use.amount} of {use.resource}, whose capacity "
                        f"is {resource.capacity}: this operator can never be applied",
                        use.pos,
                    )

    def check_norm_properties(self) -> None:
        """Check that every property pattern of a norm is declared by some ``Property``."""
        declared = {attr for decl in self.properties for attr in decl.attributes}
        names = {attr for attr, _ in declared}
        for norm in self.norms.values():
            for pattern in (*norm.forbidden, *norm.obliged):
                if pattern.attribute is None or pattern.attribute in declared:
                    continue
                attr, value = pattern.attribute
                if attr not in names:
                    hint = suggest(attr, names)
                    message = (
                        f"norm {norm.name} names property {attr}, which no Property declares{hint}"
                    )
                else:
                    values = sorted(v for a, v in declared if a == attr)
                    message = (
                        f"norm {norm.name} names ({attr} {value}), which no Property declares "
                        f"(declared values of {attr}: {', '.join(values)})"
                        f"{suggest(value, values)}"
                    )
                self.defer(message, pattern.pos)

    def check_production(self) -> None:
        """Warn about required values that nothing can produce."""
        heads = {uses.op.head for uses in self.operators}
        effects = {r.ref for uses in self.operators for r in uses.op.effects}

        def unproduced(ref: ActivityRef) -> bool:
            """Tell whether nothing can produce ``ref``."""
            role = self.role(ref.variable)
            # Sensor values come from readings; actuator values without an operator are
            # primitive behaviours, dispatched as they are.
            if role in (Role.SENSOR, Role.ACTUATOR):
                return False
            return ref not in heads and ref not in effects

        warned: set[ActivityRef] = set()
        for uses in self.operators:
            for req in uses.op.preconditions:
                if req.ref not in warned and unproduced(req.ref):
                    warned.add(req.ref)
                    self.warn(
                        f"nothing produces {req.ref}: no operator has it as head or effect, and "
                        f"{req.ref.variable} is neither a Sensor nor an Actuator",
                        uses.ref_pos[req.key],
                    )
        for norm in self.norms.values():
            refs = [norm.context, norm.scope, *(p.ref for p in norm.obliged)]
            for ref in refs:
                if ref is not None and ref.variable in self.variables and unproduced(ref):
                    self.warn(
                        f"norm {norm.name} names {ref}, which nothing produces: no operator "
                        f"has it as head or effect",
                        norm.pos,
                    )

    def role(self, name: str) -> Role:
        """Return the declared role of ``name`` (``UNDECLARED`` when there is none)."""
        var = self.variables.get(name)
        return var.role if var is not None else Role.UNDECLARED

    # -- result ----------------------------------------------------------------------------

    def domain(self) -> Domain:
        """Return the model of everything read (after :meth:`check`)."""
        assert self.domain_name is not None
        return Domain(
            name=self.domain_name.text,
            variables=tuple(self.variables.values()),
            operators=tuple(uses.op for uses in self.operators),
            resources=tuple(self.resources.values()),
            properties=tuple(self.properties),
            costs=tuple(self.costs.values()),
            norms=tuple(self.norms.values()),
            timelines_to_show=tuple(atom.text for atom in self.timelines),
            source=self.filename,
            ignored=tuple(self.ignored),
            diagnostics=tuple(sorted(self.diagnostics, key=_diagnostic_order)),
            pos=self.domain_pos,
        )


def _error_order(err: SmtPlanError) -> tuple[int, int]:
    """Return the sort key of an error: its line and column."""
    return (err.pos.line, err.pos.col) if err.pos is not None else (0, 0)


def _diagnostic_order(diag: Diagnostic) -> tuple[int, int]:
    """Return the sort key of a diagnostic: its line and column."""
    # Python's sort is stable: diagnostics at one place keep the order they were found in.
    return (diag.pos.line, diag.pos.col) if diag.pos is not None else (0, 0)


def build_domain(nodes: Sequence[Node], filename: str = "<string>") -> Domain:
    """Build a :class:`Domain` from parsed top-level nodes.

    Raises
    ------
    DDLSyntaxError
        For a malformed form.
    DDLSemanticError
        For a form that is well formed but wrong (see the module docstring).
    """
    builder = _Builder(filename)
    builder.read(nodes)
    if builder.domain_name is None:
        _semantic("the file has no (Domain NAME) form", SourcePos(filename, 1, 1))
    builder.check()
    return builder.domain()


def parse_domain(text: str, filename: str = "<string>") -> Domain:
    """Read a domain from the text of a ``.ddl`` file.

    Parameters
    ----------
    text:
        The whole file.
    filename:
        The name used in positions and kept as ``Domain.source``.

    Returns
    -------
    Domain
        The model; warnings and notes are in ``Domain.diagnostics``.

    Raises
    ------
    DDLSyntaxError
        For text that is not well formed (parentheses, the shape of a form).
    DDLSemanticError
        For a well-formed file that says something wrong.
    """
    return build_domain(parse(text, filename), filename)
