"""Feedback: what the robot reports on running behaviours, and the timeouts it never reports.

``SUCCEEDED`` fixes the behaviour's end at now, meets the goals it served and has the norm
monitor measure what it broke.  ``FAILED`` (and a behaviour running past its timeout, which is
cancelled) ends it as failed and asks for a replan; after :data:`MAX_FAILURES` failures of
one behaviour for one goal it is excluded for that goal.
"""

from __future__ import annotations

from collections.abc import Iterable, MutableMapping
from dataclasses import dataclass, field, replace

from smtplan.execution.dispatch import Agenda
from smtplan.execution.events import EventLog
from smtplan.execution.interfaces import Executor, Feedback, FeedbackStatus
from smtplan.execution.monitor import NormMonitor
from smtplan.execution.records import ActivityRecord, GoalRecord, GoalStatus, History, RecordStatus

__all__ = ["MAX_FAILURES", "FeedbackHandler", "Outcomes"]

MAX_FAILURES = 3


@dataclass
class Outcomes:
    """What came of the dispatched behaviours: labels in order, replans they caused, and the
    explanations given."""

    succeeded: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    replans: int = 0
    explanations: list[str] = field(default_factory=list)

    def explain(self, text: str) -> None:
        """Keep an explanation once."""
        if text not in self.explanations:
            self.explanations.append(text)


class FeedbackHandler:
    """Applies the executor's feedback and the timeouts (see the module docstring)."""

    def __init__(
        self,
        agenda: Agenda,
        history: History,
        goals: MutableMapping[str, GoalRecord],
        executor: Executor,
        monitor: NormMonitor,
        outcomes: Outcomes,
        log: EventLog,
    ) -> None:
        self.agenda = agenda
        self.history = history
        self.goals = goals
        self.executor = executor
        self.monitor = monitor
        self.outcomes = outcomes
        self.log = log

    def take(self, feedback: Iterable[Feedback], now: int) -> bool:
        """Apply the feedback of one tick; whether anything changed."""
        changed = False
        for fb in feedback:
            msg = self.agenda.running.pop(fb.activity_id, None)
            rec = self.history.get(fb.activity_id)
            if msg is None or rec is None:
                continue
            changed = True
            self.log.emit(
                now,
                "feedback",
                activity=rec.label,
                id=rec.id,
                status=fb.status.value,
                reported_at=fb.time,
                **({"reason": fb.reason} if fb.reason else {}),
            )
            if fb.status is FeedbackStatus.SUCCEEDED:
                rec.status = RecordStatus.FINISHED
                rec.end = (now, now)
                self.outcomes.succeeded.append(rec.label)
                if self.agenda.network is not None:
                    self.agenda.network.fix(rec.id, "end", now)
                self._progress(rec, now)
                self.monitor.finished(rec, now)
            else:
                self._fail(rec, fb.reason or "failed", now)
        return changed

    def timeouts(self, now: int) -> bool:
        """Cancel and fail every behaviour running past its timeout; whether any was."""
        changed = False
        for aid, msg in list(self.agenda.running.items()):
            if now - msg.time >= msg.timeout_ms:
                rec = self.history[aid]
                self.executor.cancel(aid, now)
                del self.agenda.running[aid]
                self.log.emit(now, "timeout", activity=rec.label, id=aid, timeout_ms=msg.timeout_ms)
                self._fail(rec, f"timed out after {msg.timeout_ms} ms", now)
                changed = True
        return changed

    def _fail(self, rec: ActivityRecord, reason: str, now: int) -> None:
        rec.status = RecordStatus.FAILED
        rec.end = (now, now)
        self.outcomes.failed.append(rec.label)
        for key in rec.goal_keys():
            goal = self.goals.get(key)
            if goal is None:
                continue
            goal.failures[rec.ref] += 1
            if goal.failures[rec.ref] >= MAX_FAILURES and rec.ref not in goal.goal.excluded:
                goal.goal = replace(goal.goal, excluded=goal.goal.excluded | {rec.ref})
                text = (
                    f"{rec.ref} failed {MAX_FAILURES} times for goal {goal.goal.ref}: it is "
                    "excluded for this goal"
                )
                self.outcomes.explanations.append(text)
                self.log.emit(now, "explanation", activity=rec.label, text=text)
        self.outcomes.replans += 1
        self.log.emit(now, "replan", activity=rec.label, reason=reason)

    def _progress(self, rec: ActivityRecord, now: int) -> None:
        """Meet the pending goals ``rec`` was done for, and those its effects meet (a goal on
        a value that a behaviour achieves, such as ``Toys::Away``, is met when it succeeds)."""
        self._meet(rec, now)
        for key, ref in rec.achieves:
            goal = self.goals.get(key)
            if goal is not None and goal.status is GoalStatus.PENDING and ref == goal.goal.ref:
                goal.status = GoalStatus.ACHIEVED
                self.log.emit(now, "goal", activity=str(ref), key=key, status="achieved")

    def _meet(self, rec: ActivityRecord, now: int) -> None:
        for key in rec.goal_keys():
            goal = self.goals.get(key)
            if goal is None or goal.status is not GoalStatus.PENDING:
                continue
            refs = {goal.goal.ref, *(a.ref for a in goal.goal.alternatives)}
            if rec.ref in refs:
                goal.status = GoalStatus.ACHIEVED
                self.log.emit(now, "goal", activity=rec.label, key=key, status="achieved")
