"""The live network: the part of the history the planner is given, and freezing the rest.

The network given to the planner holds only the live activities:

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

Everything else is frozen: it stays in the history (for the timelines and the summary), but
leaves the candidates the live set is drawn from, and the constraints that touch it are
dropped, so it is never looked at again.  Each rule above, once false for an activity, stays
false (time only moves on, a newer inference stays newer, goals never become pending again),
so freezing loses nothing the rules would keep.  The live set is bounded by the domain's
values and the window, and a tick's cost does not grow with the length of the run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from smtplan.core.norms import norm_windows
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.interfaces import DispatchMessage
from smtplan.execution.records import ActivityRecord, GoalRecord, GoalStatus, History, RecordStatus
from smtplan.planning.observations import SensorTimelines
from smtplan.planning.problem import Existing, ExistingConstraint, Problem, Status

__all__ = ["LiveNetwork", "LiveSet"]

_S = RecordStatus


@dataclass(frozen=True)
class LiveNetwork:
    """The live activities, the constraints among them, and the last committed inference of
    every context variable (by record id)."""

    existing: tuple[Existing, ...]
    constraints: tuple[ExistingConstraint, ...]
    last_inference: dict[str, int]


class LiveSet:
    """Draws the live network from the history and freezes the rest (see the module doc)."""

    def __init__(
        self,
        cfg: ExecutiveConfig,
        history: History,
        goals: Mapping[str, GoalRecord],
        timelines: SensorTimelines | None = None,
    ) -> None:
        self.cfg = cfg
        self.history = history
        self.goals = goals
        #: the observations behind reading records (the planner's view of them at ``now``)
        self.timelines = timelines
        self.norm_windows = norm_windows([n.name for n in cfg.domain.norms], cfg.norm_events)

    def select(self, now: int, running: Mapping[int, DispatchMessage]) -> LiveNetwork:
        """The live part of the network at ``now``; freeze the rest."""
        memory = self.cfg.memory_ms
        records = self.history.records
        keep: set[int] = set()
        pending_goals = {k for k, g in self.goals.items() if g.status is GoalStatus.PENDING}
        last_inf: dict[str, ActivityRecord] = {}
        for rid in self.history.unfrozen():
            rec = records[rid]
            if not rec.status.held:
                continue
            ended = rec.end[1] is not None and rec.end[1] < now and not rec.ongoing
            recent = not ended or (rec.end[1] is not None and now - rec.end[1] <= memory)
            if rec.status is _S.INFERRED:
                prev = last_inf.get(rec.ref.variable)
                if prev is None or (rec.start[0] or 0) >= (prev.start[0] or 0):
                    last_inf[rec.ref.variable] = rec
            if rec.status.existing:
                if recent or rec.ongoing:
                    keep.add(rec.id)
            elif rec.status is _S.RUNNING or (
                rec.status is _S.FINISHED
                and (recent or any(k in pending_goals for k in rec.goal_keys()))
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
            rec = records[rid]
            if rec.status is _S.INFERRED:
                for _, linked in rec.links:
                    if linked in records and records[linked].status.held:
                        keep.add(linked)
        self.history.freeze([rid for rid in self.history.unfrozen() if rid not in keep])
        existing = tuple(self._existing(records[rid], now, running) for rid in sorted(keep))
        cons = tuple(
            c for c in self.history.constraints if c.frm in keep and (c.to is None or c.to in keep)
        )
        return LiveNetwork(existing, cons, {var: rec.id for var, rec in last_inf.items()})

    def _existing(
        self, rec: ActivityRecord, now: int, running: Mapping[int, DispatchMessage]
    ) -> Existing:
        obs = self.timelines.get(rec.id) if self.timelines is not None else None
        if obs is not None:
            return obs.existing(now)
        end = rec.end
        if rec.status is _S.RUNNING:
            msg = running.get(rec.id)
            end = (now + 1, None if msg is None else (rec.start[0] or 0) + msg.timeout_ms)
            if end[1] is not None and end[1] < end[0]:
                end = (end[0], None)
        elif rec.ongoing:
            end = (now, None)
        elif rec.status is _S.INFERRED:
            end = (None, None)
        return Existing(
            id=rec.id,
            ref=rec.ref,
            status=rec.status.problem_status(),
            origin=rec.origin,
            start=rec.start,
            end=end,
            ongoing=rec.ongoing,
            expected_end=rec.expected_end,
            goal_key=rec.goal,
            goal_keys=frozenset(rec.goal_keys()),
            operator=rec.operator,
            links=rec.links,
            retractable=rec.status is _S.INFERRED,
            why=rec.why,
        )

    def problem(self, now: int, running: Mapping[int, DispatchMessage]) -> Problem:
        """The planning problem of the live network at ``now``."""
        net = self.select(now, running)
        live_ids = {e.id for e in net.existing}
        goals = []
        # a goal that a running behaviour's effect will meet is in progress (planned again
        # only if the behaviour fails)
        underway = {k for aid in running for k, _ in self.history[aid].achieves}
        for key, g in self.goals.items():
            if g.status is not GoalStatus.PENDING or key in underway:
                continue
            if g.goal.parent is not None and g.goal.parent not in live_ids:
                continue
            goals.append(g.goal)
        current = frozenset(
            e.ref
            for e in net.existing
            if e.status is Status.INFERRED and self._may_hold(self.history[e.id], now)
        )
        return Problem(
            domain=self.cfg.domain,
            now=now,
            horizon=self.cfg.horizon,
            existing=net.existing,
            constraints=net.constraints,
            goals=tuple(goals),
            norms=self.cfg.norms,
            norm_windows=self.norm_windows,
            settings=self.cfg.settings,
            last_inference=tuple(sorted(net.last_inference.items())),
            current_contexts=current,
            first_new_id=self.history.next_id,
        )

    @staticmethod
    def _may_hold(rec: ActivityRecord, now: int) -> bool:
        """Whether a committed inference may still hold at ``now`` (it is not hypothesised
        again while it may)."""
        return rec.end[1] is None or rec.end[1] >= now
