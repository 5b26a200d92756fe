"""A solver kept across sessions answers each problem as a fresh one would.

Successive problems share variable names but not constraints, so an assertion of an earlier
problem (or a constraint an earlier session added) that leaked into a later one would change
its optimum, which enumerating every assignment gives.
"""

from __future__ import annotations

import time
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode import smt as smt_module
from smtplan.encode.smt import SmtProblem, SmtStatus, SolverCache
from smtplan.encode.terms import BoolVar, IntVar, le, not_, or_
from tests.encode.test_smt import GROUPS, Problem, _brute, _build, _costs, weighted_problems, x


def _solve(cache: SolverCache | None, problem: Problem, extra: list[tuple[int, bool]]) -> Any:
    """The optimum costs of ``problem`` (None: unsatisfiable), a session on ``cache``; then
    ``extra`` literals are added for good in the same session (as lazy constraints are)."""
    n, clauses, softs = problem
    smt = _build(n, clauses, softs)
    sess = smt.session(cache=cache)
    try:
        if not sess.minimize_groups(GROUPS):
            assert not sess.has_model
            return None
        res = sess.result()
        costs = _costs([res[x(i)] for i in range(n)], softs)
        for v, pos in extra:
            if v < n:
                sess.add(x(v) if pos else not_(x(v)))
        sess.relax()
        sess.forget_model()
        sess.minimize_groups(GROUPS)
        return costs
    finally:
        sess.close()


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(weighted_problems(), st.lists(st.tuples(st.integers(0, 5), st.booleans()))),
        min_size=2,
        max_size=6,
    )
)
def test_every_problem_of_a_sequence_reaches_its_own_optimum(
    sequence: list[tuple[Problem, list[tuple[int, bool]]]],
) -> None:
    cache = SolverCache(rebuild_sessions=4)
    for problem, extra in sequence:
        assert _solve(cache, problem, extra) == _brute(*problem)
    cache.close()


def test_the_same_sequence_gets_the_same_models() -> None:
    def run() -> list[dict[str, Any]]:
        cache = SolverCache()
        out = []
        for k in range(8):
            p = SmtProblem()
            t = [IntVar("t", (i,)) for i in range(4)]
            p.declare(*t)
            for i in range(3):
                p.add(le(t[i], t[i + 1]))
            p.add(le(k, t[0]))
            p.soft(le(t[3], 10 + k), 1, "a")
            p.soft(BoolVar("b", (k % 3,)), 2, "a")
            sess = p.session(cache=cache)
            assert sess.minimize_groups(["a"])
            out.append({str(v): val for v, val in sess.result().values.items()})
            sess.close()
        cache.close()
        return out

    assert run() == run()


def test_the_solver_is_started_afresh_after_so_many_sessions() -> None:
    cache = SolverCache(rebuild_sessions=2)
    for k in range(5):
        p = SmtProblem()
        p.add(le(k, IntVar("t")))
        sess = p.session(cache=cache)
        assert sess.minimize_groups() and sess.result()[IntVar("t")] >= k
        sess.close()
    assert cache.rebuilds == 3  # sessions 1, 3 and 5 start a fresh solver


def test_retired_assertions_outgrowing_the_live_ones_start_a_fresh_solver() -> None:
    cache = SolverCache(retired_factor=2, retired_min=10)
    for k in range(30):
        p = SmtProblem()
        p.add(le(k, IntVar("t")))  # a new assertion each time: the old one is retired
        sess = p.session(cache=cache)
        assert sess.minimize_groups()
        sess.close()
    # 11 retired (more than 10) at the 13th and the 25th session: 3 solvers in all
    assert cache.rebuilds == 3
    assert cache.reused == 0 and cache.parsed == 30


def test_a_name_of_another_sort_starts_a_fresh_solver() -> None:
    cache = SolverCache()
    p = SmtProblem()
    p.add(le(3, IntVar("y")))
    sess = p.session(cache=cache)
    assert sess.minimize_groups()
    sess.close()
    q = SmtProblem()
    q.add(or_(BoolVar("y"), BoolVar("z")))
    q.soft(not_(BoolVar("y")), 1, "a")
    sess = q.session(cache=cache)
    assert sess.minimize_groups(["a"])
    res = sess.result()
    assert res[BoolVar("z")] and not res[BoolVar("y")]
    sess.close()
    assert cache.rebuilds == 2


def test_shared_assertions_are_parsed_once() -> None:
    cache = SolverCache()
    for k in range(3):
        p = SmtProblem()
        a, b = IntVar("a"), IntVar("b")
        p.add(le(a, b))
        p.add(le(k, a))
        sess = p.session(cache=cache)
        assert sess.minimize_groups()
        assert sess.result()[a] >= k
        sess.close()
    assert cache.parsed == 4 and cache.reused == 2


def _after_a_limited_session() -> tuple[SolverCache, SmtProblem]:
    """A kept solver after one session of a small problem under a 30 s limit."""
    cache = SolverCache()
    p = SmtProblem()
    p.add(le(1, IntVar("t")))
    sess = p.session(timeout_ms=30_000, cache=cache)
    assert sess.minimize_groups()
    sess.close()
    assert cache._z is not None and cache._z.timeout < smt_module._UNBOUNDED
    return cache, p


def test_a_time_limit_of_one_session_does_not_carry_over() -> None:
    cache, p = _after_a_limited_session()
    assert cache._z is not None
    sess = p.session(cache=cache)  # no limit: the solver's time-out is taken back
    assert sess.minimize_groups()
    assert cache._z.timeout == smt_module._UNBOUNDED
    assert sess.improve(le(IntVar("t"), 5)) is SmtStatus.SAT
    sess.close()


def test_what_a_problem_does_not_have_is_retired_and_parsed_again_when_it_comes_back() -> None:
    cache = SolverCache()
    t, b = IntVar("t"), BoolVar("b")

    def solve(lower: int | None, soft_b: bool) -> tuple[int, bool]:
        p = SmtProblem()
        p.declare(t, b)
        p.add(le(0, t))
        if lower is not None:
            p.add(le(lower, t))
        p.soft(le(t, 0), 1, "a")
        if soft_b:
            p.soft(b, 1, "a")
        sess = p.session(cache=cache)
        assert sess.minimize_groups(["a"])
        # a bound of this session, kept by text for the next one (or retired after it)
        assert sess.improve(le(t, 100)) is SmtStatus.SAT
        res = sess.result()
        sess.close()
        return res[t], res[b]

    assert solve(7, True) == (7, True)
    assert solve(None, False)[0] == 0  # "7 <= t" retired: it binds nothing
    assert list(cache._guard) == ["(assert (<= 0 t))"]
    parsed = cache.parsed
    assert solve(7, True) == (7, True)  # back: parsed again under a new guard, and enforced
    assert cache.parsed == parsed + 1
    assert cache.rebuilds == 1
    cache.close()


def test_a_session_sets_the_time_limit_only_when_the_one_in_force_is_off() -> None:
    p = SmtProblem()
    p.add(le(1, IntVar("t")))
    # the planner's default limit is the pool's preset: a fresh session does not set it again
    sess = p.session(timeout_ms=smt_module._PRESET_TIMEOUT_MS)
    assert sess.minimize_groups()
    assert sess._z is not None and sess._z.timeout == smt_module._PRESET_TIMEOUT_MS
    sess.close()
    # a longer limit than the preset is set: a check is never cut off before the deadline
    sess = p.session(timeout_ms=60_000)
    assert sess.minimize_groups()
    assert sess._z is not None and 59_000 <= sess._z.timeout <= 60_000
    sess.close()


def test_a_limit_left_short_by_a_long_session_is_set_again() -> None:
    cache, p = _after_a_limited_session()
    assert cache._z is not None
    cache._z.timeout = 50  # as a session that ran until 50 ms before its deadline leaves it
    sess = p.session(timeout_ms=10_000, cache=cache)
    assert sess.minimize_groups()
    assert 9_000 <= cache._z.timeout <= 10_000
    sess.close()


def test_a_limit_within_one_percent_of_the_time_left_is_not_set_again() -> None:
    p = SmtProblem()
    t = IntVar("t")
    p.add(le(1, t))
    sess = p.session(timeout_ms=60_000)
    assert sess.minimize_groups()
    assert sess._z is not None
    first = sess._z.timeout
    time.sleep(0.05)  # more than 10 ms, less than 1% of the limit
    assert sess.improve(le(t, 5)) is SmtStatus.SAT
    assert sess._z.timeout == first
    sess.close()
