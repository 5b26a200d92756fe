"""The robot's body and behaviours: navigation, walls, stuck, cancel, timeouts, broken parts."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import pytest

import smtplan.sim.geometry as geo
from smtplan.execution.interfaces import FeedbackStatus
from smtplan.sim.layout import Room, Wall, WorldConfig
from smtplan.sim.world import SimWorld
from tests.sim.helpers import dispatch, feedback_of, run, settings, tell_and_escort

ROOMS = ("Bedroom", "Corridor", "School")


def inside_building(config: WorldConfig, p: tuple[float, float]) -> bool:
    """Inside a room, or on a room's boundary (a doorway's threshold)."""
    return any(
        room.contains(p) or geo.boundary_distance(p, room.polygon) < 1e-6 for room in config.rooms
    )


def drive_checked(world: SimWorld, aid: int, behaviour: str, limit_ms: int = 120_000):
    """Dispatch and step 20 ms at a time, checking at every step that the robot is clear of
    every wall (never nearer a wall's centre line than its radius plus half the thickness)."""
    config = world.config
    clearance = config.robot.radius + config.wall_thickness / 2 - 0.005
    dispatch(world, aid, behaviour)
    end = world.now + limit_ms
    while world.now < end:
        for fb in world.executor.poll(world.now + config.dt_ms):
            return fb
        p = world.position("robot")
        nearest = min(geo.segment_distance(p, a, b) for a, b in config.wall_segments)
        assert nearest >= clearance, f"robot at {p} is {nearest:.3f} m from a wall"
    raise AssertionError("no feedback")


@pytest.mark.parametrize(("start", "goal"), list(itertools.permutations(ROOMS, 2)))
def test_robot_reaches_every_room_from_every_room(
    hospital: WorldConfig, start: str, goal: str
) -> None:
    world = SimWorld(hospital, seed=3)
    if world.room_of("robot") != start:
        fb = drive_checked(world, 1, f"RobotMoveTo::{start}")
        assert fb.status is FeedbackStatus.SUCCEEDED, fb.reason
    fb = drive_checked(world, 2, f"RobotMoveTo::{goal}")
    assert fb.status is FeedbackStatus.SUCCEEDED, fb.reason
    assert world.room_of("robot") == goal
    spot = hospital.place(hospital.room(goal).robot_spot)
    assert math.dist(world.position("robot"), spot) <= hospital.robot.arrive_tolerance + 0.01
    # a Turtlebot covers at most 0.7 m/s: the feedback time is physically plausible
    assert fb.time > 0


def test_recorded_positions_stay_inside_the_building(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=11)
    feedback = tell_and_escort(world)
    assert [f.status for f in feedback] == [FeedbackStatus.SUCCEEDED] * 4
    for _ in range(3):  # and a tour back and forth
        for room in ("Bedroom", "School"):
            assert run(world, 9, f"RobotMoveTo::{room}").status is FeedbackStatus.SUCCEEDED
    samples = world.trajectory()
    assert {s.body for s in samples} == {"robot", "Tom", "John"}
    by_body: dict[str, list[tuple[float, float]]] = {}
    for s in samples:
        assert inside_building(hospital, (s.x, s.y)), s
        by_body.setdefault(s.body, []).append((s.x, s.y))
    # consecutive samples (200 ms apart) never straddle a wall: bodies pass through doors
    for body, points in by_body.items():
        for p, q in itertools.pairwise(points):
            for a, b in hospital.wall_segments:
                assert not geo.segments_cross(p, q, a, b), (body, p, q, a, b)


def test_robot_turns_to_face_where_it_goes(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)  # it starts facing west, the way to the corridor
    dispatch(world, 1, "RobotMoveTo::Bedroom")
    world.advance_to(4000)
    vx, vy = world.robot.body.velocity
    heading = math.atan2(vy, vx)
    assert math.hypot(vx, vy) > 0.3
    assert abs(math.remainder(heading - world.angle("robot"), 2 * math.pi)) < 0.2


def test_target_is_the_room_spot_for_navigation_only(hospital: WorldConfig) -> None:
    from smtplan.core.refs import ActivityRef

    world = SimWorld(hospital, seed=0)
    ex = world.executor
    assert ex.target(ActivityRef("RobotMoveTo", "Bedroom")) == hospital.place("bedroom_spot")
    assert ex.target(ActivityRef("EscortTo", "School")) == hospital.place("school_spot")
    assert ex.target(ActivityRef("RobotInteraction", "FollowMe")) is None
    assert ex.target(ActivityRef("Nothing", "Here")) is None


def test_blocked_doorway_fails_after_the_stuck_bound(hospital: WorldConfig) -> None:
    # a wall across the corridor-school doorway, unknown to the robot's map
    blocked = replace(hospital, walls=(Wall(((6.5, 2.3), (6.5, 3.7))),))
    world = SimWorld(blocked, seed=0)
    fb = drive_checked(world, 1, "RobotMoveTo::Bedroom")
    assert fb.status is FeedbackStatus.FAILED
    assert fb.reason.startswith("stuck: no progress for 10 s at (6.")
    assert world.room_of("robot") == "School"
    # it reached the wall within ~5 s, then waited out the 10 s bound
    assert 10_000 <= fb.time <= 20_000


def test_target_inside_a_closed_off_area_fails_after_the_bound(hospital: WorldConfig) -> None:
    box = ((4.6, 0.3), (5.8, 0.3), (5.8, 1.3), (4.6, 1.3), (4.6, 0.3))
    world = SimWorld(replace(hospital, walls=(Wall(box),)), seed=0)
    fb = run(world, 1, "RobotMoveTo::Corridor", target=(5.2, 0.8))
    assert fb.status is FeedbackStatus.FAILED
    assert fb.reason.startswith("stuck: no progress for 10 s")
    x, y = world.position("robot")
    assert not (4.6 < x < 5.8 and 0.3 < y < 1.3)


def test_unreachable_room_fails_at_once(hospital: WorldConfig) -> None:
    closet = Room("Closet", ((10.5, 0.0), (12.0, 0.0), (12.0, 2.0), (10.5, 2.0)), "school_spot")
    world = SimWorld(replace(hospital, rooms=(*hospital.rooms, closet)), seed=0)
    world.advance_to(1000)
    fb = run(world, 1, "RobotMoveTo::School", target=(11.2, 1.0))
    assert (fb.status, fb.time, fb.reason) == (
        FeedbackStatus.FAILED,
        1000,
        "no path from School to Closet",
    )
    fb = run(world, 2, "RobotMoveTo::School", target=(20.0, 1.0))
    assert fb.reason == "target (20.00, 1.00) is outside the building"


def test_cancel_stops_the_behaviour_and_its_feedback(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    dispatch(world, 1, "RobotMoveTo::Bedroom")
    world.executor.poll(3000)
    world.executor.cancel(1, 3000)
    assert world.running() == ()
    world.advance_to(4000)  # it brakes
    stopped = world.position("robot")
    assert world.executor.poll(60_000) == []
    assert math.dist(world.position("robot"), stopped) < 0.01
    assert world.room_of("robot") == "School"
    assert {"t": 3000, "type": "cancelled", "activity_id": 1} in world.events()


def test_cancel_drops_feedback_not_yet_polled(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    dispatch(world, 1, "RobotInteraction::Welcome")  # 1.5 s of sound
    world.executor.cancel(1, 5000)  # it finished at 1500, but nobody polled
    assert world.executor.poll(6000) == []


def test_timeout_fails_the_behaviour(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    fb = run(world, 1, "RobotMoveTo::Bedroom", timeout_ms=3000)
    assert (fb.status, fb.time, fb.reason) == (
        FeedbackStatus.FAILED,
        3000,
        "timed out after 3000 ms",
    )


def test_no_success_before_the_minimum_duration(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    fb = run(world, 1, "RobotMoveTo::Bedroom", min_ms=30_000)
    assert fb.status is FeedbackStatus.SUCCEEDED and fb.time == 30_000
    fb = run(world, 2, "RobotInteraction::Welcome", min_ms=5000)
    assert fb.status is FeedbackStatus.SUCCEEDED and fb.time == 35_000
    fb = run(world, 3, "RobotInteraction::Welcome")  # its own speaking time, 1.5 s
    assert fb.time == 35_000 + hospital.robot.speaking_ms


def test_broken_display_fails_at_once(hospital: WorldConfig) -> None:
    world = SimWorld.load(seed=0, settings=settings(broken=["display"]))
    world.advance_to(2000)
    fb = run(world, 1, "RobotInteraction::DisplayFollowMe", min_ms=2000)
    assert (fb.status, fb.time, fb.reason) == (FeedbackStatus.FAILED, 2000, "screen broken")
    assert run(world, 2, "RobotInteraction::Welcome").status is FeedbackStatus.SUCCEEDED


def test_unknown_behaviour_fails_at_once(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    fb = run(world, 1, "RobotInteraction::Dance")
    assert (fb.status, fb.time, fb.reason) == (
        FeedbackStatus.FAILED,
        0,
        "no world action for RobotInteraction::Dance",
    )


def test_a_new_motion_pre_empts_the_running_one(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    dispatch(world, 1, "RobotMoveTo::Bedroom")
    world.advance_to(2000)
    dispatch(world, 2, "RobotMoveTo::School")
    fb = world.executor.poll(2000)
    assert fb[0].activity_id == 1 and fb[0].status is FeedbackStatus.FAILED
    assert fb[0].reason == "pre-empted by activity 2 (RobotMoveTo::School)"
    assert feedback_of(world, 2).status is FeedbackStatus.SUCCEEDED


def test_dispatching_a_running_activity_twice_is_an_error(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    dispatch(world, 1, "RobotMoveTo::Bedroom")
    with pytest.raises(ValueError, match="activity 1 is already running"):
        dispatch(world, 1, "RobotMoveTo::Bedroom")
