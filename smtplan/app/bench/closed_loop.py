"""Long closed-loop runs: does a tick's cost stay flat as the run goes on?

1. 24 simulated hours at 1 s ticks on the hospital domain, a child skipping school every 10
   minutes (scripted readings: bedroom, corridor a minute later, school a minute after that;
   John asleep every other time), with the built-in executor: tick latency median and p99 in
   the first and in the last hour, peak memory, simulated seconds per wall second.
   Targets: last hour's median within 1.2x of the first hour's, peak memory <= 150 MB, at
   least 1,000 simulated seconds per wall second.
2. The Lucia traces (testProactivePlanningLucia.ddl, location.st and stove.st) repeated 10x and
   100x, a new cycle every 25 s: the median tick by block of 50 ticks.  The original grows from
   about 25 ms to 1.3 s per tick over 500 ticks of that run and stops keeping up with its 1 s
   period after about 400 ticks.

Both plan through one :class:`~smtplan.planning.solve.Planner` per run.  A missed target says
where the time (or the memory) goes: the ticks with and without a solve, the solves' median,
the memory before the run and the activities the run keeps.  Both run the checkout's
scenarios (``experiments/trials``, ``tests/execution/scenarios``).

    python -m smtplan.app.bench.closed_loop [--quick] [--hours 24] [--json PATH]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import (
    LUCIA,
    checkout,
    peak_rss_mb,
    percentile,
    rss_mb,
    run_main,
    write_json,
)
from smtplan.app.bench.targets import LOOP_MEMORY, LOOP_RATIO, verdict
from smtplan.core.errors import ScenarioError
from smtplan.core.refs import Reading
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.solve import Planner
from smtplan.scenario.loader import load_scenario


def hospital_readings(hours: float, period_ms: int = 600_000) -> list[Reading]:
    """A child skipping school every ``period_ms``, John asleep every other time."""
    out = []
    t, k = 0, 0
    end = int(hours * 3_600_000)
    while t < end:
        out += [
            Reading(t, "ChildLocation", "Bedroom", None, "bench"),
            Reading(t + 60_000, "ChildLocation", "Corridor", None, "bench"),
            Reading(t + 120_000, "ChildLocation", "School", None, "bench"),
            Reading(t, "OtherChild", "Sleeping" if k % 2 else "None", None, "bench"),
        ]
        t += period_ms
        k += 1
    return out


#: at least this many simulated seconds per wall second
RATE = 1000.0


def long_run(root: Path, hours: float) -> dict[str, Any]:
    """Run the hospital for ``hours`` at 1 s ticks; measure the first and the last hour."""
    sc = load_scenario(root / "experiments" / "trials" / "trial1.toml")
    horizon = int(hours * 3_600_000) + 600_000
    cfg = replace(ExecutiveConfig.from_scenario(sc), horizon=horizon)
    rss_before = rss_mb()
    planner = Planner()
    sensors = ScriptedSensors(hospital_readings(hours))
    ex = Executive(cfg, sensors, BuiltinExecutor(), planner=planner)
    t0 = time.perf_counter()
    ex.run(int(hours * 3_600_000))
    wall = time.perf_counter() - t0
    planner.close()
    ticks = [1000 * x for x in ex.tick_seconds]
    hour = 3600
    first, last = ticks[:hour], ticks[-hour:]
    solves = [1000 * x for x in ex.solve_seconds]
    row: dict[str, Any] = {
        "hours": hours,
        "ticks": len(ticks),
        "wall_s": round(wall, 2),
        "sim_s_per_wall_s": round(hours * 3600 / wall, 1),
        "first_hour_median_ms": round(statistics.median(first), 4),
        "first_hour_p99_ms": round(percentile(first, 0.99), 3),
        "last_hour_median_ms": round(statistics.median(last), 4),
        "last_hour_p99_ms": round(percentile(last, 0.99), 3),
        "first_hour_s": round(sum(first) / 1000, 3),
        "last_hour_s": round(sum(last) / 1000, 3),
        "solves": ex.solves,
        "solve_median_ms": round(statistics.median(solves), 3) if solves else None,
        "solve_s": round(sum(solves) / 1000, 3),
        "dispatched": len(ex.dispatched),
        "episodes_welcomed": ex.dispatched.count("RobotInteraction::Welcome"),
        "live_activities_at_end": len(ex.problem().existing),
        "history_activities": len(ex.records),
        "rss_before_mb": round(rss_before, 1),
        "peak_rss_mb": round(peak_rss_mb(), 1),
    }
    ratio = row["last_hour_median_ms"] / max(row["first_hour_median_ms"], 1e-9)
    row["last_over_first"] = round(ratio, 3)
    print(
        f"{hours:g} h: {row['ticks']} ticks in {wall:.1f} s wall = "
        f"{row['sim_s_per_wall_s']:.0f} sim s / wall s; tick median first hour "
        f"{row['first_hour_median_ms']:.4f} ms, last hour {row['last_hour_median_ms']:.4f} ms "
        f"(ratio {ratio:.2f}); p99 {row['first_hour_p99_ms']:.2f} / "
        f"{row['last_hour_p99_ms']:.2f} ms"
    )
    print(
        f"  {row['solves']} solves, {row['dispatched']} behaviours, "
        f"{row['episodes_welcomed']} children welcomed; live activities at the end "
        f"{row['live_activities_at_end']} of {row['history_activities']}; RSS before the run "
        f"{row['rss_before_mb']:.0f} MB, peak {row['peak_rss_mb']:.0f} MB"
    )
    return row


def judge(row: dict[str, Any]) -> list[dict[str, Any]]:
    """The long run's targets, met or missed, with where its time and memory go."""
    ratio = row["last_hour_median_ms"] / max(row["first_hour_median_ms"], 1e-9)
    solve = row.get("solve_median_ms")
    where_time = (
        f"of the ticks: the first hour {row.get('first_hour_s', 0):.1f} s, the last "
        f"{row.get('last_hour_s', 0):.1f} s; {row['solves']} solves over the run took "
        f"{row.get('solve_s', 0):.1f} s (median {solve if solve is not None else '-'} ms), "
        f"{row['live_activities_at_end']} live activities at the end"
    )
    rss = row["peak_rss_mb"]
    where_memory = (
        f"of {rss:.0f} MB: {row.get('rss_before_mb', 0):.0f} MB before the run (the interpreter, "
        f"Z3, the scenario), the rest over the run, which keeps {row['history_activities']} "
        f"activity records ({row['live_activities_at_end']} live)"
    )
    rate = row["sim_s_per_wall_s"]
    return [
        verdict(
            LOOP_RATIO,
            f"{ratio:.2f}x over {row['hours']:g} h",
            ratio <= LOOP_RATIO.limits[0],
            where_time,
        ),
        verdict(LOOP_MEMORY, f"{rss:.0f} MB", rss <= LOOP_MEMORY.limits[0], where_memory),
        {
            "key": "loop-rate",
            "target": f"closed loop: >= {RATE:,.0f} simulated s per wall s",
            "value": f"{rate:.0f}",
            "pass": rate >= RATE,
        },
    ]


def lucia_repeated(root: Path, times: int) -> dict[str, Any]:
    """The Lucia traces repeated ``times`` times: the median tick by block of 50 ticks."""
    sc = load_scenario(root / LUCIA)
    base = [r for r in sc.readings()]
    readings = []
    for k in range(times):
        off = k * 25_000
        # each cycle starts from the living room with the stove off
        readings += [replace(r, time=r.time + off) for r in base]
    horizon = times * 25_000 + 100_000
    cfg = replace(ExecutiveConfig.from_scenario(sc), horizon=horizon)
    planner = Planner()
    ex = Executive(cfg, ScriptedSensors(readings), BuiltinExecutor(), planner=planner)
    ex.run(times * 25_000)
    planner.close()
    ticks = [1000 * x for x in ex.tick_seconds]
    blocks = [round(statistics.median(ticks[i : i + 50]), 4) for i in range(0, len(ticks), 50)]
    print(
        f"Lucia x{times}: {len(ticks)} ticks, {ex.solves} solves, "
        f"{ex.dispatched.count('Robot::SayWarning()')} warnings; median tick by block of 50: "
        + " ".join(f"{b:.3f}" for b in blocks[:12])
        + (" ..." if len(blocks) > 12 else "")
        + f" (last block {blocks[-1]:.3f} ms)"
    )
    return {
        "repeats": times,
        "ticks": len(ticks),
        "solves": ex.solves,
        "warnings": ex.dispatched.count("Robot::SayWarning()"),
        "block_medians_ms": blocks,
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="short runs (for CI)")
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    root = checkout("closed-loop")
    hours = 2.0 if args.quick else args.hours
    row = long_run(root, hours)
    try:
        lucia = [lucia_repeated(root, n) for n in ((2, 10) if args.quick else (10, 100))]
    except ScenarioError as exc:  # the meta-CSP corpus is not next to this checkout
        print(f"Lucia runs skipped: {exc}")
        lucia = []
    targets = judge(row)
    for t in targets:
        print(f"target {t['target']}: {t['value']} {'PASS' if t['pass'] else 'MISS'}")
    if args.json:
        write_json(
            args.json,
            {"benchmark": "closed-loop", "long_run": row, "lucia": lucia, "targets": targets},
        )
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
