"""The live network: what the planner is given, and what is frozen for good."""

from __future__ import annotations

from smtplan.core.refs import ActivityRef, Reading
from smtplan.core.why import Why
from smtplan.execution.events import EventLog
from smtplan.execution.intake import ReadingIntake
from smtplan.execution.interfaces import DispatchMessage
from smtplan.execution.live import LiveSet
from smtplan.execution.records import GoalRecord, GoalStatus, History, RecordStatus
from smtplan.planning.problem import Goal, Status
from tests.execution.parts import DOMAIN, config, record

S = RecordStatus


def _goal(key: str, parent: int | None) -> GoalRecord:
    return GoalRecord(Goal(key, ActivityRef("R", "Beep"), Why("goal", key), parent=parent))


def test_what_ended_beyond_the_memory_window_is_frozen() -> None:
    h = History()
    h.add(record(0, "C::c", S.INFERRED, (0, 0), (1000, 2000)))  # the last inference of C
    h.add(record(1, "R::Hum", S.FINISHED, (0, 0), (3000, 3000)))  # old, for no pending goal
    h.add(record(2, "R::Beep", S.FINISHED, (0, 0), (4000, 4000), goal="g"))  # its goal pends
    h.add(record(3, "R::Hum", S.FINISHED, (90_000, 90_000), (95_000, 95_000)))  # recent
    h.add(record(4, "R::Show", S.FAILED, (0, 0), (99_000, 99_000)))  # failed: never live
    h.add(record(5, "R::Beep", S.RUNNING, (98_000, 98_000), (None, None)))
    goals = {"g": _goal("g", None)}
    live = LiveSet(config(memory_ms=10_000), h, goals)
    running = {5: DispatchMessage(5, ActivityRef("R", "Beep"), 98_000, 1000)}
    net = live.select(100_000, running)
    assert [e.id for e in net.existing] == [0, 2, 3, 5]
    assert h.unfrozen() == [0, 2, 3, 5]
    assert net.last_inference == {"C": 0}
    by_id = {e.id: e for e in net.existing}
    # a running behaviour lasts past now, at most until its timeout
    assert by_id[5].status is Status.RUNNING and by_id[5].end == (100_001, None)
    running[5] = DispatchMessage(5, ActivityRef("R", "Beep"), 98_000, 50_000)
    assert live.select(100_000, running).existing[-1].end == (100_001, 148_000)
    # a committed inference is handed back with an open end, retractable
    assert by_id[0].end == (None, None) and by_id[0].retractable
    # once the goal is met, the behaviour done for it goes too
    goals["g"].status = GoalStatus.ACHIEVED
    assert [e.id for e in live.select(100_000, running).existing] == [0, 3, 5]


def test_readings_are_given_as_the_observation_rule_sees_them() -> None:
    h = History()
    intake = ReadingIntake(DOMAIN, h, EventLog(), 30_000)
    intake.take([Reading(0, "S", "a", 9000), Reading(0, "Room", "Hall")], 0)
    intake.take([Reading(4000, "S", "b")], 4000)
    live = LiveSet(config(), h, {}, intake.timelines)
    net = live.select(6000, {})
    assert net.existing == tuple(o.existing(6000) for o in intake.timelines.all())
    assert [(e.ref.value, e.end, e.ongoing) for e in net.existing] == [
        ("Hall", (6000, None), True),
        ("a", (4000, 4000), False),
        ("b", (6000, None), True),
    ]


def test_the_problem_has_the_pending_goals_of_live_contexts() -> None:
    h = History()
    h.add(record(0, "S::b", S.OBSERVED, (0, 0), (1000, 1000)))
    h.add(record(1, "C::c", S.INFERRED, (0, 0), (100, 100)))
    h.add(record(2, "C::c", S.INFERRED, (200, 200), (0, None), links=(("r1", 0),)))
    goals = {
        "1/r2": _goal("1/r2", 1),
        "x": _goal("x", None),
        "done": _goal("done", None),
    }
    goals["done"].status = GoalStatus.ACHIEVED
    p = LiveSet(config(), h, goals).problem(100_000, {})
    # long ended, the first inference stays for its pending goal, the reading for the last
    # inference that rests on it
    assert [e.id for e in p.existing] == [0, 1, 2]
    assert [g.key for g in p.goals] == ["1/r2", "x"]
    # the inference that may still hold is not hypothesised again; the ended one may be
    assert p.current_contexts == frozenset({ActivityRef("C", "c")})
    assert p.last_inference == (("C", 2),) and p.first_new_id == 3 and p.now == 100_000
    goals["1/r2"].status = GoalStatus.DROPPED
    assert [e.id for e in LiveSet(config(), h, goals).select(100_000, {}).existing] == [0, 2]
