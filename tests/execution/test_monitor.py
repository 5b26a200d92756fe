"""Norm monitoring: a finished forbidden behaviour gives one violation per enabled period it
broke; an obligation is judged once, when its period closes (or when the run ends)."""

from __future__ import annotations

from smtplan.core.norms import NormMode
from smtplan.core.settings import Settings
from smtplan.ddl import parse_domain
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.events import EventLog
from smtplan.execution.monitor import NormMonitor
from smtplan.execution.records import History, RecordStatus
from smtplan.planning.violations import Held, Violation, ViolationKind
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
    assert mon.held(ctx, 5000) == Held(1, ctx.ref, 0, None)  # it still holds


def test_a_disabled_norm_is_neither_enforced_nor_counted() -> None:
    # Quiet is off from 5000 to 7000: the beep over [4000, 9000) broke it twice (a hard
    # violation was recorded although the schedule had switched the norm off)
    ctx = record(1, "C::c", S.INFERRED, (1000, 1000), (20000, 20000))
    beep = record(2, "R::Beep", S.FINISHED, (4000, 4000), (9000, 9000))
    events = ((5000, "Quiet", False), (7000, "Quiet", True))
    mon, _ = _monitor(ctx, beep, norm_events=events)
    found = mon.finished(beep, 9000)
    assert [(v.start, v.end) for v in found] == [(4000, 5000), (7000, 9000)]
    mon, _ = _monitor(ctx, beep, norm_events=((3000, "Quiet", False),))
    assert mon.finished(beep, 9000) == []


DUTY = parse_domain(
    """(Domain Duty)
(Sensor Door (Values Open Shut))
(Actuator R (Values Knock Enter))
(SocialNorm KnockFirst
  (Context R::Enter)
  (Obliged R::Knock)
  (Constraint Before[1,3000](Obliged, Context))
  (Weight 3))
""",
    "duty.ddl",
)


def _duty(*records, **kw) -> tuple[NormMonitor, EventLog]:
    h, log = History(), EventLog()
    for r in records:
        h.add(r)
    return NormMonitor(ExecutiveConfig(domain=DUTY, horizon=100_000, **kw), h, log), log


def test_an_unmet_obligation_is_judged_once_when_its_period_closes() -> None:
    enter = record(1, "R::Enter", S.RUNNING, (2000, 2000), (2001, None))
    mon, log = _duty(enter, norms=NormMode.SOFT)
    assert mon.tick(3000) == []  # still entering: not judged yet
    enter.status, enter.end = S.FINISHED, (4000, 4000)
    (v,) = mon.tick(5000)
    assert v == Violation(
        "KnockFirst", NormMode.SOFT, 3, 2000, 4000, (1,), ("R::Enter",), ViolationKind.OBLIGATION
    )
    assert v.cost == 3 and mon.tick(6000) == []  # once
    (e,) = log.of_type("violation")
    assert e["kind"] == "obligation" and e["activity"] == "R::Enter" and e["t"] == 5000


def test_a_met_obligation_is_no_violation_and_open_ones_are_judged_at_the_end() -> None:
    knock = record(1, "R::Knock", S.FINISHED, (0, 0), (1000, 1000))
    enter = record(2, "R::Enter", S.FINISHED, (2000, 2000), (4000, 4000))
    late = record(3, "R::Enter", S.RUNNING, (6000, 6000), (6001, None))
    mon, _ = _duty(knock, enter, late, norms=NormMode.OFF)
    assert mon.tick(5000) == []  # the knock came at most 3 s before
    assert mon.tick(7000) == []  # the second entry is still going on
    (v,) = mon.close(8000)  # and no knock just before it: broken, as far as the run went
    assert (v.start, v.end, v.activities, v.mode, v.cost) == (6000, 8000, (3,), NormMode.OFF, 0)
