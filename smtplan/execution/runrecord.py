"""The record of a run, as plain typed data: what the timelines and the summary are made from.

A :class:`RunRecord` is taken from the executive at any moment (:meth:`Executive.run_record`):
every activity of the history with its state, bounds and, for a planned step, its window when
first planned; every violation that happened with its times; the domain's timelines in the
order they are shown.  Everything in it was recorded as it happened; nothing is derived again
from it.
"""

from __future__ import annotations

from dataclasses import dataclass

from smtplan.core.refs import ActivityRef, Role
from smtplan.ddl.model import Domain
from smtplan.execution.records import ActivityRecord, PlannedWindow, RecordStatus
from smtplan.planning.problem import Origin
from smtplan.planning.violations import Violation

__all__ = ["RecordedActivity", "RunRecord", "shown_timelines"]

Bounds = tuple[int | None, int | None]


@dataclass(frozen=True)
class RecordedActivity:
    """One activity of the history as it stands (see :class:`ActivityRecord`)."""

    id: int
    ref: ActivityRef
    role: Role
    origin: Origin
    status: RecordStatus
    start: Bounds
    end: Bounds
    ongoing: bool = False
    created: int = 0
    window: PlannedWindow | None = None

    @classmethod
    def of(cls, rec: ActivityRecord) -> RecordedActivity:
        return cls(
            rec.id,
            rec.ref,
            rec.role,
            rec.origin,
            rec.status,
            rec.start,
            rec.end,
            rec.ongoing,
            rec.created,
            rec.window,
        )


@dataclass(frozen=True)
class RunRecord:
    """A run so far: its time, horizon, activities (by id), violations (in the order they
    happened) and the domain's timelines with their roles, in the order they are shown."""

    now: int
    horizon: int
    activities: tuple[RecordedActivity, ...]
    violations: tuple[Violation, ...] = ()
    timelines: tuple[tuple[str, Role], ...] = ()


def shown_timelines(domain: Domain) -> tuple[tuple[str, Role], ...]:
    """The domain's timelines in the order they are shown (those it asks to show first, then
    the declared ones), each with its role."""
    names = dict.fromkeys([*domain.timelines_to_show, *(v.name for v in domain.variables)])
    return tuple((name, domain.role(name)) for name in names)
