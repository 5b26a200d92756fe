"""The world's layout and bodies: rooms, doors, walls, places, areas, furniture, parameters.

A :class:`WorldConfig` is a whole world as its file describes it (:mod:`smtplan.sim.worldfile`
reads and checks one): the building (rooms as simple polygons named as the domain's values,
doors between them, extra walls), named places and areas, furniture drawn on the map, the
parameters of the robot and of the people (each optional: the *follower*, ``[tom]``, whom the
robot tells to come and escorts, and the *resident*, ``[john]``, who rests in a room and can be
disturbed: woken by a sound, or interrupted by the robot coming in without knocking), the
world's own settings (step, sampling, the stuck bound, ...) and the binding of a domain to its
actions and sensors (:mod:`smtplan.sim.binding`).

Walls are not written out: every edge of every room is a wall, except the gaps that the doors
cut into it (:attr:`WorldConfig.wall_segments`), so a door lies on an edge of both its rooms.
Everything here is frozen data and pure geometry; nothing imports pymunk.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import smtplan.sim.geometry as geo
from smtplan.core.errors import SourcePos
from smtplan.sim.binding import Binding
from smtplan.sim.geometry import Point

__all__ = [
    "ROBOT",
    "Door",
    "EscortParams",
    "Furniture",
    "JohnParams",
    "RobotParams",
    "Room",
    "TomParams",
    "Wall",
    "WorldConfig",
    "room_containing",
]

#: name of the robot's body in sensors, trajectories and events
ROBOT = "robot"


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
    """The follower (Tom in the hospital): where he plays, how he reacts to the come message,
    where he waits for the robot and where he sits once escorted."""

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
    """The resident (John in the hospital), who rests at a place until he is disturbed.

    He rests (sleeps, works) at ``bed``.  A sound in his room disturbs him with probability
    ``wake_probability`` times its loudness; with ``entry_disturbs`` the robot coming into his
    room disturbs him too, unless it knocked at a door of the room within ``knock_ms`` before;
    at ``wakes_at`` (ms) he stops resting by himself.
    """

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
    #: whether the robot entering his room unannounced disturbs him
    entry_disturbs: bool = False
    #: how long a knock at a door of his room announces the robot (ms)
    knock_ms: int = 10000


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
class WorldConfig:
    """A whole world, as read from its file (and changed by a scenario's ``[sim]`` settings).

    ``tom`` and ``john`` are the follower and the resident, None in a world without them;
    ``broken`` names the world actions that fail at once (a dead screen).
    """

    source: str
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    places: tuple[tuple[str, Point], ...]
    areas: tuple[tuple[str, tuple[Point, ...]], ...]
    binding: Binding = field(default_factory=Binding)
    walls: tuple[Wall, ...] = ()
    furniture: tuple[Furniture, ...] = ()
    robot: RobotParams = RobotParams()
    tom: TomParams | None = TomParams()
    john: JohnParams | None = JohnParams()
    escort: EscortParams = EscortParams()
    dt_ms: int = 20
    record_period_ms: int = 200
    stuck_timeout_ms: int = 10000
    stuck_progress: float = 0.05
    wall_thickness: float = 0.06
    room_hysteresis: float = 0.1
    door_approach: float = 0.35
    broken: frozenset[str] = frozenset()

    @cached_property
    def _places(self) -> dict[str, Point]:
        return dict(self.places)

    @cached_property
    def _areas(self) -> dict[str, tuple[Point, ...]]:
        return dict(self.areas)

    @cached_property
    def _rooms(self) -> dict[str, Room]:
        return {r.name: r for r in self.rooms}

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
        return room_containing(self.rooms, p)

    def nearest_room(self, p: Point) -> Room:
        """Return the room containing ``p``, or the nearest room if ``p`` is outside all."""
        room = self.room_at(p)
        if room is not None:
            return room
        return min(self.rooms, key=lambda r: geo.boundary_distance(p, r.polygon))

    @property
    def room_names(self) -> tuple[str, ...]:
        """The rooms' names, in file order (the values a ``room_of`` sensor reads)."""
        return tuple(room.name for room in self.rooms)

    @property
    def place_names(self) -> tuple[str, ...]:
        """The places' names, in file order."""
        return tuple(name for name, _ in self.places)

    @property
    def body_names(self) -> tuple[str, ...]:
        """Names of the robot's and the people's bodies, in recording order."""
        people = (p.name for p in (self.tom, self.john) if p is not None)
        return (ROBOT, *people)

    def doors_of(self, room: str) -> tuple[Door, ...]:
        """Return the doors of a room, in file order."""
        return tuple(d for d in self.doors if room in d.rooms)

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
    pieces: list[tuple[float, float]] = []  # stretches of the wall, as fractions of it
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


def room_containing(rooms: Sequence[Room], p: Point) -> Room | None:
    """Return the room containing ``p``, or None outside every one."""
    for room in rooms:
        if room.contains(p):
            return room
    return None
