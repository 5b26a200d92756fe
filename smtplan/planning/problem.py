"""The planner's input: what exists now, what is wanted, and the settings.

A :class:`Problem` is a snapshot at time ``now`` of the constraint network the executive (or the
``plan`` command) maintains: existing activities (readings, given facts, committed inferences,
running and finished behaviours) with the constraints among them, the goals to plan, and the
norm and solver settings.  It is plain data; :mod:`smtplan.planning.solve` turns it into one Z3
problem and back into a :class:`~smtplan.planning.plan.Plan`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from smtplan.core.norms import NormMode, NormWindow
from smtplan.core.refs import ActivityRef
from smtplan.core.settings import Settings
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec, Domain

__all__ = [
    "Existing",
    "ExistingConstraint",
    "Goal",
    "Origin",
    "Problem",
    "Status",
    "apart",
]

Bounds = tuple[int | None, int | None]


class Origin(StrEnum):
    """Where an activity comes from (the ``origin`` field of the plan JSON)."""

    OBSERVED = "observed"
    INFERRED = "inferred"
    PLANNED = "planned"
    GOAL = "goal"


class Status(StrEnum):
    """The execution state of an existing activity."""

    OBSERVED = "observed"  # a sensor reading or a given fact
    INFERRED = "inferred"  # a committed context inference (retractable)
    RUNNING = "running"  # a dispatched behaviour not finished yet
    FINISHED = "finished"  # a behaviour (or anything) whose end is known


@dataclass(frozen=True)
class Existing:
    """An activity that is already in the network.

    ``start`` and ``end`` are absolute bounds (ms; ``None`` unbounded).  An ``ongoing``
    reading has no later reading yet: the planner assumes it lasts through the horizon, or
    until ``expected_end`` when the scenario predicts one.  ``goal_key`` ties a behaviour to
    the goal it was planned for, so a new plan of that goal may build on it.  ``operator`` is
    the index of the operator that justified a committed inference (its actuator requirements
    are its goals) and ``links`` maps the keys of that operator's requirements to the existing
    activities that met them.  A
    ``retractable`` activity (a committed inference) is dropped rather than making the problem
    inconsistent when later readings contradict it.
    """

    id: int
    ref: ActivityRef
    status: Status
    origin: Origin
    start: Bounds = (None, None)
    end: Bounds = (None, None)
    ongoing: bool = False
    expected_end: int | None = None
    goal_key: str | None = None
    operator: int | None = None
    links: tuple[tuple[str, int], ...] = ()
    retractable: bool = False
    #: every goal it was planned for (one activity may serve several, e.g. a requirement and
    #: an obligation); ``goal_key`` is the first
    goal_keys: frozenset[str] = frozenset()
    why: Why | None = None
    #: an observation of a sensor reading: successive readings of one sensor never overlap
    #: (each ends the one before), so the planner need not keep them apart; facts may
    reading: bool = False


def apart(a: Existing, b: Existing) -> bool:
    """Whether the stated bounds of two existing activities keep them from overlapping, whatever
    the network makes of them (a retractable one may go: never apart).  The encoder and the
    pruning decide with this one rule which pairs need keeping apart."""
    if a.retractable or b.retractable:
        return False
    if a.end[1] is not None and b.start[0] is not None and a.end[1] <= b.start[0]:
        return True
    return b.end[1] is not None and a.start[0] is not None and b.end[1] <= a.start[0]


@dataclass(frozen=True)
class ExistingConstraint:
    """An Allen constraint between existing activities (``to`` is None for unary ones)."""

    spec: ConstraintSpec
    frm: int
    to: int | None
    why: Why


@dataclass(frozen=True)
class Goal:
    """A value to plan: a scenario goal, a proactive goal of an inference, an obligation.

    ``key`` identifies the goal across replans.  ``parent`` is the existing context activity
    that posted it (with ``operator`` and ``req_key``: the operator's constraints between its
    head and this requirement apply), or None for a scenario goal.  ``constraints`` are unary
    constraints on the goal (a scenario's ``Deadline[0,60000]``).  ``excluded`` lists values
    that may not be used for this goal any more (a behaviour that failed three times).
    """

    key: str
    ref: ActivityRef
    why: Why
    constraints: tuple[ConstraintSpec, ...] = ()
    parent: int | None = None
    operator: int | None = None
    req_key: str | None = None
    excluded: frozenset[ActivityRef] = frozenset()
    #: other ways to meet the same goal (same key): the corresponding requirement of another
    #: operator of the parent's head that rests on the same evidence (e.g. DisplayFollowMe
    #: for FollowMe); at most one of them is planned
    alternatives: tuple[Goal, ...] = ()


@dataclass(frozen=True)
class Problem:
    """Everything one planning step needs (see the module docstring)."""

    domain: Domain
    now: int
    horizon: int
    existing: tuple[Existing, ...] = ()
    constraints: tuple[ExistingConstraint, ...] = ()
    goals: tuple[Goal, ...] = ()
    norms: NormMode = NormMode.HARD
    norm_windows: tuple[NormWindow, ...] | None = None
    settings: Settings = field(default_factory=Settings)
    #: the last committed inference per context variable (new ones must start after it ends)
    last_inference: tuple[tuple[str, int], ...] = ()
    #: context values whose inference is current (not hypothesised again)
    current_contexts: frozenset[ActivityRef] = frozenset()
    #: the id of the first new activity (default: after the largest existing id)
    first_new_id: int | None = None

    def existing_by_id(self) -> dict[int, Existing]:
        return {e.id: e for e in self.existing}
