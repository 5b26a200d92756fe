"""How sensor readings become observed activities: the one rule, for ``plan --at`` and ``run``.

A reading ``sensor = value at t`` ends the current observation of its sensor at ``t`` and
starts a new one.  The new observation is *ongoing*: it has lasted at least until now and is
assumed to persist until the next reading of its sensor (the planner assumes it lasts through
the horizon, or until the reading's expected end when it predicts one; ending it drops the
prediction).  A reading that repeats the current value is no change; one older than the
current observation is ignored; two readings of one sensor at one time are an error.

:class:`SensorTimelines` applies readings one at a time and says what each did (a
:class:`Change`); :func:`in_time_order` orders a batch of readings and refuses two of one
sensor at one time.  The ``plan`` command folds a scenario's script of readings with
:func:`observations`; the executive feeds the readings of each tick through the same two.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from enum import StrEnum

from smtplan.core.errors import SmtPlanError
from smtplan.core.refs import ActivityRef, Reading
from smtplan.core.why import Why
from smtplan.planning.problem import Existing, Origin, Status

__all__ = [
    "Change",
    "Observation",
    "ReadingOutcome",
    "SensorTimelines",
    "in_time_order",
    "observations",
    "reading_why",
]


def reading_why(r: Reading) -> Why:
    """The label of a reading in explanations."""
    where = f" ({r.source})" if r.source else ""
    return Why("reading", f"reading {r.sensor}::{r.value} at {r.time} ms{where}")


class ReadingOutcome(StrEnum):
    """What a reading did to its sensor's timeline."""

    STARTED = "started"  # a new observation (ending the previous one, if any)
    REPEAT = "repeat"  # the current value again: no change
    OLDER = "older"  # older than the current observation: ignored


@dataclass(frozen=True)
class Observation:
    """One observed value of a sensor: from ``start`` to ``end`` (ms; ``None``: ongoing)."""

    id: int
    ref: ActivityRef
    start: int
    end: int | None = None
    expected_end: int | None = None
    why: Why | None = None

    @property
    def ongoing(self) -> bool:
        return self.end is None

    def ended_at(self, t: int) -> Observation:
        """The observation ended by a reading at ``t`` (its prediction no longer applies)."""
        return replace(self, end=t, expected_end=None)

    def existing(self, now: int) -> Existing:
        """The observed activity as the planner sees it at ``now``: an ongoing one has lasted
        at least until ``now``, an ended one ended exactly at the next reading."""
        return Existing(
            id=self.id,
            ref=self.ref,
            status=Status.OBSERVED,
            origin=Origin.OBSERVED,
            start=(self.start, self.start),
            end=(now, None) if self.end is None else (self.end, self.end),
            ongoing=self.ongoing,
            expected_end=self.expected_end,
            why=self.why,
            reading=True,
        )


@dataclass(frozen=True)
class Change:
    """What applying ``reading`` did: ``previous`` is its sensor's observation before it (as it
    was), ``started`` the observation it began (``STARTED`` only)."""

    outcome: ReadingOutcome
    reading: Reading
    previous: Observation | None = None
    started: Observation | None = None

    @property
    def ended(self) -> Observation | None:
        """The previous observation as the reading ended it (``STARTED`` only)."""
        if self.outcome is not ReadingOutcome.STARTED or self.previous is None:
            return None
        return self.previous.ended_at(self.reading.time)


def in_time_order(readings: Iterable[Reading]) -> Iterator[Reading]:
    """The readings by time (ties by sensor name).

    Raises
    ------
    SmtPlanError
        On reaching a second reading of one sensor at one time.
    """
    seen: set[tuple[str, int]] = set()
    for r in sorted(readings, key=lambda r: (r.time, r.sensor)):
        if (r.sensor, r.time) in seen:
            raise SmtPlanError(f"two readings of {r.sensor} at {r.time} ms ({r.source})")
        seen.add((r.sensor, r.time))
        yield r


class SensorTimelines:
    """The observations of every sensor so far, and the rule that applies a reading."""

    def __init__(self) -> None:
        self._current: dict[str, int] = {}
        self._all: dict[int, Observation] = {}

    def current(self, sensor: str) -> Observation | None:
        """The ongoing observation of ``sensor`` (None before its first reading)."""
        oid = self._current.get(sensor)
        return self._all[oid] if oid is not None else None

    def current_ids(self) -> dict[str, int]:
        """The id of every sensor's ongoing observation."""
        return dict(self._current)

    def get(self, oid: int) -> Observation | None:
        return self._all.get(oid)

    def all(self) -> list[Observation]:
        """Every observation so far, in the order they started."""
        return list(self._all.values())

    def apply(self, r: Reading, new_id: Callable[[], int]) -> Change:
        """Apply one reading (``new_id`` numbers the observation it starts).

        Raises
        ------
        SmtPlanError
            If the reading has the time of the current observation but another value.
        """
        cur = self.current(r.sensor)
        if cur is not None:
            if r.time < cur.start:
                return Change(ReadingOutcome.OLDER, r, cur)
            if cur.ref.value == r.value:
                return Change(ReadingOutcome.REPEAT, r, cur)
            if r.time == cur.start:
                raise SmtPlanError(f"two readings of {r.sensor} at {r.time} ms ({r.source})")
            self._all[cur.id] = cur.ended_at(r.time)
        obs = Observation(
            new_id(),
            ActivityRef(r.sensor, r.value),
            r.time,
            None,
            r.expected_end,
            reading_why(r),
        )
        self._all[obs.id] = obs
        self._current[r.sensor] = obs.id
        return Change(ReadingOutcome.STARTED, r, cur, obs)


def observations(readings: Iterable[Reading], now: int, first_id: int = 0) -> list[Existing]:
    """The observed activities of a script of readings, seen at ``now`` (the readings due by
    then, numbered from ``first_id``)."""
    timelines = SensorTimelines()
    ids = itertools.count(first_id)
    for r in in_time_order(r for r in readings if r.time <= now):
        timelines.apply(r, ids.__next__)
    return [o.existing(now) for o in timelines.all()]
