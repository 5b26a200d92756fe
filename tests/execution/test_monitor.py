"""Norm monitoring: a finished forbidden behaviour gives one violation per period it broke."""

from __future__ import annotations

from smtplan.core.norms import NormMode
from smtplan.core.settings import Settings
from smtplan.execution.events import EventLog
from smtplan.execution.monitor import NormMonitor
from smtplan.execution.records import History, RecordStatus
from smtplan.planning.violations import Violation, ViolationKind
from tests.execution.parts import config, record

S = RecordStatus


def _monitor(*records, **kw) -> tuple[NormMonitor, EventLog]:
    h, log = History(), EventLog()
    for r in records:
        h.add(r)
    return NormMonitor(config(**kw), h, log), log


def test_a_forbidden_behaviour_during_the_context_is_a_violation_with_its_times() -> None:
    ctx = record(1, "C::c", S.INFERRED, (1000, 1000), (6000, 6000))
    beep = record(2, "R::Beep", S.FINISHED, (4000, 4000), (9000, 9000))
    mon, log = _monitor(ctx, beep, norms=NormMode.SOFT)
    (v,) = mon.finished(beep, 9000)
    assert v == Violation(
        "Quiet", NormMode.SOFT, 4, 4000, 6000, (2, 1), ("R::Beep", "C::c"), ViolationKind.FORBIDDEN
    )
    assert mon.violations == [v]
    (e,) = log.of_type("violation")
    assert e == {
        "t": 9000,
        "type": "violation",
        "norm": "Quiet",
        "activity": "R::Beep",
        "duration_ms": 2000,
        "weight": 4,
        "mode": "soft",
        "kind": "forbidden",
        "start": 4000,
        "end": 6000,
        "activities": [2, 1],
        "labels": ["R::Beep", "C::c"],
    }


def test_the_scope_bounds_the_period_and_each_overlap_counts_once() -> None:
    recs = [
        record(1, "S::a", S.OBSERVED, (0, 0), (3000, 3000)),
        record(2, "S::a", S.OBSERVED, (5000, 5000), (0, None), ongoing=True),
        record(3, "Room::Bedroom", S.OBSERVED, (2000, 2000), (0, None), ongoing=True),
        record(4, "R::Hum", S.FINISHED, (1000, 1000), (7000, 7000)),
    ]
    mon, _ = _monitor(*recs, norms=NormMode.OFF)
    found = mon.finished(recs[3], 7000)
    # the context held in [0, 3000) and from 5000 on (until now), the scope from 2000
    assert [(v.start, v.end, v.activities, v.weight, v.mode) for v in found] == [
        (2000, 3000, (4, 1, 3), None, NormMode.OFF),
        (5000, 7000, (4, 2, 3), None, NormMode.OFF),
    ]
    assert found[0].labels == ("R::Hum", "S::a", "Room::Bedroom")


def test_periods_are_half_open_and_only_what_happened_holds() -> None:
    ctx = record(1, "C::c", S.INFERRED, (0, 0), (4000, 4000))
    retracted = record(2, "C::c", S.RETRACTED, (0, 0), (9000, 9000))
    beep = record(3, "R::Beep", S.FINISHED, (4000, 4000), (8000, 8000))
    mon, log = _monitor(ctx, retracted, beep)
    assert mon.finished(beep, 8000) == [] and not log.events
    # a behaviour that is not forbidden by any norm is never a violation
    hum = record(4, "R::Show", S.FINISHED, (0, 0), (8000, 8000))
    assert mon.finished(hum, 8000) == []


def test_an_inference_bounded_only_by_the_horizon_holds_until_now() -> None:
    ctx = record(1, "C::c", S.INFERRED, (0, 0), (2000, 100_000))
    beep = record(2, "R::Beep", S.FINISHED, (3000, 3000), (5000, 5000))
    mon, _ = _monitor(ctx, beep, settings=Settings(norm_weights=(("Quiet", 7),)))
    (v,) = mon.finished(beep, 5000)
    assert (v.start, v.end, v.weight, v.mode) == (3000, 5000, 7, NormMode.HARD)
    held = mon.held(ctx.ref, (0, 10), 5000)
    assert held == [(ctx, (0, 5000))]
