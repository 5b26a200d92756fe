"""Geometry and path planning: polygons, door waypoints, paths round corners."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

import smtplan.sim.geometry as geo
from smtplan.execution.interfaces import FeedbackStatus
from smtplan.sim.layout import WorldConfig
from smtplan.sim.navigation import NavMap, path_length
from smtplan.sim.world import SimWorld
from smtplan.sim.worldfile import load_world_config
from tests.sim.helpers import run

SQUARE = ((0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0))
L_SHAPE = ((0.0, 0.0), (4.0, 0.0), (4.0, 1.5), (1.5, 1.5), (1.5, 4.0), (0.0, 4.0))


def test_polygons() -> None:
    assert geo.polygon_area(SQUARE) == 4.0
    assert geo.polygon_area(tuple(reversed(SQUARE))) == -4.0
    assert geo.centroid(SQUARE) == (1.0, 1.0)
    assert geo.is_convex(SQUARE) and not geo.is_convex(L_SHAPE)
    assert geo.point_in_polygon((1.0, 1.0), SQUARE)
    assert not geo.point_in_polygon((3.0, 1.0), SQUARE)
    assert geo.point_in_polygon((0.5, 3.0), L_SHAPE) and not geo.point_in_polygon((3, 3), L_SHAPE)
    assert geo.boundary_distance((1.0, 0.5), SQUARE) == 0.5
    assert not geo.is_simple(((0, 0), (2, 2), (2, 0), (0, 2)))


def test_segments() -> None:
    assert geo.segments_cross((0, 0), (2, 2), (0, 2), (2, 0))
    assert not geo.segments_cross((0, 0), (1, 1), (1, 1), (2, 0))  # touching at an end
    assert not geo.segments_cross((0, 0), (2, 0), (1, 0), (3, 0))  # collinear
    assert geo.segment_distance((1, 1), (0, 0), (2, 0)) == 1.0
    assert geo.segment_distance((3, 0), (0, 0), (2, 0)) == 1.0
    assert geo.segments_distance((0, 0), (1, 0), (0, 1), (1, 1)) == 1.0


def test_path_goes_through_both_doorways(hospital: WorldConfig) -> None:
    nav = NavMap(hospital, 0.23)
    start, goal = hospital.place("robot_start"), hospital.place("bedroom_spot")
    path = nav.path(start, goal)
    assert path is not None and path[-1] == goal
    # through the corridor-school door, then the bedroom-corridor door, straight on
    assert path[:-1] == [(6.85, 3.0), (6.15, 3.0), (4.35, 2.0), (3.65, 2.0)]
    assert path_length(start, path) == pytest.approx(7.67, abs=0.01)
    same_room = nav.path(start, hospital.place("school_spot"))
    assert same_room == [hospital.place("school_spot")]


def test_path_from_a_doorway_steps_to_either_side(hospital: WorldConfig) -> None:
    nav = NavMap(hospital, 0.23)
    path = nav.path((4.02, 2.0), hospital.place("bedroom_spot"))  # just in the corridor
    assert path is not None and path[0] == (3.65, 2.0)


def l_world(tmp_path: Path) -> WorldConfig:
    """The default world with an L-shaped bedroom whose robot spot is round the corner."""
    text = Path(load_world_config().source).read_text(encoding="utf-8")
    text = text.replace(
        "polygon = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]",
        "polygon = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [2.6, 4.0], [2.6, 1.6], [0.0, 1.6]]",
    )
    text = text.replace("bedroom_spot = [2.2, 2.1]", "bedroom_spot = [1.0, 0.8]")
    text = text.replace("john_bed = [0.8, 3.3]", "john_bed = [3.3, 3.3]")
    text = text.replace("center = [0.8, 3.05]", "center = [3.3, 3.05]")
    text = text.replace(
        "tom_play = [[0.5, 0.3], [3.0, 0.3], [3.0, 1.5], [0.5, 1.5]]",
        "tom_play = [[0.3, 0.3], [2.0, 0.3], [2.0, 1.3], [0.3, 1.3]]",
    )
    text = text.replace("tom_start = [1.4, 0.9]", "tom_start = [0.5, 0.5]")
    text = text.replace("center = [3.2, 3.05]", "center = [3.3, 1.0]")
    path = tmp_path / "l_world.toml"
    path.write_text(text, encoding="utf-8")
    return load_world_config(path)


def test_path_round_the_corner_of_a_non_convex_room(tmp_path: Path) -> None:
    config = l_world(tmp_path)
    bedroom = config.room("Bedroom")
    assert not bedroom.convex
    nav = NavMap(config, 0.23)
    door_side = (3.65, 2.0)
    goal = config.place("bedroom_spot")
    path = nav.path(door_side, goal)
    assert path is not None and len(path) == 2  # via the pushed-out inner corner
    corner = path[0]
    assert math.dist(corner, (2.6, 1.6)) == pytest.approx(1.5 * 0.23 + 0.02)
    for a, b in zip([door_side, *path], path, strict=False):
        for p, q in geo.polygon_edges(bedroom.polygon):
            assert geo.segments_distance(a, b, p, q) >= 0.23 - 1e-6


def test_robot_drives_round_the_corner(tmp_path: Path) -> None:
    world = SimWorld(l_world(tmp_path), seed=0)
    fb = run(world, 1, "RobotMoveTo::Bedroom")
    assert fb.status is FeedbackStatus.SUCCEEDED, fb.reason
    assert math.dist(world.position("robot"), (1.0, 0.8)) < 0.06


def test_no_path_to_a_room_without_doors(hospital: WorldConfig) -> None:
    from smtplan.sim.layout import Room

    closet = Room("Closet", ((10.5, 0.0), (12.0, 0.0), (12.0, 2.0), (10.5, 2.0)), "school_spot")
    nav = NavMap(replace(hospital, rooms=(*hospital.rooms, closet)), 0.23)
    assert nav.path(hospital.place("robot_start"), (11.0, 1.0)) is None
