"""Feedback and timeouts: success meets goals and is measured, failures replan and exclude."""

from __future__ import annotations

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.execution.dispatch import Agenda
from smtplan.execution.events import EventLog
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.feedback import MAX_FAILURES, FeedbackHandler, Outcomes
from smtplan.execution.interfaces import DispatchMessage, Feedback, FeedbackStatus
from smtplan.execution.monitor import NormMonitor
from smtplan.execution.records import GoalRecord, GoalStatus, History, RecordStatus
from smtplan.planning.problem import Goal
from tests.execution.parts import config, record

S = RecordStatus
BEEP, HUM = ActivityRef("R", "Beep"), ActivityRef("R", "Hum")


class _Setup:
    def __init__(self) -> None:
        self.history, self.log, self.agenda = History(), EventLog(), Agenda()
        self.goals = {
            "g": GoalRecord(
                Goal("g", BEEP, Why("goal", "g"), alternatives=(Goal("", HUM, Why("goal", "")),))
            )
        }
        self.executor = BuiltinExecutor()
        self.outcomes = Outcomes()
        self.monitor = NormMonitor(config(norms=NormMode.SOFT), self.history, self.log)
        self.handler = FeedbackHandler(
            self.agenda,
            self.history,
            self.goals,
            self.executor,
            self.monitor,
            self.outcomes,
            self.log,
        )

    def running(self, rid: int, ref: ActivityRef, t: int, timeout: int = 5000) -> None:
        self.history.add(record(rid, str(ref), S.RUNNING, (t, t), goal="g"))
        msg = DispatchMessage(rid, ref, t, timeout)
        self.agenda.running[rid] = msg
        self.executor.dispatch(msg)


def test_success_ends_the_behaviour_meets_its_goal_and_is_measured() -> None:
    s = _Setup()
    s.history.add(record(0, "C::c", S.INFERRED, (0, 0), (0, None), ongoing=True))
    s.running(1, HUM, 1000)  # an alternative of the goal's behaviour meets it too
    assert s.handler.take([Feedback(1, FeedbackStatus.SUCCEEDED, 2500)], 3000)
    rec = s.history[1]
    assert rec.status is S.FINISHED and rec.end == (3000, 3000) and not s.agenda.running
    assert s.goals["g"].status is GoalStatus.ACHIEVED and s.outcomes.succeeded == ["R::Hum"]
    fb, goal = s.log.events
    assert fb == {
        "t": 3000,
        "type": "feedback",
        "activity": "R::Hum",
        "id": 1,
        "status": "SUCCEEDED",
        "reported_at": 2500,
    }
    assert goal == {
        "t": 3000,
        "type": "goal",
        "activity": "R::Hum",
        "key": "g",
        "status": "achieved",
    }
    s.running(2, BEEP, 3000)
    s.handler.take([Feedback(2, FeedbackStatus.SUCCEEDED, 4000)], 4000)
    (v,) = s.monitor.violations  # Beep while C::c holds breaks Quiet
    assert (v.norm, v.start, v.end) == ("Quiet", 3000, 4000)
    # feedback on what is not running is ignored
    assert not s.handler.take([Feedback(7, FeedbackStatus.FAILED, 4000)], 4000)


def test_failures_replan_and_the_third_excludes_the_behaviour_for_its_goal() -> None:
    s = _Setup()
    for k in range(MAX_FAILURES):
        s.running(k, BEEP, 1000 * k)
        s.handler.take([Feedback(k, FeedbackStatus.FAILED, 1000 * k, "jammed")], 1000 * k)
    assert s.outcomes.failed == ["R::Beep"] * 3 and s.outcomes.replans == 3
    assert s.history[0].status is S.FAILED and s.history[0].end == (0, 0)
    goal = s.goals["g"]
    assert goal.failures[BEEP] == 3 and goal.goal.excluded == frozenset({BEEP})
    assert goal.status is GoalStatus.PENDING
    text = "R::Beep failed 3 times for goal R::Beep: it is excluded for this goal"
    assert s.outcomes.explanations == [text]
    assert [e["reason"] for e in s.log.of_type("replan")] == ["jammed"] * 3
    assert s.log.of_type("explanation") == [
        {"t": 2000, "type": "explanation", "activity": "R::Beep", "text": text}
    ]


def test_a_behaviour_past_its_timeout_is_cancelled_and_fails() -> None:
    s = _Setup()
    s.running(1, BEEP, 1000, timeout=2000)
    assert not s.handler.timeouts(2999)
    assert s.handler.timeouts(3000)
    assert s.executor.log[-1] == (3000, "cancel", 1) and not s.agenda.running
    timeout, replan = s.log.events
    assert timeout == {
        "t": 3000,
        "type": "timeout",
        "activity": "R::Beep",
        "id": 1,
        "timeout_ms": 2000,
    }
    assert replan["reason"] == "timed out after 2000 ms" and s.outcomes.failed == ["R::Beep"]
