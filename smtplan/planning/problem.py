"""The planner's input: what exists now, what is wanted, and the settings.

A :class:`Problem` is a snapshot at time ``now`` of the constraint network the executive (or the
``plan`` command) maintains: existing activities (readings, given facts, committed inferences,
running and finished behaviours) with the constraints among them, the goals to plan, and the
norm and solver settings.  It is plain data; :mod:`smtplan.planning.solve` turns it into one Z3
problem and back into a :class:`~smtplan.planning.plan.Plan`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from smtplan.ddl.model import ActivityRef, ConstraintSpec, Domain
from smtplan.errors import SourcePos

__all__ = [
    "Existing",
    "ExistingConstraint",
    "Goal",
    "NormMode",
    "NormWindow",
    "Origin",
    "Problem",
    "Settings",
    "Status",
    "Why",
    "norm_windows",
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


class NormMode(StrEnum):
    """The one switch of the norm system."""

    HARD = "hard"  # every norm is hard, weights ignored
    SOFT = "soft"  # weighted norms are soft, the others hard
    OFF = "off"  # no norm applies


@dataclass(frozen=True)
class Why:
    """Where a constraint or a fact comes from, in plain words (a tracking label).

    ``kind`` groups labels in explanations (``domain``, ``norm``, ``reading``, ``goal``,
    ``now``, ``horizon``, ``scheduler``, ``resource``, ``unavailable``, ``excluded``,
    ``structure``, ``commitment``); ``text`` says it; ``pos`` points at the file line.
    """

    kind: str
    text: str
    pos: SourcePos | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return f"{self.text} ({self.pos.short})" if self.pos is not None else self.text


@dataclass(frozen=True)
class Existing:
    """An activity that is already in the network.

    ``start`` and ``end`` are absolute bounds (ms; ``None`` unbounded).  An ``ongoing``
    reading has no later reading yet: the planner assumes it lasts through the horizon, or
    until ``expected_end`` when the scenario predicts one (DESIGN.md, "ongoing observations
    persist").  ``goal_key`` ties a behaviour to the goal it was planned for, so a new plan of
    that goal may build on it.  ``operator`` is the index of the operator that justified a
    committed inference (its actuator requirements are its goals) and ``links`` maps the keys
    of that operator's requirements to the existing activities that met them.  A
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
class NormWindow:
    """When a norm is enabled: ``[start, end)`` in ms (``end`` None: until the horizon)."""

    norm: str
    start: int
    end: int | None


def norm_windows(
    norms: Sequence[str], events: Sequence[tuple[int, str, bool]]
) -> tuple[NormWindow, ...] | None:
    """The enabled periods of each norm from ``(time, norm, enabled)`` switches.

    A norm is enabled from the start unless its first switch enables it; ``None`` (no
    switches at all) means every norm is always enabled.
    """
    if not events:
        return None
    windows: list[NormWindow] = []
    for name in norms:
        evs = sorted((e for e in events if e[1] == name), key=lambda e: e[0])
        on: int | None = None if evs and evs[0][2] else 0
        for at, _, enabled in evs:
            if enabled and on is None:
                on = at
            elif not enabled and on is not None:
                if at > on:
                    windows.append(NormWindow(name, on, at))
                on = None
        if on is not None:
            windows.append(NormWindow(name, on, None))
    return tuple(windows)


@dataclass(frozen=True)
class Settings:
    """Planner settings (all have defaults; scenarios and the CLI override them).

    ``timeout_ms`` bounds the main solve (expiry is a normal outcome: the best plan so far,
    reported as not proven optimal).  ``max_depth`` bounds the unrolling of expansions.
    ``explain`` computes reasons for unplanned goals (one extra solve each).
    """

    timeout_ms: int = 10_000
    max_depth: int = 32
    explain: bool = True
    infer: bool = True
    unavailable: frozenset[ActivityRef] = frozenset()
    unavailable_why: Why | None = None
    shared_timelines: frozenset[str] = frozenset()
    norm_weights: tuple[tuple[str, int], ...] = ()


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
    settings: Settings = Settings()
    #: the last committed inference per context variable (new ones must start after it ends)
    last_inference: tuple[tuple[str, int], ...] = ()
    #: context values whose inference is current (not hypothesised again)
    current_contexts: frozenset[ActivityRef] = frozenset()
    #: the id of the first new activity (default: after the largest existing id)
    first_new_id: int | None = None

    def existing_by_id(self) -> dict[int, Existing]:
        return {e.id: e for e in self.existing}
