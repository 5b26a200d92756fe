"""The simulated world's description, read from a TOML file and checked with positions.

A world file lays out the building (rooms as polygons named as the domain's values, doors
between rooms, extra walls), names places and areas, sets the bodies' parameters and maps the
domain's behaviours and sensors to world actions and readings.  The default file,
``smtplan/data/hospital_world.toml``, is the paper's PEIS home (§4.2): bedroom, corridor and
schoolroom in a row.  Every mistake is a :class:`~smtplan.core.errors.WorldError` placed at the key
that causes it (``file:line:col: message``).

Walls are not written out: every edge of every room is a wall, except the gaps that the doors
cut into it, so a door must lie on an edge of both its rooms.  ``[[wall]]`` adds obstacles
that the navigation map does not know about (a blocked doorway, a closed-off area).

A scenario's ``[sim]`` table changes a few settings of a loaded world; see
:func:`apply_overrides` for its keys.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import smtplan.sim.geometry as geo
from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.toml import TomlSource, load_toml
from smtplan.ddl.model import Domain
from smtplan.sim.geometry import Point

__all__ = [
    "ACTIONS",
    "OVERRIDE_KEYS",
    "ROBOT",
    "SENSOR_KINDS",
    "ActionSpec",
    "Door",
    "EscortParams",
    "Furniture",
    "JohnParams",
    "Locate",
    "RobotParams",
    "Room",
    "SensorSpec",
    "TomParams",
    "Wall",
    "WorldConfig",
    "apply_overrides",
    "check_against_domain",
    "default_world_path",
    "load_world_config",
]

#: the world actions a behaviour can map to, with the keys each one accepts
ACTIONS: dict[str, tuple[str, ...]] = {
    "display": ("message", "duration_ms"),
    "escort": ("room", "child"),
    "move_to": ("room",),
    "say": ("message", "loudness", "duration_ms"),
}

#: the kinds of sensor the world can read, with the keys each one accepts
SENSOR_KINDS: dict[str, tuple[str, ...]] = {
    "asleep": ("body", "asleep", "awake", "optional"),
    "room_of": ("body", "optional"),
}

#: the keys a scenario's ``[sim]`` table may set
OVERRIDE_KEYS = (
    "broken",
    "john_wakes_at",
    "predict_wake",
    "tom_reaction_ms",
    "tom_start",
    "wake_probability",
)

#: name of the robot's body in sensors, trajectories and events
ROBOT = "robot"

Locate = Callable[[Sequence[str | int]], SourcePos | None]


def default_world_path() -> Path:
    """Return the path of the default world file (the paper's three rooms)."""
    return Path(str(resources.files("smtplan") / "data" / "hospital_world.toml"))


# --- the model ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Room:
    """A room: a simple polygon (metres) and the place where the robot stands in it."""

    name: str
    polygon: tuple[Point, ...]
    robot_spot: str
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    @cached_property
    def convex(self) -> bool:
        return geo.is_convex(self.polygon)

    def contains(self, p: Point) -> bool:
        """Tell whether ``p`` is inside the room (the boundary is ambiguous)."""
        return geo.point_in_polygon(p, self.polygon)

    def depth(self, p: Point) -> float:
        """Return how far inside the room ``p`` is (negative outside)."""
        d = geo.boundary_distance(p, self.polygon)
        return d if self.contains(p) else -d


@dataclass(frozen=True)
class Door:
    """A doorway of ``width`` metres centred at ``at``, on the wall between two rooms."""

    rooms: tuple[str, str]
    at: Point
    width: float
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        return f"{self.rooms[0]}-{self.rooms[1]}"


@dataclass(frozen=True)
class Wall:
    """An extra wall: a polyline of static segments the navigation map does not know."""

    points: tuple[Point, ...]
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Furniture:
    """A piece of furniture, drawn on the map only (bodies pass over it)."""

    name: str
    kind: str
    center: Point
    size: tuple[float, float]
    angle: float = 0.0


@dataclass(frozen=True)
class RobotParams:
    """The robot (a Turtlebot 2 by default): body, speeds, screen and interaction times.

    ``turn_rate`` is in rad/s, ``heading`` (start) and ``view_angle`` (the half-angle of the
    cone from which its screen can be read) in degrees, distances in metres.
    """

    radius: float = 0.18
    mass: float = 6.3
    max_speed: float = 0.7
    turn_rate: float = 2.0
    start: str = "robot_start"
    heading: float = 0.0
    view_distance: float = 2.5
    view_angle: float = 45.0
    speaking_ms: int = 1500
    display_ms: int = 2000
    arrive_tolerance: float = 0.05


@dataclass(frozen=True)
class TomParams:
    """The child of interest: where he plays, how he reacts, where he waits and sits."""

    name: str = "Tom"
    radius: float = 0.15
    mass: float = 25.0
    start: str = "tom_start"
    play_area: str = "tom_play"
    play_speed: float = 0.4
    walk_speed: float = 0.9
    pause_ms: tuple[int, int] = (1000, 4000)
    reaction_ms: tuple[int, int] = (1000, 3000)
    wait_place: str = "corridor_wait"
    seat: str = "school_desk"
    follow_distance: float = 0.8
    come_message: str = "FollowMe"
    wander_radius: float = 1.0


@dataclass(frozen=True)
class JohnParams:
    """The roommate who sleeps in his bed; ``wakes_at`` (ms) makes him wake by himself."""

    name: str = "John"
    radius: float = 0.15
    mass: float = 25.0
    bed: str = "john_bed"
    wake_probability: float = 0.5
    wakes_at: int | None = None
    #: whether the sensor announces ``wakes_at`` as the Sleeping reading's expected end
    predict_wake: bool = True
    #: how long a sound takes to wake him (ms)
    wake_delay_ms: int = 500


@dataclass(frozen=True)
class EscortParams:
    """Distances (metres) and the time bound of the escort behaviour.

    The robot first approaches the child until it is within ``join_distance``; while leading
    it stops whenever he is more than ``wait_distance`` behind, and it gives up when he has
    been more than ``lost_distance`` away for ``lost_ms``.
    """

    join_distance: float = 1.2
    wait_distance: float = 2.0
    lost_distance: float = 3.5
    lost_ms: int = 10000


@dataclass(frozen=True)
class ActionSpec:
    """The world action a domain behaviour maps to, with its parameters."""

    action: str
    room: str | None = None
    message: str | None = None
    loudness: float = 0.0
    duration_ms: int | None = None
    child: str | None = None
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class SensorSpec:
    """A sensor read from the world: the room a body is in, or whether a child is asleep.

    An ``optional`` sensor is reported only when the domain declares it.
    """

    name: str
    kind: str
    body: str
    asleep: str = "Sleeping"
    awake: str = "None"
    optional: bool = False
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class WorldConfig:
    """A whole world, as read from its file (and changed by a scenario's overrides)."""

    source: str
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    places: tuple[tuple[str, Point], ...]
    areas: tuple[tuple[str, tuple[Point, ...]], ...]
    behaviours: tuple[tuple[str, ActionSpec], ...]
    sensors: tuple[SensorSpec, ...]
    walls: tuple[Wall, ...] = ()
    furniture: tuple[Furniture, ...] = ()
    robot: RobotParams = RobotParams()
    tom: TomParams = TomParams()
    john: JohnParams = JohnParams()
    escort: EscortParams = EscortParams()
    dt_ms: int = 20
    record_period_ms: int = 200
    stuck_timeout_ms: int = 10000
    stuck_progress: float = 0.05
    wall_thickness: float = 0.06
    room_hysteresis: float = 0.1
    door_approach: float = 0.35
    broken: frozenset[str] = frozenset()
    behaviours_pos: SourcePos | None = field(default=None, compare=False, repr=False)

    @cached_property
    def _places(self) -> dict[str, Point]:
        return dict(self.places)

    @cached_property
    def _areas(self) -> dict[str, tuple[Point, ...]]:
        return dict(self.areas)

    @cached_property
    def _rooms(self) -> dict[str, Room]:
        return {r.name: r for r in self.rooms}

    @cached_property
    def _behaviours(self) -> dict[str, ActionSpec]:
        return dict(self.behaviours)

    def place(self, name: str) -> Point:
        """Return the coordinates of a named place (KeyError if there is none)."""
        return self._places[name]

    def area(self, name: str) -> tuple[Point, ...]:
        """Return the polygon of a named area (KeyError if there is none)."""
        return self._areas[name]

    def room(self, name: str) -> Room:
        """Return the room called ``name`` (KeyError if there is none)."""
        return self._rooms[name]

    def room_at(self, p: Point) -> Room | None:
        """Return the room containing ``p``, or None outside the building."""
        for room in self.rooms:
            if room.contains(p):
                return room
        return None

    def action(self, behaviour: ActivityRef | str) -> ActionSpec | None:
        """Return the world action of a domain behaviour (``Var::Value``), or None."""
        return self._behaviours.get(str(behaviour))

    @property
    def body_names(self) -> tuple[str, str, str]:
        """Names of the robot's and the children's bodies, in recording order."""
        return (ROBOT, self.tom.name, self.john.name)

    @cached_property
    def door_gaps(self) -> tuple[tuple[Point, Point], ...]:
        """Return each door's opening as a segment on its wall, in door order."""
        gaps = []
        for door in self.doors:
            a, b = _edge_at(self.room(door.rooms[0]).polygon, door.at)
            length = math.dist(a, b)
            ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
            half = door.width / 2
            gaps.append(
                (
                    (door.at[0] - ux * half, door.at[1] - uy * half),
                    (door.at[0] + ux * half, door.at[1] + uy * half),
                )
            )
        return tuple(gaps)

    @cached_property
    def wall_segments(self) -> tuple[tuple[Point, Point], ...]:
        """Return every wall as a segment: room edges less the door gaps, then extra walls.

        An edge shared by two rooms is listed once.
        """
        out: list[tuple[Point, Point]] = []
        seen: set[tuple[Point, Point]] = set()
        for room in self.rooms:
            for a, b in geo.polygon_edges(room.polygon):
                for seg in _cut_doors(a, b, self.doors):
                    key = _segment_key(*seg)
                    if key not in seen:
                        seen.add(key)
                        out.append(seg)
        for wall in self.walls:
            out.extend(zip(wall.points, wall.points[1:], strict=False))
        return tuple(out)


def _edge_at(poly: Sequence[Point], p: Point) -> tuple[Point, Point]:
    """Return the polygon edge that ``p`` lies on (the nearest one)."""
    return min(geo.polygon_edges(poly), key=lambda e: geo.segment_distance(p, *e))


def _cut_doors(a: Point, b: Point, doors: Sequence[Door]) -> list[tuple[Point, Point]]:
    """Return the pieces of the wall ``a``-``b`` left after cutting out the doors on it."""
    length = math.dist(a, b)
    cuts: list[tuple[float, float]] = []
    for door in doors:
        if geo.point_on_segment(door.at, a, b, tol=1e-6):
            t = math.dist(a, door.at) / length
            half = door.width / 2 / length
            cuts.append((t - half, t + half))
    pieces: list[tuple[Point, Point]] = []
    start = 0.0
    for lo, hi in sorted(cuts):
        if lo > start + 1e-9:
            pieces.append((start, lo))
        start = max(start, hi)
    if start < 1.0 - 1e-9:
        pieces.append((start, 1.0))

    def at(t: float) -> Point:
        return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)

    return [(at(lo), at(hi)) for lo, hi in pieces]


def _segment_key(a: Point, b: Point) -> tuple[Point, Point]:
    """Return an orientation-free, rounded key of a segment, to list shared walls once."""
    ra = (round(a[0], 6), round(a[1], 6))
    rb = (round(b[0], 6), round(b[1], 6))
    return (ra, rb) if ra <= rb else (rb, ra)


# --- reading ------------------------------------------------------------------------------


def _fmt(x: float) -> str:
    """Format a number for a message: no trailing zeros (``4``, ``0.25``)."""
    return f"{x:.3f}".rstrip("0").rstrip(".")


def _fmt_point(p: Point) -> str:
    return f"({_fmt(p[0])}, {_fmt(p[1])})"


def _is_number(v: object) -> bool:
    # bool is an int in Python, but ``speed = true`` is a mistake, not a number
    return isinstance(v, int | float) and not isinstance(v, bool)


class _Reader:
    """Read typed values out of a TOML source, raising positioned WorldErrors."""

    def __init__(self, src: TomlSource) -> None:
        self.src = src

    def pos(self, path: Sequence[str | int]) -> SourcePos:
        """Place ``path``: the key where it is written, else its table's header."""
        found = self.src.locate(list(path))
        if (found.line, found.col) == (1, 1):
            # not a key: a table ([robot], [[room]] number i) is placed at its header
            header = self.src.locate([*path, "\0"])
            if (header.line, header.col) != (1, 1):
                return header
        return found

    def error(self, path: Sequence[str | int], message: str) -> WorldError:
        return WorldError(message, self.pos(path))

    def table(self, path: Sequence[str | int], value: object) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.error(path, f"'{_dotted(path)}' must be a table")
        return value

    def keys(self, path: Sequence[str | int], table: Mapping[str, Any], allowed: Sequence[str]):
        for key in table:
            if key not in allowed:
                where = f" in [{_dotted(path)}]" if path else ""
                raise self.error(
                    [*path, key],
                    f"unknown key '{key}'{where} (expected one of: {', '.join(allowed)})",
                )

    def number(
        self,
        path: Sequence[str | int],
        value: object,
        *,
        positive: bool = False,
        unit: bool = False,
    ) -> float:
        name = _dotted(path)
        if not _is_number(value):
            raise self.error(path, f"'{name}' must be a number, got {value!r}")
        x = float(value)  # type: ignore[arg-type]
        if not math.isfinite(x):
            raise self.error(path, f"'{name}' must be finite, got {value!r}")
        if positive and x <= 0:
            raise self.error(path, f"'{name}' must be positive, got {_fmt(x)}")
        if unit and not 0.0 <= x <= 1.0:
            raise self.error(path, f"'{name}' must be between 0 and 1, got {_fmt(x)}")
        return x

    def integer(self, path: Sequence[str | int], value: object, *, positive: bool = False) -> int:
        name = _dotted(path)
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.error(path, f"'{name}' must be an integer (milliseconds), got {value!r}")
        if value < 0 or (positive and value == 0):
            word = "positive" if positive else "non-negative"
            raise self.error(path, f"'{name}' must be {word}, got {value}")
        return value

    def string(self, path: Sequence[str | int], value: object) -> str:
        if not isinstance(value, str) or not value:
            raise self.error(path, f"'{_dotted(path)}' must be a non-empty string, got {value!r}")
        return value

    def point(self, path: Sequence[str | int], value: object) -> Point:
        if (
            not isinstance(value, list)
            or len(value) != 2
            or not all(_is_number(v) and math.isfinite(v) for v in value)
        ):
            raise self.error(path, f"'{_dotted(path)}' must be a point [x, y], got {value!r}")
        return (float(value[0]), float(value[1]))

    def polygon(self, path: Sequence[str | int], value: object, what: str) -> tuple[Point, ...]:
        if not isinstance(value, list):
            raise self.error(path, f"{what} must be a list of [x, y] points")
        points = tuple(self.point(path, v) for v in value)
        if len(points) < 3:
            raise self.error(path, f"{what} has {len(points)} points; a polygon needs at least 3")
        if not geo.is_simple(points):
            raise self.error(path, f"{what} crosses itself")
        if abs(geo.polygon_area(points)) < 1e-9:
            raise self.error(path, f"{what} has no area")
        return points

    def ms_range(self, path: Sequence[str | int], value: object) -> tuple[int, int]:
        name = _dotted(path)
        if (
            not isinstance(value, list)
            or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
        ):
            raise self.error(path, f"'{name}' must be [lo, hi] in milliseconds, got {value!r}")
        lo, hi = value
        if lo < 0 or hi < lo:
            raise self.error(path, f"'{name}' must satisfy 0 <= lo <= hi, got [{lo}, {hi}]")
        return (lo, hi)


def _dotted(path: Sequence[str | int]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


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
_WORLD_KEYS = (
    "dt_ms",
    "record_period_ms",
    "stuck_timeout_ms",
    "stuck_progress",
    "wall_thickness",
    "room_hysteresis",
    "door_approach",
)


def load_world_config(
    path: str | Path | None = None,
    *,
    overrides: Mapping[str, Any] | None = None,
    locate: Locate | None = None,
) -> WorldConfig:
    """Read and check a world file, then apply a scenario's overrides.

    Parameters
    ----------
    path:
        The world file; None reads the default world (the paper's three rooms).
    overrides:
        A scenario's ``[sim]`` table (see :func:`apply_overrides`).
    locate:
        Places a key of ``overrides`` in the scenario file, for error messages.

    Raises
    ------
    WorldError
        If the file cannot be read, is not TOML, or describes an impossible world.
    """
    src = load_toml(path if path is not None else default_world_path(), WorldError)
    config = _read(_Reader(src))
    if overrides:
        config = apply_overrides(config, overrides, locate=locate)
    return config


def _read(r: _Reader) -> WorldConfig:
    data = r.src.data
    r.keys([], data, _TOP_KEYS)
    world = r.table(["world"], data.get("world", {}))
    r.keys(["world"], world, _WORLD_KEYS)
    settings: dict[str, Any] = {}
    for key in ("dt_ms", "record_period_ms", "stuck_timeout_ms"):
        if key in world:
            settings[key] = r.integer(["world", key], world[key], positive=True)
    for key in ("stuck_progress", "wall_thickness", "room_hysteresis", "door_approach"):
        if key in world:
            settings[key] = r.number(["world", key], world[key], positive=True)
    dt = settings.get("dt_ms", WorldConfig.dt_ms)
    if settings.get("record_period_ms", WorldConfig.record_period_ms) % dt:
        # samples are taken at multiples of the period, which steps must land on
        raise r.error(
            ["world", "record_period_ms"],
            f"'world.record_period_ms' must be a multiple of dt_ms ({dt})",
        )

    rooms = _read_rooms(r, data)
    room_names = [room.name for room in rooms]
    places = _read_places(r, data, rooms)
    place_names = {name for name, _ in places}
    doors = _read_doors(r, data, rooms)
    for i, room in enumerate(rooms):
        if room.robot_spot not in place_names:
            raise r.error(
                ["room", i, "robot_spot"],
                f"robot spot of room '{room.name}' is '{room.robot_spot}', which is not a place",
            )
        spot_room = _room_of(rooms, dict(places)[room.robot_spot])
        if spot_room is not room:
            raise r.error(
                ["room", i, "robot_spot"],
                f"robot spot '{room.robot_spot}' of room '{room.name}' is in room "
                f"'{spot_room.name if spot_room else '?'}'",
            )
    areas = _read_areas(r, data, rooms)
    walls = _read_walls(r, data)
    furniture = _read_furniture(r, data, rooms)
    robot = _read_robot(r, data, place_names)
    tom = _read_tom(r, data, place_names, {n for n, _ in areas})
    john = _read_john(r, data, place_names)
    names = [ROBOT, tom.name, john.name]
    if len(set(names)) < 3:
        raise r.error(["john", "name"], f"the bodies need three different names, got {names}")
    escort = _read_escort(r, data)
    config = WorldConfig(
        source=r.src.path,
        rooms=rooms,
        doors=doors,
        places=places,
        areas=areas,
        behaviours=(),
        sensors=(),
        walls=walls,
        furniture=furniture,
        robot=robot,
        tom=tom,
        john=john,
        escort=escort,
        **settings,
    )
    behaviours = _read_behaviours(r, data, config, room_names)
    sensors = _read_sensors(r, data, config)
    _check_clearance(r, config)
    return replace(
        config,
        behaviours=behaviours,
        sensors=sensors,
        behaviours_pos=r.pos(["behaviours"]),
    )


def _room_of(rooms: Sequence[Room], p: Point) -> Room | None:
    """Return the room containing ``p`` (before a WorldConfig exists to ask)."""
    for room in rooms:
        if room.contains(p):
            return room
    return None


def _read_rooms(r: _Reader, data: dict[str, Any]) -> tuple[Room, ...]:
    """Read the ``[[room]]`` tables: unique names, simple polygons that do not overlap."""
    raw = data.get("room")
    if not isinstance(raw, list) or not raw:
        raise r.error(["room"], "a world needs at least one [[room]]")
    rooms: list[Room] = []
    for i, entry in enumerate(raw):
        t = r.table(["room", i], entry)
        r.keys(["room", i], t, ("name", "polygon", "robot_spot"))
        for key in ("name", "polygon", "robot_spot"):
            if key not in t:
                raise r.error(["room", i], f"room {i + 1} has no '{key}'")
        name = r.string(["room", i, "name"], t["name"])
        if any(room.name == name for room in rooms):
            raise r.error(["room", i, "name"], f"room '{name}' is defined twice")
        poly = r.polygon(["room", i, "polygon"], t["polygon"], f"the polygon of room '{name}'")
        spot = r.string(["room", i, "robot_spot"], t["robot_spot"])  # checked once places exist
        room = Room(name, poly, spot, r.pos(["room", i, "name"]))
        # overlapping rooms would make "the room Tom is in" ambiguous for the sensor
        for other in rooms:
            if _overlap(room.polygon, other.polygon):
                raise r.error(["room", i, "polygon"], f"rooms '{other.name}' and '{name}' overlap")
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


def _read_places(
    r: _Reader, data: dict[str, Any], rooms: Sequence[Room]
) -> tuple[tuple[str, Point], ...]:
    """Read ``[places]``: named points, each inside a room."""
    raw = r.table(["places"], data.get("places", {}))
    places: list[tuple[str, Point]] = []
    for name, value in raw.items():
        p = r.point(["places", name], value)
        if _room_of(rooms, p) is None:
            raise r.error(
                ["places", name], f"place '{name}' at {_fmt_point(p)} is outside every room"
            )
        places.append((name, p))
    return tuple(places)


def _read_doors(r: _Reader, data: dict[str, Any], rooms: Sequence[Room]) -> tuple[Door, ...]:
    """Read the ``[[door]]`` tables: two known rooms, a gap on an edge of each."""
    raw = data.get("door", [])
    if not isinstance(raw, list):
        raise r.error(["door"], "doors must be written as [[door]] tables")
    by_name = {room.name: room for room in rooms}
    doors: list[Door] = []
    for i, entry in enumerate(raw):
        t = r.table(["door", i], entry)
        r.keys(["door", i], t, ("between", "at", "width"))
        for key in ("between", "at"):
            if key not in t:
                raise r.error(["door", i], f"door {i + 1} has no '{key}'")
        between = t["between"]
        if (
            not isinstance(between, list)
            or len(between) != 2
            or not all(isinstance(v, str) for v in between)
        ):
            raise r.error(["door", i, "between"], "'between' must name two rooms")
        for name in between:
            if name not in by_name:
                raise r.error(
                    ["door", i, "between"],
                    f"unknown room '{name}' (rooms: {', '.join(by_name)})",
                )
        if between[0] == between[1]:
            raise r.error(
                ["door", i, "between"], f"a door needs two rooms, got '{between[0]}' twice"
            )
        at = r.point(["door", i, "at"], t["at"])
        width = r.number(["door", i, "width"], t.get("width", 0.9), positive=True)
        # the gap is cut out of both rooms' edges: it must fit on one edge of each, or a
        # sliver of wall would be left standing in the doorway
        for name in between:
            if not _on_edge(by_name[name].polygon, at, width):
                raise r.error(
                    ["door", i, "at"],
                    f"door at {_fmt_point(at)} ({_fmt(width)} m wide) is not on a wall of "
                    f"room '{name}'",
                )
        doors.append(Door((between[0], between[1]), at, width, r.pos(["door", i, "at"])))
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
    r: _Reader, data: dict[str, Any], rooms: Sequence[Room]
) -> tuple[tuple[str, tuple[Point, ...]], ...]:
    """Read ``[areas]``: named polygons, each within one room (Tom's play area)."""
    raw = r.table(["areas"], data.get("areas", {}))
    areas: list[tuple[str, tuple[Point, ...]]] = []
    for name, value in raw.items():
        poly = r.polygon(["areas", name], value, f"area '{name}'")
        room = _room_of(rooms, geo.centroid(poly))
        # vertices may lie on the room's walls, but play points are drawn inside the room
        if room is None or not all(
            room.contains(p) or geo.boundary_distance(p, room.polygon) < 1e-6 for p in poly
        ):
            raise r.error(["areas", name], f"area '{name}' is not inside one room")
        areas.append((name, poly))
    return tuple(areas)


def _read_walls(r: _Reader, data: dict[str, Any]) -> tuple[Wall, ...]:
    """Read the ``[[wall]]`` polylines (obstacles; they may stand anywhere)."""
    raw = data.get("wall", [])
    if not isinstance(raw, list):
        raise r.error(["wall"], "extra walls must be written as [[wall]] tables")
    walls: list[Wall] = []
    for i, entry in enumerate(raw):
        t = r.table(["wall", i], entry)
        r.keys(["wall", i], t, ("points",))
        value = t.get("points")
        if not isinstance(value, list) or len(value) < 2:
            raise r.error(["wall", i, "points"], "a wall needs 'points', at least two [x, y]")
        points = tuple(r.point(["wall", i, "points"], v) for v in value)
        walls.append(Wall(points, r.pos(["wall", i, "points"])))
    return tuple(walls)


def _read_furniture(
    r: _Reader, data: dict[str, Any], rooms: Sequence[Room]
) -> tuple[Furniture, ...]:
    """Read the ``[[furniture]]`` rectangles (drawn only: bodies pass over them)."""
    raw = data.get("furniture", [])
    if not isinstance(raw, list):
        raise r.error(["furniture"], "furniture must be written as [[furniture]] tables")
    out: list[Furniture] = []
    for i, entry in enumerate(raw):
        t = r.table(["furniture", i], entry)
        r.keys(["furniture", i], t, ("name", "kind", "center", "size", "angle"))
        for key in ("name", "center", "size"):
            if key not in t:
                raise r.error(["furniture", i], f"furniture {i + 1} has no '{key}'")
        name = r.string(["furniture", i, "name"], t["name"])
        center = r.point(["furniture", i, "center"], t["center"])
        if _room_of(rooms, center) is None:
            raise r.error(
                ["furniture", i, "center"],
                f"furniture '{name}' at {_fmt_point(center)} is outside every room",
            )
        w, h = r.point(["furniture", i, "size"], t["size"])
        if w <= 0 or h <= 0:
            raise r.error(["furniture", i, "size"], f"furniture '{name}' needs a positive size")
        out.append(
            Furniture(
                name,
                r.string(["furniture", i, "kind"], t.get("kind", "furniture")),
                center,
                (w, h),
                r.number(["furniture", i, "angle"], t.get("angle", 0.0)),
            )
        )
    return tuple(out)


def _place_ref(r: _Reader, path: list[str | int], value: object, places: set[str]) -> str:
    """Read the name of a place that must exist."""
    name = r.string(path, value)
    if name not in places:
        raise r.error(path, f"unknown place '{name}' (places: {', '.join(sorted(places))})")
    return name


def _params(
    r: _Reader, data: dict[str, Any], table: str, default: Any, places: set[str], **refs: set[str]
) -> dict[str, Any]:
    """Read a parameter table into keyword arguments for ``type(default)``.

    Each key's type comes from the default: floats must be positive (sizes, speeds,
    distances), integers are positive milliseconds, pairs are ``[lo, hi]`` ranges of
    milliseconds, strings are names (places, or the areas in ``refs``).  The heading, the
    viewing angle, the wake probability and ``wakes_at`` are checked apart.
    """
    raw = r.table([table], data.get(table, {}))
    fields = list(type(default).__dataclass_fields__)
    r.keys([table], raw, fields)
    out: dict[str, Any] = {}
    for key, value in raw.items():
        path: list[str | int] = [table, key]
        current = getattr(default, key)
        if key == "heading":
            out[key] = r.number(path, value)
        elif key == "wake_probability":
            out[key] = r.number(path, value, unit=True)
        elif key == "view_angle":
            angle = r.number(path, value, positive=True)
            if angle > 180:
                raise r.error(
                    path, f"'{table}.view_angle' is a half-angle, at most 180, got {_fmt(angle)}"
                )
            out[key] = angle
        elif key == "wakes_at":
            out[key] = r.integer(path, value)
        elif isinstance(current, tuple):
            out[key] = r.ms_range(path, value)
        elif isinstance(current, int) and not isinstance(current, bool):
            out[key] = r.integer(path, value, positive=True)
        elif isinstance(current, float):
            out[key] = r.number(path, value, positive=True)
        elif key in refs:
            name = r.string(path, value)
            if name not in refs[key]:
                raise r.error(
                    path, f"unknown area '{name}' (areas: {', '.join(sorted(refs[key])) or 'none'})"
                )
            out[key] = name
        elif key in ("name", "come_message"):
            out[key] = r.string(path, value)
        else:
            out[key] = _place_ref(r, path, value, places)
    # the defaults name places of the default world: a world without them must say so
    for key in fields:
        value = out.get(key, getattr(default, key))
        if key in refs and value not in refs[key]:
            raise r.error([table], f"[{table}] needs '{key}': no area '{value}' in this world")
        if key in ("start", "wait_place", "seat", "bed") and value not in places:
            raise r.error([table], f"[{table}] needs '{key}': no place '{value}' in this world")
    return out


def _read_robot(r: _Reader, data: dict[str, Any], places: set[str]) -> RobotParams:
    """Read ``[robot]`` (every key optional: a Turtlebot 2 by default)."""
    return RobotParams(**_params(r, data, "robot", RobotParams(), places))


def _read_tom(r: _Reader, data: dict[str, Any], places: set[str], areas: set[str]) -> TomParams:
    """Read ``[tom]``, the child of interest."""
    return TomParams(**_params(r, data, "tom", TomParams(), places, play_area=areas))


def _read_john(r: _Reader, data: dict[str, Any], places: set[str]) -> JohnParams:
    """Read ``[john]``, the sleeping roommate."""
    return JohnParams(**_params(r, data, "john", JohnParams(), places))


def _read_escort(r: _Reader, data: dict[str, Any]) -> EscortParams:
    """Read ``[escort]``, the escort behaviour's distances and bound."""
    return EscortParams(**_params(r, data, "escort", EscortParams(), set()))


def _read_behaviours(
    r: _Reader, data: dict[str, Any], config: WorldConfig, rooms: Sequence[str]
) -> tuple[tuple[str, ActionSpec], ...]:
    """Read ``[behaviours]``: ``"Var::Value" = {action = ..., ...}`` per domain behaviour."""
    raw = r.table(["behaviours"], data.get("behaviours", {}))
    out: list[tuple[str, ActionSpec]] = []
    for key, value in raw.items():
        path: list[str | int] = ["behaviours", key]
        try:
            ref = ActivityRef.parse(key)
        except ValueError:
            raise r.error(path, f"behaviour '{key}' is not written Variable::Value") from None
        if not isinstance(value, dict):
            raise r.error(path, f"behaviour {ref} must be a table {{action = ..., ...}}")
        action = value.get("action")
        if action not in ACTIONS:
            got = "no action" if action is None else f"unknown action {action!r}"
            raise r.error(path, f"{got} for {ref} (actions: {', '.join(sorted(ACTIONS))})")
        allowed = ACTIONS[action]
        for k in value:
            if k != "action" and k not in allowed:
                raise r.error(
                    path,
                    f"unknown key '{k}' for action '{action}' of {ref} "
                    f"(expected: {', '.join(allowed)})",
                )
        spec = _read_action(r, path, ref, action, value, config, rooms)
        # keyed by the normalised text, which is how dispatched ActivityRefs print
        out.append((str(ref), spec))
    return tuple(out)


def _read_action(
    r: _Reader,
    path: list[str | int],
    ref: ActivityRef,
    action: str,
    value: dict[str, Any],
    config: WorldConfig,
    rooms: Sequence[str],
) -> ActionSpec:
    """Read one behaviour's action parameters (the keys were checked by the caller)."""

    def need(key: str) -> Any:
        if key not in value:
            raise r.error(path, f"action '{action}' of {ref} needs '{key}'")
        return value[key]

    pos = r.pos(path)
    if action in ("move_to", "escort"):
        room = need("room")
        if room not in rooms:
            raise r.error(path, f"unknown room {room!r} for {ref} (rooms: {', '.join(rooms)})")
        child = None
        if action == "escort":
            child = value.get("child", config.tom.name)
            if child != config.tom.name:
                raise r.error(
                    path,
                    f"{ref} escorts {child!r}, but only {config.tom.name} follows the robot",
                )
        return ActionSpec(action, room=room, child=child, pos=pos)
    message = need("message")
    if not isinstance(message, str) or not message:
        raise r.error(path, f"the message of {ref} must be a non-empty string")
    duration = None
    if "duration_ms" in value:
        d = value["duration_ms"]
        if not isinstance(d, int) or isinstance(d, bool) or d <= 0:
            raise r.error(
                path, f"'duration_ms' of {ref} must be a positive integer (ms), got {d!r}"
            )
        duration = d
    loudness = 0.0
    if action == "say":
        loud = value.get("loudness", 1.0)
        if not _is_number(loud) or not 0.0 <= float(loud) <= 1.0:
            raise r.error(path, f"'loudness' of {ref} must be between 0 and 1, got {loud!r}")
        loudness = float(loud)
    return ActionSpec(action, message=message, loudness=loudness, duration_ms=duration, pos=pos)


def _read_sensors(r: _Reader, data: dict[str, Any], config: WorldConfig) -> tuple[SensorSpec, ...]:
    """Read ``[sensors]``: what each world sensor reads, and of which body."""
    raw = r.table(["sensors"], data.get("sensors", {}))
    bodies = config.body_names
    out: list[SensorSpec] = []
    for name, value in raw.items():
        path: list[str | int] = ["sensors", name]
        if not isinstance(value, dict):
            raise r.error(path, f"sensor {name} must be a table {{kind = ..., body = ...}}")
        kind = value.get("kind")
        if kind not in SENSOR_KINDS:
            got = "no kind" if kind is None else f"unknown kind {kind!r}"
            raise r.error(path, f"{got} for sensor {name} (kinds: {', '.join(SENSOR_KINDS)})")
        for k in value:
            if k != "kind" and k not in SENSOR_KINDS[kind]:
                raise r.error(
                    path,
                    f"unknown key '{k}' for sensor {name} of kind '{kind}' "
                    f"(expected: {', '.join(SENSOR_KINDS[kind])})",
                )
        body = value.get("body")
        if body not in bodies:
            raise r.error(
                path, f"sensor {name} reads unknown body {body!r} (bodies: {', '.join(bodies)})"
            )
        optional = value.get("optional", False)
        if not isinstance(optional, bool):
            raise r.error(path, f"'optional' of sensor {name} must be true or false")
        if kind == "asleep":
            # only John has a sleep state; Tom and the robot are always awake
            if body != config.john.name:
                raise r.error(path, f"sensor {name}: only {config.john.name} sleeps, not {body}")
            asleep, awake = value.get("asleep", "Sleeping"), value.get("awake", "None")
            if not (isinstance(asleep, str) and isinstance(awake, str) and asleep and awake):
                raise r.error(path, f"sensor {name}: 'asleep' and 'awake' must be values (strings)")
            if asleep == awake:
                raise r.error(path, f"sensor {name}: 'asleep' and 'awake' are both {asleep!r}")
            out.append(SensorSpec(name, kind, body, asleep, awake, optional, r.pos(path)))
        else:
            out.append(SensorSpec(name, kind, body, optional=optional, pos=r.pos(path)))
    return tuple(out)


def _check_clearance(r: _Reader, config: WorldConfig) -> None:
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
    for i, room in enumerate(config.rooms):
        spot = config.place(room.robot_spot)
        if (
            geo.boundary_distance(spot, room.polygon)
            < config.robot.radius + config.wall_thickness / 2
        ):
            raise r.error(
                ["room", i, "robot_spot"],
                f"robot spot '{room.robot_spot}' is closer to a wall of '{room.name}' than the "
                f"robot's radius",
            )


# --- overrides ----------------------------------------------------------------------------


def apply_overrides(
    config: WorldConfig, overrides: Mapping[str, Any], *, locate: Locate | None = None
) -> WorldConfig:
    """Return the world changed by a scenario's ``[sim]`` table.

    Keys: ``broken`` (a list of actions that fail at once, e.g. ``["display"]``),
    ``wake_probability`` (John's, per loud behaviour in his room, scaled by its loudness),
    ``john_wakes_at`` (ms: John wakes by himself then; 0 means he is awake from the start),
    ``predict_wake`` (whether the OtherChild sensor announces that time as the reading's
    expected end; default true), ``tom_reaction_ms`` (``[lo, hi]``, Tom's reaction delay) and
    ``tom_start`` (a place).

    Raises
    ------
    WorldError
        For an unknown key or a bad value, placed by ``locate`` when given.
    """

    def err(key: str, message: str) -> WorldError:
        return WorldError(message, locate([key]) if locate is not None else None)

    changes: dict[str, Any] = {}
    tom, john = config.tom, config.john
    # a scenario typo must not silently run the default world: unknown keys are errors
    for key, value in overrides.items():
        if key not in OVERRIDE_KEYS:
            raise err(
                key, f"unknown [sim] key '{key}' (expected one of: {', '.join(OVERRIDE_KEYS)})"
            )
        if key == "broken":
            if not isinstance(value, list) or not all(v in ACTIONS for v in value):
                raise err(
                    key,
                    f"'broken' must be a list of actions ({', '.join(sorted(ACTIONS))}), "
                    f"got {value!r}",
                )
            changes["broken"] = frozenset(value)
        elif key == "wake_probability":
            if not _is_number(value) or not 0.0 <= float(value) <= 1.0:
                raise err(key, f"'wake_probability' must be between 0 and 1, got {value!r}")
            john = replace(john, wake_probability=float(value))
        elif key == "john_wakes_at":
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise err(key, f"'john_wakes_at' must be a time in ms (>= 0), got {value!r}")
            john = replace(john, wakes_at=value)
        elif key == "predict_wake":
            if not isinstance(value, bool):
                raise err(key, f"'predict_wake' must be true or false, got {value!r}")
            john = replace(john, predict_wake=value)
        elif key == "tom_reaction_ms":
            ok = (
                isinstance(value, list)
                and len(value) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
                and 0 <= value[0] <= value[1]
            )
            if not ok:
                raise err(
                    key, f"'tom_reaction_ms' must be [lo, hi] ms with 0 <= lo <= hi, got {value!r}"
                )
            tom = replace(tom, reaction_ms=(value[0], value[1]))
        else:  # tom_start
            if value not in config._places:
                raise err(
                    key,
                    f"unknown place {value!r} for 'tom_start' "
                    f"(places: {', '.join(sorted(config._places))})",
                )
            tom = replace(tom, start=value)
    return replace(config, tom=tom, john=john, **changes)


# --- the domain ---------------------------------------------------------------------------


def check_against_domain(config: WorldConfig, domain: Domain) -> tuple[SensorSpec, ...]:
    """Check that the world speaks the domain's values; return the sensors to report.

    Every actuator value of the domain needs a world action, and every world sensor that the
    domain declares must read only values the domain lists for it.  The sensors reported
    are those the domain declares as sensors (world sensors it does not declare, optional or
    not, stay silent).

    Raises
    ------
    WorldError
        Placed at the world-file entry that does not fit the domain.
    """
    # a missing action would only show up as a FAILED dispatch mid-run: say it up front
    for var in domain.variables:
        if var.role is not Role.ACTUATOR:
            continue
        for value in domain.values_of(var.name):
            if config.action(ActivityRef(var.name, value)) is None:
                raise WorldError(
                    f"the domain's behaviour {var.name}::{value} has no world action in "
                    f"[behaviours]",
                    config.behaviours_pos,
                )
    reported: list[SensorSpec] = []
    for spec in config.sensors:
        if domain.role(spec.name) is not Role.SENSOR:
            continue
        produced = (
            [room.name for room in config.rooms]
            if spec.kind == "room_of"
            else [spec.asleep, spec.awake]
        )
        allowed = domain.values_of(spec.name)
        # a room the domain does not name would be a reading the planner cannot use
        for value in produced:
            if allowed and value not in allowed:
                raise WorldError(
                    f"sensor {spec.name} can read {value!r}, which is not one of the domain's "
                    f"values ({', '.join(allowed)})",
                    spec.pos,
                )
        reported.append(spec)
    return tuple(reported)
