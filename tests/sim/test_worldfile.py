"""World files: the default world, a table of bad files with their messages, [sim] settings."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from smtplan.core.errors import SourcePos, WorldError
from smtplan.scenario.simtable import WORLD_SETTINGS, SimSetting
from smtplan.sim.layout import WorldConfig
from smtplan.sim.world import SimWorld
from smtplan.sim.worldfile import apply_settings, default_world_path, load_world_config
from tests.sim.helpers import settings

# A two-room world; the table below changes one line of it at a time.
MINIMAL = """\
# A two-room world for the error table.

[[room]]
name = "Bedroom"
polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]
robot_spot = "bed_spot"

[[room]]
name = "School"
polygon = [[4, 0], [8, 0], [8, 4], [4, 4]]
robot_spot = "school_spot"

[[door]]
between = ["Bedroom", "School"]
at = [4.0, 2.0]

[places]
bed_spot = [2, 2]
school_spot = [6, 2]
robot_start = [6, 3]
tom_start = [1, 1]
corridor_wait = [5, 1]
school_desk = [7, 1]
john_bed = [1, 3]

[areas]
tom_play = [[0.5, 0.5], [2, 0.5], [2, 1.5], [0.5, 1.5]]

[behaviours]
"RobotMoveTo::School" = {action = "move_to", room = "School"}

[sensors]
ChildLocation = {kind = "room_of", body = "Tom"}
"""

# (text to replace, replacement, expected "line:col: message")
BAD_WORLDS = [
    (
        "polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]",
        "polygon = [[0, 0], [4, 0]]",
        "5:1: the polygon of room 'Bedroom' has 2 points; a polygon needs at least 3",
    ),
    (
        "polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]",
        "polygon = [[0, 0], [4, 4], [4, 0], [0, 4]]",
        "5:1: the polygon of room 'Bedroom' crosses itself",
    ),
    ('name = "School"', 'name = "Bedroom"', "9:1: room 'Bedroom' is defined twice"),
    (
        "polygon = [[4, 0], [8, 0], [8, 4], [4, 4]]",
        "polygon = [[3, 0], [8, 0], [8, 4], [3, 4]]",
        "10:1: rooms 'Bedroom' and 'School' overlap",
    ),
    (
        'robot_spot = "bed_spot"',
        'robot_spot = "nowhere"',
        "6:1: robot spot of room 'Bedroom' is 'nowhere', which is not a place",
    ),
    (
        'robot_spot = "bed_spot"',
        'robot_spot = "school_spot"',
        "6:1: robot spot 'school_spot' of room 'Bedroom' is in room 'School'",
    ),
    (
        "bed_spot = [2, 2]",
        "bed_spot = [0.1, 2]",
        "6:1: robot spot 'bed_spot' is closer to a wall of 'Bedroom' than the robot's radius",
    ),
    (
        'between = ["Bedroom", "School"]',
        'between = ["Bedroom", "Kitchen"]',
        "14:1: unknown room 'Kitchen' (rooms: Bedroom, School)",
    ),
    (
        "at = [4.0, 2.0]",
        "at = [3.0, 2.0]",
        "15:1: door at (3, 2) (0.9 m wide) is not on a wall of room 'Bedroom'",
    ),
    (
        "at = [4.0, 2.0]",
        "at = [4.0, 2.0]\nwidth = 0.3",
        "16:1: door Bedroom-School is 0.3 m wide, too narrow for the robot (it needs 0.42 m)",
    ),
    (
        "tom_start = [1, 1]",
        "tom_start = [12, 1]",
        "21:1: place 'tom_start' at (12, 1) is outside every room",
    ),
    (
        "tom_start = [1, 1]",
        "tom_start = [1, 1",
        "21:13: invalid TOML: unclosed array: expected ',' or ']' at line 22, column 1",
    ),
    (
        "tom_play = [[0.5, 0.5], [2, 0.5], [2, 1.5], [0.5, 1.5]]",
        "tom_play = [[3, 1], [5, 1], [5, 2]]",
        "27:1: area 'tom_play' is not inside one room",
    ),
    (
        "[places]",
        "[robot]\nmax_speed = -0.5\n\n[places]",
        "18:1: 'robot.max_speed' must be positive, got -0.5",
    ),
    (
        "[places]",
        "[tom]\nreaction_ms = [3000, 1000]\n\n[places]",
        "18:1: 'tom.reaction_ms' must be [lo, hi] in ms with 0 <= lo <= hi, got [3000, 1000]",
    ),
    (
        "[places]",
        '[tom]\nstart = "attic"\n\n[places]',
        "18:1: unknown place 'attic' for 'tom.start' (places: bed_spot, corridor_wait, john_bed, "
        "robot_start, school_desk, school_spot, tom_start)",
    ),
    (
        "[places]",
        "[john]\nwake_probability = 1.5\n\n[places]",
        "18:1: 'john.wake_probability' must be between 0 and 1, got 1.5",
    ),
    ("[places]", "[world]\ndt_ms = 0\n\n[places]", "18:1: 'world.dt_ms' must be at least 1, got 0"),
    (
        "[places]",
        "[robto]\nspeed = 1\n\n[places]",
        "17:1: unknown key 'robto' in the world file; did you mean 'robot'? (known: areas, "
        "behaviours, door, escort, furniture, john, places, robot, room, sensors, tom, wall, "
        "world)",
    ),
    ("school_desk = [7, 1]\n", "", "1:1: [tom] needs 'seat': no place 'school_desk' in this world"),
    (
        '{action = "move_to", room = "School"}',
        '{action = "dance", room = "School"}',
        "30:1: unknown action 'dance' for RobotMoveTo::School (actions: display, escort, knock, "
        "move_to, say, wait)",
    ),
    # a list where a name is wanted was looked up in a dict (TypeError: unhashable type)
    (
        '{action = "move_to", room = "School"}',
        '{action = ["move_to"], room = "School"}',
        "30:1: unknown action ['move_to'] for RobotMoveTo::School (actions: display, escort, "
        "knock, move_to, say, wait)",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = {k = 1}, body = "Tom"}',
        "33:1: unknown kind {k = 1} for sensor ChildLocation (kinds: asleep, disturbed, room_of)",
    ),
    # names from the file are echoed with their escapes: one line
    (
        'name = "Bedroom"',
        'name = "Bed\\nroom"',
        "14:1: unknown room 'Bedroom' (rooms: 'Bed\\nroom', School)",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "move_to", room = "Attic"}',
        "30:1: unknown room 'Attic' for RobotMoveTo::School (rooms: Bedroom, School)",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "move_to", room = "School", speed = 2}',
        "30:63: unknown key 'speed' in action 'move_to' of RobotMoveTo::School (known: action, "
        "place, room)",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "say"}',
        "30:1: action 'say' of RobotMoveTo::School needs 'message'",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "say", message = "Hi", loudness = 2}',
        "30:1: 'loudness' of RobotMoveTo::School must be between 0 and 1, got 2",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "escort", room = "School", child = "John"}',
        "30:1: RobotMoveTo::School escorts 'John', but only Tom follows the robot",
    ),
    (
        '"RobotMoveTo::School" =',
        '"RobotMoveTo" =',
        "30:1: behaviour 'RobotMoveTo' is not written Variable::Value",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "room_of", body = "Jim"}',
        "33:1: sensor ChildLocation reads unknown body 'Jim' (bodies: robot, Tom, John)",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "colour_of", body = "Tom"}',
        "33:1: unknown kind 'colour_of' for sensor ChildLocation (kinds: asleep, disturbed, "
        "room_of)",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "asleep", body = "Tom"}',
        "33:1: sensor ChildLocation: only John sleeps, not Tom",
    ),
    (
        "[places]",
        "[world]\ndt_ms = 1.5\n\n[places]",
        "18:1: 'world.dt_ms' must be an integer (ms), got 1.5",
    ),
    (
        "[places]",
        "[world]\nrecord_period_ms = 30\n\n[places]",
        "18:1: 'world.record_period_ms' must be a multiple of dt_ms (20)",
    ),
    (
        "[places]",
        "[world]\nstuck_progress = true\n\n[places]",
        "18:1: 'world.stuck_progress' must be a number, got true",
    ),
    (
        "[places]",
        "[world]\nfoo = 1\n\n[places]",
        "18:1: unknown key 'foo' in [world] (known: door_approach, dt_ms, people, "
        "record_period_ms, room_hysteresis, stuck_progress, stuck_timeout_ms, wall_thickness)",
    ),
    (
        "[places]",
        "[robot]\nview_angle = 200\n\n[places]",
        "18:1: 'robot.view_angle' is a half-angle, at most 180, got 200",
    ),
    (
        "[places]",
        '[robot]\nheading = "x"\n\n[places]',
        "18:1: 'robot.heading' must be a number, got 'x'",
    ),
    (
        "[places]",
        "[robot]\nspeaking_ms = 0\n\n[places]",
        "18:1: 'robot.speaking_ms' must be at least 1, got 0",
    ),
    (
        "[places]",
        "[robot]\nradius = nan\n\n[places]",
        "18:1: 'robot.radius' must be finite, got nan",
    ),
    (
        "[places]",
        '[tom]\nname = ""\n\n[places]',
        "18:1: 'tom.name' must be a non-empty string, got ''",
    ),
    ("[places]", '[tom]\nplay_area = "x"\n\n[places]', "18:1: unknown area 'x' (areas: tom_play)"),
    (
        "[places]",
        "[tom]\npause_ms = [1]\n\n[places]",
        "18:1: 'tom.pause_ms' must be [lo, hi] in ms with 0 <= lo <= hi, got [1]",
    ),
    (
        "[places]",
        "[john]\nwakes_at = -3\n\n[places]",
        "18:1: 'john.wakes_at' must be at least 0, got -3",
    ),
    (
        "[places]",
        '[john]\nname = "Tom"\n\n[places]',
        "18:1: the bodies need three different names, got ['robot', 'Tom', 'Tom']",
    ),
    (
        "[places]",
        "[escort]\nlost_ms = 0\n\n[places]",
        "18:1: 'escort.lost_ms' must be at least 1, got 0",
    ),
    (
        "[places]",
        "[escort]\nfoo = 0\n\n[places]",
        "18:1: unknown key 'foo' in [escort] (known: join_distance, lost_distance, lost_ms, "
        "wait_distance)",
    ),
    (
        "[places]",
        "[john]\npredict_wake = 3\n\n[places]",
        "18:1: 'john.predict_wake' must be true or false, got 3",
    ),
    (
        'name = "Bedroom"',
        'nam = "Bedroom"',
        "4:1: unknown key 'nam' in [[room]]; did you mean 'name'? (known: name, polygon, "
        "robot_spot)",
    ),
    ('name = "Bedroom"', "name = 5", "4:1: 'room.name' must be a string, got 5"),
    (
        "polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]",
        "polygon = 5",
        "5:1: the polygon of room 'Bedroom' must be a list of points [x, y], got 5",
    ),
    (
        "polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]",
        "polygon = [[0, 0], [4, 0], [4, 4], [0]]",
        "5:1: the polygon of room 'Bedroom' must be a list of points [x, y], got [[0, 0], [4, 0], "
        "[4, 4], [0]]",
    ),
    (
        "polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]",
        "polygon = [[0, 0], [4, 0], [8, 0]]",
        "5:1: the polygon of room 'Bedroom' has no area",
    ),
    (
        'between = ["Bedroom", "School"]',
        'between = ["Bedroom"]',
        "14:1: 'door.between' must name two rooms, got ['Bedroom']",
    ),
    (
        'between = ["Bedroom", "School"]',
        'between = ["Bedroom", "Bedroom"]',
        "14:1: a door needs two rooms, got 'Bedroom' twice",
    ),
    (
        'between = ["Bedroom", "School"]',
        'betwen = ["Bedroom", "School"]',
        "14:1: unknown key 'betwen' in [[door]]; did you mean 'between'? (known: at, between, "
        "width)",
    ),
    (
        "at = [4.0, 2.0]",
        "at = [4.0, 2.0]\nwidth = -1",
        "16:1: 'door.width' must be positive, got -1",
    ),
    ("at = [4.0, 2.0]", "at = 5", "15:1: 'door.at' must be a point [x, y], got 5"),
    ("bed_spot = [2, 2]", "bed_spot = 7", "18:1: 'places.bed_spot' must be a point [x, y], got 7"),
    (
        "tom_play = [[0.5, 0.5], [2, 0.5], [2, 1.5], [0.5, 1.5]]",
        "tom_play = 4",
        "27:1: area 'tom_play' must be a list of points [x, y], got 4",
    ),
    (
        "[places]",
        "[[wall]]\npoints = [[1, 1]]\n\n[places]",
        "18:1: a wall needs 'points', at least two [x, y]",
    ),
    (
        "[places]",
        "[[wall]]\npts = [[1, 1]]\n\n[places]",
        "18:1: unknown key 'pts' in [[wall]]; did you mean 'points'? (known: points)",
    ),
    (
        "[places]",
        '[[furniture]]\nname = "x"\ncenter = [20, 1]\nsize = [1, 1]\n\n[places]',
        "19:1: furniture 'x' at (20, 1) is outside every room",
    ),
    (
        "[places]",
        '[[furniture]]\nname = "x"\ncenter = [1, 1]\nsize = [0, 1]\n\n[places]',
        "20:1: furniture 'x' needs a positive size",
    ),
    (
        "[places]",
        '[[furniture]]\nname = "x"\ncenter = [1, 1]\n\n[places]',
        "17:1: missing key 'size' in [[furniture]]",
    ),
    (
        "[places]",
        '[[furniture]]\nname = "x"\ncenter = [1, 1]\nsize = [1, 1]\nangle = "a"\n\n[places]',
        "21:1: 'furniture.angle' must be a number, got 'a'",
    ),
    (
        "[places]",
        '[[furniture]]\nname = "x"\ncenter = [1, 1]\nsize = [1, 1]\nkind = 3\n\n[places]',
        "21:1: 'furniture.kind' must be a string, got 3",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{room = "School"}',
        "30:1: no action for RobotMoveTo::School (actions: display, escort, knock, move_to, "
        "say, wait)",
    ),
    (
        '{action = "move_to", room = "School"}',
        "5",
        "30:1: behaviour RobotMoveTo::School must be a table, got 5",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "say", message = ""}',
        "30:1: the message of RobotMoveTo::School must be a non-empty string, got ''",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "say", message = "x", duration_ms = 0}',
        "30:1: 'duration_ms' of RobotMoveTo::School must be at least 1, got 0",
    ),
    (
        '{action = "move_to", room = "School"}',
        '{action = "move_to"}',
        "30:1: action 'move_to' of RobotMoveTo::School needs either 'room' or 'place'",
    ),
    (
        '"RobotMoveTo::School" =',
        '"::School" =',
        "30:1: behaviour '::School' is not written Variable::Value",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{body = "Tom"}',
        "33:1: no kind for sensor ChildLocation (kinds: asleep, disturbed, room_of)",
    ),
    ('{kind = "room_of", body = "Tom"}', "5", "33:1: sensor ChildLocation must be a table, got 5"),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "room_of", body = "Tom", optional = 1}',
        "33:1: 'optional' of sensor ChildLocation must be true or false, got 1",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "room_of", body = "Tom", colour = 1}',
        "33:50: unknown key 'colour' in sensor ChildLocation of kind 'room_of' (known: body, "
        "kind, optional)",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "asleep", body = "John", asleep = "x", awake = "x"}',
        "33:1: sensor ChildLocation: 'asleep' and 'awake' are both 'x'",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "asleep", body = "John", asleep = 3}',
        "33:1: sensor ChildLocation: 'asleep' and 'awake' must be values (strings)",
    ),
]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "world.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_minimal_world_is_good(tmp_path: Path) -> None:
    config = load_world_config(write(tmp_path, MINIMAL))
    assert [r.name for r in config.rooms] == ["Bedroom", "School"]
    assert config.room_names == ("Bedroom", "School")
    assert config.binding.action("RobotMoveTo::School") is not None
    SimWorld(config, seed=0)


@pytest.mark.parametrize(("old", "new", "expected"), BAD_WORLDS)
def test_bad_world_files(tmp_path: Path, old: str, new: str, expected: str) -> None:
    assert old in MINIMAL
    path = write(tmp_path, MINIMAL.replace(old, new, 1))
    with pytest.raises(WorldError) as info:
        load_world_config(path)
    assert str(info.value) == f"{path}:{expected}"
    assert "\n" not in str(info.value)


def test_missing_world_file() -> None:
    with pytest.raises(WorldError, match=r"^no such file: nowhere\.toml$"):
        load_world_config("nowhere.toml")


def test_a_missing_world_file_is_placed_where_it_is_named() -> None:
    where = SourcePos("trial.toml", 9, 1)
    with pytest.raises(WorldError) as info:
        load_world_config("nowhere.toml", path_pos=where)
    assert str(info.value) == "trial.toml:9:1: no such world file: nowhere.toml"


def test_default_world_is_the_papers_layout(hospital: WorldConfig) -> None:
    assert default_world_path().name == "hospital_world.toml"
    assert [r.name for r in hospital.rooms] == ["Bedroom", "Corridor", "School"]
    assert [d.rooms for d in hospital.doors] == [("Bedroom", "Corridor"), ("Corridor", "School")]
    beds = [f for f in hospital.furniture if f.kind == "bed"]
    assert len(beds) == 2
    assert all(hospital.room_at(b.center).name == "Bedroom" for b in beds)
    assert [hospital.room_at(f.center).name for f in hospital.furniture if f.kind == "desk"] == [
        "School"
    ]
    assert (hospital.robot.radius, hospital.robot.max_speed) == (0.18, 0.7)
    # the rooms are a few metres across, in a row along x
    for room in hospital.rooms:
        xs = [p[0] for p in room.polygon]
        assert 2.0 <= max(xs) - min(xs) <= 5.0
    # the play area is within the screen's reading distance of the bedroom spot
    spot = hospital.place("bedroom_spot")
    area = hospital.area("tom_play")
    assert all(((p[0] - spot[0]) ** 2 + (p[1] - spot[1]) ** 2) ** 0.5 < 2.5 for p in area)


def test_walls_have_gaps_at_the_doors(hospital: WorldConfig) -> None:
    import smtplan.sim.geometry as geo

    for door in hospital.doors:
        assert all(geo.segment_distance(door.at, a, b) > 0.4 for a, b in hospital.wall_segments)
    # the shared walls are listed once: 4 + 4 + 4 edges, less 2 shared, plus 2 door splits
    assert len(hospital.wall_segments) == 12


def test_the_nearest_room_of_a_point_outside_the_building(hospital: WorldConfig) -> None:
    assert hospital.room_at((-1.0, 2.0)) is None
    assert hospital.nearest_room((-1.0, 2.0)).name == "Bedroom"
    assert hospital.nearest_room((11.0, 2.0)).name == "School"
    assert hospital.nearest_room((5.0, 2.0)).name == "Corridor"


# --- a scenario's [sim] settings ------------------------------------------------------------

#: a valid value of every world setting, and what it changes
GOOD_SETTINGS = {
    "broken": (["display"], lambda c: c.broken == frozenset({"display"})),
    "wake_probability": (0.9, lambda c: c.john.wake_probability == 0.9),
    "john_wakes_at": (30_000, lambda c: c.john.wakes_at == 30_000),
    "predict_wake": (False, lambda c: c.john.predict_wake is False),
    "tom_reaction_ms": ([500, 600], lambda c: c.tom.reaction_ms == (500, 600)),
    "tom_start": ("corridor_wait", lambda c: c.tom.start == "corridor_wait"),
}


def test_every_world_setting_of_the_scenario_changes_the_world(hospital: WorldConfig) -> None:
    assert set(GOOD_SETTINGS) == set(WORLD_SETTINGS)
    for key, (value, changed) in GOOD_SETTINGS.items():
        config = apply_settings(hospital, settings(**{key: value}))
        assert changed(config), key
        assert not changed(hospital), key


def test_settings_apply_in_order_and_leave_the_rest(hospital: WorldConfig) -> None:
    config = apply_settings(hospital, settings(john_wakes_at=5, wake_probability=0.25))
    assert replace(config, john=hospital.john) == hospital
    assert (config.john.wakes_at, config.john.wake_probability) == (5, 0.25)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        (
            "broken",
            ("screen",),
            "unknown action 'screen' in 'sim.broken' (actions: display, escort, knock, move_to, "
            "say, wait)",
        ),
        (
            "broken",
            ("dispaly",),
            "unknown action 'dispaly' in 'sim.broken'; did you mean 'display'? "
            "(actions: display, escort, knock, move_to, say, wait)",
        ),
        (
            "tom_start",
            "roof",
            "unknown place 'roof' for 'sim.tom_start' (places: bedroom_spot, corridor_spot, "
            "corridor_wait, john_bed, robot_start, school_desk, school_spot, tom_start)",
        ),
    ],
)
def test_a_setting_the_world_contradicts_is_placed_in_the_scenario(
    hospital: WorldConfig, key: str, value: object, message: str
) -> None:
    where = SourcePos("trial.toml", 12, 1)
    with pytest.raises(WorldError) as info:
        apply_settings(hospital, [SimSetting(key, value, where)])
    assert str(info.value) == f"trial.toml:12:1: {message}"


def test_tom_who_starts_elsewhere_plays_there() -> None:
    world = SimWorld.load(seed=0, settings=settings(tom_start="corridor_wait"))
    world.advance_to(60_000)
    assert {s.room for s in world.trajectory() if s.body == "Tom"} == {"Corridor"}


def test_john_predict_wake_is_read_in_the_world_file(tmp_path: Path) -> None:
    # it was refused as "must be a non-empty string": the key is a switch
    text = MINIMAL + "\n[john]\npredict_wake = false\n"
    assert load_world_config(write(tmp_path, text)).john.predict_wake is False
    path = write(tmp_path, text.replace("predict_wake = false", 'predict_wake = "yes"'))
    with pytest.raises(WorldError) as info:
        load_world_config(path)
    assert str(info.value) == f"{path}:36:1: 'john.predict_wake' must be true or false, got 'yes'"
