"""The search: its outcomes, and the makespan descent against brute force (its checks are
logarithmic in the drop)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.core.settings import Settings
from smtplan.encode.smt import Session, SmtStatus
from smtplan.planning.build import Builder
from smtplan.planning.encoder import encode
from smtplan.planning.plan import Outcome
from smtplan.planning.problem import Problem
from smtplan.planning.prune import prune
from smtplan.planning.search import Found, descend, search
from smtplan.planning.unroll import unroll
from tests.planning.tiny import NORM, goal, hall, problem


def _problem() -> Problem:
    """Greet (after a walk) once the hall, where a hard norm forbids greeting, is empty: the
    reading is predicted to end at 5000."""
    return problem(goal(), existing=(hall(expected_end=5000),), norm=NORM)


def _search(p: Problem) -> Found:
    enc = encode(prune(unroll(p)))
    return search(enc, p.settings.timeout_ms, Builder(enc.graph).makespan)


def test_an_optimal_plan_is_found_and_its_makespan_proven_in_one_check() -> None:
    found = _search(_problem())
    assert found.outcome is Outcome.OPTIMAL and found.model is not None
    assert found.makespan_checks == 1  # already the earliest: one failed bound proves it
    greet = found.model.enc.graph.goals[0]
    assert found.model.present(greet)


def test_contradicting_commitments_are_inconsistent() -> None:
    p = _problem()
    late = replace(p.existing[0], id=1, start=(3000, 3000), end=(2000, 2000), ongoing=False)
    found = _search(replace(p, existing=(*p.existing, late)))
    assert found.outcome is Outcome.INCONSISTENT and found.model is None


def test_an_expired_time_limit_before_any_model_is_a_timeout(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(Session, "minimize_groups", _expire)
    found = _search(replace(_problem(), settings=Settings(timeout_ms=5)))
    assert found.outcome is Outcome.TIMEOUT and found.model is None
    assert not Outcome.TIMEOUT.proven and not Outcome.FEASIBLE.proven
    assert Outcome.OPTIMAL.proven and Outcome.INCONSISTENT.proven


def _expire(sess: Session, *args: object, **kw: object) -> bool:
    """The optimisation when the time limit expires before the first model."""
    sess.timed_out = True
    return False


@settings(max_examples=300, deadline=None)
@given(
    lo=st.integers(0, 1000),
    drop=st.integers(0, 10**6),
    above=st.integers(0, 10**6),
    greedy=st.booleans(),
)
def test_the_descent_reaches_the_earliest_makespan_in_logarithmic_checks(
    lo: int, drop: int, above: int, greedy: bool
) -> None:
    # plans can end at `best` or later; a plan found under bound b ends at b (the worst case)
    # or at the best (the luckiest)
    best = lo + above
    span = best + drop
    calls: list[int] = []

    def attempt(bound: int) -> tuple[SmtStatus, int | None]:
        calls.append(bound)
        if bound < best:
            return SmtStatus.UNSAT, None
        return SmtStatus.SAT, best if greedy else bound

    assert descend(span, lo, attempt) == (best, True)
    assert len(calls) <= 2 * math.ceil(math.log2(drop + 2)) + 1
    if drop == 0:
        assert calls == ([best - 1] if best > lo else [])  # the step-by-step descent's one check


def test_a_cut_off_check_ends_the_descent_unproven() -> None:
    answers = iter([(SmtStatus.SAT, 90), (SmtStatus.UNKNOWN, None)])
    assert descend(100, 0, lambda b: next(answers)) == (90, False)


def test_a_time_out_before_any_model_keeps_what_is_known(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the answer dropped every activity, the observations too
    from smtplan.planning.solve import plan

    monkeypatch.setattr(Session, "minimize_groups", _expire)
    p = plan(replace(_problem(), settings=Settings(timeout_ms=5)))
    assert p.outcome is Outcome.TIMEOUT and not p.optimal
    assert [(a.id, str(a.ref), a.new) for a in p.activities] == [(0, "Place::Hall", False)]
    hall_ = p.activity(0)
    assert hall_.start == (0, 0) and hall_.end == (5000, 5000)  # the expected end, as assumed
    assert [u.goal for u in p.unplanned] == ["Robot::Greet"]
    assert "time limit (5 ms) expired before any plan was found" in p.explanation[0]
    assert p.network is not None
