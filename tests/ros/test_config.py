"""The ``[ros]`` table: defaults, every key, the mistakes with their exact messages, and how
each behaviour is dispatched (no ROS needed)."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.errors import ScenarioError
from smtplan.core.refs import ActivityRef
from smtplan.ros.config import (
    Dispatch,
    Route,
    SensorTopic,
    check_sensor_types,
    dispatch_table,
    read_ros_config,
)
from smtplan.scenario.loader import load_scenario

DOMAIN = Path(__file__).resolve().parents[2] / "domains" / "hospital.ddl"
HEAD = f'name = "t"\ndomain = "{DOMAIN}"\nhorizon = 600000\n'


def scenario(tmp_path: Path, ros: str = "") -> object:
    path = tmp_path / "s.toml"
    path.write_text(HEAD + ros, encoding="utf-8")
    return load_scenario(path)


def test_defaults_without_a_table(tmp_path: Path) -> None:
    cfg = read_ros_config(scenario(tmp_path))
    assert [(s.sensor, s.topic, s.type, s.field_path) for s in cfg.sensors] == [
        ("ChildLocation", "/smtplan/sensors/ChildLocation", "std_msgs/String", "data"),
        ("OtherChild", "/smtplan/sensors/OtherChild", "std_msgs/String", "data"),
    ]
    assert (cfg.move_base, cfg.behaviour_action, cfg.frame) == (
        "/move_base",
        "/smtplan/behaviour",
        "map",
    )
    assert (cfg.plan_topic, cfg.timelines_topic, cfg.odom_topic) == (
        "/smtplan/plan",
        "/smtplan/timelines",
        "/odom",
    )


def test_every_key(tmp_path: Path) -> None:
    cfg = read_ros_config(
        scenario(
            tmp_path,
            """
[ros]
frame = "world"
move_base = "robot/move_base"
behaviour_action = "/robot/behaviour"

[[ros.sensor]]
name = "ChildLocation"
topic = "/child/room"
type = "std_msgs/Int32"
values = { "0" = "Bedroom", "1" = "Corridor" }

[[ros.behaviour]]
name = "RobotMoveTo::Bedroom"
pose = [1.5, 2, 0.5]

[[ros.behaviour]]
name = "RobotInteraction::Welcome"
action = "behaviour"
arguments = { volume = 3, text = "hi" }
""",
        )
    )
    loc = cfg.sensor("ChildLocation")
    assert (loc.topic, loc.type) == ("/child/room", "std_msgs/Int32")
    assert loc.value(0) == "Bedroom" and loc.value(1) == "Corridor" and loc.value(2) == "2"
    assert loc.raw("Bedroom") == "0" and loc.raw("School") == "School"
    assert cfg.sensor("OtherChild").topic == "/smtplan/sensors/OtherChild"
    assert (cfg.frame, cfg.move_base, cfg.behaviour_action) == (
        "world",
        "robot/move_base",
        "/robot/behaviour",
    )
    bedroom = cfg.behaviour(ActivityRef("RobotMoveTo", "Bedroom"))
    assert bedroom is not None and bedroom.pose == (1.5, 2.0, 0.5) and bedroom.route is None
    welcome = cfg.behaviour(ActivityRef("RobotInteraction", "Welcome"))
    assert welcome is not None and welcome.route is Route.BEHAVIOUR
    assert welcome.arguments == ("volume=3", "text=hi")


def test_a_boolean_message_value_reads_as_toml_writes_it() -> None:
    spec = SensorTopic("OtherChild", "/t", "std_msgs/Bool", values=(("true", "Sleeping"),))
    assert spec.value(True) == "Sleeping" and spec.value(False) == "false"


S = '[[ros.sensor]]\nname = "ChildLocation"\n'
B = '[[ros.behaviour]]\nname = "RobotMoveTo::Bedroom"\n'

#: a mistake, its message, and the line:col it is placed at (the [ros] text starts on line 4)
BAD = [
    ('[ros]\ncolour = "x"\n', "unknown key 'colour' in [ros]", "5:1"),
    ('[ros]\nmove_base = "move base"\n', "'ros.move_base' must be a ROS name", "5:1"),
    (
        '[[ros.sensor]]\nname = "Tom"\n',
        "Tom is not a sensor of domain Hospital (sensors: ChildLocation, OtherChild)",
        "5:1",
    ),
    (S + S, "sensor ChildLocation has two [[ros.sensor]] entries", "7:1"),
    (S + "kind = 1\n", "unknown key 'kind' in a [[ros.sensor]]", "6:1"),
    (S + 'type = "String"\n', "'type' must be a message type package/Name, got 'String'", "6:1"),
    (
        S + 'field = "a..b"\n',
        "'field' must be a field name (a.b for a nested one), got 'a..b'",
        "6:1",
    ),
    (
        S + 'values = { k = "Kitchen" }\n',
        "ChildLocation has no value 'Kitchen' (its values: Bedroom, Corridor, School)",
        "6:12",
    ),
    (
        S + 'values = { a = "School", b = "School" }\n',
        "two message values stand for ChildLocation::School: say it once",
        "6:1",
    ),
    ('[[ros.behaviour]]\nname = "Dance::Now"\n', "Dance::Now is not a behaviour of domain", "5:1"),
    (B + B, "behaviour RobotMoveTo::Bedroom has two [[ros.behaviour]] entries", "7:1"),
    (
        B + 'action = "fly"\n',
        "'ros.behaviour.action' must be one of move_base, behaviour, got 'fly'",
        "6:1",
    ),
    (B + "pose = [1]\n", "'pose' must be [x, y] or [x, y, yaw], got [1]", "6:1"),
]


@pytest.mark.parametrize(("text", "message", "where"), BAD)
def test_mistakes_are_placed_at_their_key(
    tmp_path: Path, text: str, message: str, where: str
) -> None:
    s = scenario(tmp_path, text)
    with pytest.raises(ScenarioError) as err:
        read_ros_config(s)
    assert message in str(err.value)
    assert str(err.value).startswith(f"{tmp_path / 's.toml'}:{where}: ")


def test_dispatch_from_the_world(tmp_path: Path) -> None:
    cfg = read_ros_config(scenario(tmp_path))
    domain = scenario(tmp_path).domain
    actions = {"RobotMoveTo": "move_to", "EscortTo": "escort"}
    targets = {
        "RobotMoveTo::Bedroom": (2.2, 2.1),
        "RobotMoveTo::School": (8.2, 2.6),
        "EscortTo::School": (8.2, 2.6),
    }
    table = dispatch_table(
        cfg,
        domain,
        world_action=lambda ref: actions.get(ref.variable, "say"),
        world_target=lambda ref: targets.get(str(ref)),
    )
    assert table[ActivityRef("RobotMoveTo", "Bedroom")] == Dispatch(
        Route.MOVE_BASE, (2.2, 2.1, 0.0)
    )
    assert table[ActivityRef("EscortTo", "School")] == Dispatch(Route.BEHAVIOUR, (8.2, 2.6, 0.0))
    assert table[ActivityRef("RobotInteraction", "FollowMe")] == Dispatch(Route.BEHAVIOUR)


def test_a_navigation_without_a_target_is_refused(tmp_path: Path) -> None:
    s = scenario(
        tmp_path, '[[ros.behaviour]]\nname = "RobotMoveTo::School"\naction = "move_base"\n'
    )
    with pytest.raises(ScenarioError) as err:
        dispatch_table(read_ros_config(s), s.domain)
    assert str(err.value).endswith(
        ":5:1: RobotMoveTo::School goes to move_base but has no target: give it a pose in its "
        "[[ros.behaviour]] entry, or a world that places it ([sim])"
    )


def test_without_a_world_a_pose_makes_a_navigation(tmp_path: Path) -> None:
    s = scenario(tmp_path, '[[ros.behaviour]]\nname = "RobotMoveTo::School"\npose = [8, 2]\n')
    table = dispatch_table(read_ros_config(s), s.domain)
    assert table[ActivityRef("RobotMoveTo", "School")] == Dispatch(Route.MOVE_BASE, (8.0, 2.0, 0.0))
    assert table[ActivityRef("RobotMoveTo", "Bedroom")].route is Route.BEHAVIOUR


class _Msg:
    _type = "pkg/Msg"
    __slots__ = ("data", "inner")
    _slot_types = ("string", "pkg/Inner")


class _Inner:
    _type = "pkg/Inner"
    __slots__ = ("value",)
    _slot_types = ("int32",)


@pytest.mark.parametrize(
    ("type_", "field", "message"),
    [
        ("pkg/None", "data", "sensor ChildLocation: no message type pkg/None is installed here"),
        (
            "pkg/Msg",
            "value",
            "sensor ChildLocation: pkg/Msg has no field 'value' (fields: data, inner)",
        ),
        (
            "pkg/Msg",
            "data.x",
            "sensor ChildLocation: field 'data' of pkg/Msg is a string, not a message",
        ),
        (
            "pkg/Msg",
            "inner.other",
            "sensor ChildLocation: pkg/Inner has no field 'other' (fields: value)",
        ),
    ],
)
def test_sensor_types_checked_against_the_classes(
    tmp_path: Path, type_: str, field: str, message: str
) -> None:
    s = scenario(tmp_path, f'{S}type = "{type_}"\nfield = "{field}"\n')
    classes = {"pkg/Msg": _Msg, "pkg/Inner": _Inner, "std_msgs/String": _Msg}
    with pytest.raises(ScenarioError) as err:
        check_sensor_types(read_ros_config(s), classes.get)
    assert message in str(err.value)


def test_sensor_types_fine(tmp_path: Path) -> None:
    s = scenario(tmp_path, f'{S}type = "pkg/Msg"\nfield = "inner.value"\n')
    classes = {"pkg/Msg": _Msg, "pkg/Inner": _Inner, "std_msgs/String": _Msg}
    check_sensor_types(read_ros_config(s), classes.get)
