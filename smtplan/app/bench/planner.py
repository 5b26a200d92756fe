"""Benchmark the planner on the testSimplePlanner domain with k robots.

For each k, a generated variant of ``testSimplePlanner.ddl`` has actuators Robot1..Robotk, each
with a MoveTo() that needs the shared LocalizationService (by RFID, impossible for its usbport,
or by the laser scanner), and one goal ``Robot<i>::MoveTo()`` with ``Duration[7,INF]`` per
robot.  Prints the median plan time of 5 fresh solves (``plan``: each problem is one moment) in
one process, after untimed ones that warm it (:data:`~smtplan.app.bench.timing.WARM_S` of
solving, :func:`~smtplan.app.bench.common.timed_plans`), and the activities in the plan, next to the
original's measurements on this kind of machine (44 ms at k = 32, 154 ms at 64, 1.0 s at 128,
about 6 s at 240, no plan at all for k >= 260: its fixed capacity of 500 activities), and where
a solve's time goes (one more solve, its phases timed).  Targets: k = 16 / 64 / 256 / 1000 in
<= 20 / 50 / 200 / 1500 ms.  A run of some sizes (``--sizes``) replaces their rows in the JSON
and keeps the others.

    python -m smtplan.app.bench.planner [--quick] [--sizes 2 4 8] [--json PATH]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import (
    PhaseTimer,
    merge_rows,
    read_json,
    run_main,
    shares,
    timed_plans,
    where_text,
    write_json,
)
from smtplan.app.bench.targets import PLANNER_K, verdict
from smtplan.app.bench.timing import WARM_S
from smtplan.core.settings import Settings
from smtplan.core.why import Why
from smtplan.ddl import parse_domain, parse_unary_constraint
from smtplan.planning.problem import Goal, Problem
from smtplan.planning.solve import plan

ORIGINAL_MS = {32: 44, 64: 154, 128: 1000, 240: 6000}
TARGETS_MS = {k: t.limits[0] for k, t in PLANNER_K.items()}
#: a size's timed solves stop once its solving has taken this long (seconds)
LIMIT_S = 120.0


def domain_text(k: int) -> str:
    """testSimplePlanner.ddl with k robots instead of two."""
    lines = [
        "(Domain TestDomK)",
        "(Resource power 5)",
        "(Resource usbport 6)",
        "(Resource serialport 1)",
    ]
    lines += [f"(Actuator Robot{i})" for i in range(1, k + 1)]
    lines += [
        "(Actuator LocalizationService)",
        "(Actuator RFIDReader1)",
        "(Actuator LaserScanner1)",
    ]
    for i in range(1, k + 1):
        lines.append(
            f"(SimpleOperator (Head Robot{i}::MoveTo()) (RequiredState req1 "
            "LocalizationService::Localization()) (Constraint During(Head,req1)) "
            "(Constraint Duration[5,INF](Head)))"
        )
    lines += [
        "(SimpleOperator (Head LocalizationService::Localization()) "
        "(RequiredState req1 RFIDReader1::On()) (Constraint During(Head,req1)))",
        "(SimpleOperator (Head LocalizationService::Localization()) "
        "(RequiredState req1 LaserScanner1::On()) (Constraint During(Head,req1)))",
        "(SimpleOperator (Head RFIDReader1::On()) (RequiredResource power(5)) "
        "(RequiredResource usbport(7)))",
        "(SimpleOperator (Head LaserScanner1::On()) (RequiredResource serialport(1)) "
        "(RequiredResource power(5)))",
    ]
    return "\n".join(lines)


def problem(k: int) -> Problem:
    """The planning problem of :func:`domain_text` with ``k`` robots: a MoveTo goal each."""
    dom = parse_domain(domain_text(k), f"testSimplePlanner-k{k}.ddl")
    dur = parse_unary_constraint("Duration[7,INF]")
    goals = tuple(
        Goal(
            key=f"goal{i}",
            ref=dom.operators[i - 1].head,
            why=Why("goal", f"goal {i}"),
            constraints=(dur,),
        )
        for i in range(1, k + 1)
    )
    return Problem(
        domain=dom, now=0, horizon=600 + 10 * k, goals=goals, settings=Settings(timeout_ms=60_000)
    )


def run(sizes: Sequence[int], repeats: int) -> list[dict[str, Any]]:
    """Plan each size ``repeats`` times (and once more with its phases timed)."""
    rows = []
    timer = PhaseTimer()
    for k in sizes:
        pr = problem(k)
        times, plans = timed_plans(pr, repeats, LIMIT_S)
        result = plans[-1]
        with timer.installed(), timer.measure() as phases:
            t0 = time.perf_counter()
            plan(pr)
            timed = time.perf_counter() - t0
        ms = 1000 * statistics.median(times)
        rows.append(
            {
                "k": k,
                "median_ms": round(ms, 2),
                "activities": len(result.activities),
                "status": result.status,
                "optimal": result.optimal,
                "original_ms": ORIGINAL_MS.get(k),
                "warm_s": WARM_S,
                "target_ms": TARGETS_MS.get(k),
                "phase_shares": shares(phases, timed),
            }
        )
        orig = ORIGINAL_MS.get(k)
        print(
            f"k={k:5d}  plan {ms:9.1f} ms  activities {len(result.activities):5d}  "
            f"{result.status:8s} optimal={result.optimal!s:5s}  original "
            f"{'' if orig is None else str(orig) + ' ms':>8s}",
            flush=True,
        )
    return rows


def judge(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The targets of the sizes measured, met or missed."""
    out = []
    for r in rows:
        target = PLANNER_K.get(r["k"])
        if target is None:
            continue
        where = where_text(r.get("phase_shares", {}), f"a {r['median_ms']:.0f} ms solve")
        passed = r["median_ms"] <= target.limits[0]
        out.append(verdict(target, f"{r['median_ms']:.0f} ms", passed, where))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only (for CI)")
    ap.add_argument("--sizes", type=int, nargs="+")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    sizes = args.sizes or ([2, 4, 16] if args.quick else [2, 4, 8, 16, 32, 64, 128, 256, 1000])
    measured = run(sizes, 2 if args.quick else args.repeats)
    rows = merge_rows(read_json(args.json).get("rows", []), measured, lambda r: r["k"])
    targets = judge(rows)
    for t in targets:
        print(f"target {t['target']}: {t['value']} {'PASS' if t['pass'] else 'MISS'}")
    if args.json:
        write_json(args.json, {"benchmark": "planner-k-robots", "rows": rows, "targets": targets})
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
