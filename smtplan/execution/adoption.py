"""Plan adoption: what the executive takes from each new plan.

From a plan the executive takes, in order:

1. the bounds the plan found for the inferences already committed;
2. the retractions: an inference that later readings contradict is retracted and the pending
   goals it posted are dropped;
3. the moot goals (their context ended before they could start): dropped;
4. the new inferences, committed, each posting its operator's robot requirements as goals
   (with the alternatives the domain offers for them), and the constraints that tie them to
   what exists;
5. the steps of every goal, which replace the pending ones.  A step keeps the window it had
   when first planned as long as replans keep it (a step is followed across replans by its
   value and goal, as a replan renumbers the steps it keeps);
6. the goals the plan leaves unplanned, with their reasons (logged when the reason changes).

A plan that finds the observations and commitments inconsistent (``no-plan``) leaves nothing
pending and its explanation is logged.
"""

from __future__ import annotations

from collections.abc import MutableMapping

from smtplan.core.refs import ActivityRef, Role
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec, Domain, Operator
from smtplan.execution.dispatch import Agenda
from smtplan.execution.events import EventLog
from smtplan.execution.feedback import Outcomes
from smtplan.execution.records import (
    ActivityRecord,
    GoalRecord,
    GoalStatus,
    History,
    PlannedWindow,
    RecordStatus,
)
from smtplan.planning.plan import Plan, PlanActivity, PlanStatus
from smtplan.planning.problem import ExistingConstraint, Goal, Origin

__all__ = ["Adoption", "alternatives"]

_S = RecordStatus


class Adoption:
    """Adopts plans into the history, the goals and the agenda (see the module docstring)."""

    def __init__(
        self,
        domain: Domain,
        history: History,
        goals: MutableMapping[str, GoalRecord],
        agenda: Agenda,
        outcomes: Outcomes,
        log: EventLog,
    ) -> None:
        self.domain = domain
        self.history = history
        self.goals = goals
        self.agenda = agenda
        self.outcomes = outcomes
        self.log = log

    def adopt(self, result: Plan, now: int, quiet: bool) -> bool:
        """Adopt ``result``, planned at ``now`` (``quiet``: the retry of a replan, which logs
        less); whether goals it could not know of were posted (plan again next tick)."""
        if result.status is PlanStatus.NO_PLAN:
            text = "; ".join(result.explanation)
            self.outcomes.explain(text)
            self.log.emit(now, "explanation", status="no-plan", text=text)
            self.agenda.drop(result)
            return False
        self._existing_bounds(result)
        self._retractions(result, now)
        self._moot(result, now)
        new_inferences = [a for a in result.activities if a.new and a.role is Role.CONTEXT]
        committed, posted = self._commit(new_inferences, now)
        self._tie(result, committed)
        steps = self._steps(result, now)
        self.agenda.adopt(result, steps)
        self._unplanned(result, now, quiet)
        served = {k for rec in steps for k in rec.goal_keys()}
        if not quiet or new_inferences or result.retracted:
            self.log.emit(
                now,
                "plan",
                status=result.status,
                optimal=result.optimal,
                activities=[f"{rec.label}#{rec.id}" for rec in sorted(steps, key=lambda r: r.id)],
                solve_ms=round(result.solve_seconds * 1000, 2),
            )
        # the plan that made the inference may leave its goals out (they did not exist yet):
        # plan them, or say why not, next tick; after a full replan the retry tick does that,
        # after the retry nothing else would
        return quiet and bool(posted - served)

    def _existing_bounds(self, result: Plan) -> None:
        for a in result.activities:
            rec = self.history.get(a.id)
            if rec is not None and not a.new and rec.status is _S.INFERRED:
                rec.start, rec.end = a.start, a.end

    def _retractions(self, result: Plan, now: int) -> None:
        for rid in result.retracted:
            rec = self.history.get(rid)
            if rec is None or rec.status is not _S.INFERRED:
                continue
            rec.status = _S.RETRACTED
            rec.end = (now, now)
            self.log.emit(
                now, "retraction", activity=rec.label, id=rid, reason="later readings contradict it"
            )
            for key, g in self.goals.items():
                if g.goal.parent == rid and g.status is GoalStatus.PENDING:
                    g.status = GoalStatus.DROPPED
                    self.log.emit(
                        now,
                        "drop",
                        activity=str(g.goal.ref),
                        key=key,
                        reason=f"its context {rec.label} was retracted",
                    )

    def _moot(self, result: Plan, now: int) -> None:
        for key in result.moot:
            g = self.goals.get(key)
            if g is not None and g.status is GoalStatus.PENDING:
                g.status = GoalStatus.DROPPED
                self.log.emit(
                    now,
                    "drop",
                    activity=str(g.goal.ref),
                    key=key,
                    reason="its context ended before it started (moot)",
                )

    def _commit(self, inferences: list[PlanActivity], now: int) -> tuple[set[int], set[str]]:
        """Commit the new inferences and post their goals; the ids committed and the keys of
        the goals posted for contexts that may still hold."""
        committed: set[int] = set()
        posted: set[str] = set()
        for a in inferences:
            rec = _record(a, Origin.INFERRED, _S.INFERRED, now, serves=False)
            self.history.add(rec)
            committed.add(a.id)
            self.log.emit(
                now, "inference", activity=rec.label, id=a.id, start=list(a.start), end=list(a.end)
            )
            if a.operator is None:
                continue
            op = self.domain.operators[a.operator]
            for req in op.requirements:
                if self.domain.role(req.ref.variable) is not Role.ACTUATOR or req.effect:
                    continue
                key = f"{a.id}/{req.key}"
                if key in self.goals:
                    continue
                goal = Goal(
                    key=key,
                    ref=req.ref,
                    why=Why("goal", f"{req.ref}, required by {a.ref}", req.pos),
                    parent=a.id,
                    operator=a.operator,
                    req_key=req.key,
                    alternatives=alternatives(self.domain, a.operator, req.key, a.id),
                )
                self.goals[key] = GoalRecord(goal)
                self.log.emit(
                    now, "goal", activity=str(req.ref), key=key, status="posted", by=rec.label
                )
                # a goal of a context that is already over is moot: nothing to plan
                if a.end[1] is None or a.end[1] >= now:
                    posted.add(key)
        return committed, posted

    def _tie(self, result: Plan, committed: set[int]) -> None:
        """Keep the plan's constraints that tie committed inferences to what exists."""
        records = self.history.records
        for c in result.constraints:
            ends = [c.frm] + ([c.to] if c.to is not None else [])
            if not any(e in committed for e in ends):
                continue
            if all(e in committed or (e in records and records[e].status.existing) for e in ends):
                self.history.constraints.append(
                    ExistingConstraint(
                        ConstraintSpec(c.spec.type, c.spec.bounds, c.spec.args, c.spec.pos),
                        c.frm,
                        c.to,
                        c.why,
                    )
                )

    def _steps(self, result: Plan, now: int) -> list[ActivityRecord]:
        """The plan's steps as pending records, each with its window when first planned."""
        first: dict[tuple[ActivityRef, str | None], PlannedWindow] = {}
        for rec in self.agenda.pending.values():
            if rec.window is not None:
                first.setdefault((rec.ref, rec.goal), rec.window)
        steps = []
        for a in result.activities:
            if not a.new or a.role is Role.CONTEXT or a.id in self.history:
                continue
            key = (a.ref, a.goal)
            window = first.get(key)
            if window is None:
                est = a.start[0] if a.start[0] is not None else result.now
                window = first[key] = PlannedWindow(result.now, est, a.end[0], a.end[1])
            steps.append(_record(a, a.origin, _S.PLANNED, now, window=window))
        by_id = {rec.id: rec for rec in steps}
        for rec in steps:
            if rec.operator is None or rec.role is not Role.ACTUATOR:
                continue
            effects = {r.key for r in self.domain.operators[rec.operator].requirements if r.effect}
            rec.achieves = tuple(
                (key, eff.ref)
                for link, eid in rec.links
                if link in effects and (eff := by_id.get(eid)) is not None
                for key in eff.goal_keys()
            )
        for a in result.activities:
            self.history.reserve(a.id)
        return steps

    def _unplanned(self, result: Plan, now: int, quiet: bool) -> None:
        for key, g in self.goals.items():
            if g.status is not GoalStatus.PENDING:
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


def _record(
    a: PlanActivity,
    origin: Origin,
    status: RecordStatus,
    now: int,
    *,
    serves: bool = True,
    window: PlannedWindow | None = None,
) -> ActivityRecord:
    """The record of a plan's activity, made at ``now`` (``serves``: with the goals it serves;
    an inference serves none)."""
    return ActivityRecord(
        a.id,
        a.ref,
        a.role,
        origin,
        status,
        a.start,
        a.end,
        goal=a.goal if serves else None,
        goals=a.goals if serves else (),
        operator=a.operator,
        links=a.links,
        why=a.why,
        created=now,
        window=window,
    )


def alternatives(domain: Domain, op_index: int, key: str, parent: int) -> tuple[Goal, ...]:
    """Other operators of the same head, resting on the same evidence, whose requirement
    ``key`` is another behaviour: the committed inference's goal may use them instead."""
    op = domain.operators[op_index]

    def evidence(o: Operator) -> set[tuple[str, ActivityRef]]:
        return {
            (r.key, r.ref)
            for r in o.requirements
            if domain.role(r.ref.variable) is not Role.ACTUATOR
        }

    out = []
    for j, other in enumerate(domain.operators):
        if j == op_index or other.head != op.head or evidence(other) != evidence(op):
            continue
        for r in other.requirements:
            if r.key == key and domain.role(r.ref.variable) is Role.ACTUATOR and not r.effect:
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
