"""The closed loop: sense, infer and plan, dispatch, take feedback, on a simulated clock.

Each tick (default 1000 ms, as the original) the :class:`Executive`

1. takes the executor's feedback and the timeouts (:mod:`~smtplan.execution.feedback`):
   ``SUCCEEDED`` fixes the behaviour's end at now and has the norm monitor measure it
   (:mod:`~smtplan.execution.monitor`), ``FAILED`` or a timeout replans its goal;
2. applies the readings that are due, in time order (:mod:`~smtplan.execution.intake`, by the
   planner's rule of :mod:`smtplan.planning.observations`), and has the norm monitor judge
   the obligations whose period closed (those still open are judged when the run ends);
3. applies norm switches and scenario goals that are due;
4. when anything changed (or at the tick after a change, since an inference may need time to
   pass), gives the planner the *live* network (:mod:`~smtplan.execution.live`) and adopts
   its plan (:mod:`~smtplan.execution.adoption`): new inferences are committed (and their
   robot requirements become goals), contradicted ones retracted, moot goals dropped, and the
   pending steps of every goal replaced by the new plan's;
5. dispatches every pending behaviour that is due (:mod:`~smtplan.execution.dispatch`).

Between changes nothing is solved: the plan's temporal network is updated incrementally as
behaviours start and finish, and a behaviour that can no longer start in time makes the plan
stale, which triggers a replan.  The executive is given its planner (a
:class:`~smtplan.execution.interfaces.Planner`); it never builds one.  What it records, the
history with each step's planned window and the violations with their times, is taken as a
:class:`~smtplan.execution.runrecord.RunRecord` (:meth:`Executive.run_record`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from smtplan.core.norms import NormWindow
from smtplan.ddl.model import Domain
from smtplan.execution.adoption import Adoption
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.dispatch import Agenda, Dispatcher, ExecNetwork
from smtplan.execution.events import EventLog
from smtplan.execution.feedback import FeedbackHandler, Outcomes
from smtplan.execution.intake import ReadingIntake
from smtplan.execution.interfaces import DispatchMessage, Executor, Planner, SensorSource
from smtplan.execution.live import LiveSet
from smtplan.execution.monitor import NormMonitor
from smtplan.execution.records import ActivityRecord, GoalRecord, History, RecordStatus
from smtplan.execution.runrecord import RecordedActivity, RunRecord, shown_timelines
from smtplan.execution.summary import summarize
from smtplan.planning.plan import Plan
from smtplan.planning.problem import ExistingConstraint, Problem
from smtplan.planning.violations import Violation

__all__ = ["Executive", "ExecutiveConfig"]


class Executive:
    """Runs the closed loop against a sensor source and an executor (see the module doc)."""

    def __init__(
        self,
        config: ExecutiveConfig,
        sensors: SensorSource,
        executor: Executor,
        log: EventLog | None = None,
        *,
        planner: Planner,
        on_tick: Callable[[Executive], None] | None = None,
    ) -> None:
        self.cfg = config
        self.domain: Domain = config.domain
        self.sensors = sensors
        self.executor = executor
        self.log = log or EventLog()
        self.planner = planner
        self.on_tick = on_tick
        self.now = 0
        self.history = History()
        self.goals: dict[str, GoalRecord] = {}
        self.agenda = Agenda()
        self.outcomes = Outcomes()
        self.intake = ReadingIntake(self.domain, self.history, self.log, config.silence_ms)
        self.live = LiveSet(config, self.history, self.goals, self.intake.timelines)
        self.monitor = NormMonitor(config, self.history, self.log)
        self.dispatcher = Dispatcher(
            self.agenda, self.history, executor, self.log, config.default_timeout_ms
        )
        self.feedback = FeedbackHandler(
            self.agenda, self.history, self.goals, executor, self.monitor, self.outcomes, self.log
        )
        self.adoption = Adoption(
            self.domain, self.history, self.goals, self.agenda, self.outcomes, self.log
        )
        self.solves = 0
        self.tick_seconds: list[float] = []
        self.solve_seconds: list[float] = []
        self._dirty = True
        #: when to replan once more after a change (an inference may need time to pass)
        self._retry_at: int | None = None
        #: the time of the previous step (-1: none yet)
        self._last_step = -1
        self._due_goals = sorted(config.goals, key=lambda g: g[0])
        self._timelines = shown_timelines(self.domain)
        for ex, cons in config.facts:
            self.history.add(
                ActivityRecord(
                    ex.id,
                    ex.ref,
                    self.domain.role(ex.ref.variable),
                    ex.origin,
                    RecordStatus.OBSERVED,
                    ex.start,
                    ex.end,
                    why=ex.why,
                )
            )
            self.history.constraints.extend(cons)

    # -- the parts' state, by name -------------------------------------------------------------

    @property
    def records(self) -> dict[int, ActivityRecord]:
        """Every activity recorded so far (the pending steps are in :attr:`pending`)."""
        return self.history.records

    @property
    def constraints(self) -> list[ExistingConstraint]:
        return self.history.constraints

    @property
    def pending(self) -> dict[int, ActivityRecord]:
        return self.agenda.pending

    @property
    def running(self) -> dict[int, DispatchMessage]:
        return self.agenda.running

    @property
    def plan(self) -> Plan | None:
        return self.agenda.plan

    @property
    def network(self) -> ExecNetwork | None:
        return self.agenda.network

    @property
    def current_reading(self) -> dict[str, int]:
        """The record id of every sensor's current reading."""
        return self.intake.current()

    @property
    def norm_windows(self) -> tuple[NormWindow, ...] | None:
        return self.live.norm_windows

    @property
    def dispatched(self) -> list[str]:
        return self.dispatcher.dispatched

    @property
    def succeeded(self) -> list[str]:
        return self.outcomes.succeeded

    @property
    def failed(self) -> list[str]:
        return self.outcomes.failed

    @property
    def replans(self) -> int:
        return self.outcomes.replans

    @property
    def explanations(self) -> list[str]:
        return self.outcomes.explanations

    @property
    def violations(self) -> list[Violation]:
        """The norm violations that happened, in the order measured."""
        return self.monitor.violations

    # -- the loop ------------------------------------------------------------------------------

    def run(
        self, end: int, *, realtime: bool = False, stop: Callable[[Executive], bool] | None = None
    ) -> None:
        """Tick from the current time up to ``end`` (inclusive)."""
        t = self.now
        start_wall = time.monotonic()
        start_sim = self.now
        while t <= end:
            if realtime:
                wait = start_wall + (t - start_sim) / 1000.0 - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
            self.step(t)
            if stop is not None and stop(self):
                break
            t += self.cfg.tick
        # the obligations still open are judged as they stand at the end
        self.monitor.close(self.now)

    def step(self, now: int) -> None:
        """One tick at ``now`` (ms)."""
        t0 = time.perf_counter()
        self.now = now
        changed = False
        changed |= self.feedback.take(self.executor.poll(now), now)
        changed |= self.feedback.timeouts(now)
        changed |= self.intake.take(self.sensors.poll(now), now)
        self.monitor.tick(now)
        changed |= self._scheduled()
        changed |= self._stale()
        self.intake.silence(now)
        if changed or self._dirty:
            self._dirty = False
            # once more a tick later: a step sooner than that (a node that steps when a
            # message arrives) would give an inference no more time
            self._retry_at = now + self.cfg.tick
            self._replan()
        elif self._retry_at is not None and now >= self._retry_at:
            self._retry_at = None
            self._replan(quiet=True)
        if self.dispatcher.dispatch(now):
            self._dirty = True
        self.tick_seconds.append(time.perf_counter() - t0)
        self._last_step = now
        if self.on_tick is not None:
            self.on_tick(self)

    def _scheduled(self) -> bool:
        """Log the norm switches and post the scenario goals that are due."""
        changed = False
        for at, name, enabled in self.cfg.norm_events:
            # since the previous step (steps need not be a tick apart)
            if self._last_step < at <= self.now:
                self.log.emit(self.now, "norm", norm=name, enabled=enabled, at=at)
                changed = True
        while self._due_goals and self._due_goals[0][0] <= self.now:
            _, goal = self._due_goals.pop(0)
            self.goals[goal.key] = GoalRecord(goal)
            self.log.emit(self.now, "goal", activity=str(goal.ref), key=goal.key, status="posted")
            changed = True
        return changed

    def _stale(self) -> bool:
        """Whether the plan went stale (a pending behaviour can no longer start in time)."""
        rec = self.dispatcher.stale(self.now)
        if rec is None:
            return False
        self.log.emit(
            self.now, "replan", activity=rec.label, reason="it can no longer start in time"
        )
        self.outcomes.replans += 1
        return True

    def problem(self) -> Problem:
        """The planning problem of the live network at ``now``."""
        return self.live.problem(self.now, self.agenda.running)

    def _replan(self, quiet: bool = False) -> None:
        problem = self.problem()
        t0 = time.perf_counter()
        result = self.planner(problem)
        self.solve_seconds.append(time.perf_counter() - t0)
        self.solves += 1
        if self.adoption.adopt(result, self.now, quiet):
            self._dirty = True

    # -- results -------------------------------------------------------------------------------

    def history_records(self) -> list[ActivityRecord]:
        """Every activity so far (and the pending plan), by id."""
        out = dict(self.history.records)
        out.update(self.agenda.pending)
        return [out[k] for k in sorted(out)]

    def run_record(self) -> RunRecord:
        """What the run recorded so far, as plain data (the timelines are drawn from it)."""
        return RunRecord(
            self.now,
            self.cfg.horizon,
            tuple(RecordedActivity.of(r) for r in self.history_records()),
            tuple(self.monitor.violations),
            self._timelines,
        )

    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` object of the run so far."""
        return summarize(
            now=self.now,
            dispatched=self.dispatcher.dispatched,
            outcomes=self.outcomes,
            violations=self.monitor.violations,
            solves=self.solves,
            goals=self.goals,
            records=self.history.records.values(),
            tick_seconds=self.tick_seconds,
            solve_seconds=self.solve_seconds,
        )
