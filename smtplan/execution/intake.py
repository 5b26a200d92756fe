"""Reading intake: the readings of each tick become observed activities in the history.

The rule of how a reading becomes an observation is the planner's
(:mod:`smtplan.planning.observations`: a reading ends the current observation of its sensor
and starts an ongoing one, a repeat is no change, an older reading is ignored, two readings of
one sensor at one time are an error), so that ``plan --at T`` and a run stopped at ``T`` see
the same observations.  What only a running loop meets is handled here: a value the domain
does not declare and a reading older than the current one are warnings, a reading from the
future is applied now (with a warning), and a sensor that has said nothing for
``silence_ms`` is reported once.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from smtplan.core.refs import Reading, Role
from smtplan.ddl import validate_reading
from smtplan.ddl.model import Domain
from smtplan.execution.events import EventLog
from smtplan.execution.records import ActivityRecord, History, RecordStatus
from smtplan.planning.observations import (
    Observation,
    ReadingOutcome,
    SensorTimelines,
    in_time_order,
)
from smtplan.planning.problem import Origin

__all__ = ["ReadingIntake"]


class ReadingIntake:
    """Applies readings to the history and keeps every sensor's observations."""

    def __init__(self, domain: Domain, history: History, log: EventLog, silence_ms: int) -> None:
        self.domain = domain
        self.history = history
        self.log = log
        self.silence_ms = silence_ms
        self.timelines = SensorTimelines()
        #: the time of the last reading of every sensor heard from
        self.last_reading_time: dict[str, int] = {}
        self._warned_silent: set[str] = set()

    def current(self) -> dict[str, int]:
        """The record id of every sensor's current reading."""
        return self.timelines.current_ids()

    def observation(self, rid: int) -> Observation | None:
        """The observation behind record ``rid`` (None: not a reading)."""
        return self.timelines.get(rid)

    def take(self, readings: Iterable[Reading], now: int) -> bool:
        """Apply the readings of one tick, in time order; whether anything changed.

        Raises
        ------
        SmtPlanError
            On two readings of one sensor at one time.
        """
        changed = False
        for r in in_time_order(readings):
            diag = validate_reading(self.domain, r.sensor, r.value, r.source or "reading")
            if diag is not None:
                self.log.emit(now, "warning", activity=f"{r.sensor}::{r.value}", text=str(diag))
            changed |= self._apply(r, now)
        return changed

    def _apply(self, r: Reading, now: int) -> bool:
        if r.time > now:
            self.log.emit(
                now,
                "warning",
                activity=f"{r.sensor}::{r.value}",
                text=f"reading at {r.time} ms is in the future; applied now",
            )
            r = replace(r, time=now)
        self.last_reading_time[r.sensor] = r.time
        change = self.timelines.apply(r, self.history.new_id)
        if change.outcome is ReadingOutcome.OLDER:
            assert change.previous is not None
            self.log.emit(
                now,
                "warning",
                activity=f"{r.sensor}::{r.value}",
                text=f"reading of {r.sensor} at {r.time} ms is older than the "
                f"current one (at {change.previous.start} ms): ignored",
            )
            return False
        if change.outcome is ReadingOutcome.REPEAT:
            return False
        ended = change.ended
        if ended is not None:
            prev = self.history[ended.id]
            prev.end = (ended.end, ended.end)
            prev.ongoing = False
            prev.expected_end = ended.expected_end
        obs = change.started
        assert obs is not None
        rec = ActivityRecord(
            obs.id,
            obs.ref,
            Role.SENSOR,
            Origin.OBSERVED,
            RecordStatus.OBSERVED,
            (obs.start, obs.start),
            (now, None),
            ongoing=True,
            expected_end=obs.expected_end,
            why=obs.why,
            created=now,
        )
        self.history.add(rec)
        self.log.emit(
            now,
            "reading",
            activity=rec.label,
            id=rec.id,
            sensor=r.sensor,
            value=r.value,
            time=r.time,
            **({"expected_end": r.expected_end} if r.expected_end else {}),
        )
        return True

    def silence(self, now: int) -> None:
        """Warn once of every sensor that has not been heard from for ``silence_ms``."""
        for var in self.domain.variables:
            if var.role is not Role.SENSOR or var.name in self._warned_silent:
                continue
            if var.name not in self.last_reading_time and now >= self.silence_ms:
                self._warned_silent.add(var.name)
                self.log.emit(
                    now,
                    "warning",
                    sensor=var.name,
                    text=f"no reading of {var.name} for {now} ms: nothing that "
                    "needs it can be inferred",
                )
