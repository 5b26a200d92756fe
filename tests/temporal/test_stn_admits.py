"""STN.admits: a question about extra constraints that leaves the network exactly as it was."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smtplan.temporal.stn as stn_module
from smtplan.temporal.stn import STN, add_interval

from ._support import floyd_warshall

constraint = st.tuples(
    st.integers(0, 6),
    st.integers(0, 6),
    st.one_of(st.none(), st.integers(-15, 15)),
    st.one_of(st.none(), st.integers(-15, 15)),
)


def _network(cons: list[tuple[int, int, int | None, int | None]], horizon: int | None) -> STN:
    """A network of 7 points with those of ``cons`` that it accepts, one at a time."""
    stn = STN(horizon)
    for _ in range(6):
        stn.add_point()
    for u, v, lo, hi in cons:
        if floyd_warshall(7, [c[:4] for _, c in stn.constraints()] + [(u, v, lo, hi)], horizon):
            stn.add_constraint(u, v, lo, hi)
    return stn


def _state(stn: STN) -> tuple[object, ...]:
    """Everything a later question or addition can see of a network."""
    return (
        stn.all_bounds(),
        [(cid, tuple(c)) for cid, c in stn.constraints()],
        [stn.distance(u, v) for u in range(stn.n_points) for v in range(stn.n_points)],
    )


@pytest.mark.parametrize("wave_min_edges", [stn_module._WAVE_MIN_EDGES, 0])
@settings(max_examples=60, deadline=None)
@given(
    base=st.lists(constraint, max_size=12),
    extra=st.lists(constraint, min_size=1, max_size=6),
    horizon=st.one_of(st.none(), st.integers(10, 40)),
)
def test_admits_is_consistency_and_leaves_the_network_as_it_was(
    wave_min_edges: int,
    base: list[tuple[int, int, int | None, int | None]],
    extra: list[tuple[int, int, int | None, int | None]],
    horizon: int | None,
) -> None:
    stn = _network(base, horizon)
    before = _state(stn)
    expected = floyd_warshall(7, [c[:4] for _, c in stn.constraints()] + extra, horizon) is not None
    # a threshold of 0 sends every question through the batch wave, the default mostly not
    saved = stn_module._WAVE_MIN_EDGES
    stn_module._WAVE_MIN_EDGES = wave_min_edges
    try:
        admitted = stn.admits([(u, v, lo, hi, "extra") for u, v, lo, hi in extra])
    finally:
        stn_module._WAVE_MIN_EDGES = saved
    assert admitted is expected
    assert _state(stn) == before
    # the next constraint gets the id it would have had without the question
    twin = stn.copy()
    assert stn.add_constraint(0, 1, None, None) == twin.add_constraint(0, 1, None, None)


def test_admits_a_question_then_answers_from_the_latest_times_settled_before() -> None:
    stn = STN(100)
    a, b = add_interval(stn, "a"), add_interval(stn, "b")
    stn.add_constraint(a.end, b.start, 0, None, "a before b")
    assert stn.bounds(b.start) == (0, 100)
    stn.add_constraint(STN.ORIGIN, a.end, 30, None, "a ends after 30")  # latest times pending
    assert stn.admits([(STN.ORIGIN, b.end, None, 40, "b ends by 40")])
    assert not stn.admits([(STN.ORIGIN, b.end, None, 20, "b ends by 20")])
    assert stn.bounds(b.start) == (30, 100) and stn.bounds(a.end) == (30, 100)
    assert stn.n_constraints == 4
