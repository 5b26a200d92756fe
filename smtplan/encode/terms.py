"""Typed terms of the planner's SMT problems, and their one printer.

Planning builds its problems from these terms; only :mod:`smtplan.encode` turns them into
SMT-LIB text and reads models back, so names such as ``s7`` or ``makespan`` never cross a
module boundary.  The vocabulary is what difference logic with Booleans needs:

* variables named by structured keys: :class:`IntVar` and :class:`BoolVar` (a ``kind`` of
  lowercase letters and non-negative integer ``ids``);
* integer constants (plain ``int``), :data:`TRUE` and :data:`FALSE`;
* comparisons (:class:`Cmp`) of a variable, a constant or a difference (:class:`Sub`) with a
  variable or a constant: the difference atoms ``x - y <= c`` and the bounds ``x <= c``;
* :class:`Not`, :class:`And`, :class:`Or`, :class:`Implies`, :class:`Iff`;
* :class:`AtMost` (Z3's cardinality constraint) and :class:`PbLe` (a pseudo-Boolean sum).

Terms are immutable named tuples (cheap to make: a planning step builds thousands) and compare
by type and value.  The constructors :func:`and_`, :func:`or_`, :func:`not_`, :func:`implies`
and :func:`at_most_one` simplify constants away, and :func:`difference` writes ``y - x in
[lo, hi]`` as atoms; the encoders use those.  :class:`Printer` writes SMT-LIB: a variable's
name is its kind followed by its indices joined by ``_`` (``IntVar("s", (7,))`` is ``s7``,
``BoolVar("r", (7, 2))`` is ``r7_2``), which is injective because kinds are letters only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from enum import StrEnum
from typing import Any, NamedTuple, TypeAlias, TypeVar

__all__ = [
    "FALSE",
    "TRUE",
    "And",
    "AtMost",
    "BoolConst",
    "BoolTerm",
    "BoolVar",
    "Cmp",
    "Iff",
    "Implies",
    "IntTerm",
    "IntVar",
    "Not",
    "Or",
    "PbLe",
    "Printer",
    "Rel",
    "Sub",
    "Var",
    "and_",
    "at_most_one",
    "difference",
    "eq",
    "ge",
    "implies",
    "le",
    "lt",
    "not_",
    "num",
    "or_",
    "pb_le",
    "sub",
]


def _eq(a: tuple[Any, ...], b: object) -> bool:
    """Terms compare by type and value: as plain tuples ``And((x, y))`` would equal
    ``Or((x, y))``, and an integer variable the Boolean one of the same key."""
    return type(a) is type(b) and tuple.__eq__(a, b)


def _ne(a: tuple[Any, ...], b: object) -> bool:
    return not _eq(a, b)


_T = TypeVar("_T", bound=type)


def _by_type(cls: _T) -> _T:
    """Make a named tuple compare by type and value (its hash stays the tuple's)."""
    # setattr: assigning to the methods of a class is what mypy refuses to check
    setattr(cls, "__eq__", _eq)  # noqa: B010
    setattr(cls, "__ne__", _ne)  # noqa: B010
    setattr(cls, "__hash__", tuple.__hash__)  # noqa: B010
    return cls


@_by_type
class IntVar(NamedTuple):
    """An integer variable: ``kind`` (lowercase letters) and its indices."""

    kind: str
    ids: tuple[int, ...] = ()


@_by_type
class BoolVar(NamedTuple):
    """A Boolean variable: ``kind`` (lowercase letters) and its indices."""

    kind: str
    ids: tuple[int, ...] = ()


@_by_type
class BoolConst(NamedTuple):
    """``true`` or ``false`` (use :data:`TRUE` and :data:`FALSE`, compared by identity)."""

    value: bool


TRUE = BoolConst(True)
FALSE = BoolConst(False)

Var: TypeAlias = IntVar | BoolVar


@_by_type
class Sub(NamedTuple):
    """The difference ``left - right`` of two integer terms."""

    left: IntTerm
    right: IntTerm


#: an integer term: a variable or a constant
IntTerm: TypeAlias = IntVar | int


class Rel(StrEnum):
    """A comparison, written as SMT-LIB writes it."""

    LE = "<="
    LT = "<"
    GE = ">="
    EQ = "="


@_by_type
class Cmp(NamedTuple):
    """``left rel right``: a bound on a variable or a difference atom."""

    rel: Rel
    left: IntTerm | Sub
    right: IntTerm


@_by_type
class Not(NamedTuple):
    arg: BoolTerm


@_by_type
class And(NamedTuple):
    args: tuple[BoolTerm, ...]


@_by_type
class Or(NamedTuple):
    args: tuple[BoolTerm, ...]


@_by_type
class Implies(NamedTuple):
    premise: BoolTerm
    conclusion: BoolTerm


@_by_type
class Iff(NamedTuple):
    """Both sides have the same truth value."""

    left: BoolTerm
    right: BoolTerm


@_by_type
class AtMost(NamedTuple):
    """At most ``k`` of ``args`` hold."""

    k: int
    args: tuple[BoolTerm, ...]


@_by_type
class PbLe(NamedTuple):
    """The weights of the ``args`` that hold sum to at most ``bound``."""

    bound: int
    weights: tuple[int, ...]
    args: tuple[BoolTerm, ...]


BoolTerm: TypeAlias = BoolVar | BoolConst | Cmp | Not | And | Or | Implies | Iff | AtMost | PbLe


# -- constructors ----------------------------------------------------------------------------


# The constructors below make terms with ``tuple.__new__``: a named tuple's own ``__new__`` is
# a Python function, and a planning step makes thousands of terms.
_new = tuple.__new__


def le(left: IntTerm | Sub, right: IntTerm) -> Cmp:
    return _new(Cmp, (Rel.LE, left, right))


def lt(left: IntTerm | Sub, right: IntTerm) -> Cmp:
    return _new(Cmp, (Rel.LT, left, right))


def ge(left: IntTerm | Sub, right: IntTerm) -> Cmp:
    return _new(Cmp, (Rel.GE, left, right))


def eq(left: IntTerm | Sub, right: IntTerm) -> Cmp:
    return _new(Cmp, (Rel.EQ, left, right))


def sub(left: IntTerm, right: IntTerm) -> Sub:
    """The difference ``left - right``."""
    return _new(Sub, (left, right))


def and_(*parts: BoolTerm) -> BoolTerm:
    """The conjunction, without ``true`` parts (``false`` if any part is)."""
    return _connect(parts, TRUE, FALSE, And)


def or_(*parts: BoolTerm) -> BoolTerm:
    """The disjunction, without ``false`` parts (``true`` if any part is)."""
    return _connect(parts, FALSE, TRUE, Or)


def _connect(
    parts: tuple[BoolTerm, ...], unit: BoolConst, zero: BoolConst, cls: type[And] | type[Or]
) -> BoolTerm:
    kept = [p for p in parts if p is not unit]
    for p in kept:
        if p is zero:
            return zero
    if not kept:
        return unit
    return kept[0] if len(kept) == 1 else _new(cls, (tuple(kept),))


def not_(p: BoolTerm) -> BoolTerm:
    if p is TRUE:
        return FALSE
    if p is FALSE:
        return TRUE
    return _new(Not, (p,))


def implies(a: BoolTerm, b: BoolTerm) -> BoolTerm:
    if a is TRUE:
        return b
    if a is FALSE or b is TRUE:
        return TRUE
    return _new(Implies, (a, b))


def at_most_one(lits: Iterable[BoolTerm]) -> BoolTerm:
    """At most one of the literals holds (Z3's cardinality constraint, linear in size)."""
    kept = [x for x in lits if x is not FALSE]
    if len(kept) <= 1:
        return TRUE
    if len(kept) == 2:
        return or_(not_(kept[0]), not_(kept[1]))
    return AtMost(1, tuple(kept))


def pb_le(terms: Sequence[tuple[int, BoolTerm]], bound: int) -> PbLe:
    """The weighted literals ``(weight, literal)`` sum to at most ``bound``."""
    return PbLe(bound, tuple(w for w, _ in terms), tuple(x for _, x in terms))


def difference(x: IntTerm, y: IntTerm, lo: int | None, hi: int | None) -> list[BoolTerm]:
    """The atoms of ``y - x in [lo, hi]`` (None: unbounded); ``x`` and ``y`` are variables or
    constants.

    The one difference-constraint function: the planner's relations and the STN's encoding
    both write their constraints with it.  Constants fold into bounds on the other side, two
    constants (or twice the same variable) into nothing or :data:`FALSE`.
    """
    xc = x if type(x) is int else None
    yc = y if type(y) is int else None
    if x == y and xc is None:
        xc = yc = 0
    if xc is not None and yc is not None:
        ok = (lo is None or yc - xc >= lo) and (hi is None or yc - xc <= hi)
        return [] if ok else [FALSE]
    out: list[BoolTerm] = []
    if xc is not None:
        assert not isinstance(y, int)
        if lo is not None:
            out.append(ge(y, lo + xc))
        if hi is not None:
            out.append(le(y, hi + xc))
        return out
    if yc is not None:
        assert not isinstance(x, int)
        # yc - x in [lo, hi]  <=>  x in [yc - hi, yc - lo]
        if hi is not None:
            out.append(ge(x, yc - hi))
        if lo is not None:
            out.append(le(x, yc - lo))
        return out
    if lo is not None and hi is not None and lo == hi:
        if lo == 0:
            return [eq(y, x)]
        return [eq(sub(y, x), lo)]
    if lo is not None:
        out.append(ge(sub(y, x), lo))
    if hi is not None:
        out.append(le(sub(y, x), hi))
    return out


# -- printing --------------------------------------------------------------------------------


def num(c: int) -> str:
    """An integer literal (SMT-LIB writes negatives as ``(- 5)``)."""
    return str(c) if c >= 0 else f"(- {-c})"


#: kinds the SMT layer uses for its own variables (tracking literals, soft terms, guards)
RESERVED = frozenset({"trk", "sv", "gd", "ka"})

_KEYWORDS = frozenset({"and", "or", "not", "true", "false", "let", "ite", "distinct", "xor"})


_NAMES: dict[Var, str] = {}


def var_name(var: Var) -> str:
    """The SMT-LIB name of a variable (see the module docstring).

    Raises
    ------
    ValueError
        If the kind is not lowercase letters, an index is negative, or the name would be a
        keyword of SMT-LIB.
    """
    name = _NAMES.get(var)
    if name is None:
        name = _NAMES[var] = _name(var)
    return name


def _name(var: Var) -> str:
    kind, ids = var
    if not (kind.isascii() and kind.isalpha() and kind.islower()):
        raise ValueError(f"a variable kind is lowercase letters, not {kind!r}")
    if any(i < 0 for i in ids):
        raise ValueError(f"variable indices are non-negative: {var!r}")
    if not ids and kind in _KEYWORDS:
        raise ValueError(f"{kind!r} is an SMT-LIB keyword")
    return kind + "_".join(map(str, ids))


class Printer:
    """SMT-LIB text of terms, naming each variable once.

    ``on_new`` is called with every variable the printer names for the first time (the problem
    declares it then).  Names are kept, so naming a variable again is a dictionary look-up.
    Printing dispatches on the term's type through a table: a planning step prints thousands
    of terms, and a chain of ``isinstance`` tests cost a third of it.
    """

    def __init__(
        self, on_new: Callable[[Var, str], None] | None = None, whole_equalities: bool = False
    ) -> None:
        self.names: dict[Var, str] = {}
        self._on_new = on_new
        #: print an equality as ``=`` (else as two inequalities: see :func:`_cmp`)
        self.whole_equalities = whole_equalities

    def var(self, v: Var) -> str:
        """The name of a variable."""
        name = self.names.get(v)
        if name is None:
            name = self.names[v] = var_name(v)
            if self._on_new is not None:
                self._on_new(v, name)
        return name

    def int_text(self, t: IntTerm | Sub) -> str:
        """The text of an integer term."""
        return _int(self, t)

    def text(self, t: BoolTerm) -> str:
        """The text of a Boolean term."""
        return _TEXT[type(t)](self, t)


def _int(p: Printer, t: IntTerm | Sub) -> str:
    if type(t) is IntVar:
        return p.names.get(t) or p.var(t)
    if type(t) is Sub:
        return f"(- {_int(p, t.left)} {_int(p, t.right)})"
    assert isinstance(t, int)
    return str(t) if t >= 0 else f"(- {-t})"


def _all(p: Printer, args: tuple[BoolTerm, ...]) -> str:
    return " ".join([_TEXT[type(a)](p, a) for a in args])


def _bool_var(p: Printer, t: BoolVar) -> str:
    return p.names.get(t) or p.var(t)


def _cmp(p: Printer, t: Cmp) -> str:
    rel, left, right = t
    a, b = _int(p, left), _int(p, right)
    if rel == "=" and not p.whole_equalities:
        # as two inequalities: Z3 splits an equality so when it first simplifies a problem,
        # but not in a solver that has checked already, whose difference-logic theory then
        # gives up on it ("incomplete") inside a clause
        return f"(and (<= {a} {b}) (>= {a} {b}))"
    return f"({rel} {a} {b})"


def _implies(p: Printer, t: Implies) -> str:
    a, b = t
    return f"(=> {_TEXT[type(a)](p, a)} {_TEXT[type(b)](p, b)})"


def _and(p: Printer, t: And) -> str:
    return f"(and {_all(p, t.args)})"


def _or(p: Printer, t: Or) -> str:
    return f"(or {_all(p, t.args)})"


def _not(p: Printer, t: Not) -> str:
    return f"(not {p.text(t.arg)})"


def _const(p: Printer, t: BoolConst) -> str:
    return "true" if t.value else "false"


def _iff(p: Printer, t: Iff) -> str:
    return f"(= {p.text(t.left)} {p.text(t.right)})"


def _at_most(p: Printer, t: AtMost) -> str:
    return f"((_ at-most {t.k}) {_all(p, t.args)})"


def _pb_le(p: Printer, t: PbLe) -> str:
    ws = " ".join(map(str, t.weights))
    return f"((_ pble {t.bound} {ws}) {_all(p, t.args)})"


_TEXT: dict[type, Callable[[Printer, Any], str]] = {
    BoolVar: _bool_var,
    Cmp: _cmp,
    Implies: _implies,
    And: _and,
    Or: _or,
    Not: _not,
    BoolConst: _const,
    Iff: _iff,
    AtMost: _at_most,
    PbLe: _pb_le,
}
