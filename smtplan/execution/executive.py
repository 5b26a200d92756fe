"""The closed loop: sense, infer and plan, dispatch, take feedback, on a simulated clock.

Each tick (default 1000 ms, as the original) the :class:`Executive`

1. takes the executor's feedback (``SUCCEEDED`` fixes the behaviour's end at now, ``FAILED``
   removes the step and replans its goal; a behaviour running past its timeout is cancelled and
   counts as a failure; after three failures of one behaviour for one goal it is excluded);
2. applies the readings that are due, in time order (a reading ends the current activity of its
   sensor and starts an ongoing one; a repeat of the current value is no change);
3. applies norm switches and scenario goals that are due;
4. when anything changed (or at the tick after a change, since an inference may need time to
   pass), builds a :class:`~smtplan.planning.problem.Problem` of the *live* network and plans:
   new inferences are committed (and their robot requirements become goals), contradicted ones
   retracted (their pending goals dropped), goals whose context ended before they started are
   dropped as moot, and the pending steps of every goal are replaced by the new plan;
5. dispatches every pending behaviour whose earliest start has come and whose predecessors in
   the plan's network have finished, fixing its start at now.

Between changes nothing is solved: the plan's temporal network (a copy of the plan's STN) is
updated incrementally as behaviours start and finish, and a behaviour that can no longer start
in time makes the plan stale, which triggers a replan.

**Long runs.** The network given to the planner holds only the live activities:

- what has not ended: the current reading of every sensor, running behaviours, inferences
  that may still hold, the scenario's facts;
- readings, inferences and finished behaviours that ended within the memory window
  (``memory_ms``, 60 s by default; a scenario sets it in ``[executor]``): a requirement that
  reaches further into the past (``b`` long after an ``a``) needs a wider window.  Keeping the
  last occurrence of every value instead made a step of a generated hospital (4 children,
  4 robots) three times slower (58 live activities instead of 23), as every old reading,
  inference and behaviour became a candidate again;
- the last inference of every context variable (a new one must start after it), the inference
  behind every pending goal, what a kept inference rests on (its links), and finished
  behaviours done for a pending goal.

Everything else is frozen: it stays in the history (``records``, for the timelines and the
summary), but leaves the candidates the live set is drawn from, and the constraints that touch
it are dropped, so it is never looked at again.  Each rule above, once false for an activity,
stays false (time only moves on, a newer inference stays newer, goals never become pending
again), so freezing loses nothing the rules would keep.  The live set is bounded by the
domain's values and the window, and a tick's cost does not grow with the length of the run.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from smtplan.core.errors import SmtPlanError
from smtplan.core.norms import NormMode, NormWindow, norm_windows
from smtplan.core.refs import ActivityRef, Reading, Role
from smtplan.core.settings import Settings
from smtplan.core.why import Why
from smtplan.ddl import validate_reading
from smtplan.ddl.model import ConstraintSpec, Domain
from smtplan.execution.events import EventLog
from smtplan.execution.interfaces import (
    DispatchMessage,
    Executor,
    Feedback,
    FeedbackStatus,
    SensorSource,
)
from smtplan.planning.plan import Plan, PlanStatus
from smtplan.planning.problem import Existing, ExistingConstraint, Goal, Origin, Problem, Status
from smtplan.planning.snapshot import reading_why
from smtplan.planning.solve import plan as solve_plan

__all__ = ["ActivityRecord", "Executive", "ExecutiveConfig", "GoalRecord"]

MAX_FAILURES = 3


@dataclass
class ActivityRecord:
    """What the executive knows of one activity, for planning and for the history.

    ``status``: ``observed``, ``inferred``, ``planned``, ``running``, ``finished``, ``failed``,
    ``retracted``, ``dropped``.  ``start``/``end`` are the latest known bounds.
    """

    id: int
    ref: ActivityRef
    role: Role
    origin: Origin
    status: str
    start: tuple[int | None, int | None]
    end: tuple[int | None, int | None]
    ongoing: bool = False
    expected_end: int | None = None
    goal: str | None = None
    operator: int | None = None
    links: tuple[tuple[str, int], ...] = ()
    why: Why | None = None
    created: int = 0
    #: every goal it serves (``goal`` is the first)
    goals: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        return str(self.ref)


@dataclass
class GoalRecord:
    """A goal the executive pursues: from a committed inference or a scenario goal."""

    goal: Goal
    status: str = "pending"  # pending | achieved | dropped
    failures: Counter[ActivityRef] = field(default_factory=Counter)
    unplanned_reason: str | None = None


@dataclass(frozen=True)
class ExecutiveConfig:
    """Settings of the loop (a scenario provides them; see ``Executive.from_scenario``)."""

    domain: Domain
    horizon: int
    tick: int = 1000
    norms: NormMode = NormMode.HARD
    norm_events: tuple[tuple[int, str, bool], ...] = ()
    settings: Settings = field(default_factory=Settings)
    default_timeout_ms: int = 60_000
    memory_ms: int = 60_000
    goals: tuple[tuple[int, Goal], ...] = ()
    facts: tuple[tuple[Existing, tuple[ExistingConstraint, ...]], ...] = ()
    silence_ms: int = 30_000


class _ExecNetwork:
    """The adopted plan's STN, followed as behaviours start and finish."""

    def __init__(self, plan: Plan) -> None:
        self.stn = plan.network.copy() if plan.network is not None else None
        self.intervals = dict(plan.intervals)

    def fix(self, aid: int, which: str, t: int) -> bool:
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
        return self.stn.bounds(self.intervals[aid].start)

    def duration(self, aid: int) -> tuple[int | None, int | None]:
        if self.stn is None or aid not in self.intervals:
            return (0, None)
        iv = self.intervals[aid]
        return self.stn.distance(iv.start, iv.end)

    def must_precede(self, before: int, after: int) -> bool:
        """Whether ``before`` ends no later than ``after`` starts in every schedule."""
        if self.stn is None or before not in self.intervals or after not in self.intervals:
            return False
        lo, _ = self.stn.distance(self.intervals[before].end, self.intervals[after].start)
        return lo is not None and lo >= 0


class Executive:
    """Runs the closed loop against a sensor source and an executor (see the module doc)."""

    def __init__(
        self,
        config: ExecutiveConfig,
        sensors: SensorSource,
        executor: Executor,
        log: EventLog | None = None,
        *,
        on_tick: Callable[[Executive], None] | None = None,
    ) -> None:
        self.cfg = config
        self.domain = config.domain
        self.sensors = sensors
        self.executor = executor
        self.log = log or EventLog()
        self.on_tick = on_tick
        self.now = 0
        self.records: dict[int, ActivityRecord] = {}
        self.constraints: list[ExistingConstraint] = []
        self.goals: dict[str, GoalRecord] = {}
        self.current_reading: dict[str, int] = {}
        self.last_reading_time: dict[str, int] = {}
        self.pending: dict[int, ActivityRecord] = {}
        self.running: dict[int, DispatchMessage] = {}
        self.plan: Plan | None = None
        self.network: _ExecNetwork | None = None
        self.next_id = 0
        #: records not frozen yet (the live set is drawn from these), in creation order
        self._unfrozen: dict[int, None] = {}
        self._by_ref: dict[ActivityRef, list[int]] = {}
        self.norm_windows = self._norm_windows()
        self._dirty = True
        self._retry = 0
        self._due_goals = sorted(config.goals, key=lambda g: g[0])
        self._warned_silent: set[str] = set()
        self.dispatched: list[str] = []
        self.succeeded: list[str] = []
        self.failed: list[str] = []
        self.replans = 0
        self.solves = 0
        self.tick_seconds: list[float] = []
        self.solve_seconds: list[float] = []
        self.violations: list[dict[str, Any]] = []
        self.explanations: list[str] = []
        for ex, cons in config.facts:
            self._add_record(
                ActivityRecord(
                    ex.id,
                    ex.ref,
                    self.domain.role(ex.ref.variable),
                    ex.origin,
                    "observed",
                    ex.start,
                    ex.end,
                    why=ex.why,
                )
            )
            self.constraints.extend(cons)

    # -- configuration -------------------------------------------------------------------------

    def _norm_windows(self) -> tuple[NormWindow, ...] | None:
        return norm_windows([n.name for n in self.domain.norms], self.cfg.norm_events)

    def _add_record(self, rec: ActivityRecord) -> None:
        if rec.id not in self.records:
            self._unfrozen[rec.id] = None
            self._by_ref.setdefault(rec.ref, []).append(rec.id)
        self.records[rec.id] = rec
        self.next_id = max(self.next_id, rec.id + 1)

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

    def step(self, now: int) -> None:
        """One tick at ``now`` (ms)."""
        t0 = time.perf_counter()
        self.now = now
        changed = False
        changed |= self._feedback(self.executor.poll(now))
        changed |= self._timeouts()
        changed |= self._readings(self.sensors.poll(now))
        changed |= self._scheduled()
        changed |= self._check_pending()
        self._silence()
        if changed or self._dirty:
            self._dirty = False
            self._retry = 1
            self._replan()
        elif self._retry > 0:
            self._retry -= 1
            self._replan(quiet=True)
        self._dispatch()
        self.tick_seconds.append(time.perf_counter() - t0)
        if self.on_tick is not None:
            self.on_tick(self)

    # -- feedback and timeouts -----------------------------------------------------------------

    def _feedback(self, feedback: Iterable[Feedback]) -> bool:
        changed = False
        for fb in feedback:
            msg = self.running.pop(fb.activity_id, None)
            rec = self.records.get(fb.activity_id)
            if msg is None or rec is None:
                continue
            changed = True
            self.log.emit(
                self.now,
                "feedback",
                activity=rec.label,
                id=rec.id,
                status=fb.status.value,
                reported_at=fb.time,
                **({"reason": fb.reason} if fb.reason else {}),
            )
            if fb.status is FeedbackStatus.SUCCEEDED:
                rec.status = "finished"
                rec.end = (self.now, self.now)
                self.succeeded.append(rec.label)
                if self.network is not None:
                    self.network.fix(rec.id, "end", self.now)
                self._goal_progress(rec)
                self._actual_violations(rec)
            else:
                self._fail(rec, fb.reason or "failed")
        return changed

    def _fail(self, rec: ActivityRecord, reason: str) -> None:
        rec.status = "failed"
        rec.end = (self.now, self.now)
        self.failed.append(rec.label)
        for key in self._goal_keys(rec):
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
                self.explanations.append(text)
                self.log.emit(self.now, "explanation", activity=rec.label, text=text)
        self.replans += 1
        self.log.emit(self.now, "replan", activity=rec.label, reason=reason)

    def _timeouts(self) -> bool:
        changed = False
        for aid, msg in list(self.running.items()):
            if self.now - msg.time >= msg.timeout_ms:
                rec = self.records[aid]
                self.executor.cancel(aid, self.now)
                del self.running[aid]
                self.log.emit(
                    self.now, "timeout", activity=rec.label, id=aid, timeout_ms=msg.timeout_ms
                )
                self._fail(rec, f"timed out after {msg.timeout_ms} ms")
                changed = True
        return changed

    def _goal_keys(self, rec: ActivityRecord) -> list[str]:
        keys = list(rec.goals)
        if rec.goal is not None and rec.goal not in keys:
            keys.insert(0, rec.goal)
        return keys

    def _goal_progress(self, rec: ActivityRecord) -> None:
        for key in self._goal_keys(rec):
            goal = self.goals.get(key)
            if goal is None or goal.status != "pending":
                continue
            refs = {goal.goal.ref, *(a.ref for a in goal.goal.alternatives)}
            if rec.ref in refs:
                goal.status = "achieved"
                self.log.emit(self.now, "goal", activity=rec.label, key=key, status="achieved")

    # -- readings ------------------------------------------------------------------------------

    def _readings(self, readings: Iterable[Reading]) -> bool:
        changed = False
        ordered = sorted(readings, key=lambda r: (r.time, r.sensor))
        seen: set[tuple[str, int]] = set()
        for r in ordered:
            if (r.sensor, r.time) in seen:
                raise SmtPlanError(f"two readings of {r.sensor} at {r.time} ms ({r.source})")
            seen.add((r.sensor, r.time))
            diag = validate_reading(self.domain, r.sensor, r.value, r.source or "reading")
            if diag is not None:
                self.log.emit(
                    self.now, "warning", activity=f"{r.sensor}::{r.value}", text=str(diag)
                )
            changed |= self._apply_reading(r)
        return changed

    def _apply_reading(self, r: Reading) -> bool:
        if r.time > self.now:
            self.log.emit(
                self.now,
                "warning",
                activity=f"{r.sensor}::{r.value}",
                text=f"reading at {r.time} ms is in the future; applied now",
            )
            r = replace(r, time=self.now)
        self.last_reading_time[r.sensor] = r.time
        cur_id = self.current_reading.get(r.sensor)
        cur = self.records.get(cur_id) if cur_id is not None else None
        if cur is not None:
            if cur.start[0] is not None and r.time < cur.start[0]:
                self.log.emit(
                    self.now,
                    "warning",
                    activity=f"{r.sensor}::{r.value}",
                    text=f"reading of {r.sensor} at {r.time} ms is older than the "
                    f"current one (at {cur.start[0]} ms): ignored",
                )
                return False
            if cur.ref.value == r.value:
                return False
            if cur.start[0] is not None and r.time == cur.start[0]:
                raise SmtPlanError(f"two readings of {r.sensor} at {r.time} ms ({r.source})")
            cur.end = (r.time, r.time)
            cur.ongoing = False
            cur.expected_end = None
        rid = self.next_id
        self.next_id += 1
        rec = ActivityRecord(
            rid,
            ActivityRef(r.sensor, r.value),
            Role.SENSOR,
            Origin.OBSERVED,
            "observed",
            (r.time, r.time),
            (self.now, None),
            ongoing=True,
            expected_end=r.expected_end,
            why=reading_why(r),
            created=self.now,
        )
        self._add_record(rec)
        self.current_reading[r.sensor] = rid
        self.log.emit(
            self.now,
            "reading",
            activity=rec.label,
            id=rid,
            sensor=r.sensor,
            value=r.value,
            time=r.time,
            **({"expected_end": r.expected_end} if r.expected_end else {}),
        )
        return True

    def _silence(self) -> None:
        for var in self.domain.variables:
            if var.role is not Role.SENSOR or var.name in self._warned_silent:
                continue
            if var.name not in self.last_reading_time and self.now >= self.cfg.silence_ms:
                self._warned_silent.add(var.name)
                self.log.emit(
                    self.now,
                    "warning",
                    sensor=var.name,
                    text=f"no reading of {var.name} for {self.now} ms: nothing that "
                    "needs it can be inferred",
                )

    def _scheduled(self) -> bool:
        changed = False
        for at, name, enabled in self.cfg.norm_events:
            if at == self.now or (self.now - self.cfg.tick < at <= self.now):
                self.log.emit(self.now, "norm", norm=name, enabled=enabled, at=at)
                changed = True
        while self._due_goals and self._due_goals[0][0] <= self.now:
            _, goal = self._due_goals.pop(0)
            self.goals[goal.key] = GoalRecord(goal)
            self.log.emit(self.now, "goal", activity=str(goal.ref), key=goal.key, status="posted")
            changed = True
        return changed

    def _check_pending(self) -> bool:
        """Whether a pending behaviour can no longer start in time (the plan went stale)."""
        if self.network is None:
            return False
        for aid in self.pending:
            _, hi = self.network.start_bounds(aid)
            if hi is not None and hi < self.now:
                self.log.emit(
                    self.now,
                    "replan",
                    activity=self.pending[aid].label,
                    reason="it can no longer start in time",
                )
                self.replans += 1
                return True
        return False

    # -- planning ------------------------------------------------------------------------------

    def _live(self) -> tuple[list[Existing], list[ExistingConstraint]]:
        """The live part of the network; freeze the rest (see the module docstring)."""
        now, memory = self.now, self.cfg.memory_ms
        keep: set[int] = set()
        pending_goals = {k for k, g in self.goals.items() if g.status == "pending"}
        last_inf: dict[str, ActivityRecord] = {}
        for rid in self._unfrozen:
            rec = self.records[rid]
            if rec.status in ("retracted", "dropped", "failed", "planned"):
                continue
            ended = rec.end[1] is not None and rec.end[1] < now and not rec.ongoing
            recent = not ended or (rec.end[1] is not None and now - rec.end[1] <= memory)
            if rec.status == "inferred":
                prev = last_inf.get(rec.ref.variable)
                if prev is None or (rec.start[0] or 0) >= (prev.start[0] or 0):
                    last_inf[rec.ref.variable] = rec
            if rec.status in ("observed", "inferred"):
                if recent or rec.ongoing:
                    keep.add(rec.id)
            elif rec.status == "running" or (
                rec.status == "finished"
                and (recent or any(k in pending_goals for k in self._goal_keys(rec)))
            ):
                keep.add(rec.id)
        for rec in last_inf.values():
            keep.add(rec.id)
        for key in pending_goals:
            parent = self.goals[key].goal.parent
            if parent is not None:
                keep.add(parent)
        # what a kept inference rests on stays too
        for rid in list(keep):
            rec = self.records[rid]
            if rec.status == "inferred":
                for _, linked in rec.links:
                    if linked in self.records and self.records[linked].status not in (
                        "planned",
                        "dropped",
                        "failed",
                        "retracted",
                    ):
                        keep.add(linked)
        frozen = [rid for rid in self._unfrozen if rid not in keep]
        if frozen:
            for rid in frozen:
                del self._unfrozen[rid]
            gone = set(frozen)
            self.constraints = [
                c for c in self.constraints if c.frm not in gone and c.to not in gone
            ]
        existing: list[Existing] = []
        for rid in sorted(keep):
            rec = self.records[rid]
            status = {
                "observed": Status.OBSERVED,
                "inferred": Status.INFERRED,
                "running": Status.RUNNING,
                "finished": Status.FINISHED,
            }[rec.status]
            end = rec.end
            if rec.status == "running":
                msg = self.running.get(rid)
                end = (now + 1, None if msg is None else (rec.start[0] or 0) + msg.timeout_ms)
                if end[1] is not None and end[1] < end[0]:
                    end = (end[0], None)
            elif rec.ongoing:
                end = (now, None)
            elif rec.status == "inferred":
                end = (None, None)
            existing.append(
                Existing(
                    id=rid,
                    ref=rec.ref,
                    status=status,
                    origin=rec.origin,
                    start=rec.start,
                    end=end,
                    ongoing=rec.ongoing,
                    expected_end=rec.expected_end,
                    goal_key=rec.goal,
                    goal_keys=frozenset(self._goal_keys(rec)),
                    operator=rec.operator,
                    links=rec.links,
                    retractable=rec.status == "inferred",
                    why=rec.why,
                )
            )
        cons = [c for c in self.constraints if c.frm in keep and (c.to is None or c.to in keep)]
        self._last_inference = {var: rec.id for var, rec in last_inf.items()}
        return existing, cons

    def problem(self) -> Problem:
        """The planning problem of the live network at ``now``."""
        existing, cons = self._live()
        live_ids = {e.id for e in existing}
        goals = []
        for g in self.goals.values():
            if g.status != "pending":
                continue
            if g.goal.parent is not None and g.goal.parent not in live_ids:
                continue
            goals.append(g.goal)
        current = frozenset(
            e.ref for e in existing if e.status is Status.INFERRED and self._inference_current(e.id)
        )
        return Problem(
            domain=self.domain,
            now=self.now,
            horizon=self.cfg.horizon,
            existing=tuple(existing),
            constraints=tuple(cons),
            goals=tuple(goals),
            norms=self.cfg.norms,
            norm_windows=self.norm_windows,
            settings=self.cfg.settings,
            last_inference=tuple(sorted(self._last_inference.items())),
            current_contexts=current,
            first_new_id=self.next_id,
        )

    def _inference_current(self, rid: int) -> bool:
        rec = self.records[rid]
        return rec.end[1] is None or rec.end[1] >= self.now

    def _replan(self, quiet: bool = False) -> None:
        problem = self.problem()
        t0 = time.perf_counter()
        result = solve_plan(problem)
        self.solve_seconds.append(time.perf_counter() - t0)
        self.solves += 1
        self._adopt(result, quiet=quiet)

    def _adopt(self, result: Plan, quiet: bool) -> None:
        now = self.now
        if result.status is PlanStatus.NO_PLAN:
            text = "; ".join(result.explanation)
            if text not in self.explanations:
                self.explanations.append(text)
            self.log.emit(now, "explanation", status="no-plan", text=text)
            self._clear_pending()
            self.plan, self.network = result, None
            return
        # bounds of what exists
        for a in result.activities:
            rec = self.records.get(a.id)
            if rec is not None and not a.new and rec.status == "inferred":
                rec.start, rec.end = a.start, a.end
        for rid in result.retracted:
            rec = self.records.get(rid)
            if rec is not None and rec.status == "inferred":
                rec.status = "retracted"
                rec.end = (now, now)
                self.log.emit(
                    now,
                    "retraction",
                    activity=rec.label,
                    id=rid,
                    reason="later readings contradict it",
                )
                for key, g in self.goals.items():
                    if g.goal.parent == rid and g.status == "pending":
                        g.status = "dropped"
                        self.log.emit(
                            now,
                            "drop",
                            activity=str(g.goal.ref),
                            key=key,
                            reason=f"its context {rec.label} was retracted",
                        )
        for key in result.moot:
            g = self.goals.get(key)
            if g is not None and g.status == "pending":
                g.status = "dropped"
                self.log.emit(
                    now,
                    "drop",
                    activity=str(g.goal.ref),
                    key=key,
                    reason="its context ended before it started (moot)",
                )
        # new inferences are committed
        new_inferences = [a for a in result.activities if a.new and a.role is Role.CONTEXT]
        committed: set[int] = set()
        posted: set[str] = set()  # goals posted now, of contexts that may still hold
        for a in new_inferences:
            rec = ActivityRecord(
                a.id,
                a.ref,
                a.role,
                Origin.INFERRED,
                "inferred",
                a.start,
                a.end,
                operator=a.operator,
                links=a.links,
                why=a.why,
                created=now,
            )
            self._add_record(rec)
            committed.add(a.id)
            self.log.emit(
                now, "inference", activity=rec.label, id=a.id, start=list(a.start), end=list(a.end)
            )
            if a.operator is not None:
                op = self.domain.operators[a.operator]
                for req in op.requirements:
                    if self.domain.role(req.ref.variable) is not Role.ACTUATOR or req.effect:
                        continue
                    key = f"{a.id}/{req.key}"
                    if key not in self.goals:
                        goal = Goal(
                            key=key,
                            ref=req.ref,
                            why=Why("goal", f"{req.ref}, required by {a.ref}", req.pos),
                            parent=a.id,
                            operator=a.operator,
                            req_key=req.key,
                            alternatives=self._alternatives(a.operator, req.key, a.id),
                        )
                        self.goals[key] = GoalRecord(goal)
                        self.log.emit(
                            now,
                            "goal",
                            activity=str(req.ref),
                            key=key,
                            status="posted",
                            by=rec.label,
                        )
                        # a goal of a context that is already over is moot: nothing to plan
                        if a.end[1] is None or a.end[1] >= now:
                            posted.add(key)
        # constraints that tie committed inferences to what exists
        for c in result.constraints:
            ends = [c.frm] + ([c.to] if c.to is not None else [])
            if not any(e in committed for e in ends):
                continue
            if all(
                e in committed
                or (e in self.records and self.records[e].status in ("observed", "inferred"))
                for e in ends
            ):
                self.constraints.append(
                    ExistingConstraint(
                        ConstraintSpec(c.spec.type, c.spec.bounds, c.spec.args, c.spec.pos),
                        c.frm,
                        c.to,
                        c.why,
                    )
                )
        # pending steps: replaced by this plan's
        self._clear_pending()
        for a in result.activities:
            if not a.new or a.role is Role.CONTEXT or a.id in self.records:
                continue
            rec = ActivityRecord(
                a.id,
                a.ref,
                a.role,
                a.origin,
                "planned",
                a.start,
                a.end,
                goal=a.goal,
                goals=a.goals,
                operator=a.operator,
                links=a.links,
                why=a.why,
                created=now,
            )
            self.pending[a.id] = rec
            self.next_id = max(self.next_id, a.id + 1)
        self.next_id = max([self.next_id] + [a.id + 1 for a in result.activities])
        for key, g in self.goals.items():
            if g.status != "pending":
                continue
            reason = next((u.reason for u in result.unplanned if u.key == key), None)
            if reason != g.unplanned_reason:
                g.unplanned_reason = reason
                if reason is not None:
                    self.log.emit(
                        now, "unplanned", activity=str(g.goal.ref), key=key, reason=reason
                    )
        for u in result.unplanned:
            if u.key not in self.goals and not quiet:
                self.log.emit(now, "unplanned", activity=u.goal, key=u.key, reason=u.reason)
        self.plan = result
        self.network = _ExecNetwork(result)
        served = {k for rec in self.pending.values() for k in self._goal_keys(rec)}
        if quiet and posted - served:
            # the plan that made the inference may leave its goals out (they did not exist
            # yet): plan them, or say why not, next tick; after a full replan the retry tick
            # does that, after the retry nothing else would
            self._dirty = True
        if not quiet or new_inferences or result.retracted:
            self.log.emit(
                now,
                "plan",
                status=result.status,
                optimal=result.optimal,
                activities=[f"{self.pending[i].label}#{i}" for i in sorted(self.pending)],
                solve_ms=round(result.solve_seconds * 1000, 2),
            )

    def _alternatives(self, op_index: int, key: str, parent: int) -> tuple[Goal, ...]:
        """Other operators of the same head, resting on the same evidence, whose requirement
        ``key`` is another behaviour: the committed inference's goal may use them instead."""
        dom = self.domain
        op = dom.operators[op_index]

        def evidence(o: Any) -> set[tuple[str, ActivityRef]]:
            return {
                (r.key, r.ref)
                for r in o.requirements
                if dom.role(r.ref.variable) is not Role.ACTUATOR
            }

        out = []
        for j, other in enumerate(dom.operators):
            if j == op_index or other.head != op.head or evidence(other) != evidence(op):
                continue
            for r in other.requirements:
                if r.key == key and dom.role(r.ref.variable) is Role.ACTUATOR and not r.effect:
                    out.append(
                        Goal(
                            key="",
                            ref=r.ref,
                            why=Why("goal", f"{r.ref}, required by {other.head}", r.pos),
                            parent=parent,
                            operator=j,
                            req_key=key,
                        )
                    )
        return tuple(out)

    def _clear_pending(self) -> None:
        self.pending.clear()

    # -- dispatching ---------------------------------------------------------------------------

    def _dispatch(self) -> None:
        if self.network is None or self.plan is None:
            return
        net = self.network
        for aid in sorted(self.pending, key=lambda i: (net.start_bounds(i)[0], i)):
            rec = self.pending[aid]
            if rec.role is not Role.ACTUATOR:
                continue
            lo, hi = net.start_bounds(aid)
            if lo > self.now or (hi is not None and hi < self.now):
                continue
            if not self._predecessors_done(aid):
                continue
            dmin, _ = net.duration(aid)
            timeout = self._declared_max_duration(aid) or self.cfg.default_timeout_ms
            if not net.fix(aid, "start", self.now):
                self._dirty = True
                continue
            msg = DispatchMessage(
                aid, rec.ref, self.now, int(timeout), int(dmin or 0), self.executor.target(rec.ref)
            )
            del self.pending[aid]
            rec.status = "running"
            rec.start = (self.now, self.now)
            self._add_record(rec)
            self.running[aid] = msg
            self.dispatched.append(rec.label)
            self.executor.dispatch(msg)
            fields: dict[str, Any] = {"timeout_ms": msg.timeout_ms}
            if msg.target is not None:
                fields["target"] = list(msg.target)
            self.log.emit(self.now, "dispatch", activity=rec.label, id=aid, **fields)
            for v in self.plan.violations:
                if aid in v.activities:
                    self.log.emit(
                        self.now,
                        "violation",
                        activity=rec.label,
                        norm=v.norm,
                        weight=v.weight,
                        predicted_ms=v.duration_ms,
                    )

    def _declared_max_duration(self, aid: int) -> int | None:
        """The upper bound of the activity's written Duration constraints, if any."""
        assert self.plan is not None
        his = [
            c.spec.bounds[0][1]
            for c in self.plan.constraints
            if c.frm == aid
            and c.to is None
            and c.spec.type == "Duration"
            and c.spec.bounds
            and c.spec.bounds[0][1] is not None
        ]
        return min(his) if his else None

    def _predecessors_done(self, aid: int) -> bool:
        net = self.network
        assert net is not None
        for other in [*self.pending, *self.running]:
            if other == aid:
                continue
            if net.must_precede(other, aid):
                return False
        return True

    # -- actual norm violations ----------------------------------------------------------------

    def _actual_violations(self, rec: ActivityRecord) -> None:
        """Record the overlap of a finished behaviour with a norm's context (what happened)."""
        if self.cfg.norms is NormMode.OFF and not self.domain.norms:
            return
        s, e = rec.start[0] or 0, rec.end[0] or 0
        for norm in self.domain.norms:
            if not norm.forbidden or not any(
                self.domain.matches(p, rec.ref) for p in norm.forbidden
            ):
                continue
            for c in self._held(norm.context, s, e):
                scopes = self._held(norm.scope, s, e) if norm.scope is not None else [c]
                for sc in scopes:
                    lo, hi = max(c[0], sc[0]), min(c[1], sc[1])
                    # periods are half-open, as in planning: starting when the context ends
                    # is allowed (the world reports a sound's effect after the sound starts)
                    if lo >= hi or not (s < hi and lo < e):
                        continue
                    v = {
                        "norm": norm.name,
                        "activity": rec.label,
                        "duration_ms": max(0, min(e, hi) - max(s, lo)),
                        "weight": dict(self.cfg.settings.norm_weights).get(norm.name, norm.weight),
                        "mode": self.cfg.norms.value,
                    }
                    self.violations.append(v)
                    self.log.emit(self.now, "violation", **v)

    def _held(self, ref: ActivityRef, s: int, e: int) -> list[tuple[int, int]]:
        out = []
        for rid in self._by_ref.get(ref, ()):
            r = self.records[rid]
            if r.status in ("retracted", "dropped", "failed", "planned"):
                continue
            a = r.start[0] if r.start[0] is not None else 0
            b = self.now if (r.ongoing or r.end[0] is None) else r.end[0]
            if r.status == "inferred" and r.end[1] is not None and r.end[1] >= self.cfg.horizon:
                b = self.now
            if a < e and s < b:
                out.append((a, b))
        return out

    # -- results -------------------------------------------------------------------------------

    def history(self) -> list[ActivityRecord]:
        """Every activity so far (and the pending plan), by id."""
        out = dict(self.records)
        out.update(self.pending)
        return [out[k] for k in sorted(out)]

    def summary(self) -> dict[str, Any]:
        import statistics

        ticks = self.tick_seconds
        return {
            "dispatched": list(self.dispatched),
            "succeeded": list(self.succeeded),
            "failed": list(self.failed),
            "violations": len(self.violations),
            "violation_ms": sum(v["duration_ms"] for v in self.violations),
            "replans": self.replans,
            "solves": self.solves,
            "sim_time_ms": self.now,
            "goals": {k: g.status for k, g in self.goals.items()},
            "inferences": [
                r.label
                for r in self.records.values()
                if r.origin is Origin.INFERRED and r.status in ("inferred",)
            ],
            "retracted": [r.label for r in self.records.values() if r.status == "retracted"],
            "explanations": list(self.explanations),
            "ticks": len(ticks),
            "tick_ms_median": round(1000 * statistics.median(ticks), 3) if ticks else 0.0,
            "tick_ms_max": round(1000 * max(ticks), 3) if ticks else 0.0,
            "solve_ms_median": round(1000 * statistics.median(self.solve_seconds), 3)
            if self.solve_seconds
            else 0.0,
        }
