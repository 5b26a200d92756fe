"""The world's parts on their own: bodies, the record, the sensors, the running behaviours."""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import replace
from typing import Any

import pytest

from smtplan.core.refs import ActivityRef, Reading
from smtplan.execution.interfaces import DispatchMessage, Feedback, FeedbackStatus
from smtplan.sim.behaviours import RunningBehaviours
from smtplan.sim.binding import ActionSpec, Binding, WorldSensor
from smtplan.sim.bodies import Bodies, Mover
from smtplan.sim.children import John
from smtplan.sim.geometry import Point
from smtplan.sim.layout import WorldConfig
from smtplan.sim.perception import WorldSensors
from smtplan.sim.recording import Recorder, TrajectorySample

# --- bodies ---------------------------------------------------------------------------------


def test_bodies_start_at_their_places_in_their_rooms(hospital: WorldConfig) -> None:
    bodies = Bodies(hospital)
    states = bodies.states()
    assert list(states) == ["robot", "Tom", "John"]
    assert states["robot"][:2] == pytest.approx(hospital.place("robot_start"))
    assert [s[3] for s in states.values()] == ["School", "Bedroom", "Bedroom"]
    with pytest.raises(KeyError, match="no body 'Jim' \\(bodies: robot, Tom, John\\)"):
        bodies.room_of("Jim")


def test_a_room_changes_only_once_a_body_is_well_inside_it(hospital: WorldConfig) -> None:
    bodies = Bodies(hospital)
    bodies.teleport("Tom", (3.95, 2.0))
    # the threshold of the bedroom door: past the wall, but not room_hysteresis deep
    bodies.mover("Tom").teleport((4.05, 2.0))
    bodies.step(0.02)
    assert bodies.room_of("Tom") == "Bedroom"
    bodies.mover("Tom").teleport((4.5, 2.0))
    bodies.step(0.02)
    assert bodies.room_of("Tom") == "Corridor"
    with pytest.raises(ValueError, match="outside the building"):
        bodies.teleport("Tom", (-1.0, 2.0))


# --- the record -----------------------------------------------------------------------------


def test_the_record_keeps_events_and_samples_in_order() -> None:
    rec = Recorder()
    rec.emit([{"t": 0, "type": "sound"}, {"t": 5, "type": "display"}])
    rec.emit([{"t": 9, "type": "sound"}])
    assert [e["t"] for e in rec.events()] == [0, 5, 9]
    assert rec.events_since(2) == [{"t": 9, "type": "sound"}]
    assert rec.counts() == {"sound": 2, "display": 1}
    rec.events()[0]["t"] = 99  # a copy: the record does not change
    assert rec.events()[0]["t"] == 0
    rec.sample(0, {"robot": (1.0, 2.0, 0.5, "School"), "Tom": (0.0, 0.0, 0.0, "Bedroom")})
    rec.sample(200, {"robot": (1.5, 2.0, 0.5, "School")})
    assert rec.trajectory()[0] == TrajectorySample(0, "robot", 1.0, 2.0, 0.5, "School")
    assert [s.t_ms for s in rec.trajectory_since(1)] == [0, 200]


# --- the sensors ----------------------------------------------------------------------------


def test_sensors_report_changes_only_and_a_predicted_wake(hospital: WorldConfig) -> None:
    bodies = Bodies(hospital)
    john = John(replace(hospital.john, wakes_at=5000), bodies.mover("John"), _rng())
    specs = (
        WorldSensor("Where", "room_of", "Tom"),
        WorldSensor("Sleep", "asleep", "John", "Zzz", "Up"),
    )
    sensors = WorldSensors(specs, bodies, john)
    assert sensors.names == ("Where", "Sleep")
    sensors.read(0)
    sensors.read(20)
    assert sensors.take() == [
        Reading(0, "Where", "Bedroom", None, "sim"),
        Reading(0, "Sleep", "Zzz", 5000, "sim"),
    ]
    john.step(5000)
    sensors.read(5000)
    assert sensors.take() == [Reading(5000, "Sleep", "Up", None, "sim")]
    assert sensors.take() == []


def _rng() -> Any:
    import numpy as np

    return np.random.default_rng(0)


# --- the running behaviours, against a world that only records what is asked of it ---------


class FakeChild:
    name = "Tom"
    state = None
    waiting_for_robot = False
    position = (1.0, 1.0)
    destination = (1.0, 1.0)
    radius = 0.15

    def follow(self, leader: Mover, now: int) -> list[dict[str, Any]]:
        return []

    def release(self, now: int, room: str | None) -> list[dict[str, Any]]:
        return []


class FakeWorld:
    """The narrow world a behaviour acts on (``WorldOps``), with no physics behind it."""

    def __init__(self, config: WorldConfig) -> None:
        self.config = config
        self.calls: list[tuple[Any, ...]] = []

    @property
    def robot(self) -> Mover:
        raise AssertionError("a sound needs no body")

    @property
    def child(self) -> FakeChild:
        return FakeChild()

    def robot_path(self, goal: Point) -> list[Point] | None:
        return None

    def nearest_room(self, p: Point) -> str:
        return "Bedroom"

    def room_of(self, body: str) -> str:
        return "Bedroom"

    def line_of_sight(self, a: Point, b: Point) -> bool:
        return True

    def nearest_awake_child(self) -> Point:
        return (1.0, 1.0)

    def emit(self, events: Collection[dict[str, Any]]) -> None:
        self.calls.append(("emit", *events))

    def start_sound(self, activity_id: int, message: str, loudness: float, now: int, until: int):
        self.calls.append(("start_sound", activity_id, message, loudness, now, until))

    def stop_sound(self, activity_id: int) -> None:
        self.calls.append(("stop_sound", activity_id))

    def show(self, activity_id: int, message: str, now: int) -> None:
        self.calls.append(("show", activity_id, message, now))

    def hide(self, activity_id: int) -> None:
        self.calls.append(("hide", activity_id))


SAY = ActionSpec("say", message="Hi", loudness=0.5)
BINDING = Binding((("Talk::Hi", SAY), ("Show::Hi", ActionSpec("display", message="Hi"))))


def message(aid: int, behaviour: str, time: int = 0, timeout: int = 0, least: int = 0):
    return DispatchMessage(aid, ActivityRef.parse(behaviour), time, timeout, least)


def test_a_sound_lasts_its_planned_time_and_at_least_its_speaking_time(
    hospital: WorldConfig,
) -> None:
    world = FakeWorld(hospital)
    running = RunningBehaviours(world, BINDING, frozenset())
    assert running.start(message(1, "Talk::Hi", least=4000), 0)
    assert world.calls == [("start_sound", 1, "Hi", 0.5, 0, 4000)]
    assert running.running() == (1,)
    running.step(3980)
    assert running.take_feedback() == []
    running.step(4000)
    assert running.take_feedback() == [Feedback(1, FeedbackStatus.SUCCEEDED, 4000, "")]
    assert world.calls[-1] == ("stop_sound", 1) and running.running() == ()
    assert running.start(message(2, "Talk::Hi"), 5000)
    assert world.calls[-1][-1] == 5000 + hospital.robot.speaking_ms


def test_what_cannot_start_fails_at_once(hospital: WorldConfig) -> None:
    world = FakeWorld(hospital)
    running = RunningBehaviours(world, BINDING, frozenset({"display"}))
    assert not running.start(message(1, "Dance::Waltz"), 10)
    assert not running.start(message(2, "Show::Hi"), 10)
    assert running.take_feedback() == [
        Feedback(1, FeedbackStatus.FAILED, 10, "no world action for Dance::Waltz"),
        Feedback(2, FeedbackStatus.FAILED, 10, "screen broken"),
    ]
    assert world.calls == [] and running.target(ActivityRef.parse("Talk::Hi")) is None


def test_a_behaviour_past_its_timeout_fails_and_a_cancelled_one_says_nothing(
    hospital: WorldConfig,
) -> None:
    world = FakeWorld(hospital)
    running = RunningBehaviours(world, BINDING, frozenset())
    running.start(message(1, "Talk::Hi", timeout=1000, least=5000), 0)
    with pytest.raises(ValueError, match="activity 1 is already running"):
        running.start(message(1, "Talk::Hi"), 0)
    running.step(1000)
    assert running.take_feedback() == [
        Feedback(1, FeedbackStatus.FAILED, 1000, "timed out after 1000 ms")
    ]
    running.start(message(2, "Talk::Hi", least=5000), 2000)
    assert running.cancel(2, 2500) and not running.cancel(2, 2600)
    running.forget(2)
    running.step(9000)
    assert running.take_feedback() == [] and world.calls[-1] == ("stop_sound", 2)
