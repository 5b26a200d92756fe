"""Reading intake: readings become observation records by the planner's rule, with warnings."""

from __future__ import annotations

import pytest

from smtplan.core.errors import SmtPlanError
from smtplan.core.refs import Reading
from smtplan.execution.events import EventLog
from smtplan.execution.intake import ReadingIntake
from smtplan.execution.records import History, RecordStatus
from tests.execution.parts import DOMAIN


def _intake(silence_ms: int = 30_000) -> tuple[ReadingIntake, History, EventLog]:
    h, log = History(), EventLog()
    h.reserve(2)  # facts come first
    return ReadingIntake(DOMAIN, h, log, silence_ms), h, log


def test_readings_become_records_and_events() -> None:
    intake, h, log = _intake()
    assert intake.take([Reading(0, "S", "a", 4000, "f:1"), Reading(0, "Room", "Hall")], 0)
    assert intake.current() == {"Room": 3, "S": 4}  # in time order, ties by sensor
    a = h[4]
    assert (a.status, a.start, a.end, a.ongoing, a.expected_end, a.created) == (
        RecordStatus.OBSERVED,
        (0, 0),
        (0, None),
        True,
        4000,
        0,
    )
    assert intake.take([Reading(2000, "S", "b")], 3000)
    assert (h[4].end, h[4].ongoing, h[4].expected_end) == ((2000, 2000), False, None)
    assert h[5].end == (3000, None) and intake.observation(5) is not None
    assert intake.observation(0) is None
    reading = log.of_type("reading")[0]
    assert reading == {
        "t": 0,
        "type": "reading",
        "activity": "Room::Hall",
        "id": 3,
        "sensor": "Room",
        "value": "Hall",
        "time": 0,
    }
    assert log.of_type("reading")[1]["expected_end"] == 4000


def test_a_repeat_changes_nothing_and_an_older_reading_is_a_warning() -> None:
    intake, h, log = _intake()
    intake.take([Reading(1000, "S", "a")], 1000)
    assert not intake.take([Reading(2000, "S", "a")], 2000)
    assert not intake.take([Reading(500, "S", "b", source="late")], 3000)
    (w,) = log.of_type("warning")
    assert w["text"] == "reading of S at 500 ms is older than the current one (at 1000 ms): ignored"
    assert len(h.records) == 1 and intake.last_reading_time == {"S": 500}


def test_a_reading_from_the_future_is_applied_now() -> None:
    intake, h, log = _intake()
    intake.take([Reading(5000, "S", "a")], 1000)
    (w,) = log.of_type("warning")
    assert w["text"] == "reading at 5000 ms is in the future; applied now"
    assert h[3].start == (1000, 1000)


def test_unknown_values_warn_and_two_readings_at_one_time_stop_the_run() -> None:
    intake, _, log = _intake()
    intake.take([Reading(0, "Free", "zzz", source="kb")], 0)
    (w,) = log.of_type("warning")
    assert w["activity"] == "Free::zzz" and "zzz" in w["text"]
    with pytest.raises(SmtPlanError, match=r"zzz is not a declared value of sensor S \(a, b\)"):
        intake.take([Reading(0, "S", "zzz", source="kb")], 0)
    with pytest.raises(SmtPlanError, match=r"^two readings of Room at 7 ms \(x\)$"):
        intake.take(
            [Reading(7, "Room", "Hall", source="x"), Reading(7, "Room", "Bedroom", source="x")], 7
        )


def test_a_silent_sensor_is_reported_once() -> None:
    intake, _, log = _intake(silence_ms=2000)
    intake.take([Reading(0, "S", "a"), Reading(0, "Free", "x")], 0)
    heard = len(log.of_type("warning"))  # Free::x justifies nothing in this domain
    intake.silence(1000)
    assert len(log.of_type("warning")) == heard
    intake.silence(2000)
    intake.silence(3000)
    (w,) = log.of_type("warning")[heard:]
    assert w["sensor"] == "Room" and w["t"] == 2000
    assert w["text"] == "no reading of Room for 2000 ms: nothing that needs it can be inferred"
