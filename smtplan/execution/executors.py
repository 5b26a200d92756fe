"""The built-in executor: every behaviour succeeds after its minimum duration.

Used for trace-driven and scripted runs and in tests.  Faults make chosen behaviours fail at
once or never finish (so the executive's timeout fires), a given number of times or always.
(The simulated world, :mod:`smtplan.sim`, is an executor too.)
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import StrEnum

from smtplan.core.refs import ActivityRef
from smtplan.execution.interfaces import DispatchMessage, Feedback, FeedbackStatus

__all__ = ["BuiltinExecutor", "Fault", "FaultKind"]


class FaultKind(StrEnum):
    """What an injected fault does to a behaviour."""

    FAIL = "fail"  # it fails at once
    TIMEOUT = "timeout"  # it never finishes


@dataclass
class Fault:
    """Make ``behaviour`` ``fail`` or ``timeout``; ``times`` dispatches (None: always).
    ``kind`` may be given by its name (as a scenario writes it)."""

    behaviour: ActivityRef
    kind: FaultKind
    times: int | None = None

    def __post_init__(self) -> None:
        self.kind = FaultKind(self.kind)


class BuiltinExecutor:
    """Completes each dispatched behaviour after ``max(min_duration, 1)`` ms of simulated time."""

    def __init__(
        self,
        faults: Iterable[Fault] = (),
        targets: dict[ActivityRef, tuple[float, float]] | None = None,
    ) -> None:
        self.faults = list(faults)
        self._left = {id(f): f.times for f in self.faults}
        self._running: dict[int, tuple[DispatchMessage, FaultKind | None]] = {}
        self._targets = dict(targets or {})
        self.log: list[tuple[int, str, int]] = []

    def target(self, behaviour: ActivityRef) -> tuple[float, float] | None:
        return self._targets.get(behaviour)

    def _fault_for(self, ref: ActivityRef) -> FaultKind | None:
        for f in self.faults:
            if f.behaviour != ref:
                continue
            left = self._left[id(f)]
            if left is None:
                return f.kind
            if left > 0:
                self._left[id(f)] = left - 1
                return f.kind
        return None

    def dispatch(self, message: DispatchMessage) -> None:
        self._running[message.activity_id] = (message, self._fault_for(message.behaviour))
        self.log.append((message.time, "dispatch", message.activity_id))

    def cancel(self, activity_id: int, now: int) -> None:
        if self._running.pop(activity_id, None) is not None:
            self.log.append((now, "cancel", activity_id))

    def poll(self, now: int) -> list[Feedback]:
        out: list[Feedback] = []
        for aid, (msg, fault) in list(self._running.items()):
            if fault is FaultKind.TIMEOUT:
                continue
            if fault is FaultKind.FAIL:
                out.append(Feedback(aid, FeedbackStatus.FAILED, now, "injected failure"))
                del self._running[aid]
                continue
            done = msg.time + max(msg.min_duration_ms, 1)
            if done <= now:
                out.append(Feedback(aid, FeedbackStatus.SUCCEEDED, done))
                del self._running[aid]
        return sorted(out, key=lambda f: (f.time, f.activity_id))
