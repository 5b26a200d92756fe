"""The planner's answer: a network of activities with exact flexible bounds, and its report.

A :class:`Plan` holds every activity of the chosen network (existing ones, new inferences, planned
behaviours) with the bounds ``[est, lst]`` of its start and ``[eet, let]`` of its end in the
minimal network, the constraints that justify them, the norms it breaks (soft norms) with their
price, the goals it could not plan with the reason, and how the search ended (its
:class:`Outcome`: whether optimality was proven).
``to_json`` gives the ``plan --json`` object of ``docs/plan-json.md`` (a
constraint's ``bounds`` are those in force: the written ones, else the relation's defaults);
``to_text`` a table grouped by timeline.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from smtplan.core.norms import NormMode, Weight, number_json, number_text
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.relations import RELATIONS
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.planning.problem import Origin
from smtplan.planning.violations import Violation

__all__ = ["Outcome", "Plan", "PlanActivity", "PlanConstraint", "PlanStatus", "Unplanned"]

Bounds = tuple[int | None, int | None]


@dataclass(frozen=True)
class PlanActivity:
    """One activity of a plan.

    ``new`` marks activities this plan adds (inferences adopted now, planned behaviours);
    ``goal`` is the key of the goal a planned activity serves; ``operator`` and ``links`` say
    how an adopted inference or a planned activity is justified (the operator's index and its
    requirement keys mapped to activity ids), so the executive can commit them.
    """

    id: int
    ref: ActivityRef
    role: Role
    origin: Origin
    start: Bounds
    end: Bounds
    new: bool = False
    status: str = "planned"
    goal: str | None = None
    operator: int | None = None
    links: tuple[tuple[str, int], ...] = ()
    ongoing: bool = False
    #: every goal it serves (``goal`` is the first)
    goals: tuple[str, ...] = ()
    why: Why | None = field(default=None, compare=False)

    @property
    def est(self) -> int:
        return self.start[0] or 0


@dataclass(frozen=True)
class PlanConstraint:
    """An Allen constraint of the plan's network, with where it comes from."""

    spec: ConstraintSpec
    frm: int
    to: int | None
    why: Why = field(compare=False)


@dataclass(frozen=True)
class Unplanned:
    """A goal with no plan now, and why (the blocking norms, requirements, constraints).

    ``reason`` is the whole explanation on one line; when the goal has several alternatives
    (operators, or obliged values), ``alternatives`` gives each value with what blocks it
    alone, and ``common`` what blocks them all (the norm of an obligation)."""

    goal: str
    key: str
    reason: str
    causes: tuple[Why, ...] = ()
    alternatives: tuple[tuple[str, str], ...] = ()
    common: str = ""

    def to_json(self) -> dict[str, Any]:
        """The entry of ``unplanned`` in the plan JSON."""
        out: dict[str, Any] = {"goal": self.goal, "reason": self.reason}
        if self.alternatives:
            out["alternatives"] = [{"value": v, "reason": r} for v, r in self.alternatives]
        return out

    def to_text(self) -> list[str]:
        """Its lines in the readable plan: one per alternative, each naming what blocks it."""
        if not self.alternatives:
            return [f"unplanned {self.goal}: {self.reason}"]
        head = f"unplanned {self.goal}" + (f": {self.common}" if self.common else "")
        return [head + ", and each way of planning it is blocked:"] + [
            f"  {value}: {reason}" for value, reason in self.alternatives
        ]


class PlanStatus(StrEnum):
    """What a planning step found (the ``status`` of the plan JSON)."""

    PLAN = "plan"  # every goal is planned
    PARTIAL = "partial"  # the goals in ``unplanned`` have no plan now, the rest is planned
    NO_PLAN = "no-plan"  # the observations and commitments are inconsistent


class Outcome(StrEnum):
    """How the search for a plan ended (in the manner of unified-planning's
    ``PlanGenerationResultStatus``)."""

    OPTIMAL = "optimal"  # a plan, proven lexicographically optimal
    FEASIBLE = "feasible"  # a plan whose optimality was not proven (time or effort limit)
    TIMEOUT = "timeout"  # the time limit expired before any plan was found
    INCONSISTENT = "inconsistent"  # proven: the observations and commitments admit no plan

    @property
    def proven(self) -> bool:
        """Whether the answer is proven: an optimal plan, or that there is none."""
        return self is Outcome.OPTIMAL or self is Outcome.INCONSISTENT


@dataclass(frozen=True)
class Plan:
    """See the module docstring.

    ``status`` is :attr:`PlanStatus.PLAN` (every goal planned), :attr:`PlanStatus.PARTIAL`
    (the goals in ``unplanned`` have no plan now, the rest is planned) or
    :attr:`PlanStatus.NO_PLAN` (observations and commitments are inconsistent;
    ``explanation`` says which).  ``outcome`` says how the search ended, and ``optimal``
    whether that answer is proven.  ``violations`` are the soft norms the plan breaks, measured
    on its earliest schedule.
    """

    status: PlanStatus
    now: int
    horizon: int
    norms: NormMode
    activities: tuple[PlanActivity, ...] = ()
    constraints: tuple[PlanConstraint, ...] = ()
    violations: tuple[Violation, ...] = ()
    cost_violations: Weight = 0
    cost_behaviours: Weight = 0
    unplanned: tuple[Unplanned, ...] = ()
    explanation: tuple[str, ...] = ()
    outcome: Outcome = Outcome.OPTIMAL
    retracted: tuple[int, ...] = ()
    moot: tuple[str, ...] = ()
    solve_seconds: float = 0.0
    stats: dict[str, Any] = field(default_factory=dict, compare=False)
    #: the chosen network as a temporal network (an STN) and each activity's interval in it;
    #: the executive copies it to follow execution incrementally
    network: Any = field(default=None, compare=False, repr=False)
    intervals: dict[int, Any] = field(default_factory=dict, compare=False, repr=False)

    # -- queries -----------------------------------------------------------------------------

    @property
    def optimal(self) -> bool:
        """Whether this is a plan proven optimal (a ``no-plan`` is proven too, but it is no
        optimal plan: see :attr:`Outcome.proven`)."""
        return self.outcome is Outcome.OPTIMAL

    def activity(self, aid: int) -> PlanActivity:
        for a in self.activities:
            if a.id == aid:
                return a
        raise KeyError(aid)

    def on(self, variable: str) -> tuple[PlanActivity, ...]:
        """The activities of one timeline, by earliest start."""
        return tuple(
            sorted(
                (a for a in self.activities if a.ref.variable == variable),
                key=lambda a: (a.est, a.id),
            )
        )

    def values(self, variable: str) -> tuple[str, ...]:
        return tuple(a.ref.value for a in self.on(variable))

    def has(self, ref: ActivityRef | str) -> bool:
        r = ActivityRef.parse(ref) if isinstance(ref, str) else ref
        return any(a.ref == r for a in self.activities)

    def new_activities(self) -> tuple[PlanActivity, ...]:
        return tuple(a for a in self.activities if a.new)

    # -- output ------------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """The ``plan --json`` object (``docs/plan-json.md``)."""
        return {
            "status": self.status,
            "now": self.now,
            "norms": self.norms.value,
            "activities": [
                {
                    "id": a.id,
                    "variable": a.ref.variable,
                    "value": a.ref.value,
                    "role": a.role.value,
                    "origin": a.origin.value,
                    "start": list(a.start),
                    "end": list(a.end),
                }
                for a in self.activities
            ],
            "constraints": [
                {
                    "type": c.spec.type,
                    "from": c.frm,
                    "to": c.to,
                    "bounds": [list(b) for b in _effective_bounds(c.spec)],
                }
                for c in self.constraints
            ],
            "violations": [v.to_json() for v in self.violations],
            "cost": {
                "violations": number_json(self.cost_violations),
                "behaviours": number_json(self.cost_behaviours),
            },
            "unplanned": [u.to_json() for u in self.unplanned],
            "explanation": list(self.explanation),
            "optimal": self.optimal,
            "outcome": self.outcome.value,
        }

    def to_text(self) -> str:
        """A readable table: activities by timeline with their bounds and justifications."""
        proof = "yes" if self.optimal else "not proven"
        if self.outcome is Outcome.INCONSISTENT:
            proof = "no (no plan exists)"
        lines = [
            f"status: {self.status}   now: {self.now} ms   norms: {self.norms.value}"
            f"   optimal: {proof}"
        ]
        why_of: dict[int, list[str]] = {}
        for c in self.constraints:
            if c.why.kind in ("domain", "norm", "goal", "scheduler", "resource"):
                text = str(c.spec) if c.to is None else f"{c.spec.type}({c.frm},{c.to})"
                where = f" {c.why.pos.short}" if c.why.pos is not None else ""
                why_of.setdefault(c.frm, []).append(f"{text}{where}")
        variables: list[str] = []
        for a in self.activities:
            if a.ref.variable not in variables:
                variables.append(a.ref.variable)
        for var in variables:
            acts = self.on(var)
            lines.append(f"\n{var} ({acts[0].role.value})")
            for a in acts:
                s = f"[{_b(a.start[0])},{_b(a.start[1])}]"
                e = f"[{_b(a.end[0])},{_b(a.end[1])}]"
                tag = a.origin.value + (" new" if a.new else "")
                lines.append(f"  #{a.id:<4} {a.ref.value:<24} start {s:<22} end {e:<22} {tag}")
                for w in why_of.get(a.id, [])[:4]:
                    lines.append(f"        {w}")
        if self.violations:
            lines.append("\nviolations:")
            for v in self.violations:
                lines.append(
                    f"  {v.norm} (weight {_w(v.weight)}) activities "
                    f"{', '.join('#' + str(i) for i in v.activities)} for "
                    f"{v.duration_ms} ms"
                )
        lines.append(
            f"\ncost: violations {number_text(self.cost_violations)}, "
            f"behaviours {number_text(self.cost_behaviours)}"
        )
        for u in self.unplanned:
            lines.extend(u.to_text())
        for x in self.explanation:
            lines.append(f"explanation: {x}")
        return "\n".join(lines)


def _effective_bounds(spec: ConstraintSpec) -> tuple[tuple[int | None, int | None], ...]:
    """The bound groups a constraint has in force: as written, else its relation's defaults
    (``After`` gives ``[[1, null]]``), so the JSON says what the network holds."""
    if spec.bounds:
        return spec.bounds
    rel = RELATIONS.get(spec.type)
    return rel.defaults if rel is not None else ()


def _w(v: Weight | None) -> str:
    return "none" if v is None else number_text(v)


def _b(v: int | None) -> str:
    return "INF" if v is None else str(v)
