"""The Z3 encoding agrees with the shortest-path layer: verdicts, schedules and cores."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode.dl import check_with_z3, encode_stn, point
from smtplan.encode.smt import SmtStatus
from smtplan.encode.terms import IntVar
from smtplan.temporal.stn import STN, NegativeCycleError, add_interval, add_relation
from tests.temporal._support import floyd_warshall, planted_cycle_network


def satisfies(values: dict[int, int], edges, horizon: int | None) -> bool:
    for t in values.values():
        if t < 0 or (horizon is not None and t > horizon):
            return False
    for u, v, lo, hi, _ in edges:
        d = values[v] - values[u]
        if (lo is not None and d < lo) or (hi is not None and d > hi):
            return False
    return True


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(2, 9),
    horizon=st.one_of(st.none(), st.integers(0, 60)),
)
def test_z3_verdict_equals_the_shortest_path_verdict(seed: int, n: int, horizon) -> None:
    rng = random.Random(seed)
    edges = []
    for i in range(rng.randint(1, 3 * n)):
        u, v = rng.randrange(n), rng.randrange(n)
        lo = rng.choice([None, rng.randint(-25, 25)])
        hi = rng.choice([None, rng.randint(-25, 25)])
        edges.append((u, v, lo, hi, f"e{i}"))
    verdict = check_with_z3(edges, n, horizon=horizon)
    reference = floyd_warshall(n, [e[:4] for e in edges], horizon)
    assert verdict.consistent == (reference is not None)
    stn = STN(horizon)
    for _ in range(n - 1):
        stn.add_point()
    try:
        stn.add_constraints(edges)
    except NegativeCycleError as err:
        assert not verdict.consistent
        assert verdict.core_labels
        # Z3's core is itself inconsistent; the STN's cycle is one explanation of it.
        core = [e for e in edges if e[4] in set(verdict.core_labels)]
        assert floyd_warshall(n, [e[:4] for e in core], horizon) is None
        cycle = [e for e in edges if e[4] in set(err.labels)]
        assert floyd_warshall(n, [e[:4] for e in cycle], horizon) is None
    else:
        assert verdict.consistent
        assert satisfies(verdict.values, edges, horizon)
        for p, t in verdict.values.items():
            lo, hi = stn.bounds(p)
            assert lo <= t and (hi is None or t <= hi)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 40), k=st.integers(2, 7))
def test_z3_core_of_a_planted_cycle_is_exactly_that_cycle(seed: int, n: int, k: int) -> None:
    k = min(k, n - 1)
    background, cycle, labels = planted_cycle_network(seed, n, k, extra=3 * n)
    edges = background + cycle
    random.Random(seed).shuffle(edges)
    verdict = check_with_z3(edges, n, horizon=100_000)
    assert verdict.status is SmtStatus.UNSAT
    assert set(verdict.core_labels) == labels
    stn = STN(100_000)
    for _ in range(n - 1):
        stn.add_point()
    with pytest.raises(NegativeCycleError) as info:
        stn.add_constraints(edges)
    assert set(info.value.labels) == set(verdict.core_labels)


def test_horizon_conflicts_are_explained_by_the_same_labels() -> None:
    edges = [(1, 2, 8, None, "gap"), (0, 1, 5, None, "late start")]
    verdict = check_with_z3(edges, 3, horizon=10)
    assert not verdict.consistent
    assert set(verdict.core_labels) == {"gap", "late start"}
    assert check_with_z3(edges, 3, horizon=13).consistent


def test_an_stn_is_encoded_with_deterministic_names_and_its_labels() -> None:
    stn = STN(100)
    a, b = add_interval(stn, "A"), add_interval(stn, "B")
    add_relation(stn, "Before", [(5, 10)], a, b, label="domain.ddl:3")
    add_relation(stn, "Duration", [(20, 30)], b)
    prob, names = encode_stn(stn)
    assert names == {p: point(p) for p in range(5)} == {p: IntVar("t", (p,)) for p in range(5)}
    labels = {c.label for _, c in stn.constraints()}
    assert "domain.ddl:3" in labels
    assert prob.size[:2] == (5, len(labels))  # five points, one tracking literal per label
    verdict = check_with_z3(stn)
    assert verdict.consistent and verdict.status is SmtStatus.SAT
    edges = [(c.u, c.v, c.lo, c.hi, c.label) for _, c in stn.constraints()]
    assert satisfies(verdict.values, edges, 100)
    assert verdict.values[STN.ORIGIN] == 0
    untracked = check_with_z3(stn, track=False)
    assert untracked.consistent and satisfies(untracked.values, edges, 100)


def test_an_stn_is_written_with_the_one_difference_function() -> None:
    stn = STN(50)
    a = add_interval(stn, "A")
    add_relation(stn, "Duration", [(20, 30)], a)
    prob, _ = encode_stn(stn, track=False)
    text = prob.text()
    assert "(assert (and (>= (- t1 t0) 0) (<= (- t1 t0) 50)))" in text  # 0 <= t1 <= horizon
    assert "(assert (and (>= (- t2 t1) 20) (<= (- t2 t1) 30)))" in text
