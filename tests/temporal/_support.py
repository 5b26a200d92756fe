"""Reference algorithms and network generators for the temporal tests (no smtplan code)."""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

INF = math.inf

Cons = tuple[int, int, int | None, int | None]


def distance_graph(n: int, cons: Sequence[Cons], horizon: int | None) -> list[list[float]]:
    """Return the distance matrix of the constraints plus the implicit ``0 <= t <= horizon``."""
    d = [[0.0 if i == j else INF for j in range(n)] for i in range(n)]
    for p in range(1, n):
        d[p][0] = min(d[p][0], 0)
        if horizon is not None:
            d[0][p] = min(d[0][p], horizon)
    for u, v, lo, hi in cons:
        if u == v:
            if (hi is not None and hi < 0) or (lo is not None and lo > 0):
                d[u][u] = -1  # a negative self-loop
            continue
        if hi is not None:
            d[u][v] = min(d[u][v], hi)
        if lo is not None:
            d[v][u] = min(d[v][u], -lo)
    return d


def floyd_warshall(n: int, cons: Sequence[Cons], horizon: int | None) -> list[list[float]] | None:
    """Return all-pairs shortest distances, or None if there is a negative cycle."""
    d = distance_graph(n, cons, horizon)
    for k in range(n):
        dk = d[k]
        for i in range(n):
            dik = d[i][k]
            if dik == INF:
                continue
            di = d[i]
            for j in range(n):
                if dik + dk[j] < di[j]:
                    di[j] = dik + dk[j]
    if any(d[i][i] < 0 for i in range(n)):
        return None
    return d


def bellman_ford_bounds(
    n: int, cons: Sequence[Cons], horizon: int | None
) -> list[tuple[int, int | None]] | None:
    """Return each point's (earliest, latest) by two textbook Bellman-Ford runs, or None."""
    edges: list[tuple[int, int, int]] = []
    for p in range(1, n):
        edges.append((p, 0, 0))
        if horizon is not None:
            edges.append((0, p, horizon))
    for u, v, lo, hi in cons:
        if u == v:
            if (hi is not None and hi < 0) or (lo is not None and lo > 0):
                return None
            continue
        if hi is not None:
            edges.append((u, v, hi))
        if lo is not None:
            edges.append((v, u, -lo))

    def sssp(es: list[tuple[int, int, int]]) -> list[float] | None:
        dist = [INF] * n
        dist[0] = 0
        for _ in range(n):
            changed = False
            for a, b, w in es:
                if dist[a] + w < dist[b]:
                    dist[b] = dist[a] + w
                    changed = True
            if not changed:
                return dist
        return None  # still changing after n passes: a negative cycle

    fwd = sssp(edges)
    back = sssp([(b, a, w) for a, b, w in edges])
    if fwd is None or back is None:
        return None
    return [(int(-back[p]), None if fwd[p] == INF else int(fwd[p])) for p in range(n)]


def planted_cycle_network(
    seed: int, n: int, k: int, extra: int, horizon: int = 100_000
) -> tuple[list[tuple[int, int, int | None, int | None, str]], list[tuple], set[str]]:
    """Return (background, cycle constraints, cycle labels) with a unique negative cycle.

    The background is satisfied by a hidden schedule ``T`` with a slack of at least 1000 on
    every side, and ``T`` lies at least 1000 away from 0 and the horizon.  The cycle's edges
    are tight under ``T`` except one, which is 1 too small.  The weight of any cycle is the
    sum of its reduced costs ``w + T[tail] - T[head]``, so every cycle other than the
    planted one has a reduced cost of at least 1000 somewhere and is positive.
    """
    rng = random.Random(seed)
    t = [0] + [rng.randint(1000, horizon - 1000) for _ in range(n - 1)]
    background = []
    for i in range(extra):
        u, v = rng.randrange(n), rng.randrange(n)
        if u == v:
            continue
        d = t[v] - t[u]
        lo = rng.choice([None, d - rng.randint(1000, 3000)])
        hi = rng.choice([None, d + rng.randint(1000, 3000)])
        background.append((u, v, lo, hi, f"bg{i}"))
    points = rng.sample(range(1, n), k) if k < n else list(range(1, n))
    if rng.random() < 0.3:
        points[0] = 0  # through the origin
    short = rng.randrange(len(points))
    cycle = []
    for i, a in enumerate(points):
        b = points[(i + 1) % len(points)]
        w = t[b] - t[a] - (1 if i == short else 0)
        lo = rng.choice([None, w - rng.randint(1000, 3000)])
        cycle.append((a, b, lo, w, f"cyc{i}"))
    return background, cycle, {c[4] for c in cycle}
