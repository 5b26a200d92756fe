"""Plane geometry for the simulated world: polygons, segments, distances.

Pure functions over ``(x, y)`` tuples of floats, so that the world file's validation, the
navigation planner, the tests and the world map share one definition of "inside a room" and
"crosses a wall".  Point-in-polygon is the even-odd crossing test; polygons are simple (not
self-crossing) and may be given in either orientation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = [
    "Point",
    "boundary_distance",
    "centroid",
    "is_convex",
    "is_simple",
    "orientation",
    "point_in_polygon",
    "point_on_segment",
    "polygon_area",
    "polygon_edges",
    "segment_distance",
    "segments_cross",
    "segments_distance",
]

Point = tuple[float, float]

#: tolerance (metres) under which two points or a point and a line are taken to coincide
EPS = 1e-9


def polygon_edges(poly: Sequence[Point]) -> list[tuple[Point, Point]]:
    """Return the closed polygon's edges ``(p[i], p[i+1])``, the last one back to ``p[0]``."""
    n = len(poly)
    return [(poly[i], poly[(i + 1) % n]) for i in range(n)]


def polygon_area(poly: Sequence[Point]) -> float:
    """Return the signed area (shoelace formula): positive when counter-clockwise."""
    total = 0.0
    for (x1, y1), (x2, y2) in polygon_edges(poly):
        total += x1 * y2 - x2 * y1
    return total / 2.0


def centroid(poly: Sequence[Point]) -> Point:
    """Return the area centroid of a simple polygon (the vertex mean if it is degenerate)."""
    area = polygon_area(poly)
    if abs(area) < EPS:
        return (sum(p[0] for p in poly) / len(poly), sum(p[1] for p in poly) / len(poly))
    cx = cy = 0.0
    for (x1, y1), (x2, y2) in polygon_edges(poly):
        cross = x1 * y2 - x2 * y1
        cx += (x1 + x2) * cross
        cy += (y1 + y2) * cross
    return (cx / (6.0 * area), cy / (6.0 * area))


def orientation(a: Point, b: Point, c: Point) -> float:
    """Return the cross product of ``b - a`` and ``c - a``: > 0 when ``a, b, c`` turn left."""
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def is_convex(poly: Sequence[Point]) -> bool:
    """Tell whether a simple polygon is convex (collinear vertices allowed)."""
    n = len(poly)
    sign = 0.0
    # convex iff every non-degenerate turn goes the same way
    for i in range(n):
        turn = orientation(poly[i], poly[(i + 1) % n], poly[(i + 2) % n])
        if abs(turn) < EPS:
            continue
        if sign == 0.0:
            sign = turn
        elif (turn > 0) != (sign > 0):
            return False
    return True


def point_on_segment(p: Point, a: Point, b: Point, tol: float = 1e-6) -> bool:
    """Tell whether ``p`` lies on the segment ``a``-``b`` within ``tol`` metres."""
    return segment_distance(p, a, b) <= tol


def segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Tell whether the open segments ``a-b`` and ``c-d`` cross at a single interior point.

    Touching at an end point or running along each other does not count: this is the test
    for "a path passes *through* a wall", where grazing a wall's end is allowed.
    """
    # a and b on strictly opposite sides of c-d, and c and d of a-b; EPS keeps points
    # that lie on the other line (a wall's end, a shared corner) from counting
    d1 = orientation(c, d, a)
    d2 = orientation(c, d, b)
    d3 = orientation(a, b, c)
    d4 = orientation(a, b, d)
    return ((d1 > EPS and d2 < -EPS) or (d1 < -EPS and d2 > EPS)) and (
        (d3 > EPS and d4 < -EPS) or (d3 < -EPS and d4 > EPS)
    )


def segment_distance(p: Point, a: Point, b: Point) -> float:
    """Return the distance from point ``p`` to the segment ``a``-``b``."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    if length2 < EPS * EPS:
        return math.hypot(p[0] - ax, p[1] - ay)
    # the projection of p on the line, clamped to the segment
    t = max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))


def segments_distance(a: Point, b: Point, c: Point, d: Point) -> float:
    """Return the smallest distance between the segments ``a-b`` and ``c-d``."""
    if segments_cross(a, b, c, d):
        return 0.0
    # otherwise the nearest points include an end point of one of them
    return min(
        segment_distance(a, c, d),
        segment_distance(b, c, d),
        segment_distance(c, a, b),
        segment_distance(d, a, b),
    )


def point_in_polygon(p: Point, poly: Sequence[Point]) -> bool:
    """Tell whether ``p`` is inside the polygon (even-odd rule; the boundary is ambiguous)."""
    x, y = p
    inside = False
    # called for every body at every physics step: a plain loop, no edge list
    x1, y1 = poly[-1]
    for x2, y2 in poly:
        # count crossings of the horizontal ray to the right of p
        if (y1 > y) != (y2 > y) and x1 + (y - y1) * (x2 - x1) / (y2 - y1) > x:
            inside = not inside
        x1, y1 = x2, y2
    return inside


def boundary_distance(p: Point, poly: Sequence[Point]) -> float:
    """Return the distance from ``p`` to the polygon's boundary (inside or outside)."""
    return min(segment_distance(p, a, b) for a, b in polygon_edges(poly))


def is_simple(poly: Sequence[Point]) -> bool:
    """Tell whether no two non-adjacent edges of the polygon cross or touch."""
    edges = polygon_edges(poly)
    n = len(edges)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # adjacent edges share a vertex by construction
            (a, b), (c, d) = edges[i], edges[j]
            if segments_distance(a, b, c, d) < 1e-9:
                return False
    return True
