"""Equalities written whole (``=``) in a problem that a fresh solver parses before its first
check, and split into two inequalities wherever a solver may have checked already.

Against brute force: random difference-logic problems over small integers, with equalities
(and their negations) in clauses, some of the clauses added after the first optimisation, reach
the same lexicographic optimum with the equalities whole or split; the texts differ only there;
a kept solver refuses a problem that writes them whole.
"""

from __future__ import annotations

import itertools
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode.smt import SmtProblem, SolverCache
from smtplan.encode.terms import (
    BoolTerm,
    BoolVar,
    IntVar,
    and_,
    eq,
    le,
    not_,
    or_,
    sub,
)

INTS = 3
BOOLS = 3
TOP = 3  # every integer in [0, TOP]
GROUPS = ("a", "b")

# an atom: ("eq", i, j, c) is  v_i - v_j = c,  ("le", i, j, c) is  v_i - v_j <= c,
# ("b", k) is Boolean k; a literal is (atom, positive)
Atom = tuple[Any, ...]
Lit = tuple[Atom, bool]


def v(i: int) -> IntVar:
    return IntVar("v", (i,))


def b(k: int) -> BoolVar:
    return BoolVar("b", (k,))


def _term(atom: Atom) -> BoolTerm:
    if atom[0] == "b":
        return b(atom[1])
    _, i, j, c = atom
    if atom[0] == "eq":
        return eq(v(i), v(j)) if c == 0 else eq(sub(v(i), v(j)), c)
    return le(sub(v(i), v(j)), c)


def _lit(lit: Lit) -> BoolTerm:
    atom, pos = lit
    return _term(atom) if pos else not_(_term(atom))


def _holds(lit: Lit, ints: tuple[int, ...], bools: tuple[bool, ...]) -> bool:
    atom, pos = lit
    if atom[0] == "b":
        value = bools[atom[1]]
    else:
        _, i, j, c = atom
        d = ints[i] - ints[j]
        value = d == c if atom[0] == "eq" else d <= c
    return value == pos


pairs = st.tuples(st.integers(0, INTS - 1), st.integers(0, INTS - 1)).filter(lambda p: p[0] != p[1])
atoms = st.one_of(
    st.builds(lambda p, c: ("eq", p[0], p[1], c), pairs, st.integers(-2, 2)),
    st.builds(lambda p, c: ("le", p[0], p[1], c), pairs, st.integers(-2, 2)),
    st.builds(lambda k: ("b", k), st.integers(0, BOOLS - 1)),
)
lits = st.tuples(atoms, st.booleans())
clauses = st.lists(lits, min_size=1, max_size=3)
softs = st.lists(
    st.tuples(lits, st.integers(1, 3), st.sampled_from(GROUPS)), min_size=1, max_size=5
)


def _problem(whole: bool, hard: list[list[Lit]], soft: list[tuple[Lit, int, str]]) -> SmtProblem:
    p = SmtProblem(whole_equalities=whole)
    p.declare(*(v(i) for i in range(INTS)), *(b(k) for k in range(BOOLS)))
    for i in range(INTS):
        p.add(and_(le(0, v(i)), le(v(i), TOP)))
    for clause in hard:
        p.add(or_(*(_lit(x) for x in clause)))
    for lit, w, g in soft:
        p.soft(_lit(lit), w, g)
    p.order_groups(GROUPS)
    return p


def _brute(hard: list[list[Lit]], soft: list[tuple[Lit, int, str]]) -> tuple[int, ...] | None:
    best = None
    for ints in itertools.product(range(TOP + 1), repeat=INTS):
        for bools in itertools.product((False, True), repeat=BOOLS):
            if all(any(_holds(x, ints, bools) for x in c) for c in hard):
                cost = tuple(
                    sum(w for x, w, grp in soft if grp == g and not _holds(x, ints, bools))
                    for g in GROUPS
                )
                best = cost if best is None or cost < best else best
    return best


def _optimum(p: SmtProblem, later: list[list[Lit]], soft: list[tuple[Lit, int, str]]) -> Any:
    """The session's lexicographic optimum, with ``later`` clauses added after a first
    optimisation (as lazily found constraints are)."""
    sess = p.session()
    try:
        if not sess.minimize_groups(GROUPS) and not sess.has_model:
            return None
        if later:
            sess.relax()
            for clause in later:
                sess.add(or_(*(_lit(x) for x in clause)))
            sess.forget_model()
            if not sess.minimize_groups(GROUPS) and not sess.has_model:
                return None
        assert sess.optimal, "a check gave up (an equality the solver could not decide?)"
        res = sess.result()
        ints = tuple(res[v(i)] for i in range(INTS))
        bools = tuple(res[b(k)] for k in range(BOOLS))
        return tuple(
            sum(w for x, w, grp in soft if grp == g and not _holds(x, ints, bools)) for g in GROUPS
        )
    finally:
        sess.close()


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(st.lists(clauses, max_size=6), st.lists(clauses, max_size=3), softs)
def test_whole_and_split_equalities_reach_the_brute_force_optimum(
    hard: list[list[Lit]], later: list[list[Lit]], soft: list[tuple[Lit, int, str]]
) -> None:
    oracle = _brute(hard + later, soft)
    for whole in (True, False):
        assert _optimum(_problem(whole, hard, soft), later, soft) == oracle


def test_the_texts_differ_in_the_equalities_only() -> None:
    hard: list[list[Lit]] = [
        [(("eq", 0, 1, 0), True)],
        [(("eq", 1, 2, 2), False), (("b", 0), True)],
    ]
    soft: list[tuple[Lit, int, str]] = [
        ((("le", 0, 2, 1), True), 1, "a"),
        ((("eq", 2, 0, -1), True), 1, "b"),
    ]
    whole, split = _problem(True, hard, soft), _problem(False, hard, soft)
    assert whole.whole_equalities and not split.whole_equalities
    assert "(assert (= v0 v1))" in whole.text()
    assert "(assert (or (not (= (- v1 v2) 2)) b0))" in whole.text()
    assert "(assert (and (<= v0 v1) (>= v0 v1)))" in split.text()
    assert [t for _, t, _ in whole.soft_texts()] == ["(<= (- v0 v2) 1)", "(= (- v2 v0) (- 1))"]
    assert whole.text().replace("(= v0 v1)", "(and (<= v0 v1) (>= v0 v1))").replace(
        "(= (- v1 v2) 2)", "(and (<= (- v1 v2) 2) (>= (- v1 v2) 2))"
    ).replace("(= (- v2 v0) (- 1))", "(and (<= (- v2 v0) (- 1)) (>= (- v2 v0) (- 1)))") == (
        split.text()
    )
    # a term for a session is split whichever the problem writes
    assert whole.term_text(eq(v(0), v(2))) == "(and (<= v0 v2) (>= v0 v2))"
    assert whole.whole_equalities  # and the problem's own printing is left as it was
    assert whole.with_assertion(0, le(v(0), 2)).whole_equalities


def test_a_kept_solver_refuses_a_problem_with_whole_equalities() -> None:
    cache = SolverCache()
    try:
        with pytest.raises(ValueError, match="a kept solver needs a problem that splits"):
            cache.load(_problem(True, [[(("eq", 0, 1, 0), True)]], []))
        # the same problem split is loaded
        _, guards, _ = cache.load(_problem(False, [[(("eq", 0, 1, 0), True)]], []))
        assert guards
    finally:
        cache.close()


def test_a_fresh_encoding_writes_equalities_whole_a_moment_encoding_splits_them() -> None:
    from smtplan.app.bench.planner import problem
    from smtplan.planning.encoder import encode
    from smtplan.planning.prune import prune
    from smtplan.planning.unroll import unroll

    graph = prune(unroll(problem(2)))
    fresh, moment = encode(graph), encode(graph, moment=True)
    assert fresh.smt.whole_equalities and not moment.smt.whole_equalities
    assert "(= s3 s2)" in fresh.smt.text() and "(= s3 s2)" not in moment.smt.text()
    assert "(and (<= s3 s2) (>= s3 s2))" in moment.smt.text()
