"""The search: its outcomes, and the makespan descent against brute force (its checks are
logarithmic in the drop)."""

from __future__ import annotations

import math
from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.core.refs import ActivityRef
from smtplan.core.settings import Settings
from smtplan.core.why import Why
from smtplan.ddl import parse_domain
from smtplan.encode.smt import SmtStatus
from smtplan.planning.build import Builder
from smtplan.planning.encoder import encode
from smtplan.planning.plan import Outcome
from smtplan.planning.problem import Existing, Goal, Origin, Problem, Status
from smtplan.planning.prune import prune
from smtplan.planning.search import descend, search
from smtplan.planning.unroll import unroll

DDL = """(Domain Quiet)
(Sensor Place (Values Hall Room))
(Actuator Robot (Values Greet))
(Operator (Head Robot::Greet) (Constraint Duration[100,200](Head)))
(SocialNorm NoGreetInHall (Context Place::Hall) (Forbidden Robot::Greet))
"""


def _problem(**kw: object) -> Problem:
    hall = Existing(
        0,
        ActivityRef("Place", "Hall"),
        Status.OBSERVED,
        Origin.OBSERVED,
        start=(0, 0),
        end=(1000, None),
        ongoing=True,
        expected_end=5000,
    )
    goal = Goal("g0", ActivityRef("Robot", "Greet"), Why("goal", "goal Robot::Greet"))
    p = Problem(parse_domain(DDL, "quiet.ddl"), 1000, 100000, existing=(hall,), goals=(goal,))
    return replace(p, **kw)  # type: ignore[arg-type]


def _search(p: Problem):  # type: ignore[no-untyped-def]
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


def test_an_expired_time_limit_before_any_model_is_a_timeout(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from smtplan.encode import smt

    monkeypatch.setattr(smt.Session, "_check", lambda self, *a, **k: _expire(self))
    found = _search(replace(_problem(), settings=Settings(timeout_ms=5)))
    assert found.outcome is Outcome.TIMEOUT and found.model is None
    assert not Outcome.TIMEOUT.proven and not Outcome.FEASIBLE.proven
    assert Outcome.OPTIMAL.proven and Outcome.INCONSISTENT.proven


def _expire(sess):  # type: ignore[no-untyped-def]
    import z3

    sess.timed_out = True
    return z3.unknown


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
