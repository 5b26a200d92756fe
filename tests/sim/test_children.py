"""Tom and John: hearing, seeing, reacting, following, sleeping and waking; and the sensors."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from smtplan.core.refs import Reading
from smtplan.execution.interfaces import FeedbackStatus
from smtplan.sim.children import TomState
from smtplan.sim.layout import WorldConfig
from smtplan.sim.world import SimWorld
from tests.sim.helpers import dispatch, run, settings, tell_and_escort


def told(world: SimWorld) -> list[dict]:
    return [e for e in world.events() if e["type"] == "tom_told"]


# --- the escort -----------------------------------------------------------------------------


def test_escort_brings_tom_into_the_schoolroom(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=5)
    readings: list[Reading] = world.sensors.poll(0)
    feedback = tell_and_escort(world)
    assert [f.status for f in feedback] == [FeedbackStatus.SUCCEEDED] * 4
    escort = feedback[2]
    assert world.room_of("Tom") == "School" and world.room_of("robot") == "School"
    # he walked behind the robot: following, at about the follow distance when it stopped
    types = [e["type"] for e in world.events()]
    assert types.index("tom_reacted") < types.index("tom_waiting") < types.index("tom_following")
    readings += world.sensors.poll(world.now)
    places = [r.value for r in readings if r.sensor == "ChildLocation"]
    assert places == ["Bedroom", "Corridor", "School"]
    school_at = next(r.time for r in readings if r.value == "School")
    assert school_at <= escort.time
    # then he goes to his desk and stays there
    world.advance_to(world.now + 15_000)
    assert world.tom.state is TomState.SEATED
    assert math.dist(world.position("Tom"), hospital.place("school_desk")) < 0.1
    world.advance_to(world.now + 20_000)
    assert math.dist(world.position("Tom"), hospital.place("school_desk")) < 0.1


def test_tom_follows_behind_the_robot(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=2)
    run(world, 1, "RobotMoveTo::Bedroom")
    run(world, 2, "RobotInteraction::FollowMe")
    assert world.run_until(lambda w: w.tom.state is TomState.WAITING, world.now + 60_000)
    dispatch(world, 3, "EscortTo::School")
    assert world.run_until(lambda w: w.tom.state is TomState.FOLLOWING, world.now + 30_000)
    gaps = []
    while world.running():
        world.advance_to(world.now + 200)
        gaps.append(math.dist(world.position("robot"), world.position("Tom")))
    # behind: the robot leads him east, into the schoolroom
    assert world.position("robot")[0] > world.position("Tom")[0] + 0.5
    assert max(gaps) < world.config.escort.wait_distance + 0.3
    assert sorted(gaps)[len(gaps) // 2] < 1.3  # he keeps about 0.8 m behind it


def test_escort_fails_when_tom_was_never_told(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    run(world, 1, "RobotMoveTo::Corridor")
    now = world.now
    fb = run(world, 2, "EscortTo::School")
    assert (fb.status, fb.time) == (FeedbackStatus.FAILED, now)
    assert fb.reason == "Tom is not waiting for the robot (he was never told to come)"
    world.advance_to(world.now + 30_000)
    assert world.tom.state is TomState.PLAYING and world.room_of("Tom") == "Bedroom"


def test_escort_fails_when_tom_gets_lost(hospital: WorldConfig) -> None:
    # a Tom who cannot keep up: he crawls, and the robot gives up after lost_ms
    slow = replace(
        hospital,
        tom=replace(hospital.tom, walk_speed=0.02),
        escort=replace(hospital.escort, wait_distance=5.0, lost_distance=1.5, lost_ms=4000),
    )
    world = SimWorld(slow, seed=0)
    world.teleport("Tom", (5.2, 0.9))
    world.tom.state = TomState.WAITING  # as if he had been told and walked there
    world.teleport("robot", (4.6, 1.2), 0.0)
    fb = run(world, 1, "EscortTo::School")
    assert fb.status is FeedbackStatus.FAILED
    assert fb.reason == "lost Tom: more than 1.5 m behind for 4 s"
    assert world.tom.state is TomState.WAITING  # he waits for the next try


def test_tom_keeps_playing_if_never_told(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=4)
    world.advance_to(120_000)
    assert world.tom.state is TomState.PLAYING
    tom = [(s.x, s.y) for s in world.trajectory() if s.body == "Tom"]
    area = hospital.area("tom_play")
    xs, ys = [p[0] for p in area], [p[1] for p in area]
    assert all(
        min(xs) - 0.2 <= x <= max(xs) + 0.2 and min(ys) - 0.2 <= y <= max(ys) + 0.2
        for x, y in tom[1:]
    )
    assert len({(round(x, 1), round(y, 1)) for x, y in tom}) > 20  # he moves about


# --- hearing and seeing -----------------------------------------------------------------------


def test_follow_me_is_heard_only_in_the_same_room(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    run(world, 1, "RobotMoveTo::Corridor")
    run(world, 2, "RobotInteraction::FollowMe", min_ms=5000)
    assert told(world) == [] and world.tom.state is TomState.PLAYING
    run(world, 3, "RobotMoveTo::Bedroom")
    now = world.now
    run(world, 4, "RobotInteraction::FollowMe")
    assert told(world) == [{"t": now, "type": "tom_told", "via": "sound", "message": "FollowMe"}]


def test_display_in_another_room_is_not_seen(still_tom: WorldConfig) -> None:
    world = SimWorld(still_tom, seed=0)
    run(world, 1, "RobotMoveTo::Corridor")
    fb = run(world, 2, "RobotInteraction::DisplayFollowMe", min_ms=8000)
    assert fb.status is FeedbackStatus.SUCCEEDED
    assert told(world) == []
    world.advance_to(world.now + 10_000)
    assert world.tom.state is TomState.PLAYING


def test_display_too_far_away_is_not_seen(still_tom: WorldConfig) -> None:
    short_sighted = replace(still_tom, robot=replace(still_tom.robot, view_distance=1.0))
    world = SimWorld(short_sighted, seed=0)
    run(world, 1, "RobotMoveTo::Bedroom")
    assert math.dist(world.position("robot"), world.position("Tom")) > 1.0
    run(world, 2, "RobotInteraction::DisplayFollowMe", min_ms=8000)
    assert told(world) == []


def test_display_facing_away_is_not_seen(still_tom: WorldConfig) -> None:
    # John is awake and nearer, on the other side: the robot turns its screen to him
    world = SimWorld(replace(still_tom, john=replace(still_tom.john, wakes_at=0)), seed=0)
    world.teleport("robot", (1.6, 2.9))
    assert math.dist(world.position("robot"), world.position("Tom")) < 2.5
    run(world, 1, "RobotInteraction::DisplayFollowMe", min_ms=8000)
    assert told(world) == []
    to_john = math.atan2(3.3 - 2.9, 0.8 - 1.6)
    assert abs(math.remainder(world.angle("robot") - to_john, 2 * math.pi)) < 0.05


def test_display_that_can_be_seen_is_seen(still_tom: WorldConfig) -> None:
    world = SimWorld(still_tom, seed=0)
    run(world, 1, "RobotMoveTo::Bedroom")
    fb = run(world, 2, "RobotInteraction::DisplayFollowMe", min_ms=2000)
    assert fb.status is FeedbackStatus.SUCCEEDED
    (event,) = told(world)
    assert event["via"] == "display" and event["t"] < fb.time
    # the robot turned to face him
    me, tom = world.position("robot"), world.position("Tom")
    to_tom = math.atan2(tom[1] - me[1], tom[0] - me[0])
    assert abs(math.remainder(world.angle("robot") - to_tom, 2 * math.pi)) < 0.05
    assert world.run_until(lambda w: w.room_of("Tom") == "Corridor", world.now + 30_000)
    assert world.john.asleep  # a display is silent


def test_screen_visibility_geometry(still_tom: WorldConfig) -> None:
    world = SimWorld(still_tom, seed=0)
    world.teleport("Tom", (3.0, 1.0))
    world.teleport("robot", (1.5, 1.0), 0.0)  # facing him, 1.5 m away
    assert world.screen_visible("Tom")
    world.teleport("robot", (1.5, 1.0), math.radians(40))  # inside the 45 degree cone
    assert world.screen_visible("Tom")
    world.teleport("robot", (1.5, 1.0), math.radians(60))
    assert not world.screen_visible("Tom")
    world.teleport("robot", (1.5, 1.0), math.pi)  # facing away
    assert not world.screen_visible("Tom")
    world.teleport("robot", (0.4, 1.0), 0.0)  # 2.6 m: too far
    assert not world.screen_visible("Tom")
    world.teleport("Tom", (4.6, 2.5))  # in the corridor, behind the wall
    world.teleport("robot", (3.0, 2.5), 0.0)
    assert not world.screen_visible("Tom")


# --- John -----------------------------------------------------------------------------------


def test_loud_behaviour_in_the_bedroom_wakes_john(hospital: WorldConfig) -> None:
    world = SimWorld.load(seed=0, settings=settings(wake_probability=1.0))
    assert [r.value for r in world.sensors.poll(0) if r.sensor == "OtherChild"] == ["Sleeping"]
    run(world, 1, "RobotMoveTo::Bedroom")
    now = world.now
    run(world, 2, "RobotInteraction::FollowMe")
    assert not world.john.asleep
    woke = [e for e in world.events() if e["type"] == "john_woke"]
    assert woke == [
        {"t": now, "type": "john_woke", "cause": "sound", "message": "FollowMe", "activity_id": 2}
    ]
    readings = [r for r in world.sensors.poll(world.now) if r.sensor == "OtherChild"]
    # he is awake half a second after the sound starts (JohnParams.wake_delay_ms)
    assert readings == [Reading(now + 500, "OtherChild", "None", None, "sim")]


def test_loud_behaviour_in_the_bedroom_wakes_john_with_its_probability() -> None:
    woke = 0
    for seed in range(40):
        world = SimWorld.load(seed=seed, settings=settings(wake_probability=1.0))
        world.teleport("robot", (2.2, 2.1))
        run(world, 1, "RobotInteraction::Welcome")  # loudness 0.6
        woke += not world.john.asleep
    assert 10 < woke < 38  # about 24 of 40


@pytest.mark.slow
def test_loud_behaviour_in_the_schoolroom_never_wakes_john() -> None:
    for seed in range(40):
        world = SimWorld.load(seed=seed, settings=settings(wake_probability=1.0))
        assert world.room_of("robot") == "School"
        run(world, 1, "RobotInteraction::FollowMe")
        run(world, 2, "RobotInteraction::Welcome")
        assert world.john.asleep
        assert [r.value for r in world.sensors.poll(world.now) if r.sensor == "OtherChild"] == [
            "Sleeping"
        ]


def test_display_never_wakes_john() -> None:
    world = SimWorld.load(seed=0, settings=settings(wake_probability=1.0))
    run(world, 1, "RobotMoveTo::Bedroom")
    run(world, 2, "RobotInteraction::DisplayFollowMe", min_ms=5000)
    assert world.john.asleep


def test_john_wakes_by_himself_and_the_sensor_predicts_it() -> None:
    world = SimWorld.load(seed=0, settings=settings(john_wakes_at=5000))
    assert world.sensors.poll(0) == [
        Reading(0, "ChildLocation", "Bedroom", None, "sim"),
        Reading(0, "OtherChild", "Sleeping", 5000, "sim"),
    ]
    assert world.sensors.poll(4980) == []
    assert world.sensors.poll(9000) == [Reading(5000, "OtherChild", "None", None, "sim")]
    assert {"t": 5000, "type": "john_woke", "cause": "by himself"} in world.events()


def test_john_awake_from_the_start() -> None:
    world = SimWorld.load(seed=0, settings=settings(john_wakes_at=0))
    assert [r.value for r in world.sensors.poll(0)] == ["Bedroom", "None"]
    assert not any(e["type"] == "john_woke" for e in world.events())


# --- sensors --------------------------------------------------------------------------------


def test_sensors_report_changes_only_stamped_when_they_happened(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=7)
    got = world.sensors.poll(0)
    assert [(r.time, r.sensor, r.value, r.source) for r in got] == [
        (0, "ChildLocation", "Bedroom", "sim"),
        (0, "OtherChild", "Sleeping", "sim"),
    ]
    for t in range(1000, 20_000, 1000):
        assert world.sensors.poll(t) == []  # Tom plays in the bedroom, John sleeps
    run(world, 1, "RobotMoveTo::Bedroom")
    run(world, 2, "RobotInteraction::DisplayFollowMe", min_ms=2000)
    world.advance_to(world.now + 30_000)
    later = world.sensors.poll(world.now)
    assert [r.value for r in later] == ["Corridor"]
    corridor = next(e["t"] for e in world.events() if e["type"] == "tom_reacted")
    assert later[0].time > corridor


def test_robot_room_sensor_is_optional(hospital: WorldConfig) -> None:
    from smtplan.core.refs import Role
    from smtplan.ddl.model import Domain, Variable

    assert SimWorld(hospital, seed=0).sensor_names == ("ChildLocation", "OtherChild")
    domain = Domain(
        "D",
        variables=(
            Variable("RobotLocation", Role.SENSOR, ("Bedroom", "Corridor", "School")),
            Variable("OtherChild", Role.SENSOR, ("Sleeping", "None")),
        ),
    )
    world = SimWorld(hospital, seed=0, domain=domain)
    assert world.sensor_names == ("OtherChild", "RobotLocation")
    assert [(r.sensor, r.value) for r in world.sensors.poll(0)] == [
        ("OtherChild", "Sleeping"),
        ("RobotLocation", "School"),
    ]


@pytest.mark.parametrize("order", ["sensors first", "executor first"])
def test_poll_order_within_a_tick_does_not_matter(hospital: WorldConfig, order: str) -> None:
    def trial(first_sensors: bool) -> tuple[list, list]:
        world = SimWorld(hospital, seed=9)
        dispatch(world, 1, "RobotMoveTo::Bedroom")
        readings, feedback = [], []
        for t in range(0, 30_000, 1000):
            if first_sensors:
                readings += world.sensors.poll(t)
                feedback += world.executor.poll(t)
            else:
                feedback += world.executor.poll(t)
                readings += world.sensors.poll(t)
        return readings, feedback

    assert trial(order == "sensors first") == trial(True)


def test_a_refused_escort_does_not_stop_a_running_move(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    dispatch(world, 1, "RobotMoveTo::Corridor")
    world.advance_to(2000)
    dispatch(world, 2, "EscortTo::School")
    (refused,) = world.executor.poll(2000)
    assert (refused.activity_id, refused.status) == (2, FeedbackStatus.FAILED)
    assert world.running() == (1,)
    fb = world.executor.poll(60_000)
    assert [(f.activity_id, f.status) for f in fb] == [(1, FeedbackStatus.SUCCEEDED)]


@pytest.mark.slow
@pytest.mark.parametrize(
    "tell", ["RobotInteraction::FollowMe", "RobotInteraction::DisplayFollowMe"]
)
def test_the_trial_succeeds_for_many_seeds(tell: str) -> None:
    for seed in range(40):
        world = SimWorld.load(seed=seed)
        feedback = tell_and_escort(world, tell)
        assert [f.status for f in feedback] == [FeedbackStatus.SUCCEEDED] * 4, (seed, feedback)
        assert world.room_of("Tom") == "School"
        if tell.endswith("DisplayFollowMe"):
            assert world.john.asleep  # nothing loud was done in the bedroom
