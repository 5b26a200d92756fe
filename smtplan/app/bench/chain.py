"""Benchmark a temporal network built one constraint at a time: a chain of activities.

A plan grows by single additions: each activity is two points with a ``Duration[10, 20]``
between them, and each follows the previous one with a gap of at least 1 (``Before``), inside
a horizon of ``100 n``.  Every constraint is posted on its own (:meth:`STN.add_constraint`),
and the bounds are asked for as a planner would:

* ``forward``: the chain built in time order, every bound asked for once at the end (the
  target: 5,000 activities within 5 s on a 2-core machine);
* ``forward, asked each time``: the same, asking the new activity's bounds after every
  addition (each answer is exact, so each addition costs the points whose latest time moves:
  every point before it);
* ``backward``: the chain built from its last activity to its first, bounds at the end (every
  addition moves the earliest time of every later activity).

Every row checks its final bounds against :meth:`STN.recompute` (from scratch).

Run ``python -m smtplan.app.bench.chain`` (500, 1,000 and 5,000 activities; ``--quick``: 200 and
1,000; ``--sizes``), ``--json PATH`` to write the results.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from enum import StrEnum
from pathlib import Path

from smtplan.app.bench.common import run_main, write_json
from smtplan.app.bench.targets import CHAIN, verdict
from smtplan.temporal.stn import STN

__all__ = ["Mode", "Row", "build_chain", "main"]

#: The target on a 2-core machine: (mode, activities, limit in seconds).
TARGET = ("forward", 5_000, CHAIN.limits[0])

#: Above this many activities the quadratic modes are not run (they would take minutes).
QUADRATIC_MAX = 2_000


class Mode(StrEnum):
    """How the chain is built and when its bounds are asked for."""

    FORWARD = "forward"
    ASKED = "forward, asked each time"
    BACKWARD = "backward"


@dataclass
class Row:
    """One measurement: the seconds to build the chain and answer its bounds (``build_s`` of
    them posting the constraints, ``bounds_s`` answering every bound at the end)."""

    mode: Mode
    activities: int
    seconds: float
    per_constraint_us: float
    agree: bool
    build_s: float = 0.0
    bounds_s: float = 0.0


def build_chain(n: int, mode: Mode) -> STN:
    """Build the chain of ``n`` activities in ``mode``, one constraint at a time."""
    stn = STN(100 * n)
    prev: int | None = None
    for _ in range(n):
        s, e = stn.add_point(), stn.add_point()
        stn.add_constraint(s, e, 10, 20, "Duration")
        if prev is not None:
            if mode is Mode.BACKWARD:
                stn.add_constraint(e, prev, 1, None, "Before")
            else:
                stn.add_constraint(prev, s, 1, None, "Before")
        prev = s if mode is Mode.BACKWARD else e
        if mode is Mode.ASKED:
            stn.bounds(s)
            stn.bounds(e)
    return stn


def measure(n: int, mode: Mode) -> Row:
    """Time building the chain and asking every bound; check them against a recomputation."""
    t0 = time.perf_counter()
    stn = build_chain(n, mode)
    t1 = time.perf_counter()
    bounds = stn.all_bounds()
    seconds = time.perf_counter() - t0
    fresh = stn.copy()
    fresh.recompute()
    n_constraints = stn.n_constraints
    return Row(
        mode,
        n,
        seconds,
        1e6 * seconds / n_constraints,
        fresh.all_bounds() == bounds,
        round(t1 - t0, 4),
        round(t0 + seconds - t1, 4),
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print (and optionally write) its figures."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="200 and 1,000 activities")
    ap.add_argument("--sizes", type=int, nargs="+", help="numbers of activities")
    ap.add_argument("--json", type=Path, help="write the results as JSON here")
    args = ap.parse_args(argv)
    sizes = args.sizes or ([200, 1_000] if args.quick else [500, 1_000, TARGET[1]])
    rows = []
    for n in sizes:
        for mode in Mode:
            if mode is not Mode.FORWARD and n > QUADRATIC_MAX:
                continue
            rows.append(measure(n, mode))
            print(f"measured {mode} n={n}", file=sys.stderr, flush=True)
    print("| build | activities | seconds | per constraint | bounds agree |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r.mode} | {r.activities} | {r.seconds:.3f} | {r.per_constraint_us:.1f} us | "
            f"{r.agree} |"
        )
    target_mode, size, limit = TARGET
    mode = Mode(target_mode)
    hit = [r for r in rows if r.mode is mode and r.activities == size]
    label = f"{size:,} activities built {mode}, one constraint at a time, <= {limit:g} s"
    targets = []
    print("\ntargets (2-core machine):")
    if hit:
        r = hit[0]
        ok = r.seconds <= limit
        where = (
            f"of {r.seconds:.2f} s: posting the {2 * size - 1:,} constraints {r.build_s:.2f} s, "
            f"the bounds at the end {r.bounds_s:.2f} s"
        )
        targets.append(verdict(CHAIN, f"{r.seconds:.2f} s", ok, where))
        print(f"  {'PASS' if ok else 'MISS'} {label}: {r.seconds:.2f} s")
    else:
        print(f"  {label}: not measured at these sizes")
    if args.json:
        write_json(args.json, {"rows": [asdict(r) for r in rows], "targets": targets})
    return 0 if all(r.agree for r in rows) else 1


if __name__ == "__main__":
    sys.exit(run_main(main))
