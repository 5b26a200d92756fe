"""The relation table against the relations' definitions, converses, JEPD and convex hulls."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.core.relations import BASIC_RELATIONS, RELATIONS, hull
from smtplan.temporal.stn import STN, Interval, add_interval, add_relation, relation_constraints

HORIZON = 15
A = Interval(1, 2)
B = Interval(3, 4)

Bound = tuple[int | None, int | None]


def within(x: int, b: Bound) -> bool:
    """Whether ``x`` lies in the bound group ``b`` (None: INF)."""
    lo, hi = b
    return (lo is None or x >= lo) and (hi is None or x <= hi)


def absolute(b: Bound) -> Bound:
    """An absolute bound: an infinite upper bound means the horizon."""
    return (b[0], HORIZON if b[1] is None else b[1])


# The definitions, written from the relations' meaning in words (semantics section 2 and the
# documented deviations), not from the table: ``a`` and ``b`` are (start, end), ``g`` the
# bound groups.
Oracle = Callable[[tuple[int, int], tuple[int, int], list[Bound]], bool]
DEFINITIONS: dict[str, Oracle] = {
    # A ends, then B starts, with the gap in g0.
    "Before": lambda a, b, g: within(b[0] - a[1], g[0]),
    # B ends, then A starts.
    "After": lambda a, b, g: within(a[0] - b[1], g[0]),
    "Meets": lambda a, b, g: a[1] == b[0],
    "MetBy": lambda a, b, g: b[1] == a[0],
    "Equals": lambda a, b, g: a == b,
    # Same start; A ends first, by g0.
    "Starts": lambda a, b, g: a[0] == b[0] and within(b[1] - a[1], g[0]),
    "StartedBy": lambda a, b, g: a[0] == b[0] and within(a[1] - b[1], g[0]),
    # A inside B: B starts first by g0, A ends first by g1.
    "During": lambda a, b, g: within(a[0] - b[0], g[0]) and within(b[1] - a[1], g[1]),
    "Contains": lambda a, b, g: within(b[0] - a[0], g[0]) and within(a[1] - b[1], g[1]),
    # Same end; B starts first, by g0.
    "Finishes": lambda a, b, g: a[1] == b[1] and within(a[0] - b[0], g[0]),
    "FinishedBy": lambda a, b, g: a[1] == b[1] and within(b[0] - a[0], g[0]),
    # A starts first (g0), they overlap (g1), B ends last (g2).
    "Overlaps": lambda a, b, g: (
        within(b[0] - a[0], g[0]) and within(a[1] - b[0], g[1]) and within(b[1] - a[1], g[2])
    ),
    "OverlappedBy": lambda a, b, g: (
        within(a[0] - b[0], g[0]) and within(b[1] - a[0], g[1]) and within(a[1] - b[1], g[2])
    ),
    # Absolute times (INF is the horizon).
    "Release": lambda a, b, g: within(a[0], absolute(g[0])),
    "Deadline": lambda a, b, g: within(a[1], absolute(g[0])),
    "At": lambda a, b, g: within(a[0], absolute(g[0])) and within(a[1], absolute(g[1])),
    "Duration": lambda a, b, g: within(a[1] - a[0], g[0]),
    "Forever": lambda a, b, g: a[1] == HORIZON,
    "BeforeOrMeets": lambda a, b, g: within(b[0] - a[1], g[0]),
    "MetByOrAfter": lambda a, b, g: within(a[0] - b[1], g[0]),
    # B starts first, A starts no later than B ends (the gap in g0), A ends last.
    "MetByOrOverlappedBy": lambda a, b, g: (
        b[0] < a[0] and within(b[1] - a[0], g[0]) and b[1] < a[1]
    ),
    "MetByOrOverlappedByOrAfter": lambda a, b, g: b[0] < a[0] and b[1] < a[1],
    # A starts inside (B.S, B.E]; the bound group applies to B.E - A.S (a documented fix).
    "MetByOrOverlappedByOrIsFinishedByOrDuring": lambda a, b, g: (
        b[0] < a[0] and within(b[1] - a[0], g[0])
    ),
    # Its meaning, A.S < B.S and A.E < B.E (the original posts the converse).
    "MeetsOrOverlapsOrBefore": lambda a, b, g: a[0] < b[0] and a[1] < b[1],
    # A inside B, borders allowed, with the gaps g0 (starts) and g1 (ends).
    "DuringOrEquals": lambda a, b, g: within(a[0] - b[0], g[0]) and within(b[1] - a[1], g[1]),
    "DuringOrEqualsOrStartsOrFinishes": lambda a, b, g: (
        within(a[0] - b[0], g[0]) and within(b[1] - a[1], g[1])
    ),
    # B starts inside (A.S, A.E], with A.E - B.S in g0.
    "MeetsOrOverlapsOrFinishedByOrContains": lambda a, b, g: (
        a[0] < b[0] and within(a[1] - b[0], g[0])
    ),
    # B ends inside [A.S, A.E), with B.E - A.S in g0.
    "ContainsOrStartedByOrOverlappedByOrMetBy": lambda a, b, g: (
        b[1] < a[1] and within(b[1] - a[0], g[0])
    ),
    "StartsOrStartedBy": lambda a, b, g: within(b[0] - a[0], g[0]),
    "StartStart": lambda a, b, g: within(b[0] - a[0], g[0]),
    "EndsOrEndedBy": lambda a, b, g: within(b[1] - a[1], g[0]),
    "EndEnd": lambda a, b, g: within(b[1] - a[1], g[0]),
    # The intervals intersect (touching counts).
    "NotBeforeAndNotAfter": lambda a, b, g: a[0] <= b[1] and b[0] <= a[1],
    # Its meaning, B.S < A.E < B.E (the original posts nothing).
    "EndsDuring": lambda a, b, g: b[0] < a[1] < b[1],
    "DisjunctionRelation": lambda a, b, g: True,
}

# The qualitative definitions of the thirteen basic relations (default bounds: strict).
QUALITATIVE: dict[str, Callable[[tuple[int, int], tuple[int, int]], bool]] = {
    "Before": lambda a, b: a[1] < b[0],
    "After": lambda a, b: b[1] < a[0],
    "Meets": lambda a, b: a[1] == b[0],
    "MetBy": lambda a, b: b[1] == a[0],
    "Equals": lambda a, b: a == b,
    "Starts": lambda a, b: a[0] == b[0] and a[1] < b[1],
    "StartedBy": lambda a, b: a[0] == b[0] and b[1] < a[1],
    "During": lambda a, b: b[0] < a[0] and a[1] < b[1],
    "Contains": lambda a, b: a[0] < b[0] and b[1] < a[1],
    "Finishes": lambda a, b: a[1] == b[1] and b[0] < a[0],
    "FinishedBy": lambda a, b: a[1] == b[1] and a[0] < b[0],
    "Overlaps": lambda a, b: a[0] < b[0] < a[1] < b[1],
    "OverlappedBy": lambda a, b: b[0] < a[0] < b[1] < a[1],
}


def holds(cons: list[tuple[int, int, int | None, int | None]], values: dict[int, int]) -> bool:
    """Whether concrete times satisfy difference constraints ``v - u in [lo, hi]``."""
    return all(within(values[v] - values[u], (lo, hi)) for u, v, lo, hi in cons)


def times(a: tuple[int, int], b: tuple[int, int]) -> dict[int, int]:
    return {STN.ORIGIN: 0, A.start: a[0], A.end: a[1], B.start: b[0], B.end: b[1]}


def interval(lo: int = 0, hi: int = HORIZON) -> st.SearchStrategy[tuple[int, int]]:
    return st.tuples(st.integers(lo, hi), st.integers(lo, hi)).map(lambda p: tuple(sorted(p)))


def proper_interval() -> st.SearchStrategy[tuple[int, int]]:
    return st.tuples(st.integers(0, 12), st.integers(1, 6)).map(lambda p: (p[0], p[0] + p[1]))


@st.composite
def bound_groups(draw: st.DrawFn, name: str) -> list[Bound]:
    """Draw the bound groups of a relation (empty: the defaults), valid for its strictness."""
    spec = RELATIONS[name]
    if spec.params == 0 or draw(st.booleans()):
        return []
    groups = []
    for strict in spec.strict:
        lo_min = 1 if strict else (0 if spec.absolute else -4)
        lo = draw(st.integers(lo_min, 8))
        hi = draw(st.one_of(st.none(), st.integers(lo, 12)))
        groups.append((lo, hi))
    return groups


def effective(name: str, groups: list[Bound]) -> list[Bound]:
    return groups or list(RELATIONS[name].defaults)


def test_the_table_has_every_type_of_the_semantics() -> None:
    assert set(RELATIONS) == set(DEFINITIONS)
    assert tuple(QUALITATIVE) == BASIC_RELATIONS


@pytest.mark.parametrize("name", sorted(DEFINITIONS))
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_constraints_hold_exactly_when_the_definition_holds(name: str, data: st.DataObject) -> None:
    groups = data.draw(bound_groups(name), label="bounds")
    a = data.draw(interval(), label="A")
    b = data.draw(interval(), label="B")
    spec = RELATIONS[name]
    cons = relation_constraints(name, groups, A, None if spec.unary else B, horizon=HORIZON)
    assert holds(cons, times(a, b)) == DEFINITIONS[name](a, b, effective(name, groups))


@pytest.mark.parametrize("name", BASIC_RELATIONS)
@settings(max_examples=60, deadline=None)
@given(a=interval(), b=interval())
def test_basic_relations_with_defaults_are_the_qualitative_allen_relations(
    name: str, a: tuple[int, int], b: tuple[int, int]
) -> None:
    cons = relation_constraints(name, [], A, B, horizon=None)
    assert holds(cons, times(a, b)) == QUALITATIVE[name](a, b)


@settings(max_examples=200, deadline=None)
@given(a=proper_interval(), b=proper_interval())
def test_the_basic_relations_are_mutually_exclusive_and_jointly_exhaustive(
    a: tuple[int, int], b: tuple[int, int]
) -> None:
    holding = [
        name
        for name in BASIC_RELATIONS
        if holds(relation_constraints(name, [], A, B, horizon=None), times(a, b))
    ]
    assert len(holding) == 1, holding


CONVERSES = sorted(n for n, s in RELATIONS.items() if s.converse is not None)


def test_converses_are_symmetric_and_have_the_same_bound_groups() -> None:
    assert CONVERSES
    for name in CONVERSES:
        spec, conv = RELATIONS[name], RELATIONS[RELATIONS[name].converse]
        assert conv.converse == name
        assert (conv.arity, conv.defaults, conv.strict) == (spec.arity, spec.defaults, spec.strict)


@pytest.mark.parametrize("name", CONVERSES)
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_a_relation_and_its_converse_agree_with_swapped_arguments(
    name: str, data: st.DataObject
) -> None:
    groups = data.draw(bound_groups(name), label="bounds")
    a = data.draw(interval(), label="A")
    b = data.draw(interval(), label="B")
    conv = RELATIONS[name].converse
    forward = relation_constraints(name, groups, A, B, horizon=HORIZON)
    backward = relation_constraints(conv, groups, B, A, horizon=HORIZON)
    assert holds(forward, times(a, b)) == holds(backward, times(a, b))


def test_documented_deviations_are_noted_in_the_table() -> None:
    for name in (
        "MeetsOrOverlapsOrBefore",
        "EndsDuring",
        "MetByOrOverlappedByOrIsFinishedByOrDuring",
    ):
        assert "original" in RELATIONS[name].note
    # The fix of MeetsOrOverlapsOrBefore: it is not its converse any more.
    assert holds(
        relation_constraints("MeetsOrOverlapsOrBefore", [], A, B, horizon=None),
        times((0, 5), (2, 8)),
    )


def test_absolute_relations_use_the_horizon_for_inf() -> None:
    assert relation_constraints("Release", [(10, None)], A, horizon=100) == [(0, 1, 10, 100)]
    assert relation_constraints("Release", [(10, None)], A, horizon=None) == [(0, 1, 10, None)]
    assert relation_constraints("Deadline", [(5, 5)], A, A, horizon=100) == [(0, 2, 5, 5)]
    assert relation_constraints("Forever", [], A, horizon=100) == [(2, 0, -100, -100)]


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: relation_constraints("Before", [(0, None)], A, B, horizon=None), "strict"),
        (lambda: relation_constraints("During", [(1, 5)], A, B, horizon=None), "bound group"),
        (lambda: relation_constraints("Before", [(5, 3)], A, B, horizon=None), "empty"),
        (lambda: relation_constraints("Forever", [], A, horizon=None), "horizon"),
        (lambda: relation_constraints("Before", [], A, None, horizon=None), "two intervals"),
        (lambda: relation_constraints("Duration", [], A, B, horizon=None), "unary"),
        (lambda: relation_constraints("Befor", [], A, B, horizon=None), "unknown"),
    ],
)
def test_bad_relations_are_refused_with_a_clear_message(call, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()


# -- convex hulls ---------------------------------------------------------------------------


def minimal_network(spec_or_name, groups=()) -> list[tuple[int | None, int | None]]:
    """The exact bounds of all pairwise differences of A and B under a relation."""
    stn = STN()
    a, b = add_interval(stn, "A"), add_interval(stn, "B")
    add_relation(stn, spec_or_name, list(groups), a, b)
    pts = (a.start, a.end, b.start, b.end)
    return [stn.distance(u, v) for u in pts for v in pts]


def test_hull_of_before_and_meets_is_before_or_meets() -> None:
    assert minimal_network(hull(["Before", "Meets"])) == minimal_network("BeforeOrMeets")
    assert minimal_network(hull(["After", "MetBy"])) == minimal_network("MetByOrAfter")


def test_hull_of_during_and_equals_is_during_or_equals() -> None:
    assert minimal_network(hull(["During", "Equals", "Starts", "Finishes"])) == minimal_network(
        "DuringOrEquals"
    )


@pytest.mark.parametrize("name", BASIC_RELATIONS)
def test_hull_of_one_relation_is_the_relation(name: str) -> None:
    assert minimal_network(hull([name])) == minimal_network(name)


def test_hull_of_all_thirteen_is_unconstrained() -> None:
    spec = hull(list(BASIC_RELATIONS))
    assert spec.diffs == ()
    assert relation_constraints(spec, [], A, B, horizon=None) == []


def test_hull_loses_non_convex_disjunctions_as_the_original_does() -> None:
    # Before or After: every difference can be anything, so nothing is left.
    assert hull(["Before", "After"]).diffs == ()


@settings(max_examples=150, deadline=None)
@given(
    names=st.sets(st.sampled_from(BASIC_RELATIONS), min_size=1, max_size=5),
    a=interval(),
    b=interval(),
)
def test_hull_contains_every_relation_it_joins(names, a, b) -> None:
    spec = hull(sorted(names))
    assert spec.name == "|".join(n for n in BASIC_RELATIONS if n in names)
    if any(QUALITATIVE[n](a, b) for n in names):
        assert holds(relation_constraints(spec, [], A, B, horizon=None), times(a, b))


def test_hull_refuses_non_basic_relations() -> None:
    with pytest.raises(ValueError, match="basic"):
        hull(["Before", "BeforeOrMeets"])
    with pytest.raises(ValueError, match="empty"):
        hull([])
