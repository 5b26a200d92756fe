"""World files: the default world, a table of bad files with their messages, overrides."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import Role
from smtplan.ddl.model import Domain, Variable
from smtplan.sim.config import (
    OVERRIDE_KEYS,
    WorldConfig,
    apply_overrides,
    check_against_domain,
    default_world_path,
    load_world_config,
)
from smtplan.sim.world import SimWorld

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

MOVE = '{action = "move_to", room = "School"}'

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
    ("tom_start = [1, 1]", "tom_start = [1, 1", "22:1: invalid TOML: Unclosed array"),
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
        "18:1: 'tom.reaction_ms' must satisfy 0 <= lo <= hi, got [3000, 1000]",
    ),
    (
        "[places]",
        '[tom]\nstart = "attic"\n\n[places]',
        "18:1: unknown place 'attic' (places: bed_spot, corridor_wait, john_bed, robot_start, "
        "school_desk, school_spot, tom_start)",
    ),
    (
        "[places]",
        "[john]\nwake_probability = 1.5\n\n[places]",
        "18:1: 'john.wake_probability' must be between 0 and 1, got 1.5",
    ),
    ("[places]", "[world]\ndt_ms = 0\n\n[places]", "18:1: 'world.dt_ms' must be positive, got 0"),
    (
        "[places]",
        "[robto]\nspeed = 1\n\n[places]",
        "17:1: unknown key 'robto' (expected one of: world, room, door, wall, places, areas, "
        "furniture, robot, tom, john, escort, behaviours, sensors)",
    ),
    (
        "school_desk = [7, 1]\n",
        "",
        "1:1: [tom] needs 'seat': no place 'school_desk' in this world",
    ),
    (
        MOVE,
        '{action = "dance", room = "School"}',
        "30:1: unknown action 'dance' for RobotMoveTo::School "
        "(actions: display, escort, move_to, say)",
    ),
    (
        MOVE,
        '{action = "move_to", room = "Attic"}',
        "30:1: unknown room 'Attic' for RobotMoveTo::School (rooms: Bedroom, School)",
    ),
    (
        MOVE,
        '{action = "move_to", room = "School", speed = 2}',
        "30:1: unknown key 'speed' for action 'move_to' of RobotMoveTo::School (expected: room)",
    ),
    (MOVE, '{action = "say"}', "30:1: action 'say' of RobotMoveTo::School needs 'message'"),
    (
        MOVE,
        '{action = "say", message = "Hi", loudness = 2}',
        "30:1: 'loudness' of RobotMoveTo::School must be between 0 and 1, got 2",
    ),
    (
        MOVE,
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
        "33:1: unknown kind 'colour_of' for sensor ChildLocation (kinds: asleep, room_of)",
    ),
    (
        '{kind = "room_of", body = "Tom"}',
        '{kind = "asleep", body = "Tom"}',
        "33:1: sensor ChildLocation: only John sleeps, not Tom",
    ),
]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "world.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_minimal_world_is_good(tmp_path: Path) -> None:
    config = load_world_config(write(tmp_path, MINIMAL))
    assert [r.name for r in config.rooms] == ["Bedroom", "School"]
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


def test_overrides_change_the_world(hospital: WorldConfig) -> None:
    config = apply_overrides(
        hospital,
        {
            "broken": ["display"],
            "wake_probability": 0.9,
            "john_wakes_at": 30_000,
            "tom_reaction_ms": [500, 600],
            "tom_start": "corridor_wait",
        },
    )
    assert config.broken == frozenset({"display"})
    assert (config.john.wake_probability, config.john.wakes_at) == (0.9, 30_000)
    assert config.tom.reaction_ms == (500, 600)
    assert config.tom.start == "corridor_wait"
    assert set(OVERRIDE_KEYS) == {
        "broken",
        "wake_probability",
        "john_wakes_at",
        "predict_wake",
        "tom_reaction_ms",
        "tom_start",
    }


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (
            {"wake_prob": 1},
            "unknown [sim] key 'wake_prob' (expected one of: broken, john_wakes_at, "
            "predict_wake, tom_reaction_ms, tom_start, wake_probability)",
        ),
        (
            {"broken": ["screen"]},
            "'broken' must be a list of actions (display, escort, move_to, say), got ['screen']",
        ),
        ({"wake_probability": 2}, "'wake_probability' must be between 0 and 1, got 2"),
        ({"john_wakes_at": -5}, "'john_wakes_at' must be a time in ms (>= 0), got -5"),
        ({"predict_wake": 1}, "'predict_wake' must be true or false, got 1"),
        (
            {"tom_reaction_ms": [5, 1]},
            "'tom_reaction_ms' must be [lo, hi] ms with 0 <= lo <= hi, got [5, 1]",
        ),
        ({"tom_start": "roof"}, "unknown place 'roof' for 'tom_start' (places: "),
    ],
)
def test_bad_overrides_are_placed_in_the_scenario(overrides: dict, message: str) -> None:
    where = SourcePos("trial.toml", 12, 1)
    with pytest.raises(WorldError) as info:
        SimWorld.load(seed=0, overrides=overrides, locate=lambda parts: where)
    assert str(info.value).startswith(f"trial.toml:12:1: {message}")


def test_tom_who_starts_elsewhere_plays_there() -> None:
    world = SimWorld.load(seed=0, overrides={"tom_start": "corridor_wait"})
    world.advance_to(60_000)
    assert {s.room for s in world.trajectory() if s.body == "Tom"} == {"Corridor"}


def domain(**extra: Variable) -> Domain:
    variables = (
        Variable("ChildLocation", Role.SENSOR, ("Bedroom", "Corridor", "School")),
        Variable("OtherChild", Role.SENSOR, ("Sleeping", "None")),
        Variable("RobotInteraction", Role.ACTUATOR, ("FollowMe", "DisplayFollowMe", "Welcome")),
        Variable("RobotMoveTo", Role.ACTUATOR, ("School", "Bedroom")),
        Variable("EscortTo", Role.ACTUATOR, ("School",)),
        *extra.values(),
    )
    return Domain("Hospital", variables=variables)


def test_the_default_world_speaks_the_hospital_domain(hospital: WorldConfig) -> None:
    sensors = check_against_domain(hospital, domain())
    assert [s.name for s in sensors] == ["ChildLocation", "OtherChild"]


def line_of(text: str) -> int:
    """Return the line number of ``text`` at the start of a line of the default world."""
    lines = default_world_path().read_text(encoding="utf-8").splitlines()
    return next(n for n, line in enumerate(lines, start=1) if line.startswith(text))


def test_a_domain_behaviour_without_world_action_is_an_error(hospital: WorldConfig) -> None:
    dance = Variable("Dance", Role.ACTUATOR, ("Waltz",))
    with pytest.raises(WorldError) as info:
        check_against_domain(hospital, domain(dance=dance))
    assert str(info.value) == (
        f"{default_world_path()}:{line_of('[behaviours]')}:1: the domain's behaviour "
        "Dance::Waltz has no world action in [behaviours]"
    )


def test_a_sensor_value_outside_the_domain_is_an_error(hospital: WorldConfig) -> None:
    narrow = Domain("D", variables=(Variable("ChildLocation", Role.SENSOR, ("Bedroom", "School")),))
    with pytest.raises(WorldError) as info:
        SimWorld(hospital, seed=0, domain=narrow)
    assert str(info.value) == (
        f"{default_world_path()}:{line_of('ChildLocation =')}:1: sensor ChildLocation can read "
        "'Corridor', which is not one of the domain's values (Bedroom, School)"
    )
