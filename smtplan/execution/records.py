"""What the executive knows: a record per activity and per goal, and the history that holds them.

Every activity the loop has seen or made (readings, facts, inferences, dispatched behaviours,
the steps of the current plan) has an :class:`ActivityRecord`; every goal it pursues a
:class:`GoalRecord`.  Their states are the enums :class:`RecordStatus` and
:class:`GoalStatus`, compared by identity.  The :class:`History` keeps every record for good
(the timelines and the summary read it) and tracks which ones are not frozen yet, the
candidates of the live network (see :mod:`smtplan.execution.live`).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from enum import StrEnum

from smtplan.core.refs import ActivityRef, Role
from smtplan.core.why import Why
from smtplan.planning.problem import ExistingConstraint, Goal, Origin, Status

__all__ = [
    "ActivityRecord",
    "GoalRecord",
    "GoalStatus",
    "History",
    "PlannedWindow",
    "RecordStatus",
]

Bounds = tuple[int | None, int | None]


class RecordStatus(StrEnum):
    """The state of an activity in the executive's history."""

    OBSERVED = "observed"  # a sensor reading or a given fact
    INFERRED = "inferred"  # a committed context inference
    PLANNED = "planned"  # a step of the current plan, not dispatched
    RUNNING = "running"  # dispatched, no feedback yet
    FINISHED = "finished"  # succeeded
    FAILED = "failed"  # failed or timed out
    RETRACTED = "retracted"  # an inference that later readings contradict

    @property
    def held(self) -> bool:
        """Whether an activity in this state has happened (or is happening)."""
        return self not in _NOT_HELD

    @property
    def existing(self) -> bool:
        """Whether it is part of the world (observed or committed), not only planned."""
        return self in (RecordStatus.OBSERVED, RecordStatus.INFERRED)

    def problem_status(self) -> Status:
        """The planner's name of a live record's state."""
        return _PROBLEM_STATUS[self]


_NOT_HELD = frozenset({RecordStatus.RETRACTED, RecordStatus.FAILED, RecordStatus.PLANNED})
_PROBLEM_STATUS = {
    RecordStatus.OBSERVED: Status.OBSERVED,
    RecordStatus.INFERRED: Status.INFERRED,
    RecordStatus.RUNNING: Status.RUNNING,
    RecordStatus.FINISHED: Status.FINISHED,
}


class GoalStatus(StrEnum):
    """The state of a goal the executive pursues."""

    PENDING = "pending"
    ACHIEVED = "achieved"
    DROPPED = "dropped"


@dataclass(frozen=True)
class PlannedWindow:
    """A planned step's bounds when it was first planned (ms): when, its earliest start, its
    earliest end and its latest end (``latest_end`` None: unbounded)."""

    planned_at: int
    start: int
    end: int | None
    latest_end: int | None


@dataclass
class ActivityRecord:
    """What the executive knows of one activity, for planning and for the history.

    ``start``/``end`` are the latest known bounds.  ``window`` is a planned step's window
    when it was first planned (kept across the replans that keep the step, and after its
    dispatch).
    """

    id: int
    ref: ActivityRef
    role: Role
    origin: Origin
    status: RecordStatus
    start: Bounds
    end: Bounds
    ongoing: bool = False
    expected_end: int | None = None
    goal: str | None = None
    operator: int | None = None
    links: tuple[tuple[str, int], ...] = ()
    why: Why | None = None
    created: int = 0
    #: every goal it serves (``goal`` is the first)
    goals: tuple[str, ...] = ()
    window: PlannedWindow | None = None
    #: the goals its effects meet, with the value each effect gives (a behaviour that
    #: achieves ``Toys::Away`` meets a goal on it when it succeeds)
    achieves: tuple[tuple[str, ActivityRef], ...] = ()

    @property
    def label(self) -> str:
        return str(self.ref)

    def goal_keys(self) -> list[str]:
        """Every goal it serves, ``goal`` first."""
        keys = list(self.goals)
        if self.goal is not None and self.goal not in keys:
            keys.insert(0, self.goal)
        return keys


@dataclass
class GoalRecord:
    """A goal the executive pursues: from a committed inference or a scenario goal."""

    goal: Goal
    status: GoalStatus = GoalStatus.PENDING
    failures: Counter[ActivityRef] = field(default_factory=Counter)
    unplanned_reason: str | None = None


class History:
    """Every record by id, the constraints among existing activities, and the id counter.

    Records are never removed.  A record is *frozen* once the live network leaves it for good;
    :meth:`unfrozen` lists the others in the order they were added.
    """

    def __init__(self) -> None:
        self.records: dict[int, ActivityRecord] = {}
        self.constraints: list[ExistingConstraint] = []
        self.next_id = 0
        self._unfrozen: dict[int, None] = {}
        self._by_ref: dict[ActivityRef, list[int]] = {}

    def add(self, rec: ActivityRecord) -> None:
        """Add (or replace) a record; ids after it are fresh."""
        if rec.id not in self.records:
            self._unfrozen[rec.id] = None
            self._by_ref.setdefault(rec.ref, []).append(rec.id)
        self.records[rec.id] = rec
        self.reserve(rec.id)

    def new_id(self) -> int:
        rid = self.next_id
        self.next_id += 1
        return rid

    def reserve(self, rid: int) -> None:
        """Make sure ``rid`` is never handed out again."""
        self.next_id = max(self.next_id, rid + 1)

    def get(self, rid: int) -> ActivityRecord | None:
        return self.records.get(rid)

    def __getitem__(self, rid: int) -> ActivityRecord:
        return self.records[rid]

    def __contains__(self, rid: object) -> bool:
        return rid in self.records

    def of_ref(self, ref: ActivityRef) -> list[ActivityRecord]:
        """The records of one value, in the order they were added."""
        return [self.records[rid] for rid in self._by_ref.get(ref, ())]

    def unfrozen(self) -> list[int]:
        return list(self._unfrozen)

    def freeze(self, ids: list[int]) -> None:
        """Leave ``ids`` out of the live network for good, with the constraints on them."""
        if not ids:
            return
        for rid in ids:
            del self._unfrozen[rid]
        gone = set(ids)
        self.constraints = [c for c in self.constraints if c.frm not in gone and c.to not in gone]
