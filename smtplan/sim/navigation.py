"""Waypoint navigation through the building: a room graph with a waypoint pair per doorway.

Every door gives two waypoints, one in front of it in each room (``door_approach`` metres
along the wall's normal), so a body passes a doorway straight on.  A path from a start to a
goal is a shortest path (Dijkstra) in the graph whose nodes are the start, the goal and the
door waypoints: nodes in the same room are joined by the path inside that room, which is the
straight segment in a convex room and a shortest path in the visibility graph of the room's
reflex corners (pushed out by the body's clearance) in a non-convex one; the two waypoints of
a door are joined through the doorway.

The map knows the rooms and doors only, not the extra ``[[wall]]`` obstacles: like a robot
with an out-of-date map, a body then drives into the obstacle and the stuck bound fails it.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import smtplan.sim.geometry as geo
from smtplan.core.errors import WorldError
from smtplan.sim.geometry import Point
from smtplan.sim.layout import Door, Room, WorldConfig

__all__ = ["NavMap", "path_length"]


def path_length(start: Point, path: Sequence[Point]) -> float:
    """Return the length of the polyline from ``start`` through ``path``."""
    total, prev = 0.0, start
    for p in path:
        total += math.dist(prev, p)
        prev = p
    return total


@dataclass(frozen=True)
class _DoorSides:
    door: Door
    sides: dict[str, Point]  # room name -> waypoint in front of the door in that room
    normal: Point  # unit normal of the door's wall
    along: Point  # unit vector along the wall


class NavMap:
    """Plan paths for a circular body of a given clearance (its radius plus a margin).

    Parameters
    ----------
    config:
        The world.
    clearance:
        How far from walls the path keeps inside non-convex rooms (metres).

    Raises
    ------
    WorldError
        If a door's waypoints fall outside its rooms (a door too close to a corner).
    """

    def __init__(self, config: WorldConfig, clearance: float) -> None:
        self.config = config
        self.clearance = clearance
        self._doors: list[_DoorSides] = [self._door_sides(d) for d in config.doors]
        self._corners: dict[str, list[Point]] = {
            room.name: self._corner_nodes(room) for room in config.rooms if not room.convex
        }
        self._cache: dict[tuple[str, Hashable, Hashable], tuple[float, list[Point]] | None] = {}

    # -- construction --------------------------------------------------------------------

    def _door_sides(self, door: Door) -> _DoorSides:
        room_a = self.config.room(door.rooms[0])
        a, b = min(
            geo.polygon_edges(room_a.polygon), key=lambda e: geo.segment_distance(door.at, *e)
        )
        length = math.dist(a, b)
        along = ((b[0] - a[0]) / length, (b[1] - a[1]) / length)
        normal = (-along[1], along[0])
        step = self.config.door_approach
        ahead = (door.at[0] + normal[0] * step, door.at[1] + normal[1] * step)
        behind = (door.at[0] - normal[0] * step, door.at[1] - normal[1] * step)
        if not room_a.contains(ahead):
            ahead, behind = behind, ahead
        sides = {door.rooms[0]: ahead, door.rooms[1]: behind}
        for name, p in sides.items():
            if not self.config.room(name).contains(p):
                raise WorldError(
                    f"door {door.name}: its waypoint {door.at} +- {step} m is outside room "
                    f"'{name}' (lower world.door_approach or move the door)",
                    door.pos,
                )
        return _DoorSides(door, sides, normal, along)

    def _corner_nodes(self, room: Room) -> list[Point]:
        """Return the reflex corners of a non-convex room, pushed into the room."""
        poly = room.polygon
        ccw = geo.polygon_area(poly) > 0
        n = len(poly)
        nodes: list[Point] = []
        for i in range(n):
            prev, v, nxt = poly[i - 1], poly[i], poly[(i + 1) % n]
            turn = geo.orientation(prev, v, nxt)
            if (turn < 0) != ccw or abs(turn) < 1e-12:
                continue  # a convex corner never lies on a shortest path
            n1 = _inward_normal(prev, v, ccw)
            n2 = _inward_normal(v, nxt, ccw)
            sx, sy = n1[0] + n2[0], n1[1] + n2[1]
            norm = math.hypot(sx, sy)
            # 1.5 x clearance along the bisector keeps ~1.06 x clearance from both walls
            k = 1.5 * self.clearance + 0.02
            node = (v[0] + sx / norm * k, v[1] + sy / norm * k)
            if room.contains(node):
                nodes.append(node)
        return nodes

    # -- queries -------------------------------------------------------------------------

    def room_at(self, p: Point) -> Room:
        """Return the room containing ``p``, or the nearest room if ``p`` is outside all."""
        return self.config.nearest_room(p)

    def path(self, start: Point, goal: Point) -> list[Point] | None:
        """Return the waypoints from ``start`` (excluded) to ``goal`` (included), or None.

        None means that no path exists in the map (the goal's room cannot be reached).
        """
        start_room = self.room_at(start).name
        goal_room = self.room_at(goal).name
        if start_room == goal_room and self.config.room(start_room).convex:
            return [goal]
        # Dijkstra over start, goal and door waypoints; a node is (key, room, point)
        nodes: list[tuple[Hashable, str, Point]] = [("start", start_room, start)]
        for i, ds in enumerate(self._doors):
            for room, p in ds.sides.items():
                nodes.append(((i, room), room, p))
        nodes.append(("goal", goal_room, goal))
        edges: dict[Hashable, list[tuple[Hashable, float, list[Point]]]] = {
            key: [] for key, _, _ in nodes
        }
        for (ka, ra, pa), (kb, rb, pb) in itertools.combinations(nodes, 2):
            if ra == rb:
                found = self._in_room(ra, pa, pb, (ka, kb))
                if found is not None:
                    cost, pts = found
                    edges[ka].append((kb, cost, pts))
                    back = [*reversed(pts[:-1]), pa]
                    edges[kb].append((ka, cost, back))
        for i, ds in enumerate(self._doors):
            (ra, pa), (rb, pb) = ds.sides.items()
            edges[(i, ra)].append(((i, rb), math.dist(pa, pb), [pb]))
            edges[(i, rb)].append(((i, ra), math.dist(pa, pb), [pa]))
        # a body standing in a doorway may step to either side of it
        for key, p in (("start", start), ("goal", goal)):
            for i, ds in enumerate(self._doors):
                if self._in_doorway(p, ds):
                    for room, side in ds.sides.items():
                        cost = math.dist(p, side)
                        if key == "start":
                            edges["start"].append(((i, room), cost, [side]))
                        else:
                            edges[(i, room)].append(("goal", cost, [goal]))
        return _dijkstra(edges, "start", "goal")

    def _in_doorway(self, p: Point, ds: _DoorSides) -> bool:
        dx, dy = p[0] - ds.door.at[0], p[1] - ds.door.at[1]
        across = abs(dx * ds.normal[0] + dy * ds.normal[1])
        sideways = abs(dx * ds.along[0] + dy * ds.along[1])
        return across <= self.config.door_approach and sideways <= ds.door.width / 2

    def _in_room(
        self, room_name: str, a: Point, b: Point, key: tuple[Hashable, Hashable] | None
    ) -> tuple[float, list[Point]] | None:
        """Return the cost and waypoints of the path from ``a`` to ``b`` inside a room."""
        # door-to-door paths never change: cache them
        cacheable = key is not None and all(isinstance(k, tuple) for k in key)
        if cacheable:
            assert key is not None
            ck = (room_name, key[0], key[1])
            if ck in self._cache:
                return self._cache[ck]
        room = self.config.room(room_name)
        if room.convex or self._visible(room, a, b):
            result: tuple[float, list[Point]] | None = (math.dist(a, b), [b])
        else:
            result = self._visibility_path(room, a, b)
        if cacheable:
            self._cache[ck] = result
        return result

    def _visible(self, room: Room, a: Point, b: Point) -> bool:
        """Tell whether the segment ``a-b`` stays inside the room with the clearance."""
        poly = room.polygon
        mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        if not room.contains(mid):
            return False
        # end points may be nearer a wall than the clearance (a body pushed there)
        need = min(self.clearance, geo.boundary_distance(a, poly), geo.boundary_distance(b, poly))
        for p, q in geo.polygon_edges(poly):
            if geo.segments_cross(a, b, p, q) or geo.segments_distance(a, b, p, q) < need - 1e-6:
                return False
        return True

    def _visibility_path(self, room: Room, a: Point, b: Point) -> tuple[float, list[Point]] | None:
        corners = self._corners.get(room.name, [])
        pts: list[Point] = [a, *corners, b]
        edges: dict[Hashable, list[tuple[Hashable, float, list[Point]]]] = {
            i: [] for i in range(len(pts))
        }
        for i, j in itertools.combinations(range(len(pts)), 2):
            if self._visible(room, pts[i], pts[j]):
                d = math.dist(pts[i], pts[j])
                edges[i].append((j, d, [pts[j]]))
                edges[j].append((i, d, [pts[i]]))
        path = _dijkstra(edges, 0, len(pts) - 1)
        if path is None:
            return None
        return path_length(a, path), path


def _inward_normal(p: Point, q: Point, ccw: bool) -> Point:
    dx, dy = q[0] - p[0], q[1] - p[1]
    norm = math.hypot(dx, dy)
    # the interior lies to the left of each edge of a counter-clockwise polygon
    return (-dy / norm, dx / norm) if ccw else (dy / norm, -dx / norm)


def _dijkstra(
    edges: dict[Hashable, list[tuple[Hashable, float, list[Point]]]],
    source: Hashable,
    target: Hashable,
) -> list[Point] | None:
    """Return the concatenated waypoints of a shortest path, or None if there is none."""
    dist: dict[Hashable, float] = {source: 0.0}
    prev: dict[Hashable, tuple[Hashable, list[Point]]] = {}
    counter = itertools.count()  # ties are broken by insertion order: deterministic
    heap: list[tuple[float, int, Hashable]] = [(0.0, next(counter), source)]
    done: set[Hashable] = set()
    while heap:
        d, _, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if node == target:
            break
        for nxt, cost, pts in edges.get(node, []):
            nd = d + cost
            if nd < dist.get(nxt, math.inf) - 1e-12:
                dist[nxt] = nd
                prev[nxt] = (node, pts)
                heapq.heappush(heap, (nd, next(counter), nxt))
    if target not in done:
        return None
    out: list[Point] = []
    node = target
    while node != source:
        parent, pts = prev[node]
        out[:0] = pts
        node = parent
    return out
