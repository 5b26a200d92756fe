"""A scenario's ``[ros]`` table: the topics, message fields and actions of the ROS nodes.

Every key is optional; without the table the nodes use the defaults::

    [ros]
    frame = "map"                          # the frame of targets and of the robot's pose
    move_base = "/move_base"               # the navigation action (move_base_msgs/MoveBase)
    behaviour_action = "/smtplan/behaviour"  # smtplan's behaviour action (smtplan_msgs/Behaviour)
    plan_topic = "/smtplan/plan"           # the current plan, latched (JSON in std_msgs/String)
    timelines_topic = "/smtplan/timelines" # the timelines so far, latched (likewise)
    odom_topic = "/odom"                   # the world node's odometry (nav_msgs/Odometry)

    [[ros.sensor]]                         # one entry per sensor of the domain (any left out:
    name = "ChildLocation"                 #   the defaults)
    topic = "/child/room"                  # default: /smtplan/sensors/<name>
    type = "std_msgs/String"               # the message type (default std_msgs/String)
    field = "data"                         # the field that holds the value, dotted (default data)
    values = { kitchen = "Bedroom" }       # the message's values (as text) to the domain's

    [[ros.behaviour]]                      # one entry per behaviour of the domain, if any
    name = "RobotMoveTo::Bedroom"
    action = "move_base"                   # move_base or behaviour
    pose = [2.2, 2.1, 0.0]                 # the target: x, y (m) and yaw (rad) in the frame
    arguments = { speed = "slow" }         # parameters of a behaviour goal (key=value)

Which behaviours are navigations: those whose ``action`` says so; without one, a behaviour
with a ``pose`` here, or whose world action (the ``[sim]`` world's binding) is ``move_to``.
Their target is the ``pose`` given here, else the world's place for them
(:meth:`smtplan.sim.world.SimWorld.target`): :func:`dispatch_table` decides both, once.

Mistakes are reported as scenario errors at their key; what only ROS can check (that a
message type exists, that it has the field) is checked by :func:`check_sensor_types` when the
node starts, placed at the key too.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from smtplan.core.errors import ScenarioError, SourcePos
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.toml import TomlTable
from smtplan.core.words import echo
from smtplan.ddl.model import Domain
from smtplan.scenario.model import Scenario

__all__ = [
    "SENSOR_TOPIC_PREFIX",
    "BehaviourSpec",
    "Dispatch",
    "Pose",
    "RosConfig",
    "Route",
    "SensorTopic",
    "check_sensor_types",
    "dispatch_table",
    "read_ros_config",
]

#: where a sensor's values are published by default (followed by the sensor's name)
SENSOR_TOPIC_PREFIX = "/smtplan/sensors/"

#: a target: x, y (m) and yaw (rad)
Pose = tuple[float, float, float]

_TOP = (
    "frame",
    "move_base",
    "behaviour_action",
    "plan_topic",
    "timelines_topic",
    "odom_topic",
    "sensor",
    "behaviour",
)
_SENSOR_KEYS = ("name", "topic", "type", "field", "values")
_BEHAVIOUR_KEYS = ("name", "action", "pose", "arguments")
_NAME = re.compile(r"^[~/]?[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")
_TYPE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*/[A-Za-z][A-Za-z0-9_]*$")
_FIELD = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


class Route(StrEnum):
    """How a behaviour is dispatched: a navigation goal or a goal of smtplan's action."""

    MOVE_BASE = "move_base"
    BEHAVIOUR = "behaviour"


@dataclass(frozen=True)
class SensorTopic:
    """Where a sensor's readings arrive and how its value is read from a message."""

    sensor: str
    topic: str
    type: str = "std_msgs/String"
    #: the field that holds the value (dotted for a nested one)
    field_path: str = "data"
    #: the message's values (as text) and the domain values they stand for
    values: tuple[tuple[str, str], ...] = ()
    pos: SourcePos | None = field(default=None, compare=False)

    def value(self, raw: object) -> str:
        """The domain value a message's field value stands for."""
        text = _text(raw)
        return dict(self.values).get(text, text)

    def raw(self, value: str) -> str:
        """The message's text for a domain value (the inverse of :meth:`value`)."""
        back = {v: k for k, v in self.values}
        return back.get(value, value)


@dataclass(frozen=True)
class BehaviourSpec:
    """A ``[[ros.behaviour]]`` entry: a behaviour's route, target and arguments, as given."""

    behaviour: ActivityRef
    route: Route | None = None
    pose: Pose | None = None
    arguments: tuple[str, ...] = ()
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Dispatch:
    """How one behaviour is dispatched: its route, its target (if any) and its arguments."""

    route: Route
    pose: Pose | None = None
    arguments: tuple[str, ...] = ()


@dataclass(frozen=True)
class RosConfig:
    """The ``[ros]`` table, checked against the domain (see the module docstring)."""

    sensors: tuple[SensorTopic, ...]
    behaviours: tuple[BehaviourSpec, ...] = ()
    frame: str = "map"
    move_base: str = "/move_base"
    behaviour_action: str = "/smtplan/behaviour"
    plan_topic: str = "/smtplan/plan"
    timelines_topic: str = "/smtplan/timelines"
    odom_topic: str = "/odom"

    def sensor(self, name: str) -> SensorTopic:
        """The topic of sensor ``name``."""
        return next(s for s in self.sensors if s.sensor == name)

    def behaviour(self, ref: ActivityRef) -> BehaviourSpec | None:
        """What the table says of behaviour ``ref`` (None: nothing)."""
        return next((b for b in self.behaviours if b.behaviour == ref), None)


def read_ros_config(scenario: Scenario) -> RosConfig:
    """Read and check the scenario's ``[ros]`` table (the defaults without one).

    Raises
    ------
    ScenarioError
        At the key of a mistake: an unknown key, a sensor or behaviour the domain does not
        have, a malformed topic, type or field, a value the sensor cannot take.
    """
    domain = scenario.domain
    table = scenario.ros
    if table is None:
        return RosConfig(tuple(_default_sensor(v.name) for v in _sensors(domain)))
    table.keys(_TOP)
    given: dict[str, SensorTopic] = {}
    for t in table.tables("sensor"):
        t.keys(_SENSOR_KEYS, where="a [[ros.sensor]]")
        name = t.string("name", nonempty=True)
        if domain.role(name) is not Role.SENSOR:
            raise t.error(
                f"{name} is not a sensor of domain {domain.name} "
                f"(sensors: {', '.join(v.name for v in _sensors(domain))})",
                "name",
            )
        if name in given:
            raise t.error(f"sensor {name} has two [[ros.sensor]] entries", "name")
        given[name] = _sensor(t, name, domain)
    sensors = tuple(given.get(v.name) or _default_sensor(v.name) for v in _sensors(domain))
    specs: list[BehaviourSpec] = []
    for t in table.tables("behaviour"):
        spec = _behaviour(t, domain)
        if any(b.behaviour == spec.behaviour for b in specs):
            raise t.error(f"behaviour {spec.behaviour} has two [[ros.behaviour]] entries", "name")
        specs.append(spec)
    return RosConfig(
        sensors,
        tuple(specs),
        frame=_name(table, "frame", "map", frame=True),
        move_base=_name(table, "move_base", "/move_base"),
        behaviour_action=_name(table, "behaviour_action", "/smtplan/behaviour"),
        plan_topic=_name(table, "plan_topic", "/smtplan/plan"),
        timelines_topic=_name(table, "timelines_topic", "/smtplan/timelines"),
        odom_topic=_name(table, "odom_topic", "/odom"),
    )


def _sensors(domain: Domain) -> list[Any]:
    return [v for v in domain.variables if v.role is Role.SENSOR]


def _default_sensor(name: str) -> SensorTopic:
    return SensorTopic(name, SENSOR_TOPIC_PREFIX + name)


def _name(t: TomlTable, key: str, default: str, *, frame: bool = False) -> str:
    """A ROS name (a topic, an action's namespace, a frame) at ``key``."""
    value = t.string(key, default, nonempty=True)
    if not _NAME.match(value.lstrip("/") if frame else value):
        what = "a frame id" if frame else "a ROS name (letters, digits, _ and /)"
        raise t.error(f"'{'.'.join(map(str, t.at(key)))}' must be {what}, got {echo(value)}", key)
    return value


def _sensor(t: TomlTable, name: str, domain: Domain) -> SensorTopic:
    type_ = t.string("type", "std_msgs/String")
    if not _TYPE.match(type_):
        raise t.error(f"'type' must be a message type package/Name, got {echo(type_)}", "type")
    field_ = t.string("field", "data")
    if not _FIELD.match(field_):
        raise t.error(
            f"'field' must be a field name (a.b for a nested one), got {echo(field_)}", "field"
        )
    values = t.table("values")
    allowed = domain.values_of(name)
    pairs = []
    for raw, value in values.items():
        value = values.string(raw)
        if allowed and value not in allowed:
            raise values.error(
                f"{name} has no value {value!r} (its values: {', '.join(allowed)})", raw
            )
        pairs.append((raw, value))
    targets = [v for _, v in pairs]
    for v in targets:
        if targets.count(v) > 1:
            raise t.error(f"two message values stand for {name}::{v}: say it once", "values")
    return SensorTopic(
        name,
        _name(t, "topic", SENSOR_TOPIC_PREFIX + name),
        type_,
        field_,
        tuple(pairs),
        t.pos("name"),
    )


def _behaviour(t: TomlTable, domain: Domain) -> BehaviourSpec:
    t.keys(_BEHAVIOUR_KEYS, where="a [[ros.behaviour]]")
    key = t.string("name", nonempty=True)
    try:
        ref = ActivityRef.parse(key)
    except ValueError:
        ref = None
    actuators = [
        str(ActivityRef(v.name, x))
        for v in domain.variables
        if v.role is Role.ACTUATOR
        for x in domain.values_of(v.name)
    ]
    if ref is None or str(ref) not in actuators:
        raise t.error(
            f"{key} is not a behaviour of domain {domain.name} "
            f"(behaviours: {', '.join(actuators)})",
            "name",
        )
    route = Route(t.choice("action", [r.value for r in Route])) if "action" in t else None
    pose: Pose | None = None
    if "pose" in t:
        raw = t.get("pose")
        ok = (
            isinstance(raw, list)
            and len(raw) in (2, 3)
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in raw)
        )
        if not ok:
            raise t.error(f"'pose' must be [x, y] or [x, y, yaw], got {echo(raw)}", "pose")
        pose = (float(raw[0]), float(raw[1]), float(raw[2]) if len(raw) == 3 else 0.0)
    args = t.table("arguments")
    arguments = tuple(f"{k}={_text(args.get(k))}" for k in args)
    return BehaviourSpec(ref, route, pose, arguments, t.pos("name"))


def _text(raw: object) -> str:
    """A message field's value as text (``true``/``false`` for booleans, as TOML writes them)."""
    if isinstance(raw, bool):
        return "true" if raw else "false"
    if isinstance(raw, bytes):
        return raw.decode("utf-8", "replace")
    return str(raw)


def dispatch_table(
    config: RosConfig,
    domain: Domain,
    *,
    world_action: Callable[[ActivityRef], str | None] | None = None,
    world_target: Callable[[ActivityRef], tuple[float, float] | None] | None = None,
) -> dict[ActivityRef, Dispatch]:
    """How every behaviour of the domain is dispatched (see the module docstring).

    ``world_action`` and ``world_target`` give a behaviour's world action and target in the
    scenario's simulated world (None: the scenario has no world).

    Raises
    ------
    ScenarioError
        A navigation without a target (at its ``[[ros.behaviour]]`` entry when it has one).
    """
    out: dict[ActivityRef, Dispatch] = {}
    for var in domain.variables:
        if var.role is not Role.ACTUATOR:
            continue
        for value in domain.values_of(var.name):
            ref = ActivityRef(var.name, value)
            spec = config.behaviour(ref) or BehaviourSpec(ref)
            action = world_action(ref) if world_action is not None else None
            pose = spec.pose
            if pose is None and world_target is not None:
                xy = world_target(ref)
                pose = (xy[0], xy[1], 0.0) if xy is not None else None
            route = spec.route
            if route is None:
                navigation = spec.pose is not None or action == "move_to"
                route = Route.MOVE_BASE if navigation else Route.BEHAVIOUR
            if route is Route.MOVE_BASE and pose is None:
                raise ScenarioError(
                    f"{ref} goes to move_base but has no target: give it a pose in its "
                    "[[ros.behaviour]] entry, or a world that places it ([sim])",
                    spec.pos,
                )
            out[ref] = Dispatch(route, pose, spec.arguments)
    return out


def check_sensor_types(config: RosConfig, resolve: Callable[[str], Any]) -> None:
    """Check that every sensor's message type exists and has its field.

    ``resolve`` gives the class of a message type (None: not installed here).

    Raises
    ------
    ScenarioError
        Placed at the sensor's table.
    """
    for s in config.sensors:
        current = resolve(s.type)
        if current is None:
            raise ScenarioError(
                f"sensor {s.sensor}: no message type {s.type} is installed here", s.pos
            )
        parts = s.field_path.split(".")
        for i, part in enumerate(parts):
            slots = list(getattr(current, "__slots__", ()))
            if part not in slots:
                raise ScenarioError(
                    f"sensor {s.sensor}: {current._type} has no field {part!r} "
                    f"(fields: {', '.join(slots) or 'none'})",
                    s.pos,
                )
            kind = current._slot_types[slots.index(part)]
            if i + 1 < len(parts):
                current = resolve(kind)
                if current is None:
                    raise ScenarioError(
                        f"sensor {s.sensor}: field {part!r} of {s.type} is a {kind}, not a message",
                        s.pos,
                    )
