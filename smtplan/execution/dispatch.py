"""Dispatching: the adopted plan's steps are started when they are due.

The :class:`Agenda` holds the adopted plan, its temporal network as followed during execution
(:class:`ExecNetwork`, a copy of the plan's STN), the steps still to dispatch and the
behaviours running.  Between replans nothing is solved: the network is updated incrementally
as behaviours start and finish.

The :class:`Dispatcher` starts every pending behaviour whose earliest start has come and whose
predecessors in the plan's network have finished, fixing its start at now; its timeout is the
upper bound of its written duration (or the default).  A behaviour that can no longer start in
time makes the plan stale (:meth:`Dispatcher.stale`), which asks for a replan.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from smtplan.core.errors import SmtPlanError
from smtplan.core.refs import Role
from smtplan.execution.events import EventLog
from smtplan.execution.interfaces import DispatchMessage, Executor
from smtplan.execution.records import ActivityRecord, History, RecordStatus
from smtplan.planning.plan import Plan

__all__ = ["Agenda", "Dispatcher", "ExecNetwork"]


class ExecNetwork:
    """The adopted plan's STN, followed as behaviours start and finish."""

    def __init__(self, plan: Plan) -> None:
        self.stn = plan.network.copy() if plan.network is not None else None
        self.intervals = dict(plan.intervals)

    def fix(self, aid: int, which: Literal["start", "end"], t: int) -> bool:
        """Fix the ``start`` or ``end`` of ``aid`` at ``t``; False when the network cannot
        take it (the plan went stale)."""
        if self.stn is None or aid not in self.intervals:
            return True
        iv = self.intervals[aid]
        point = iv.start if which == "start" else iv.end
        try:
            self.stn.add_constraint(self.stn.ORIGIN, point, t, t, f"{which} of {aid} at {t}")
        except SmtPlanError:
            return False
        return True

    def start_bounds(self, aid: int) -> tuple[int, int | None]:
        if self.stn is None or aid not in self.intervals:
            return (0, None)
        lo, hi = self.stn.bounds(self.intervals[aid].start)
        return (lo, hi)

    def duration(self, aid: int) -> tuple[int | None, int | None]:
        if self.stn is None or aid not in self.intervals:
            return (0, None)
        iv = self.intervals[aid]
        lo, hi = self.stn.distance(iv.start, iv.end)
        return (lo, hi)

    def must_precede(self, before: int, after: int) -> bool:
        """Whether ``before`` ends no later than ``after`` starts in every schedule."""
        if self.stn is None or before not in self.intervals or after not in self.intervals:
            return False
        lo, _ = self.stn.distance(self.intervals[before].end, self.intervals[after].start)
        return lo is not None and lo >= 0


@dataclass
class Agenda:
    """The adopted plan and what is left of it: the steps to dispatch, the behaviours running
    (their dispatch messages), and the plan's network as followed."""

    plan: Plan | None = None
    network: ExecNetwork | None = None
    pending: dict[int, ActivityRecord] = field(default_factory=dict)
    running: dict[int, DispatchMessage] = field(default_factory=dict)

    def adopt(self, plan: Plan, steps: list[ActivityRecord]) -> None:
        """Follow ``plan`` from now on: its ``steps`` replace the pending ones."""
        self.pending = {rec.id: rec for rec in steps}
        self.plan, self.network = plan, ExecNetwork(plan)

    def drop(self, plan: Plan) -> None:
        """No plan to follow (``plan`` found none): nothing is pending."""
        self.pending = {}
        self.plan, self.network = plan, None


class Dispatcher:
    """Starts the due steps of the agenda (see the module docstring)."""

    def __init__(
        self,
        agenda: Agenda,
        history: History,
        executor: Executor,
        log: EventLog,
        default_timeout_ms: int,
    ) -> None:
        self.agenda = agenda
        self.history = history
        self.executor = executor
        self.log = log
        self.default_timeout_ms = default_timeout_ms
        #: the labels of the behaviours dispatched, in order
        self.dispatched: list[str] = []

    def dispatch(self, now: int) -> bool:
        """Dispatch every due step at ``now``; whether the network refused one (replan)."""
        ag = self.agenda
        if ag.network is None or ag.plan is None:
            return False
        net, plan = ag.network, ag.plan
        stale = False
        for aid in sorted(ag.pending, key=lambda i: (net.start_bounds(i)[0], i)):
            rec = ag.pending[aid]
            if rec.role is not Role.ACTUATOR:
                continue
            lo, hi = net.start_bounds(aid)
            if lo > now or (hi is not None and hi < now):
                continue
            if not self._predecessors_done(net, aid):
                continue
            dmin, _ = net.duration(aid)
            timeout = _declared_max_duration(plan, aid) or self.default_timeout_ms
            if not net.fix(aid, "start", now):
                stale = True
                continue
            msg = DispatchMessage(
                aid, rec.ref, now, int(timeout), int(dmin or 0), self.executor.target(rec.ref)
            )
            del ag.pending[aid]
            rec.status = RecordStatus.RUNNING
            rec.start = (now, now)
            self.history.add(rec)
            ag.running[aid] = msg
            self.dispatched.append(rec.label)
            self.executor.dispatch(msg)
            fields: dict[str, Any] = {"timeout_ms": msg.timeout_ms}
            if msg.target is not None:
                fields["target"] = list(msg.target)
            self.log.emit(now, "dispatch", activity=rec.label, id=aid, **fields)
            for v in plan.violations:
                if aid in v.activities:
                    # what the plan predicts: the plan's record (the measured one follows)
                    self.log.emit(
                        now, "predicted_violation", **(v.to_json() | {"activity": rec.label})
                    )
        return stale

    def stale(self, now: int) -> ActivityRecord | None:
        """A pending step that can no longer start in time (the plan went stale), if any."""
        net = self.agenda.network
        if net is None:
            return None
        for aid, rec in self.agenda.pending.items():
            _, hi = net.start_bounds(aid)
            if hi is not None and hi < now:
                return rec
        return None

    def _predecessors_done(self, net: ExecNetwork, aid: int) -> bool:
        return not any(
            other != aid and net.must_precede(other, aid)
            for other in [*self.agenda.pending, *self.agenda.running]
        )


def _declared_max_duration(plan: Plan, aid: int) -> int | None:
    """The upper bound of the activity's written Duration constraints, if any."""
    his = [
        hi
        for c in plan.constraints
        if c.frm == aid
        and c.to is None
        and c.spec.type == "Duration"
        and c.spec.bounds
        and (hi := c.spec.bounds[0][1]) is not None
    ]
    return min(his) if his else None
