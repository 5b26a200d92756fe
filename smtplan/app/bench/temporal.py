"""Benchmark the temporal core against scipy's Bellman-Ford on the same networks.

Two families of consistent networks, built from a hidden schedule so that they are feasible:

* ``random``: ``n`` time points (the origin included) at random times in ``[0, H]``, a chain
  through them in time order and ``2n`` constraints between random pairs, each bounding the
  pair's difference in the schedule with a random slack of up to 100 on either side.
* ``plan``: a chain of activities (two points each, ``S <= E``) with ``Duration``, consecutive
  activities linked by ``Before`` or ``Meets``, and one in five carrying a sub-activity
  ``During`` it; the shape a plan has.

For each network and size it measures, side by side with the reference (scipy's
``csgraph.bellman_ford`` from the origin on the distance graph and on its transpose, i.e. the
same earliest and latest times; scipy has no incremental mode, so its cost per added or
removed constraint is one such recomputation):

* ``bounds``: every point's bounds from scratch (:meth:`STN.recompute`, Goldberg-Radzik and
  Dijkstra on reduced costs) against the two Bellman-Ford runs;
* ``add``: the median time to add one constraint incrementally (random pairs, bounds around
  the hidden schedule's difference, so they often tighten);
* ``remove``: the median and worst time to remove a random constraint;
* ``z3``: Z3's check of the tracked encoding (``check_with_z3``; the time of ``check`` and,
  in brackets, everything: writing, parsing, solving and decoding) against one Bellman-Ford
  run from the origin (consistency);
* ``memory``: the peak memory (tracemalloc) of building the STN from the edge list against
  building scipy's sparse matrix.

Run ``python -m smtplan.app.bench.temporal`` (sizes 100, 1,000, 10,000 and 50,000; a few
minutes, most of it in scipy and Z3 at 50,000), ``--quick`` for the small sizes only (a few
seconds), ``--sizes 1000 5000`` for others, ``--json PATH`` to write the results.  The
references need scipy and networkx (``pip install 'smtplan[bench]'``); without them the
benchmark says so and measures nothing.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import random
import statistics
import sys
import time
import tracemalloc
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from smtplan.app.bench.common import run_main, write_json
from smtplan.encode.dl import check_with_z3
from smtplan.temporal.stn import STN, Interval, relation_constraints

if TYPE_CHECKING:
    import networkx as nx
    from scipy.sparse import csr_matrix

#: the references' packages (the ``bench`` extra), imported where they are used
REFERENCES = ("scipy", "networkx")

Edge = tuple[int, int, int | None, int | None, str]

#: The targets on a 2-core machine: (measure, size, limit in seconds).
TARGETS = (
    ("bounds", 10_000, 0.5),
    ("bounds/ref", 10_000, 3.0),
    ("add", 1_000, 0.1e-3),
    ("remove", 10_000, 0.5),
    ("z3", 10_000, 2.0),
)


@dataclass
class Network:
    """A benchmark network: its points, constraints and a schedule that satisfies them."""

    kind: str
    n: int
    horizon: int
    edges: list[Edge]
    schedule: list[int]


@dataclass
class Row:
    """The measurements of one network (seconds and bytes; ``ref_*`` are scipy's)."""

    kind: str
    n: int
    constraints: int
    build: float = 0.0
    bounds: float = 0.0
    ref_bounds: float = 0.0
    scipy_bounds: float = 0.0
    nx_bounds: float = 0.0
    add: float = 0.0
    remove: float = 0.0
    remove_max: float = 0.0
    z3: float = 0.0
    z3_total: float = 0.0
    ref_check: float = 0.0
    memory: int = 0
    ref_memory: int = 0
    agree: bool = False
    notes: list[str] = field(default_factory=list)


# -- networks -------------------------------------------------------------------------------


def random_network(n: int, seed: int) -> Network:
    """Return a random consistent network with ``n`` points (see the module docstring)."""
    rng = random.Random(seed)
    horizon = 100 * n
    t = [0] + [rng.randint(0, horizon) for _ in range(n - 1)]
    edges: list[Edge] = []
    prev = 0
    for p in sorted(range(1, n), key=t.__getitem__):
        d = t[p] - t[prev]
        edges.append((prev, p, max(0, d - rng.randint(0, 20)), d + rng.randint(0, 50), f"c{p}"))
        prev = p
    for i in range(2 * n):
        u, v = rng.randrange(n), rng.randrange(n)
        if u != v:
            d = t[v] - t[u]
            edges.append((u, v, d - rng.randint(0, 100), d + rng.randint(0, 100), f"r{i}"))
    return Network("random", n, horizon, edges, t)


def plan_network(n: int, seed: int) -> Network:
    """Return a plan-shaped consistent network with about ``n`` points."""
    rng = random.Random(seed)
    horizon = 100 * n
    edges: list[Edge] = []
    schedule = [0]
    now = 0

    def activity(start: int, length: int) -> Interval:
        iv = Interval(len(schedule), len(schedule) + 1)
        schedule.extend((start, start + length))
        edges.append((iv.start, iv.end, 0, None, f"a{iv.start}"))
        return iv

    def post(
        kind: str,
        bounds: list[tuple[int | None, int | None]],
        a: Interval,
        b: Interval | None = None,
    ) -> None:
        label = f"{kind}@{a.start}"
        for u, v, lo, hi in relation_constraints(kind, bounds, a, b, horizon=horizon):
            edges.append((u, v, lo, hi, label))

    prev: Interval | None = None
    while len(schedule) + 4 <= n:
        gap = rng.choice((0, 0, 0, rng.randint(1, 30)))
        length = rng.randint(20, 60)
        iv = activity(now + gap, length)
        post("Duration", [(max(0, length - rng.randint(0, 10)), length + rng.randint(0, 40))], iv)
        if prev is not None:
            if gap == 0:
                post("Meets", [], prev, iv)
            else:
                post("Before", [(1, gap + rng.randint(0, 50))], prev, iv)
        if rng.random() < 0.2:
            sub_start = now + gap + rng.randint(1, 5)
            sub = activity(sub_start, rng.randint(1, 10))
            post("Duration", [(1, 15)], sub)
            post("During", [(1, None), (1, None)], sub, iv)
        now += gap + length
        prev = iv
    return Network("plan", len(schedule), horizon, edges, schedule)


# -- our side -------------------------------------------------------------------------------


def build_stn(net: Network) -> STN:
    """Build the network's STN in one batch."""
    stn = STN(net.horizon)
    for _ in range(net.n - 1):
        stn.add_point()
    stn.add_constraints(net.edges)
    return stn


def random_additions(net: Network, k: int, seed: int) -> list[Edge]:
    """Return ``k`` constraints the hidden schedule satisfies (random pairs, random slack)."""
    rng = random.Random(seed)
    out: list[Edge] = []
    for i in range(k):
        u, v = rng.randrange(net.n), rng.randrange(net.n)
        d = net.schedule[v] - net.schedule[u]
        out.append((u, v, d - rng.randint(0, 100), d + rng.randint(0, 100), f"add{i}"))
    return out


# -- the reference --------------------------------------------------------------------------


def distance_matrix(net: Network) -> csr_matrix:
    """Return the distance graph (implicit bounds included) as a scipy sparse matrix.

    Parallel edges are merged to their least weight first (a sparse matrix would add them).
    Explicit zeros stay edges: scipy's csgraph treats stored zeros of a sparse matrix as edges.
    """
    from scipy.sparse import csr_matrix

    best: dict[tuple[int, int], int] = {}

    def put(a: int, b: int, w: int) -> None:
        if a != b and w < best.get((a, b), w + 1):
            best[(a, b)] = w

    for u, v, lo, hi, _ in net.edges:
        if hi is not None:
            put(u, v, hi)
        if lo is not None:
            put(v, u, -lo)
    for p in range(1, net.n):
        put(p, 0, 0)
        put(0, p, net.horizon)
    keys = list(best)
    rows = np.fromiter((k[0] for k in keys), dtype=np.int64, count=len(keys))
    cols = np.fromiter((k[1] for k in keys), dtype=np.int64, count=len(keys))
    data = np.fromiter((best[k] for k in keys), dtype=np.float64, count=len(keys))
    return csr_matrix((data, (rows, cols)), shape=(net.n, net.n))


def scipy_bounds(graph: csr_matrix, transposed: csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """Return (earliest, latest) of every point by two Bellman-Ford runs from the origin."""
    from scipy.sparse.csgraph import bellman_ford

    latest = bellman_ford(graph, directed=True, indices=0)
    to_origin = bellman_ford(transposed, directed=True, indices=0)
    return -to_origin, latest


def nx_bounds(graph: nx.DiGraph, reverse: nx.DiGraph) -> tuple[dict[int, float], dict[int, float]]:
    """Return (earliest, latest) by networkx's Goldberg-Radzik from the origin, both ways."""
    import networkx as nx

    latest = nx.goldberg_radzik(graph, 0)[1]
    to_origin = nx.goldberg_radzik(reverse, 0)[1]
    return {p: -d for p, d in to_origin.items()}, latest


def nx_graph(graph: csr_matrix) -> nx.DiGraph:
    """Return the distance graph as a networkx graph (stored zeros kept as edges)."""
    import networkx as nx

    coo = graph.tocoo()
    g = nx.DiGraph()
    g.add_nodes_from(range(graph.shape[0]))
    g.add_weighted_edges_from(
        zip(coo.row.tolist(), coo.col.tolist(), coo.data.astype(int).tolist(), strict=True)
    )
    return g


# -- measuring ------------------------------------------------------------------------------


def timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    """Run ``fn`` once and return (seconds, result)."""
    gc.collect()
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def peak_memory(fn: Callable[[], Any]) -> int:
    """Return the peak traced memory (bytes) while ``fn`` runs (its result is dropped)."""
    gc.collect()
    tracemalloc.start()
    try:
        keep = fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    del keep
    return peak


def measure(net: Network, *, seed: int, z3: bool, adds: int, removes: int, scipy_max: int) -> Row:
    """Measure one network."""
    import networkx as nx
    from scipy.sparse.csgraph import bellman_ford

    row = Row(net.kind, net.n, len(net.edges))
    row.build, stn = timed(lambda: build_stn(net))
    row.bounds, _ = timed(stn.recompute)

    graph = distance_matrix(net)
    g = nx_graph(graph)
    rg = g.reverse(copy=True)
    row.nx_bounds, (ref_est, ref_lst) = timed(lambda: nx_bounds(g, rg))
    nx_check, _ = timed(lambda: nx.goldberg_radzik(g, 0))
    row.ref_check = nx_check
    row.ref_bounds = row.nx_bounds
    if net.n <= scipy_max:
        transposed = graph.T.tocsr()
        row.scipy_bounds, (est, lst) = timed(lambda: scipy_bounds(graph, transposed))
        scipy_check, _ = timed(lambda: bellman_ford(graph, directed=True, indices=0))
        row.ref_bounds = min(row.scipy_bounds, row.nx_bounds)
        row.ref_check = min(scipy_check, nx_check)
        if not all(est[p] == ref_est[p] and lst[p] == ref_lst[p] for p in range(net.n)):
            row.notes.append("scipy and networkx disagree")
    else:
        row.notes.append("scipy skipped (--scipy-max)")
    mine = stn.all_bounds()
    row.agree = all(mine[p] == (ref_est[p], ref_lst[p]) for p in range(net.n))

    # Incremental adds on a copy, one at a time (the schedule satisfies all of them).
    work = stn.copy()
    times = []
    for u, v, lo, hi, label in random_additions(net, adds, seed + 1):
        t0 = time.perf_counter()
        work.add_constraint(u, v, lo, hi, label)
        times.append(time.perf_counter() - t0)
    row.add = statistics.median(times)

    # Removals of random constraints from the built network.
    rng = random.Random(seed + 2)
    cids = [cid for cid, _ in stn.constraints()]
    times = []
    for cid in rng.sample(cids, min(removes, len(cids))):
        t0 = time.perf_counter()
        stn.remove_constraint(cid)
        times.append(time.perf_counter() - t0)
    row.remove = statistics.median(times)
    row.remove_max = max(times)

    if z3:
        fresh = build_stn(net)
        t0 = time.perf_counter()
        verdict = check_with_z3(fresh)
        row.z3_total = time.perf_counter() - t0
        row.z3 = verdict.seconds
        if not verdict.consistent:
            row.notes.append(f"z3 says {verdict.status}")
    row.memory = peak_memory(lambda: build_stn(net))
    row.ref_memory = peak_memory(lambda: distance_matrix(net))
    return row


# -- reporting ------------------------------------------------------------------------------


def _ms(s: float) -> str:
    return f"{s * 1e3:9.3f}" if s < 1 else f"{s * 1e3:9.0f}"


def _ratio(a: float, b: float) -> str:
    if b <= 0:
        return f"{'-':>8}"
    r = a / b
    return f"{r:7.2f}x" if r >= 0.01 else f"{r:7.0e}x"


def print_table(rows: list[Row]) -> None:
    """Print the measurements side by side with the reference."""
    head = (
        f"{'network':>8} {'points':>7} {'constr':>7} | {'bounds':>9} {'scipy':>9} {'nx-GR':>9} "
        f"{'ratio':>8} | {'add':>9} {'ratio':>8} | {'rm med':>9} {'rm max':>9} {'ratio':>8} | "
        f"{'z3 check':>9} {'z3 all':>9} {'ref':>9} {'ratio':>8} | "
        f"{'MB':>6} {'scipy':>6} {'ratio':>6} | {'build':>9} ok"
    )
    print("times in ms; ratios are ours / the faster reference")
    print(head)
    print("-" * len(head))
    for r in rows:
        z3 = (
            f"{_ms(r.z3)} {_ms(r.z3_total)} {_ms(r.ref_check)} {_ratio(r.z3, r.ref_check)}"
            if r.z3_total
            else f"{'-':>9} {'-':>9} {_ms(r.ref_check)} {'-':>8}"
        )
        print(
            f"{r.kind:>8} {r.n:>7} {r.constraints:>7} | {_ms(r.bounds)} "
            f"{_ms(r.scipy_bounds) if r.scipy_bounds else '        -'} "
            f"{_ms(r.nx_bounds)} {_ratio(r.bounds, r.ref_bounds)} | {_ms(r.add)} "
            f"{_ratio(r.add, r.ref_bounds)} | {_ms(r.remove)} {_ms(r.remove_max)} "
            f"{_ratio(r.remove_max, r.ref_bounds)} | {z3} | "
            f"{r.memory / 2**20:6.1f} {r.ref_memory / 2**20:6.1f} "
            f"{r.memory / max(1, r.ref_memory):5.1f}x | {_ms(r.build)} "
            f"{'yes' if r.agree else 'NO'} {' '.join(r.notes)}"
        )
    print(
        "bounds: every point's bounds from scratch (ours: STN.recompute; scipy: csgraph "
        "Bellman-Ford, nx-GR: networkx Goldberg-Radzik, both from the origin both ways)\n"
        "add: median incremental add (the references recompute); rm: removal; z3 check: "
        "Z3's check() of the tracked encoding, z3 all: writing, parsing, solving, decoding;\n"
        "ref for z3: the faster reference run one way (consistency); MB: peak memory of "
        "building the STN vs scipy's matrix; build: the STN from the edge list in one batch;\n"
        "ok: our bounds equal both references'"
    )


def check_targets(rows: list[Row]) -> list[dict[str, Any]]:
    """Compare the measurements with the targets; return one verdict per target and network."""
    out = []
    for measure_name, size, limit in TARGETS:
        for r in rows:
            if r.n < size * 0.9 or r.n > size * 1.1:
                continue
            if measure_name == "bounds":
                value = r.bounds
            elif measure_name == "bounds/ref":
                value = r.bounds / r.ref_bounds if r.ref_bounds else float("inf")
            elif measure_name == "add":
                value = r.add
            elif measure_name == "remove":
                value = r.remove_max
            elif not r.z3_total:
                continue
            else:
                value = r.z3
            out.append(
                {
                    "target": measure_name,
                    "network": r.kind,
                    "points": r.n,
                    "value": value,
                    "limit": limit,
                    "pass": value <= limit,
                }
            )
    return out


def print_targets(verdicts: list[dict[str, Any]]) -> None:
    """Print the targets with PASS/MISS."""
    if not verdicts:
        print("(no size near a target's size was run)")
        return
    names = {
        "bounds": "all bounds (s)",
        "bounds/ref": "all bounds / best ref",
        "add": "add, median (s)",
        "remove": "remove, worst (s)",
        "z3": "z3 check (s)",
    }
    for v in verdicts:
        unit = "x" if v["target"] == "bounds/ref" else "s"
        print(
            f"  {names[v['target']]:<20} {v['network']:>7} {v['points']:>7}: "
            f"{v['value']:.6f}{unit} <= {v['limit']}{unit}  {'PASS' if v['pass'] else 'MISS'}"
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print (and optionally write) its figures."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only (a few seconds)")
    ap.add_argument("--sizes", type=int, nargs="+", help="numbers of time points")
    ap.add_argument("--kinds", nargs="+", default=["random", "plan"], choices=["random", "plan"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--adds", type=int, default=200, help="incremental adds to time")
    ap.add_argument("--removes", type=int, default=20, help="removals to time")
    ap.add_argument("--no-z3", action="store_true", help="skip the Z3 checks")
    ap.add_argument(
        "--scipy-max",
        type=int,
        default=20_000,
        help="largest size for scipy's Bellman-Ford (about 70 s per run at 50,000 points)",
    )
    ap.add_argument("--json", type=Path, help="write the results as JSON here")
    args = ap.parse_args(argv)
    missing = [m for m in REFERENCES if importlib.util.find_spec(m) is None]
    if missing:
        print(
            f"temporal: the references need {' and '.join(missing)} (pip install "
            "'smtplan[bench]'); skipped"
        )
        return 0
    sizes = args.sizes or ([100, 1000] if args.quick else [100, 1000, 10_000, 50_000])
    rows = []
    for n in sizes:
        for kind in args.kinds:
            net = random_network(n, args.seed) if kind == "random" else plan_network(n, args.seed)
            row = measure(
                net,
                seed=args.seed,
                z3=not args.no_z3,
                adds=args.adds,
                removes=args.removes,
                scipy_max=args.scipy_max,
            )
            rows.append(row)
            print(f"measured {kind} n={net.n}", file=sys.stderr, flush=True)
    print_table(rows)
    print("\ntargets (2-core machine):")
    verdicts = check_targets(rows)
    print_targets(verdicts)
    if args.json:
        write_json(args.json, {"rows": [asdict(r) for r in rows], "targets": verdicts})
    return 0 if all(r.agree for r in rows) else 1


if __name__ == "__main__":
    sys.exit(run_main(main))
