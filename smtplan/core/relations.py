"""The quantitative Allen relations of the meta-CSP framework, as data.

Each relation ``A TYPE B`` (or unary ``TYPE(A)``) is a list of difference constraints
``y - x in [lo, hi]`` over the start (``AS``/``BS``) and end (``AE``/``BE``) points of its
intervals, the origin ``O`` (time 0) and the horizon ``H``.  A bound comes either from one of
the relation's *bound groups* (the ``[lb,ub]`` written after the type in the DDL, or the
relation's defaults) or is a constant of the relation.  ``None`` is an infinite bound.

The table follows the original framework's, with three deliberate differences:

* ``MeetsOrOverlapsOrBefore``: the original posts the converse (``A.S > B.S, A.E > B.E``) because
  of swapped variable names; smtplan posts the relation's meaning, ``A.S < B.S`` and ``A.E < B.E``.
* ``EndsDuring``: the original posts nothing; smtplan posts its meaning, ``B.S < A.E < B.E``.
* ``MetByOrOverlappedByOrIsFinishedByOrDuring``: the original ignores its bound group; smtplan
  applies it to ``B.E - A.S`` (the default ``[0,INF]`` gives the original's constraint).  With
  that, it is the converse of ``MeetsOrOverlapsOrFinishedByOrContains`` (``B`` starts in
  ``(A.S, A.E]``); ``ContainsOrStartedByOrOverlappedByOrMetBy`` (``B`` ends in ``[A.S, A.E)``)
  has no converse in the table.

Disjunctions of basic relations are their *convex hull* (:func:`hull`), as in the original's
``AllenIntervalConstraint(T1, T2, ...)``: the component-wise union of the exact bounds of
``(B.S - A.S, B.E - A.S, B.S - A.E, B.E - A.E)`` under each relation.

Strictness is the original's: the thirteen basic relations (other than the equalities) have a
default gap of ``[1,INF]`` and refuse a lower bound below 1 (``strict``); the ``...OrMeets``
family and the other unions accept 0.  Every interval also carries ``S <= E`` (zero-length
intervals are allowed, as in the original's automatic ``Duration[0,INF]``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType

__all__ = [
    "BASIC_RELATIONS",
    "POINTS",
    "RELATIONS",
    "DiffSpec",
    "RelationSpec",
    "hull",
    "relation",
]

#: The symbolic time points a relation's constraints may mention.
POINTS = ("AS", "AE", "BS", "BE", "O", "H")

Bound = tuple[int | None, int | None]
INF_BOUNDS: Bound = (None, None)


@dataclass(frozen=True)
class DiffSpec:
    """``y - x`` lies in a bound group (``param`` is its index) or in the fixed ``[lo, hi]``."""

    x: str
    y: str
    param: int | None = None
    lo: int | None = None
    hi: int | None = None

    def __post_init__(self) -> None:
        if self.x not in POINTS or self.y not in POINTS:
            raise ValueError(f"unknown time point in {self}")


@dataclass(frozen=True)
class RelationSpec:
    """One relation type: its arity, bound groups and difference constraints.

    Attributes
    ----------
    name:
        The type name exactly as the DDL spells it (case-sensitive, like the original).
    arity:
        1 for unary relations (``Duration[..](X)``), 2 for binary ones.
    defaults:
        The default ``(lo, hi)`` of each bound group, used when the DDL gives none; its length
        is the number of bound groups the type takes.
    strict:
        Per bound group, whether its lower bound must be at least 1 (the original throws a
        ``MalformedBoundsException`` for 0).
    diffs:
        The difference constraints the relation stands for.
    converse:
        The relation that holds with the arguments swapped, where there is one.
    basic:
        True for the thirteen basic Allen relations.
    absolute:
        True when the bounds are absolute times (Release, Deadline, At), where an infinite
        upper bound means the horizon.
    alias_of:
        For deprecated spellings, the name of the relation they stand for.
    note:
        How smtplan differs from the original for this type, if it does.
    """

    name: str
    arity: int
    defaults: tuple[Bound, ...]
    strict: tuple[bool, ...]
    diffs: tuple[DiffSpec, ...]
    converse: str | None = None
    basic: bool = False
    absolute: bool = False
    alias_of: str | None = None
    note: str = ""

    @property
    def params(self) -> int:
        """The number of ``[lb,ub]`` bound groups the type takes."""
        return len(self.defaults)

    @property
    def unary(self) -> bool:
        """Whether the relation constrains one interval (``Duration[..](X)``)."""
        return self.arity == 1


_GAP: Bound = (1, None)  # the strict default gap of basic relations
_ANY: Bound = (0, None)  # the non-strict default


def _d(
    x: str, y: str, param: int | None = None, lo: int | None = None, hi: int | None = None
) -> DiffSpec:
    return DiffSpec(x, y, param, lo, hi)


def _eq(x: str, y: str) -> DiffSpec:
    return DiffSpec(x, y, None, 0, 0)


_TABLE: tuple[RelationSpec, ...] = (
    # --- the thirteen basic relations -------------------------------------------------------
    RelationSpec("Before", 2, (_GAP,), (True,), (_d("AE", "BS", 0),), "After", True),
    RelationSpec("After", 2, (_GAP,), (True,), (_d("BE", "AS", 0),), "Before", True),
    RelationSpec("Meets", 2, (), (), (_eq("AE", "BS"),), "MetBy", True),
    RelationSpec("MetBy", 2, (), (), (_eq("BE", "AS"),), "Meets", True),
    RelationSpec("Equals", 2, (), (), (_eq("AS", "BS"), _eq("BE", "AE")), "Equals", True),
    RelationSpec(
        "Starts", 2, (_GAP,), (True,), (_eq("AS", "BS"), _d("AE", "BE", 0)), "StartedBy", True
    ),
    RelationSpec(
        "StartedBy", 2, (_GAP,), (True,), (_eq("AS", "BS"), _d("BE", "AE", 0)), "Starts", True
    ),
    RelationSpec(
        "During",
        2,
        (_GAP, _GAP),
        (True, True),
        (_d("BS", "AS", 0), _d("AE", "BE", 1)),
        "Contains",
        True,
    ),
    RelationSpec(
        "Contains",
        2,
        (_GAP, _GAP),
        (True, True),
        (_d("AS", "BS", 0), _d("BE", "AE", 1)),
        "During",
        True,
    ),
    RelationSpec(
        "Finishes", 2, (_GAP,), (True,), (_d("BS", "AS", 0), _eq("AE", "BE")), "FinishedBy", True
    ),
    RelationSpec(
        "FinishedBy", 2, (_GAP,), (True,), (_d("AS", "BS", 0), _eq("AE", "BE")), "Finishes", True
    ),
    RelationSpec(
        "Overlaps",
        2,
        (_GAP, _GAP, _GAP),
        (True, True, True),
        (_d("AS", "BS", 0), _d("BS", "AE", 1), _d("AE", "BE", 2)),
        "OverlappedBy",
        True,
    ),
    RelationSpec(
        "OverlappedBy",
        2,
        (_GAP, _GAP, _GAP),
        (True, True, True),
        (_d("BS", "AS", 0), _d("AS", "BE", 1), _d("BE", "AE", 2)),
        "Overlaps",
        True,
    ),
    # --- unary relations ----------------------------------------------------------------------
    RelationSpec("Release", 1, (_ANY,), (False,), (_d("O", "AS", 0),), absolute=True),
    RelationSpec("Deadline", 1, (_ANY,), (False,), (_d("O", "AE", 0),), absolute=True),
    RelationSpec(
        "At", 1, (_ANY, _ANY), (False, False), (_d("O", "AS", 0), _d("O", "AE", 1)), absolute=True
    ),
    RelationSpec("Duration", 1, (_ANY,), (False,), (_d("AS", "AE", 0),)),
    RelationSpec("Forever", 1, (), (), (_eq("AE", "H"),)),
    # --- non-strict forms and named unions ------------------------------------------------------
    RelationSpec("BeforeOrMeets", 2, (_ANY,), (False,), (_d("AE", "BS", 0),), "MetByOrAfter"),
    RelationSpec("MetByOrAfter", 2, (_ANY,), (False,), (_d("BE", "AS", 0),), "BeforeOrMeets"),
    RelationSpec(
        "MetByOrOverlappedBy",
        2,
        (_ANY,),
        (False,),
        (_d("BS", "AS", lo=1), _d("AS", "BE", 0), _d("BE", "AE", lo=1)),
    ),
    RelationSpec(
        "MetByOrOverlappedByOrAfter",
        2,
        (),
        (),
        (_d("BS", "AS", lo=1), _d("BE", "AE", lo=1)),
        "MeetsOrOverlapsOrBefore",
    ),
    RelationSpec(
        "MetByOrOverlappedByOrIsFinishedByOrDuring",
        2,
        (_ANY,),
        (False,),
        (_d("BS", "AS", lo=1), _d("AS", "BE", 0)),
        "MeetsOrOverlapsOrFinishedByOrContains",
        note="the original ignores the bound group; smtplan applies it to B.E - A.S",
    ),
    RelationSpec(
        "MeetsOrOverlapsOrBefore",
        2,
        (),
        (),
        (_d("AS", "BS", lo=1), _d("AE", "BE", lo=1)),
        "MetByOrOverlappedByOrAfter",
        note="the original posts the converse (A.S > B.S, A.E > B.E); smtplan posts A.S < B.S, "
        "A.E < B.E",
    ),
    RelationSpec(
        "DuringOrEquals",
        2,
        (_ANY, _ANY),
        (False, False),
        (_d("BS", "AS", 0), _d("AE", "BE", 1)),
    ),
    RelationSpec(
        "DuringOrEqualsOrStartsOrFinishes",
        2,
        (_ANY, _ANY),
        (False, False),
        (_d("BS", "AS", 0), _d("AE", "BE", 1)),
    ),
    RelationSpec(
        "MeetsOrOverlapsOrFinishedByOrContains",
        2,
        (_ANY,),
        (False,),
        (_d("AS", "BS", lo=1), _d("BS", "AE", 0)),
        "MetByOrOverlappedByOrIsFinishedByOrDuring",
        note="PDDL 'at start'",
    ),
    RelationSpec(
        "ContainsOrStartedByOrOverlappedByOrMetBy",
        2,
        (_ANY,),
        (False,),
        (_d("BE", "AE", lo=1), _d("AS", "BE", 0)),
        note="PDDL 'at end'",
    ),
    RelationSpec("StartsOrStartedBy", 2, (_ANY,), (False,), (_d("AS", "BS", 0),)),
    RelationSpec(
        "StartStart",
        2,
        (_ANY,),
        (False,),
        (_d("AS", "BS", 0),),
        alias_of="StartsOrStartedBy",
        note="deprecated spelling of StartsOrStartedBy",
    ),
    RelationSpec("EndsOrEndedBy", 2, (_ANY,), (False,), (_d("AE", "BE", 0),)),
    RelationSpec(
        "EndEnd",
        2,
        (_ANY,),
        (False,),
        (_d("AE", "BE", 0),),
        alias_of="EndsOrEndedBy",
        note="deprecated spelling of EndsOrEndedBy",
    ),
    RelationSpec(
        "NotBeforeAndNotAfter",
        2,
        (),
        (),
        (_d("AS", "BE", lo=0), _d("BS", "AE", lo=0)),
        "NotBeforeAndNotAfter",
    ),
    RelationSpec(
        "EndsDuring",
        2,
        (),
        (),
        (_d("BS", "AE", lo=1), _d("AE", "BE", lo=1)),
        note="the original posts nothing; smtplan posts B.S < A.E < B.E",
    ),
    RelationSpec(
        "DisjunctionRelation",
        2,
        (),
        (),
        (),
        note="a placeholder in the original with no constraints; it has no effect here either",
    ),
)

#: Every relation type by its DDL name.
RELATIONS: Mapping[str, RelationSpec] = MappingProxyType({r.name: r for r in _TABLE})

#: The thirteen basic Allen relations, in the table's order.
BASIC_RELATIONS: tuple[str, ...] = tuple(r.name for r in _TABLE if r.basic)


def relation(name: str) -> RelationSpec:
    """Return the relation called ``name``.

    Raises
    ------
    KeyError
        If there is no such relation (the DDL reader turns this into a positioned error with a
        did-you-mean suggestion).
    """
    return RELATIONS[name]


#: The four differences a convex hull bounds, as ``y - x``: B.S-A.S, B.E-A.S, B.S-A.E, B.E-A.E.
HULL_COMPONENTS: tuple[tuple[str, str], ...] = (
    ("AS", "BS"),
    ("AS", "BE"),
    ("AE", "BS"),
    ("AE", "BE"),
)

_HULL_POINTS = ("AS", "AE", "BS", "BE")


def _minimal_bounds(spec: RelationSpec) -> dict[tuple[str, str], Bound]:
    """Return the exact bounds of every ``y - x`` under ``spec`` with default bounds.

    Floyd-Warshall on the four points with ``S <= E`` for both intervals: the minimal network
    of a consistent STN (Dechter, Meiri & Pearl 1991).  A basic relation is satisfiable, so
    there is no negative cycle.
    """
    idx = {p: i for i, p in enumerate(_HULL_POINTS)}
    inf = float("inf")
    d = [[0.0 if i == j else inf for j in range(4)] for i in range(4)]

    def post(x: str, y: str, lo: int | None, hi: int | None) -> None:
        i, j = idx[x], idx[y]
        if hi is not None:
            d[i][j] = min(d[i][j], hi)
        if lo is not None:
            d[j][i] = min(d[j][i], -lo)

    post("AS", "AE", 0, None)
    post("BS", "BE", 0, None)
    for diff in spec.diffs:
        lo, hi = spec.defaults[diff.param] if diff.param is not None else (diff.lo, diff.hi)
        post(diff.x, diff.y, lo, hi)
    for k in range(4):
        for i in range(4):
            for j in range(4):
                if d[i][k] + d[k][j] < d[i][j]:
                    d[i][j] = d[i][k] + d[k][j]
    out: dict[tuple[str, str], Bound] = {}
    for x, y in HULL_COMPONENTS:
        i, j = idx[x], idx[y]
        out[(x, y)] = (
            None if d[j][i] == inf else int(-d[j][i]),
            None if d[i][j] == inf else int(d[i][j]),
        )
    return out


def hull(types: Sequence[str]) -> RelationSpec:
    """Return the convex hull of a disjunction of basic relations, as a relation.

    For each basic relation (with its default bounds, on intervals with ``S <= E``) the exact
    bounds of ``B.S - A.S``, ``B.E - A.S``, ``B.S - A.E`` and ``B.E - A.E`` are computed; the
    hull bounds each difference by the union (smallest lower, largest upper bound) over the
    relations, and drops the differences that end up unbounded both ways, as the original's
    ``getQuantitativeTranslationOfAllen`` does.

    Parameters
    ----------
    types:
        Names of basic relations (repetitions and order do not matter).

    Returns
    -------
    RelationSpec
        A binary relation without bound groups named like ``Before|Meets`` (the basic
        relations in table order), with one fixed :class:`DiffSpec` per bounded difference;
        :func:`smtplan.temporal.stn.relation_constraints` accepts it in place of a name.
        The hull of all thirteen has no constraints.

    Raises
    ------
    ValueError
        If ``types`` is empty or names something other than a basic relation.
    """
    names = set(types)
    if not names:
        raise ValueError("the hull of an empty disjunction is undefined (it is unsatisfiable)")
    bad = sorted(n for n in names if n not in RELATIONS or not RELATIONS[n].basic)
    if bad:
        raise ValueError(f"a convex hull combines basic Allen relations only, not {bad}")
    ordered = tuple(n for n in BASIC_RELATIONS if n in names)
    return _hull(ordered)


@lru_cache(maxsize=256)
def _hull(ordered: tuple[str, ...]) -> RelationSpec:
    union: dict[tuple[str, str], Bound] = {}
    for name in ordered:
        for key, (lo, hi) in _minimal_bounds(RELATIONS[name]).items():
            if key not in union:
                union[key] = (lo, hi)
            else:
                ulo, uhi = union[key]
                union[key] = (
                    None if ulo is None or lo is None else min(ulo, lo),
                    None if uhi is None or hi is None else max(uhi, hi),
                )
    diffs = tuple(
        DiffSpec(x, y, None, lo, hi) for (x, y), (lo, hi) in union.items() if (lo, hi) != INF_BOUNDS
    )
    return RelationSpec("|".join(ordered), 2, (), (), diffs, note="convex hull of a disjunction")
