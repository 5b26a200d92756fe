"""The SMT layer: lexicographic optimisation against brute force, cores, bounded proofs.

The session's solution-improving search and Z3's ``Optimize`` must both reach the
lexicographic optimum that enumerating every assignment finds; a proof cut off by the conflict
bound keeps its model and says it is not optimal; fresh contexts give the same answer to the
same problem however many solves came before.
"""

from __future__ import annotations

import itertools
import multiprocessing
import threading
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode import smt as smt_module
from smtplan.encode.smt import SmtProblem, SmtStatus
from smtplan.encode.terms import BoolTerm, BoolVar, IntVar, Sub, at_most_one, le, not_, or_

GROUPS = ("a", "b", "c")

Lit = tuple[int, bool]
Soft = tuple[Lit, int, str]
Problem = tuple[int, list[list[Lit]], list[Soft]]


@st.composite
def weighted_problems(draw: Any) -> Problem:
    """Up to 6 Booleans, random 1-3 literal clauses, soft literals in up to 3 groups."""
    n = draw(st.integers(2, 6))
    lit = st.tuples(st.integers(0, n - 1), st.booleans())
    clauses = draw(st.lists(st.lists(lit, min_size=1, max_size=3), max_size=8))
    softs = draw(
        st.lists(st.tuples(lit, st.integers(1, 5), st.sampled_from(GROUPS)), min_size=1, max_size=8)
    )
    return n, clauses, softs


def x(*ids: int) -> BoolVar:
    return BoolVar("x", ids)


def _lit(v: int, pos: bool) -> BoolTerm:
    return x(v) if pos else not_(x(v))


def _build(n: int, clauses: list[list[Lit]], softs: list[Soft]) -> SmtProblem:
    p = SmtProblem()
    p.declare(*(x(i) for i in range(n)))
    for clause in clauses:
        p.add(or_(*(_lit(v, s) for v, s in clause)))
    for (v, s), w, g in softs:
        p.soft(_lit(v, s), w, g)
    p.order_groups(GROUPS)
    return p


def _costs(assign: Any, softs: list[Soft]) -> tuple[int, ...]:
    return tuple(sum(w for (v, s), w, grp in softs if grp == g and assign[v] != s) for g in GROUPS)


def _brute(n: int, clauses: list[list[Lit]], softs: list[Soft]) -> tuple[int, ...] | None:
    best = None
    for assign in itertools.product((False, True), repeat=n):
        if all(any(assign[v] == s for v, s in c) for c in clauses):
            cost = _costs(assign, softs)
            best = cost if best is None or cost < best else best
    return best


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(weighted_problems(), st.sampled_from([(), ("c",), ("b", "c")]))
def test_session_and_optimize_reach_the_brute_force_optimum(
    problem: Problem, dense: tuple[str, ...]
) -> None:
    n, clauses, softs = problem
    oracle = _brute(n, clauses, softs)
    smt = _build(n, clauses, softs)
    sess = smt.session()
    proven = sess.minimize_groups(GROUPS, dense=dense)
    if oracle is None:
        assert not sess.has_model and not proven
        assert smt.solve().status is SmtStatus.UNSAT
        return
    assert proven
    res = sess.result()
    assign = [res[x(i)] for i in range(n)]
    assert _costs(assign, softs) == oracle
    opt = smt.solve()
    assert opt.status is SmtStatus.SAT and opt.optimal
    assert _costs([opt[x(i)] for i in range(n)], softs) == oracle


def test_an_unsat_core_names_the_tracked_labels() -> None:
    p = SmtProblem()
    a, b, c = IntVar("a"), IntVar("b"), IntVar("c")
    p.declare(a, b, c)
    p.track(le(Sub(b, a), -5), "b at least 5 before a")
    p.track(le(Sub(a, b), 3), "a at most 3 after b")
    p.track(le(Sub(c, a), 100), "c soon after a")  # unrelated
    res = p.solve(minimize_core=True)
    assert res.status is SmtStatus.UNSAT
    assert set(res.core) == {"b at least 5 before a", "a at most 3 after b"}


def _pigeons(pigeons: int, holes: int) -> SmtProblem:
    """Each hole takes at most one pigeon; every pigeon placed is preferred (a dense group).

    Placing all is impossible when pigeons outnumber holes, and proving it is the pigeonhole
    principle, hard for the clause learning of an SMT solver.
    """
    p = SmtProblem()
    xs = [[x(i, j) for j in range(holes)] for i in range(pigeons)]
    p.declare(*(v for row in xs for v in row))
    for j in range(holes):
        p.add(at_most_one([xs[i][j] for i in range(pigeons)]))
    for i in range(pigeons):
        for j, k in itertools.combinations(range(holes), 2):
            p.add(or_(not_(xs[i][j]), not_(xs[i][k])))
        p.soft(or_(*xs[i]), 1, "new")
    return p


def test_a_time_out_is_a_time_out_not_a_keyboard_interrupt() -> None:
    # Z3 answers "canceled" when its time limit expires; that answer was taken for Ctrl-C and
    # raised KeyboardInterrupt (`smtplan plan` exited 130 "interrupted")
    sess = _pigeons(10, 9).session(200)
    try:
        assert not sess.minimize_groups(["new"])
        assert sess.timed_out and not sess.result().optimal
    finally:
        sess.close()


def test_a_proof_cut_off_by_the_conflict_bound_keeps_its_model_and_is_not_optimal() -> None:
    sess = _pigeons(10, 9).session(proof_conflicts=50)
    assert not sess.minimize_groups(["new"], dense=["new"])
    assert sess.has_model and not sess.timed_out
    res = sess.result()
    assert not res.optimal
    # the model is a real one: at most one pigeon per hole
    for j in range(9):
        assert sum(res[x(i, j)] for i in range(10)) <= 1
    # unbounded, the small case is proven (one pigeon left out)
    small = _pigeons(5, 4).session()
    assert small.minimize_groups(["new"], dense=["new"])
    placed = sum(any(small.result()[x(i, j)] for j in range(4)) for i in range(5))
    assert placed == 4


def test_the_bound_applies_only_to_proofs() -> None:
    # a non-dense group's first check (all kept) is not bounded: a satisfiable problem that
    # needs search is still solved to its optimum with a tiny bound
    p = _pigeons(9, 9)
    sess = p.session(proof_conflicts=1)
    assert sess.minimize_groups(["new"])
    res = sess.result()
    assert res.optimal
    assert all(any(res[x(i, j)] for j in range(9)) for i in range(9))


def _answer(seed: int) -> str:
    p = _pigeons(7, 7)
    p.soft(x(0, 0), seed % 3 + 1, "tie")
    sess = p.session()
    sess.minimize_groups(["new", "tie"])
    res = sess.result()
    return "".join("1" if res[v] else "0" for v in sorted(p.variables))


def test_the_same_problem_gets_the_same_model_after_other_solves() -> None:
    first = _answer(0)
    for seed in range(1, 6):
        _answer(seed)  # other problems solved in between
        assert _answer(0) == first


@pytest.mark.parametrize("start", ["fork", pytest.param("spawn", marks=pytest.mark.slow)])
def test_worker_processes_get_the_same_model(start: str) -> None:
    mine = _answer(0)
    with multiprocessing.get_context(start).Pool(2) as pool:
        assert set(pool.map(_answer, [0, 0, 0], chunksize=1)) == {mine}


def test_a_closed_session_refuses_to_work_instead_of_touching_a_freed_context() -> None:
    sess = _pigeons(3, 3).session()
    assert sess.minimize_groups(["new"])
    sess.close()
    with pytest.raises(RuntimeError, match="closed"):
        sess.minimize_groups(["new"])
    sess.close()  # closing twice is harmless


def test_a_failing_worker_costs_a_synchronous_context_not_a_hang(monkeypatch) -> None:
    pool = smt_module._Contexts()
    real = smt_module._Contexts._fresh

    def fresh():
        if threading.current_thread().name == "z3-contexts":  # the pool's worker
            raise MemoryError("no memory for a context")
        return real()

    monkeypatch.setattr(pool, "_fresh", fresh)
    answers: list[object] = []

    def use() -> None:
        for _ in range(3):
            _ctx, solver = pool.take()
            solver.from_string("(declare-const x Int)(assert (> x 2))")
            answers.append(str(solver.check()))

    t = threading.Thread(target=use, daemon=True)
    t.start()
    t.join(timeout=30)
    assert not t.is_alive(), "take() hung after the worker failed"
    assert answers == ["sat", "sat", "sat"]
    pool.before_fork()  # returns: the worker is idle again


_INTERRUPTED = """
import os, signal, sys, threading, time
sys.path.insert(0, {tests!r})
from encode.test_smt import _pigeons
sess = _pigeons(9, 8).session()
threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t = time.perf_counter()
try:
    sess.minimize_groups(["new"])
    print("no interrupt", time.perf_counter() - t)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter() - t)
"""


@pytest.mark.slow  # a whole process, interrupted after 0.3 s
def test_ctrl_c_during_a_check_is_a_keyboard_interrupt(tmp_path) -> None:
    # Ctrl-C during a check must stop the program: Z3's own SIGINT handling (off now) answered
    # unknown, which the session took for a time-out, and could leave Z3's handler installed
    # (Ctrl-C in `smtplan run` was lost)
    import signal
    import subprocess
    import sys
    from pathlib import Path

    tests = str(Path(__file__).resolve().parents[1])
    script = _INTERRUPTED.format(tests=tests)
    # a job started in the background inherits SIGINT ignored: give the child the default
    out = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    ).stdout.split()
    assert out[0] == "interrupted", out
    assert float(out[1]) < 60.0  # raised when the running check returns


def test_the_text_declares_in_order_and_writes_soft_terms_by_group() -> None:
    p = SmtProblem()
    a, b, m = BoolVar("a"), BoolVar("b"), IntVar("m")
    p.declare(b)
    p.add(or_(a, b))
    p.soft(a, 2, "late")
    p.soft(not_(b), 1, "early")
    p.minimize(m)
    p.order_groups(["early", "late"])
    assert p.text().splitlines() == [
        "(declare-const b Bool)",
        "(declare-const a Bool)",
        "(declare-const m Int)",
        "(assert (or a b))",
        "(assert-soft (not b) :weight 1 :id early)",
        "(assert-soft a :weight 2 :id late)",
        "(minimize m)",
    ]
    assert p.text(with_objectives=False).splitlines()[-1] == "(assert (or a b))"
    assert p.size == (1, 2, 1) and p.has(m) and not p.has(IntVar("n"))
    assert p.groups == ("early", "late")


def test_models_are_decoded_by_variable_through_the_api() -> None:
    p = SmtProblem()
    t, u, free = IntVar("t", (0,)), IntVar("t", (1,)), IntVar("t", (2,))
    on, off, idle = BoolVar("q", (0,)), BoolVar("q", (1,)), BoolVar("q", (2,))
    p.declare(t, u, free, on, off, idle)
    p.add(le(t, -70000))  # negative values too
    p.add(le(Sub(t, u), -5))
    p.add(le(Sub(u, t), 5))
    p.add(on)
    p.add(not_(off))
    sess = p.session()
    assert sess.minimize_groups()
    for res in (p.solve(), sess.result()):
        assert res.status is SmtStatus.SAT
        assert res[t] <= -70000 and res[u] - res[t] == 5
        assert res[on] is True and res[off] is False
        assert isinstance(res[free], int) and isinstance(res[idle], bool)
    part = sess.result(decode=[u, on])
    assert set(part.values) == {u, on}
    assert part[t] == 0  # not decoded: the default
    sess.close()


def test_a_session_refuses_terms_over_variables_it_has_not_parsed() -> None:
    p = SmtProblem()
    a = BoolVar("a")
    p.declare(a)
    sess = p.session()
    with pytest.raises(ValueError, match="undeclared variables: zz"):
        sess.add(or_(a, BoolVar("zz")))
    sess.close()


def test_the_smt_layers_own_variable_kinds_are_reserved() -> None:
    with pytest.raises(ValueError, match="reserved"):
        SmtProblem().declare(BoolVar("trk", (0,)))


def test_improve_says_whether_a_bound_holds() -> None:
    p = SmtProblem()
    m = IntVar("m")
    p.declare(m)
    p.add(le(10, m))
    sess = p.session()
    assert sess.minimize_groups()
    assert sess.improve(le(m, 12)) is SmtStatus.SAT and sess.result()[m] <= 12
    assert sess.improve(le(m, 9)) is SmtStatus.UNSAT
    assert sess.result()[m] <= 12  # the last model is kept
    sess.close()
