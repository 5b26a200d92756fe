"""Re-optimising after constraints were added, from the levels reached before them."""

from __future__ import annotations

from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode.terms import or_
from tests.encode.test_smt import (
    GROUPS,
    Lit,
    Problem,
    _brute,
    _build,
    _costs,
    _lit,
    weighted_problems,
    x,
)


@settings(max_examples=120, deadline=None)
@given(
    weighted_problems(),
    st.lists(
        st.lists(st.tuples(st.integers(0, 5), st.booleans()), min_size=1, max_size=3),
        min_size=1,
        max_size=3,
    ),
    st.sampled_from([(), ("c",), ("b", "c")]),
)
def test_floors_reach_the_brute_force_optimum_of_the_grown_problem(
    problem: Problem, added: list[list[Lit]], dense: tuple[str, ...]
) -> None:
    n, clauses, softs = problem
    added = [[(v % n, s) for v, s in clause] for clause in added]
    smt = _build(n, clauses, softs)
    sess = smt.session()
    try:
        if not sess.minimize_groups(GROUPS, dense=dense):
            return  # the problem is unsatisfiable already
        before = dict(sess.levels)
        assert all(proven for _, proven in before.values())
        # constraints added for good, the levels taken back, then optimised from the floors
        sess.relax()
        for clause in added:
            sess.add(or_(*(_lit(v, s) for v, s in clause)))
        sess.forget_model()
        oracle = _brute(n, clauses + added, softs)
        proven = sess.minimize_groups(GROUPS, dense=dense, floors=before)
        if oracle is None:
            assert not sess.has_model and not proven
            return
        assert proven
        res = sess.result()
        assert _costs([res[x(i)] for i in range(n)], softs) == oracle
        # the levels left say what the model costs, group by group
        assert {g: c for g, (c, _) in sess.levels.items()} == {
            g: c for g, c in zip(GROUPS, oracle, strict=True) if g in sess.levels
        }
    finally:
        sess.close()


def test_a_level_kept_as_before_needs_no_second_proof() -> None:
    # a: prefer x0; new (dense): prefer not x1, not x2; x1 or x2 must hold
    smt = _build(
        3,
        [[(1, True), (2, True)]],
        [((0, True), 1, "a"), ((1, False), 1, "c"), ((2, False), 1, "c")],
    )
    sess = smt.session()
    try:
        assert sess.minimize_groups(GROUPS, dense=["c"])
        before = dict(sess.levels)
        assert before["c"] == (1, True)
        sess.relax()
        sess.add(or_(x(0), x(1)))  # changes nothing of the optimum
        sess.forget_model()
        checks = sess.checks
        assert sess.minimize_groups(GROUPS, dense=["c"], floors=before)
        after: dict[str, Any] = dict(sess.levels)
        assert after == before
        # "a" at 0 (one check), "c" found at its floor: no proof that it cannot be 0
        assert sess.checks - checks == 1
    finally:
        sess.close()
