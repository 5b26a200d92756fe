"""The incremental STN against Floyd-Warshall and Bellman-Ford, explanations and atomicity."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smtplan.temporal.stn as stn_module
from smtplan.core.errors import InfeasibleError
from smtplan.temporal.stn import (
    STN,
    EdgeKind,
    NegativeCycleError,
    add_interval,
    add_relation,
)

from ._support import INF, bellman_ford_bounds, floyd_warshall, planted_cycle_network


def make(n: int, horizon: int | None) -> STN:
    stn = STN(horizon)
    for _ in range(n - 1):
        stn.add_point()
    return stn


def expected_bounds(d: list[list[float]], p: int) -> tuple[int, int | None]:
    return int(-d[p][0]), None if d[0][p] == INF else int(d[0][p])


def expected_distance(d: list[list[float]], u: int, v: int) -> tuple[int | None, int | None]:
    return (None if d[v][u] == INF else int(-d[v][u])), (None if d[u][v] == INF else int(d[u][v]))


def assert_is_negative_cycle(err: NegativeCycleError, labels_of: dict) -> None:
    """The reported cycle is closed, negative, and made of real edges with their labels."""
    cyc = err.cycle
    assert cyc
    assert sum(e.weight for e in cyc) < 0
    for e, f in zip(cyc, cyc[1:] + cyc[:1], strict=True):
        assert e.head == f.tail
    for e in cyc:
        if e.kind is EdgeKind.CONSTRAINT:
            assert e.label in labels_of
            assert e.weight in labels_of[e.label]
    assert set(err.labels) == {e.label for e in cyc if e.kind is EdgeKind.CONSTRAINT}


def weights_by_label(items) -> dict:
    """label -> the weights of the distance-graph edges its constraints post."""
    out: dict = {}
    for _, _, lo, hi, label in items:
        ws = out.setdefault(label, set())
        if hi is not None:
            ws.add(hi)
        if lo is not None:
            ws.add(-lo)
    return out


# -- random networks against the references ----------------------------------------------------

constraint = st.tuples(
    st.integers(0, 7),
    st.integers(0, 7),
    st.one_of(st.none(), st.integers(-20, 20)),
    st.one_of(st.none(), st.integers(-20, 20)),
)
operation = st.one_of(
    st.tuples(st.just("add"), st.lists(constraint, min_size=1, max_size=4)),
    st.tuples(st.just("big"), st.lists(constraint, min_size=20, max_size=40)),
    st.tuples(st.just("remove"), st.integers(0, 10_000)),
)


@pytest.mark.slow
@pytest.mark.parametrize("wave_min_edges", [stn_module._WAVE_MIN_EDGES, 0])
@settings(max_examples=120, deadline=None)
@given(
    n=st.integers(1, 8),
    horizon=st.one_of(st.none(), st.integers(0, 40)),
    ops=st.lists(operation, min_size=1, max_size=12),
)
def test_incremental_adds_and_removes_agree_with_recomputation(
    wave_min_edges: int, n: int, horizon: int | None, ops
) -> None:
    """After every add, rejected add and removal the bounds are Bellman-Ford's from scratch.

    Run twice: with the normal batch threshold and with every batch propagated as a wave.
    """
    saved = stn_module._WAVE_MIN_EDGES
    stn_module._WAVE_MIN_EDGES = wave_min_edges
    try:
        _run_operations(n, horizon, ops)
    finally:
        stn_module._WAVE_MIN_EDGES = saved


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(1, 8),
    horizon=st.one_of(st.none(), st.integers(0, 40)),
    ops=st.lists(operation, min_size=1, max_size=12),
)
def test_incremental_adds_and_removes_agree_with_recomputation_quickly(
    n: int, horizon: int | None, ops
) -> None:
    """The same property on fewer examples, in the fast suite (the slow one runs 2 x 120)."""
    _run_operations(n, horizon, ops)


lazy_operation = st.one_of(
    operation,
    st.tuples(st.just("look"), st.integers(0, 7)),
    st.tuples(st.just("copy"), st.just(0)),
)


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(1, 8),
    horizon=st.one_of(st.none(), st.integers(0, 40)),
    ops=st.lists(lazy_operation, min_size=1, max_size=16),
)
def test_bounds_asked_only_now_and_then_agree_with_recomputation(
    n: int, horizon: int | None, ops
) -> None:
    """Latest times are settled when asked: runs of adds, rejected adds and removals between two
    questions (and copies taken meanwhile) give Bellman-Ford's bounds from scratch."""
    stn = make(n, horizon)
    live: dict[int, tuple] = {}
    copies: list[tuple[STN, list[tuple]]] = []
    counter = 0
    for kind, arg in ops:
        if kind == "look":
            expected = bellman_ford_bounds(n, [c[:4] for c in live.values()], horizon)
            assert expected is not None
            p = arg % n
            assert stn.bounds(p) == expected[p]
            assert stn.latest(p) == expected[p][1]
            continue
        if kind == "copy":
            copies.append((stn.copy(), list(live.values())))
            continue
        if kind == "remove":
            if live:
                cid = sorted(live)[arg % len(live)]
                stn.remove_constraint(cid)
                del live[cid]
            continue
        batch = []
        for u, v, lo, hi in arg:
            counter += 1
            batch.append((u % n, v % n, lo, hi, f"k{counter}"))
        try:
            cids = stn.add_constraints(batch)
        except NegativeCycleError:
            pass
        else:
            live.update(zip(cids, batch, strict=True))
        # Earliest times are kept exact at every step: asking for them settles nothing.
        expected = bellman_ford_bounds(n, [c[:4] for c in live.values()], horizon)
        assert expected is not None
        assert [stn.earliest(p) for p in range(n)] == [lo for lo, _ in expected]
    expected = bellman_ford_bounds(n, [c[:4] for c in live.values()], horizon)
    assert stn.all_bounds() == expected
    for copy, kept in copies:
        assert copy.all_bounds() == bellman_ford_bounds(n, [c[:4] for c in kept], horizon)


def test_a_chain_built_forward_settles_its_latest_times_once() -> None:
    """Adding to a forward chain does not touch the latest times until one is asked for."""
    stn = STN(1000)
    prev = None
    for i in range(50):
        s, e = stn.add_point(f"S{i}"), stn.add_point(f"E{i}")
        stn.add_constraint(s, e, 10, 20)
        if prev is not None:
            stn.add_constraint(prev, s, 1, None)
        prev = e
    assert stn._df[1:] == [1000] * 100  # nothing settled yet
    assert stn.bounds(1) == (0, 1000 - 49 * 11 - 10)
    assert stn.bounds(prev) == (49 * 11 + 10, 1000)
    assert not stn._pend


def _run_operations(n: int, horizon: int | None, ops) -> None:
    stn = make(n, horizon)
    live: dict[int, tuple] = {}
    counter = 0
    for kind, arg in ops:
        if kind == "remove":
            if not live:
                continue
            cid = sorted(live)[arg % len(live)]
            stn.remove_constraint(cid)
            del live[cid]
        else:
            batch = []
            for u, v, lo, hi in arg:
                counter += 1
                batch.append((u % n, v % n, lo, hi, f"k{counter}"))
            before = stn.all_bounds()
            count = stn.n_constraints
            reference = floyd_warshall(
                n, [c[:4] for c in live.values()] + [c[:4] for c in batch], horizon
            )
            try:
                cids = stn.add_constraints(batch)
            except NegativeCycleError as err:
                assert reference is None, "a consistent batch was rejected"
                assert stn.all_bounds() == before
                assert stn.n_constraints == count
                assert_is_negative_cycle(err, weights_by_label(list(live.values()) + batch))
            else:
                assert reference is not None, "an inconsistent batch was accepted"
                live.update(zip(cids, batch, strict=True))
        expected = bellman_ford_bounds(n, [c[:4] for c in live.values()], horizon)
        assert expected is not None
        assert stn.all_bounds() == expected
        assert stn.n_constraints == len(live)


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(2, 12),
    horizon=st.one_of(st.none(), st.integers(5, 200)),
)
def test_bounds_and_distances_equal_floyd_warshall(seed: int, n: int, horizon) -> None:
    rng = random.Random(seed)
    stn = make(n, horizon)
    live = []
    for i in range(3 * n):
        u, v = rng.randrange(n), rng.randrange(n)
        lo = rng.choice([None, rng.randint(-30, 30)])
        hi = rng.choice([None, rng.randint(-30, 30)])
        try:
            stn.add_constraint(u, v, lo, hi, f"c{i}")
            live.append((u, v, lo, hi))
        except NegativeCycleError:
            assert floyd_warshall(n, [*live, (u, v, lo, hi)], horizon) is None
    d = floyd_warshall(n, live, horizon)
    assert d is not None
    for p in range(n):
        assert stn.bounds(p) == expected_bounds(d, p)
        assert stn.bounds(p) == (stn.earliest(p), stn.latest(p))
    for u in range(n):
        for v in range(n):
            assert stn.distance(u, v) == expected_distance(d, u, v)
    copy = stn.copy()
    copy.recompute()
    assert copy.all_bounds() == stn.all_bounds()
    # The earliest times are a schedule.
    sched = stn.earliest_schedule()
    for u, v, lo, hi in live:
        gap = sched[v] - sched[u]
        assert (lo is None or gap >= lo) and (hi is None or gap <= hi)


# -- explanations ------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(3, 30),
    k=st.integers(2, 6),
    batch=st.booleans(),
)
def test_the_explanation_of_a_planted_cycle_is_exactly_that_cycle(
    seed: int, n: int, k: int, batch: bool
) -> None:
    k = min(k, n - 1)
    background, cycle, labels = planted_cycle_network(seed, n, k, extra=3 * n)
    stn = make(n, 100_000)
    stn.add_constraints(background)
    before = stn.all_bounds()
    random.Random(seed).shuffle(cycle)
    with pytest.raises(NegativeCycleError) as info:
        if batch:
            stn.add_constraints(cycle)
        else:
            for c in cycle:
                stn.add_constraint(*c)
    assert set(info.value.labels) == labels
    assert len(info.value.labels) == len(labels)
    assert not info.value.uses_horizon
    assert_is_negative_cycle(info.value, weights_by_label(background + cycle))
    if batch:
        assert stn.all_bounds() == before
        assert stn.n_constraints == len(background)


def test_a_big_rejected_batch_is_explained_by_its_cycle_and_rolled_back() -> None:
    background, cycle, labels = planted_cycle_network(7, 200, 12, extra=600)
    stn = make(200, 100_000)
    stn.add_constraints(background)
    before = stn.all_bounds()
    filler = [(u, v, lo, hi, f"f{i}") for i, (u, v, lo, hi, _) in enumerate(background[:100])]
    with pytest.raises(NegativeCycleError) as info:
        stn.add_constraints(filler + cycle)  # more edges than the wave threshold
    assert set(info.value.labels) == labels
    assert stn.all_bounds() == before
    assert stn.n_constraints == len(background)
    assert stn.add_constraint(1, 2, None, None) == len(background)  # ids are not burnt


def test_implicit_bounds_take_part_in_explanations() -> None:
    stn = make(3, 10)
    with pytest.raises(NegativeCycleError) as info:
        stn.add_constraint(STN.ORIGIN, 1, None, -5, "before the origin")
    assert info.value.labels == ("before the origin",)
    assert info.value.uses_origin and not info.value.uses_horizon
    assert isinstance(info.value, InfeasibleError)
    assert "before the origin" in info.value.explanation
    with pytest.raises(NegativeCycleError) as info:
        stn.add_constraints([(1, 2, 8, None, "gap"), (STN.ORIGIN, 1, 5, None, "late start")])
    assert set(info.value.labels) == {"gap", "late start"}
    assert info.value.uses_horizon
    assert any("horizon" in line for line in info.value.explanation)
    assert stn.all_bounds() == [(0, 0), (0, 10), (0, 10)]


def test_empty_and_self_constraints() -> None:
    stn = make(3, None)
    with pytest.raises(NegativeCycleError) as info:
        stn.add_constraint(1, 2, 5, 3, "empty")
    assert info.value.labels == ("empty",)
    assert info.value.length < 0
    with pytest.raises(NegativeCycleError):
        stn.add_constraint(1, 1, 1, None, "self")
    cid = stn.add_constraint(1, 1, -1, 2, "trivial self")
    stn.remove_constraint(cid)
    assert stn.n_constraints == 0


# -- the rollback case of semantics section 3 -------------------------------------------------


def test_a_rejected_equals_tightens_nothing_and_a_later_duration_is_accepted() -> None:
    """B.S in [0,50]; a rejected Equals(A,B) must leave B.S in [0,50].

    The original applies Equals's first constraint (B.S = A.S, so B.S = 10), rejects the
    second one and keeps the tightening, so it then refuses ``Duration[45,50](B)``.
    """
    stn = STN(100)
    a, b = add_interval(stn, "A"), add_interval(stn, "B")
    add_relation(stn, "At", [(10, 10), (12, 12)], a)
    add_relation(stn, "Release", [(0, 50)], b)
    add_relation(stn, "Deadline", [(61, None)], b)
    before = stn.all_bounds()
    assert stn.bounds(b.start) == (0, 50)
    with pytest.raises(NegativeCycleError) as info:
        add_relation(stn, "Equals", [], a, b, label="Equals(A,B)")
    assert "Equals(A,B)" in info.value.labels
    assert stn.all_bounds() == before
    assert stn.bounds(b.start) == (0, 50)
    add_relation(stn, "Duration", [(45, 50)], b)
    assert stn.bounds(b.start) == (11, 50)


# -- bookkeeping ---------------------------------------------------------------------------


def test_parallel_constraints_are_all_kept() -> None:
    stn = make(3, 100)
    loose = stn.add_constraint(1, 2, 5, 50, "loose")
    tight = stn.add_constraint(1, 2, 10, 20, "tight")
    stn.add_constraint(1, 2, 10, 20, "tight again")
    assert stn.distance(1, 2) == (10, 20)
    stn.remove_constraint(tight)
    assert stn.distance(1, 2) == (10, 20)
    stn.remove_constraint(2)
    assert stn.distance(1, 2) == (5, 50)
    stn.remove_constraint(loose)
    assert stn.distance(1, 2) == (-100, 100)
    with pytest.raises(KeyError):
        stn.remove_constraint(loose)


def test_copies_are_independent_and_names_are_kept() -> None:
    stn = STN(50)
    iv = add_interval(stn, "walk")
    assert (stn.name(iv.start), stn.name(iv.end), stn.name(STN.ORIGIN)) == (
        "walk.S",
        "walk.E",
        "origin",
    )
    other = stn.copy()
    add_relation(other, "Duration", [(10, 20)], iv)
    assert stn.bounds(iv.end) == (0, 50) and other.bounds(iv.end) == (10, 50)
    assert [c.label for _, c in other.constraints()] == [
        "walk: start <= end",
        "Duration[10,20](walk)",
    ]
    assert stn.n_points == other.n_points == 3
    assert stn.consistent and stn.horizon == 50


def test_bad_points_and_horizons_are_refused() -> None:
    stn = make(2, None)
    with pytest.raises(IndexError):
        stn.add_constraint(0, 5, 0, 1)
    with pytest.raises(IndexError):
        stn.distance(0, 9)
    with pytest.raises(ValueError):
        STN(-1)


def test_without_a_horizon_latest_times_are_unbounded() -> None:
    stn = make(3, None)
    stn.add_constraint(1, 2, 3, 7)
    assert stn.bounds(1) == (0, None) and stn.bounds(2) == (3, None)
    assert stn.distance(1, 2) == (3, 7)
    assert stn.distance(2, 1) == (-7, -3)
    assert stn.distance(0, 2) == (3, None) and stn.distance(2, 0) == (None, -3)


@pytest.mark.parametrize("seed", [1, 2])
def test_a_plan_built_in_one_batch_or_one_by_one_has_the_reference_bounds(seed: int) -> None:
    """A chain of activities (Duration, Before/Meets, During), the planner's shape."""
    rng = random.Random(seed)
    stn = STN(5000)
    items = []
    prev = None
    for i in range(60):
        iv = add_interval(stn, f"a{i}")
        items.append(("Duration", [(rng.randint(1, 5), rng.randint(6, 20))], iv, None))
        if prev is not None:
            kind = rng.choice(["Meets", "Before", "BeforeOrMeets"])
            items.append((kind, [] if kind == "Meets" else [(1, rng.randint(5, 40))], prev, iv))
        if rng.random() < 0.3:
            sub = add_interval(stn, f"s{i}")
            items.append(("Duration", [(1, 3)], sub, None))
            items.append(("During", [], sub, iv))
        prev = iv
    one_by_one = stn.copy()
    edges = []
    for kind, bounds, a, b in items:
        for u, v, lo, hi in stn_module.relation_constraints(kind, bounds, a, b, horizon=5000):
            edges.append((u, v, lo, hi, kind))
    stn.add_constraints(edges)
    for kind, bounds, a, b in items:
        add_relation(one_by_one, kind, bounds, a, b)
    cons = [(c.u, c.v, c.lo, c.hi) for _, c in stn.constraints()]
    reference = bellman_ford_bounds(stn.n_points, cons, 5000)
    assert stn.all_bounds() == one_by_one.all_bounds() == reference
    # Removing every seventh constraint keeps them exact.
    for cid in [cid for cid, _ in stn.constraints()][::7]:
        stn.remove_constraint(cid)
    cons = [(c.u, c.v, c.lo, c.hi) for _, c in stn.constraints()]
    assert stn.all_bounds() == bellman_ford_bounds(stn.n_points, cons, 5000)


def test_a_batched_interval_is_posted_with_its_batch() -> None:
    stn = STN(100)
    batch: list = []
    a = add_interval(stn, "A", batch=batch)
    b = add_interval(stn, "B")
    assert batch == [(a.start, a.end, 0, None, "A: start <= end")]
    assert stn.bounds(a.end) == (0, 100)  # not posted yet: A.E may precede A.S
    assert stn.distance(a.start, a.end) == (-100, 100)
    batch.append((a.end, b.start, 10, None, "A before B"))
    stn.add_constraints(batch)
    assert stn.distance(a.start, a.end) == (0, 90)
    assert stn.bounds(b.start) == (10, 100)
    with pytest.raises(NegativeCycleError) as err:
        stn.add_constraints([(a.end, a.start, 1, None, "E before S")])
    assert "A: start <= end" in err.value.labels
