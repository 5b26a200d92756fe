"""Read a world file (TOML) into a checked :class:`~smtplan.sim.layout.WorldConfig`.

A world file lays out the building (``[[room]]`` polygons named as the domain's values,
``[[door]]`` between rooms, extra ``[[wall]]`` obstacles that the navigation map does not know
about: a blocked doorway, a closed-off area), names ``[places]`` and ``[areas]``, draws
``[[furniture]]``, sets the bodies' parameters (``[robot]``, ``[escort]``, and the people the
world has, ``[world] people``: the follower ``[tom]`` and the resident ``[john]``) and the
world's own settings (``[world]``), and binds the domain's behaviours and sensors to world
actions and readings (``[behaviours]``, ``[sensors]``, see :mod:`smtplan.sim.binding`).
The default file, ``smtplan/data/hospital_world.toml``, is the paper's PEIS home (§4.2):
bedroom, corridor and schoolroom in a row.

Values are read with the one TOML reader (:class:`~smtplan.core.toml.TomlReader`); every
mistake is a :class:`~smtplan.core.errors.WorldError` placed at the key that causes it
(``file:line:col: message``).  A scenario's ``[sim]`` settings change a loaded world
(:func:`apply_settings`); a setting the world contradicts is placed in the scenario.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any

import smtplan.sim.geometry as geo
from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import ActivityRef
from smtplan.core.toml import TomlPath, TomlReader, TomlTable, load_toml
from smtplan.core.words import echo, suggest, word
from smtplan.scenario.simtable import SimSetting
from smtplan.sim.binding import (
    ACTIONS,
    RESIDENT_VALUES,
    SENSOR_KINDS,
    ActionSpec,
    Binding,
    WorldSensor,
)
from smtplan.sim.geometry import Point
from smtplan.sim.layout import (
    ROBOT,
    Door,
    EscortParams,
    Furniture,
    JohnParams,
    RobotParams,
    Room,
    TomParams,
    Wall,
    WorldConfig,
    room_containing,
)

__all__ = ["PEOPLE", "apply_settings", "default_world_path", "load_world_config"]

_TOP_KEYS = (
    "world",
    "room",
    "door",
    "wall",
    "places",
    "areas",
    "furniture",
    "robot",
    "tom",
    "john",
    "escort",
    "behaviours",
    "sensors",
)
_WORLD_INTEGERS = ("dt_ms", "record_period_ms", "stuck_timeout_ms")
_WORLD_NUMBERS = ("stuck_progress", "wall_thickness", "room_hysteresis", "door_approach")
#: the people a world may have, by the table that describes each: the follower, the resident
PEOPLE = ("tom", "john")


def default_world_path() -> Path:
    """Return the path of the default world file (the paper's three rooms)."""
    return Path(str(resources.files("smtplan") / "data" / "hospital_world.toml"))


def load_world_config(
    path: str | Path | None = None,
    *,
    settings: Iterable[SimSetting] = (),
    path_pos: SourcePos | None = None,
) -> WorldConfig:
    """Read and check a world file, then apply a scenario's ``[sim]`` settings.

    Parameters
    ----------
    path:
        The world file; None reads the default world (the paper's three rooms).
    settings:
        The world settings of a scenario's ``[sim]`` table (see :func:`apply_settings`).
    path_pos:
        Where ``path`` is written (a scenario's ``[sim] world``), to place a missing file.

    Raises
    ------
    WorldError
        If the file cannot be read, is not TOML, or describes an impossible world.
    """
    src = load_toml(
        path if path is not None else default_world_path(),
        WorldError,
        what="world file" if path_pos is not None else "file",
        pos=path_pos,
    )
    config = _read(TomlReader(src, WorldError, top="the world file"))
    return apply_settings(config, settings)


# --- messages -----------------------------------------------------------------------------


def _fmt(x: float) -> str:
    """Format a number for a message: no trailing zeros (``4``, ``0.25``)."""
    return f"{x:.3f}".rstrip("0").rstrip(".")


def _fmt_point(p: Point) -> str:
    return f"({_fmt(p[0])}, {_fmt(p[1])})"


# --- the file -----------------------------------------------------------------------------


def _read(r: TomlReader) -> WorldConfig:
    root = r.root
    root.keys(_TOP_KEYS)
    world = root.table("world")
    world.keys((*_WORLD_INTEGERS, *_WORLD_NUMBERS, "people"))
    people = _read_people(root)
    settings: dict[str, Any] = {}
    for key in _WORLD_INTEGERS:
        if key in world:
            settings[key] = world.integer(key, minimum=1, unit="ms")
    for key in _WORLD_NUMBERS:
        if key in world:
            settings[key] = world.number(key, positive=True)
    dt = settings.get("dt_ms", WorldConfig.dt_ms)
    if settings.get("record_period_ms", WorldConfig.record_period_ms) % dt:
        # samples are taken at multiples of the period, which steps must land on
        raise world.error(
            f"'world.record_period_ms' must be a multiple of dt_ms ({dt})", "record_period_ms"
        )

    rooms = _read_rooms(root)
    room_names = [room.name for room in rooms]
    places = _read_places(root, rooms)
    place_names = {name for name, _ in places}
    doors = _read_doors(root, rooms)
    for i, room in enumerate(rooms):
        if room.robot_spot not in place_names:
            raise r.error(
                ["room", i, "robot_spot"],
                f"robot spot of room {echo(room.name)} is {echo(room.robot_spot)}, "
                "which is not a place",
            )
        spot_room = room_containing(rooms, dict(places)[room.robot_spot])
        if spot_room is not room:
            raise r.error(
                ["room", i, "robot_spot"],
                f"robot spot {echo(room.robot_spot)} of room {echo(room.name)} is in room "
                f"{echo(spot_room.name) if spot_room else '?'}",
            )
    areas = _read_areas(root, rooms)
    walls = _read_walls(root)
    furniture = _read_furniture(root, rooms)
    robot = RobotParams(**_params(root, "robot", RobotParams(), place_names))
    tom = (
        TomParams(**_params(root, "tom", TomParams(), place_names, play_area={n for n, _ in areas}))
        if "tom" in people
        else None
    )
    john = (
        JohnParams(**_params(root, "john", JohnParams(), place_names)) if "john" in people else None
    )
    names = [ROBOT, *(p.name for p in (tom, john) if p is not None)]
    if len(set(names)) < len(names):
        last = "john" if john is not None else "tom"
        count = {2: "two", 3: "three"}[len(names)]
        raise r.error([last, "name"], f"the bodies need {count} different names, got {echo(names)}")
    escort = EscortParams(**_params(root, "escort", EscortParams(), set()))
    config = WorldConfig(
        source=r.src.path,
        rooms=rooms,
        doors=doors,
        places=places,
        areas=areas,
        walls=walls,
        furniture=furniture,
        robot=robot,
        tom=tom,
        john=john,
        escort=escort,
        **settings,
    )
    behaviours = _read_behaviours(root, config, room_names)
    sensors = _read_sensors(root, config)
    config = replace(config, binding=Binding(behaviours, sensors, r.pos(["behaviours"])))
    _check_clearance(r, config)
    return config


def _read_people(root: TomlTable) -> tuple[str, ...]:
    """Read ``[world] people``: which of the follower (``tom``) and the resident (``john``)
    the world has (default: both); a table describing a person the world lacks is an error."""
    world = root.table("world")
    if "people" not in world:
        return PEOPLE
    r = world.reader
    path = world.at("people")
    names = r.strings(world.get("people"), path)
    for name in names:
        if name not in PEOPLE:
            raise r.error(
                path,
                f"unknown person {echo(name)} in 'world.people'{suggest(name, PEOPLE)} "
                f"(people: {', '.join(PEOPLE)})",
            )
    if len(set(names)) < len(names):
        raise r.error(path, f"'world.people' names a person twice: {echo(list(names))}")
    for name in PEOPLE:
        if name not in names and name in root:
            raise root.error(
                f"[{name}] describes a person this world does not have: add {name!r} to "
                "[world] people, or remove the table",
                name,
            )
    return tuple(names)


def _polygon(r: TomlReader, value: object, path: TomlPath, what: str) -> tuple[Point, ...]:
    """Read a simple polygon of at least three points with an area."""
    points = r.points(value, path, name=what)
    if len(points) < 3:
        raise r.error(path, f"{what} has {len(points)} points; a polygon needs at least 3")
    if not geo.is_simple(points):
        raise r.error(path, f"{what} crosses itself")
    if abs(geo.polygon_area(points)) < 1e-9:
        raise r.error(path, f"{what} has no area")
    return points


def _read_rooms(root: TomlTable) -> tuple[Room, ...]:
    """Read the ``[[room]]`` tables: unique names, simple polygons that do not overlap."""
    raw = root.get("room")
    if not isinstance(raw, list) or not raw:
        raise root.error("a world needs at least one [[room]]", "room")
    rooms: list[Room] = []
    for t in root.tables("room"):
        t.keys(("name", "polygon", "robot_spot"))
        for key in ("name", "polygon", "robot_spot"):
            t.require(key)
        name = t.string("name", nonempty=True)
        if any(room.name == name for room in rooms):
            raise t.error(f"room {echo(name)} is defined twice", "name")
        poly = _polygon(
            t.reader, t.get("polygon"), t.at("polygon"), f"the polygon of room {echo(name)}"
        )
        spot = t.string("robot_spot", nonempty=True)  # checked once places exist
        room = Room(name, poly, spot, t.pos("name"))
        # overlapping rooms would make "the room Tom is in" ambiguous for the sensor
        for other in rooms:
            if _overlap(room.polygon, other.polygon):
                raise t.error(f"rooms {echo(other.name)} and {echo(name)} overlap", "polygon")
        rooms.append(room)
    return tuple(rooms)


def _overlap(a: Sequence[Point], b: Sequence[Point]) -> bool:
    """Tell whether two simple polygons share interior (sharing edges is fine)."""
    for p, q in geo.polygon_edges(a):
        for s, t in geo.polygon_edges(b):
            if geo.segments_cross(p, q, s, t):
                return True
    # no edges cross: they overlap if a point just inside one is inside the other; probe
    # vertices, centroids and edge midpoints nudged inwards (this catches rooms that
    # share a stretch of boundary and overlap beyond it)
    probes = [(geo.centroid(a), b), (geo.centroid(b), a)]
    probes += [(p, b) for p in a if geo.boundary_distance(p, b) > 1e-6]
    probes += [(p, a) for p in b if geo.boundary_distance(p, a) > 1e-6]
    probes += [(p, b) for p in _inner_midpoints(a)] + [(p, a) for p in _inner_midpoints(b)]
    return any(geo.point_in_polygon(p, other) for p, other in probes)


def _inner_midpoints(poly: Sequence[Point]) -> list[Point]:
    """Return each edge's midpoint moved 1 mm into the polygon."""
    sign = 1.0 if geo.polygon_area(poly) > 0 else -1.0
    out = []
    for (x1, y1), (x2, y2) in geo.polygon_edges(poly):
        length = math.hypot(x2 - x1, y2 - y1)
        nx, ny = -(y2 - y1) / length * sign, (x2 - x1) / length * sign
        out.append(((x1 + x2) / 2 + nx * 1e-3, (y1 + y2) / 2 + ny * 1e-3))
    return out


def _read_places(root: TomlTable, rooms: Sequence[Room]) -> tuple[tuple[str, Point], ...]:
    """Read ``[places]``: named points, each inside a room."""
    raw = root.table("places")
    places: list[tuple[str, Point]] = []
    for name in raw:
        p = raw.point(name)
        if room_containing(rooms, p) is None:
            raise raw.error(f"place {echo(name)} at {_fmt_point(p)} is outside every room", name)
        places.append((name, p))
    return tuple(places)


def _read_doors(root: TomlTable, rooms: Sequence[Room]) -> tuple[Door, ...]:
    """Read the ``[[door]]`` tables: two known rooms, a gap on an edge of each."""
    by_name = {room.name: room for room in rooms}
    doors: list[Door] = []
    for t in root.tables("door"):
        t.keys(("between", "at", "width"))
        for key in ("between", "at"):
            t.require(key)
        between = t.get("between")
        if (
            not isinstance(between, list)
            or len(between) != 2
            or not all(isinstance(v, str) for v in between)
        ):
            raise t.error(f"'door.between' must name two rooms, got {echo(between)}", "between")
        for name in between:
            if name not in by_name:
                raise t.error(
                    f"unknown room {echo(name)} (rooms: {', '.join(map(word, by_name))})", "between"
                )
        if between[0] == between[1]:
            raise t.error(f"a door needs two rooms, got {echo(between[0])} twice", "between")
        at = t.point("at")
        width = t.number("width", 0.9, positive=True)
        # the gap is cut out of both rooms' edges: it must fit on one edge of each, or a
        # sliver of wall would be left standing in the doorway
        for name in between:
            if not _on_edge(by_name[name].polygon, at, width):
                raise t.error(
                    f"door at {_fmt_point(at)} ({_fmt(width)} m wide) is not on a wall of "
                    f"room {echo(name)}",
                    "at",
                )
        doors.append(Door((between[0], between[1]), at, width, t.pos("at")))
    return tuple(doors)


def _on_edge(poly: Sequence[Point], at: Point, width: float) -> bool:
    """Tell whether a door of ``width`` centred at ``at`` fits on one edge of ``poly``."""
    for a, b in geo.polygon_edges(poly):
        if not geo.point_on_segment(at, a, b, tol=1e-6):
            continue
        # a door running past a corner would open into a third wall
        if math.dist(at, a) >= width / 2 - 1e-9 and math.dist(at, b) >= width / 2 - 1e-9:
            return True
    return False


def _read_areas(
    root: TomlTable, rooms: Sequence[Room]
) -> tuple[tuple[str, tuple[Point, ...]], ...]:
    """Read ``[areas]``: named polygons, each within one room (Tom's play area)."""
    raw = root.table("areas")
    areas: list[tuple[str, tuple[Point, ...]]] = []
    for name, value in raw.items():
        poly = _polygon(raw.reader, value, raw.at(name), f"area {echo(name)}")
        room = room_containing(rooms, geo.centroid(poly))
        # vertices may lie on the room's walls, but play points are drawn inside the room
        if room is None or not all(
            room.contains(p) or geo.boundary_distance(p, room.polygon) < 1e-6 for p in poly
        ):
            raise raw.error(f"area {echo(name)} is not inside one room", name)
        areas.append((name, poly))
    return tuple(areas)


def _read_walls(root: TomlTable) -> tuple[Wall, ...]:
    """Read the ``[[wall]]`` polylines (obstacles; they may stand anywhere)."""
    walls: list[Wall] = []
    for t in root.tables("wall"):
        t.keys(("points",))
        value = t.get("points")
        if not isinstance(value, list) or len(value) < 2:
            raise t.error("a wall needs 'points', at least two [x, y]", "points")
        walls.append(Wall(t.points("points"), t.pos("points")))
    return tuple(walls)


def _read_furniture(root: TomlTable, rooms: Sequence[Room]) -> tuple[Furniture, ...]:
    """Read the ``[[furniture]]`` rectangles (drawn only: bodies pass over them)."""
    out: list[Furniture] = []
    for t in root.tables("furniture"):
        t.keys(("name", "kind", "center", "size", "angle"))
        for key in ("name", "center", "size"):
            t.require(key)
        name = t.string("name", nonempty=True)
        center = t.point("center")
        if room_containing(rooms, center) is None:
            raise t.error(
                f"furniture {echo(name)} at {_fmt_point(center)} is outside every room", "center"
            )
        w, h = t.point("size")
        if w <= 0 or h <= 0:
            raise t.error(f"furniture {echo(name)} needs a positive size", "size")
        out.append(
            Furniture(
                name,
                t.string("kind", "furniture", nonempty=True),
                center,
                (w, h),
                t.number("angle", 0.0),
            )
        )
    return tuple(out)


def _place_ref(r: TomlReader, path: TomlPath, value: object, places: Iterable[str]) -> str:
    """Read the name of a place that must exist."""
    name = r.string(value, path, nonempty=True)
    if name not in places:
        raise r.error(
            path,
            f"unknown place {echo(name)} for {r.key_name(path)}{suggest(name, places)} "
            f"(places: {', '.join(map(word, sorted(places)))})",
        )
    return name


def _params(
    root: TomlTable, table: str, default: Any, places: set[str], **refs: set[str]
) -> dict[str, Any]:
    """Read a parameter table into keyword arguments for ``type(default)``.

    Each key's type comes from the default: booleans are switches, floats must be positive
    (sizes, speeds, distances), integers are positive milliseconds, pairs are ``[lo, hi]``
    ranges of milliseconds, strings are names (places, or the areas in ``refs``).  The
    heading, the viewing angle, the wake probability and ``wakes_at`` are checked apart.
    """
    raw = root.table(table)
    r = raw.reader
    fields = list(type(default).__dataclass_fields__)
    raw.keys(fields)
    out: dict[str, Any] = {}
    for key, value in raw.items():
        path = raw.at(key)
        current = getattr(default, key)
        if key == "heading":
            out[key] = r.number(value, path)
        elif key == "wake_probability":
            out[key] = r.number(value, path, unit_interval=True)
        elif key == "view_angle":
            angle = r.number(value, path, positive=True)
            if angle > 180:
                raise r.error(
                    path, f"{r.key_name(path)} is a half-angle, at most 180, got {echo(value)}"
                )
            out[key] = angle
        elif key == "wakes_at":
            out[key] = r.integer(value, path, unit="ms")
        elif isinstance(current, bool):
            out[key] = r.boolean(value, path)
        elif isinstance(current, tuple):
            out[key] = r.ms_range(value, path)
        elif isinstance(current, int):
            out[key] = r.integer(value, path, minimum=1, unit="ms")
        elif isinstance(current, float):
            out[key] = r.number(value, path, positive=True)
        elif key in refs:
            name = r.string(value, path, nonempty=True)
            if name not in refs[key]:
                raise r.error(
                    path,
                    f"unknown area {echo(name)} "
                    f"(areas: {', '.join(map(word, sorted(refs[key]))) or 'none'})",
                )
            out[key] = name
        elif key in ("name", "come_message"):
            out[key] = r.string(value, path, nonempty=True)
        else:
            out[key] = _place_ref(r, path, value, places)
    # the defaults name places of the default world: a world without them must say so
    for key in fields:
        value = out.get(key, getattr(default, key))
        if key in refs and value not in refs[key]:
            raise raw.error(f"[{table}] needs {echo(key)}: no area {echo(value)} in this world")
        if key in ("start", "wait_place", "seat", "bed") and value not in places:
            raise raw.error(f"[{table}] needs {echo(key)}: no place {echo(value)} in this world")
    return out


# --- the binding --------------------------------------------------------------------------


def _read_behaviours(
    root: TomlTable, config: WorldConfig, rooms: Sequence[str]
) -> tuple[tuple[str, ActionSpec], ...]:
    """Read ``[behaviours]``: ``"Var::Value" = {action = ..., ...}`` per domain behaviour."""
    raw = root.table("behaviours")
    r = raw.reader
    out: list[tuple[str, ActionSpec]] = []
    for key, value in raw.items():
        path = raw.at(key)
        try:
            ref = ActivityRef.parse(key)
        except ValueError:
            raise r.error(path, f"behaviour {echo(key)} is not written Variable::Value") from None
        entry = r.table(value, path, name=f"behaviour {word(str(ref))}")
        action = _variant(entry, path, "action", ACTIONS, str(ref))
        entry.keys(("action", *ACTIONS[action]), where=f"action {echo(action)} of {word(str(ref))}")
        spec = _read_action(r, path, ref, action, entry, config, rooms)
        # keyed by the normalised text, which is how dispatched ActivityRefs print
        out.append((str(ref), spec))
    return tuple(out)


def _variant(
    entry: TomlTable, path: TomlPath, key: str, variants: Mapping[str, object], what: str
) -> str:
    """Read the key that says what an entry is (a behaviour's action, a sensor's kind)."""
    value = entry.get(key)
    if not isinstance(value, str) or value not in variants:
        got = f"no {key}" if value is None else f"unknown {key} {echo(value)}"
        raise entry.reader.error(path, f"{got} for {what} ({key}s: {', '.join(sorted(variants))})")
    assert isinstance(value, str)
    return value


def _read_action(
    r: TomlReader,
    path: TomlPath,
    ref: ActivityRef,
    action: str,
    entry: TomlTable,
    config: WorldConfig,
    rooms: Sequence[str],
) -> ActionSpec:
    """Read one behaviour's action parameters (the keys were checked by the caller)."""

    def need(key: str) -> Any:
        if key not in entry:
            raise r.error(path, f"action {echo(action)} of {word(str(ref))} needs {echo(key)}")
        return entry.get(key)

    def room_key() -> str:
        room = need("room")
        if room not in rooms:
            raise r.error(
                path,
                f"unknown room {echo(room)} for {word(str(ref))} "
                f"(rooms: {', '.join(map(word, rooms))})",
            )
        return str(room)

    def duration() -> int | None:
        if "duration_ms" not in entry:
            return None
        return r.integer(
            entry.get("duration_ms"),
            path,
            minimum=1,
            unit="ms",
            name=f"'duration_ms' of {word(str(ref))}",
        )

    def loudness(default: float) -> float:
        return r.number(
            entry.get("loudness", default),
            path,
            unit_interval=True,
            name=f"'loudness' of {word(str(ref))}",
        )

    pos = r.pos(path)
    if action == "move_to":
        if ("room" in entry) == ("place" in entry):
            raise r.error(path, f"action 'move_to' of {ref} needs either 'room' or 'place'")
        if "place" in entry:
            place = _place_ref(r, path, entry.get("place"), config.place_names)
            return ActionSpec(action, place=place, pos=pos)
        return ActionSpec(action, room=room_key(), pos=pos)
    if action == "escort":
        room = room_key()
        if config.tom is None:
            raise r.error(
                path, f"{ref} escorts a follower, but this world has none (see [world] people)"
            )
        child = entry.get("child", config.tom.name)
        if child != config.tom.name:
            raise r.error(
                path,
                f"{word(str(ref))} escorts {echo(child)}, "
                f"but only {word(config.tom.name)} follows the robot",
            )
        return ActionSpec(action, room=room, child=str(child), pos=pos)
    if action == "knock":
        room = room_key()
        if not config.doors_of(room):
            raise r.error(path, f"{ref} knocks at a door of {room}, which has none")
        reach = r.number(entry.get("reach", 1.0), path, positive=True, name=f"'reach' of {ref}")
        return ActionSpec(
            action,
            room=room,
            loudness=loudness(0.3),
            duration_ms=duration(),
            reach=reach,
            pos=pos,
        )
    if action == "wait":
        return ActionSpec(action, duration_ms=duration(), pos=pos)
    message = r.string(
        need("message"), path, nonempty=True, name=f"the message of {word(str(ref))}"
    )
    return ActionSpec(
        action,
        message=message,
        loudness=loudness(1.0) if action == "say" else 0.0,
        duration_ms=duration(),
        pos=pos,
    )


def _read_sensors(root: TomlTable, config: WorldConfig) -> tuple[WorldSensor, ...]:
    """Read ``[sensors]``: what each world sensor reads, and of which body."""
    raw = root.table("sensors")
    r = raw.reader
    bodies = config.body_names
    out: list[WorldSensor] = []
    for name, value in raw.items():
        path = raw.at(name)
        entry = r.table(value, path, name=f"sensor {word(name)}")
        kind = _variant(entry, path, "kind", SENSOR_KINDS, f"sensor {word(name)}")
        entry.keys(("kind", *SENSOR_KINDS[kind]), where=f"sensor {word(name)} of kind {echo(kind)}")
        body = entry.get("body")
        if body not in bodies:
            raise r.error(
                path,
                f"sensor {word(name)} reads unknown body {echo(body)} "
                f"(bodies: {', '.join(map(word, bodies))})",
            )
        optional = r.boolean(
            entry.get("optional", False), path, name=f"'optional' of sensor {word(name)}"
        )
        pos = r.pos(path)
        if kind in RESIDENT_VALUES:
            # only the resident rests; the follower and the robot are never disturbed
            resident = config.john.name if config.john is not None else None
            if body != resident:
                does = "sleeps" if kind == "asleep" else "can be disturbed"
                who = f"only {word(resident)} {does}" if resident else "this world has no resident"
                raise r.error(path, f"sensor {word(name)}: {who}, not {word(str(body))}")
            resting_key, disturbed_key = SENSOR_KINDS[kind][1:3]
            default = RESIDENT_VALUES[kind]
            resting = entry.get(resting_key, default[0])
            disturbed = entry.get(disturbed_key, default[1])
            if not (
                isinstance(resting, str) and isinstance(disturbed, str) and resting and disturbed
            ):
                raise r.error(
                    path,
                    f"sensor {word(name)}: '{resting_key}' and '{disturbed_key}' must be values "
                    "(strings)",
                )
            if resting == disturbed:
                raise r.error(
                    path,
                    f"sensor {word(name)}: '{resting_key}' and '{disturbed_key}' are both "
                    f"{echo(resting)}",
                )
            out.append(WorldSensor(name, kind, body, resting, disturbed, optional, pos))
        else:
            out.append(WorldSensor(name, kind, body, optional=optional, pos=pos))
    return tuple(out)


def _check_clearance(r: TomlReader, config: WorldConfig) -> None:
    """Check that the robot fits through every door and stands clear of walls at its spots."""
    # the door jambs are wall segments with half the thickness as radius, on both sides
    need = 2 * config.robot.radius + config.wall_thickness
    for i, door in enumerate(config.doors):
        if door.width < need:
            raise r.error(
                ["door", i, "width"],
                f"door {door.name} is {_fmt(door.width)} m wide, too narrow for the robot "
                f"(it needs {_fmt(need)} m)",
            )
    clear = config.robot.radius + config.wall_thickness / 2
    for i, room in enumerate(config.rooms):
        spot = config.place(room.robot_spot)
        if geo.boundary_distance(spot, room.polygon) < clear:
            raise r.error(
                ["room", i, "robot_spot"],
                f"robot spot {echo(room.robot_spot)} is closer to a wall of {echo(room.name)} "
                "than the "
                f"robot's radius",
            )
    # a place the robot drives to must leave it room, as a robot spot does
    for key, spec in config.binding.behaviours:
        if spec.place is None:
            continue
        p = config.place(spec.place)
        room = config.nearest_room(p)
        if geo.boundary_distance(p, room.polygon) < clear:
            raise r.error(
                ["behaviours", key],
                f"place '{spec.place}' of {key} is closer to a wall of '{room.name}' than the "
                "robot's radius",
            )


# --- a scenario's [sim] settings ------------------------------------------------------------


def apply_settings(config: WorldConfig, settings: Iterable[SimSetting]) -> WorldConfig:
    """Return the world changed by a scenario's ``[sim]`` settings (checked for their types).

    ``broken`` (world actions that fail at once), ``wake_probability`` (John's, per loud
    behaviour in his room, scaled by its loudness), ``john_wakes_at`` (ms: John wakes by
    himself then; 0 means he is awake from the start), ``predict_wake`` (whether the sleep
    sensor announces that time as the reading's expected end), ``tom_reaction_ms`` (Tom's
    reaction delay) and ``tom_start`` (a place).

    Raises
    ------
    WorldError
        For a value this world contradicts (an action or a place it does not have), placed
        at the setting in the scenario.
    """
    for setting in settings:
        config = _APPLY[setting.key](config, setting)
    return config


def _broken(config: WorldConfig, s: SimSetting) -> WorldConfig:
    assert isinstance(s.value, tuple)
    for name in s.value:
        if name not in ACTIONS:
            raise WorldError(
                f"unknown action {echo(name)} in 'sim.broken'{suggest(str(name), ACTIONS)} "
                f"(actions: {', '.join(sorted(ACTIONS))})",
                s.pos,
            )
    return replace(config, broken=frozenset(str(name) for name in s.value))


def _resident(config: WorldConfig, s: SimSetting) -> JohnParams:
    if config.john is None:
        raise WorldError(f"'sim.{s.key}': this world has no resident ([john])", s.pos)
    return config.john


def _follower(config: WorldConfig, s: SimSetting) -> TomParams:
    if config.tom is None:
        raise WorldError(f"'sim.{s.key}': this world has no follower ([tom])", s.pos)
    return config.tom


def _wake_probability(config: WorldConfig, s: SimSetting) -> WorldConfig:
    assert isinstance(s.value, float)
    return replace(config, john=replace(_resident(config, s), wake_probability=s.value))


def _john_wakes_at(config: WorldConfig, s: SimSetting) -> WorldConfig:
    assert isinstance(s.value, int)
    return replace(config, john=replace(_resident(config, s), wakes_at=s.value))


def _predict_wake(config: WorldConfig, s: SimSetting) -> WorldConfig:
    assert isinstance(s.value, bool)
    return replace(config, john=replace(_resident(config, s), predict_wake=s.value))


def _tom_reaction(config: WorldConfig, s: SimSetting) -> WorldConfig:
    assert isinstance(s.value, tuple)
    lo, hi = s.value
    assert isinstance(lo, int) and isinstance(hi, int)
    return replace(config, tom=replace(_follower(config, s), reaction_ms=(lo, hi)))


def _tom_start(config: WorldConfig, s: SimSetting) -> WorldConfig:
    assert isinstance(s.value, str)
    tom = _follower(config, s)
    places = config.place_names
    if s.value not in places:
        raise WorldError(
            f"unknown place {echo(s.value)} for 'sim.tom_start'{suggest(s.value, places)} "
            f"(places: {', '.join(map(word, sorted(places)))})",
            s.pos,
        )
    return replace(config, tom=replace(tom, start=s.value))


#: how each world setting of ``[sim]`` changes a world (every key of the scenario's schema)
_APPLY = {
    "broken": _broken,
    "wake_probability": _wake_probability,
    "john_wakes_at": _john_wakes_at,
    "predict_wake": _predict_wake,
    "tom_reaction_ms": _tom_reaction,
    "tom_start": _tom_start,
}
