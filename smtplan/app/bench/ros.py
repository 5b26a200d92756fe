"""Benchmark the planner node through a real ROS master: how fast it reacts.

Each run is ``smtplan ros-trial`` on one of the paper's trials (a master on a free loopback
port, the world node and the planner node: three processes, as deployed), to the end of the
story (36 s of the trial's time; the world at ``--rate`` times real time).  Over all runs it
measures, in wall time:

- **sensor message → goal**: from the world node publishing a sensor message (the wall time
  it logs in its ``events.jsonl``) to the planner node sending the goal that message led to
  (the wall time the planner node records in ``summary.json``: ``ros.latency``);
- **result → dispatch**: from the planner node receiving a goal's result to its sending the
  next goal that result led to;

each as median and p95 (target: median <= 20 ms and p95 <= 50 ms), and how long the messages
took between the nodes.  A goal counts as led to by the last input the planner took before
it, within a tick (later, it was scheduled to start then).  Where ROS is not installed the
benchmark says so and measures nothing.

Usage::

    python -m smtplan.app.bench.ros            # trials 1 and 2, 5 seeds each (a few minutes)
    python -m smtplan.app.bench.ros --quick    # trial 2 once (half a minute)
    python -m smtplan.app.bench.ros --json results/ros.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import checkout, percentile, run_main, write_json
from smtplan.core.errors import SmtPlanError

__all__ = ["TARGET_MEDIAN_MS", "TARGET_P95_MS", "latencies", "main", "stats"]

TARGET_MEDIAN_MS = 20.0
TARGET_P95_MS = 50.0
#: the trial's time each run goes to (the welcome is over by about 34 s)
END_MS = 36000


def stats(values: Sequence[float]) -> dict[str, Any]:
    """Count, median, p95 (nearest rank) and maximum of some latencies (ms)."""
    if not values:
        return {"n": 0, "median_ms": None, "p95_ms": None, "max_ms": None}
    return {
        "n": len(values),
        "median_ms": round(statistics.median(values), 3),
        "p95_ms": round(percentile(values, 0.95), 3),
        "max_ms": round(max(values), 3),
    }


def latencies(
    summary: dict[str, Any], world_events: Sequence[dict[str, Any]]
) -> dict[str, list[float]]:
    """A run's latencies (ms): sensor message published to goal sent, result received to goal
    sent, and message published to received (the transport between the nodes).

    A sensor message is the world's last publication of that sensor and value before the
    planner received it.
    """
    published = [
        (e["wall"], e["sensor"], e["value"])
        for e in world_events
        if e.get("type") == "ros" and e.get("what") == "published"
    ]
    out: dict[str, list[float]] = {"sensor_to_goal": [], "result_to_dispatch": [], "transport": []}
    for s in summary["ros"]["latency"]["samples"]:
        if s["input"] == "result":
            out["result_to_dispatch"].append(s["ms"])
            continue
        sensor, _, value = s["what"].partition("=")
        sent = [w for w, n, v in published if n == sensor and v == value and w <= s["wall"]]
        if not sent:
            continue
        transport = (s["wall"] - max(sent)) * 1000
        out["transport"].append(round(transport, 3))
        out["sensor_to_goal"].append(round(transport + s["ms"], 3))
    return out


def _ros_here() -> str | None:
    """Why ROS cannot be used here (None: it can)."""
    check = subprocess.run(
        [sys.executable, "-m", "smtplan.ros.env", "--check"], capture_output=True, text=True
    )
    return None if check.returncode == 0 else check.stderr.strip().removeprefix("smtplan: ")


def run_trial(root: Path, trial: int, seed: int, rate: float, work: Path) -> dict[str, Any]:
    """One ``smtplan ros-trial`` run; its summary, the world's events and its wall time.

    Raises
    ------
    SmtPlanError
        The trial did not finish (its output said why).
    """
    out = work / f"trial{trial}-seed{seed}"
    cmd = [
        sys.executable,
        "-m",
        "smtplan",
        "ros-trial",
        str(root / "experiments" / "trials" / f"trial{trial}.toml"),
        "--out",
        str(out),
        "--end",
        str(END_MS),
        "--seed",
        str(seed),
        "--rate",
        f"{rate:g}",
    ]
    env = {**os.environ, "ROS_HOME": str(work / "ros_home")}
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SmtPlanError(f"trial {trial} (seed {seed}) failed: {done.stderr.strip()}")
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    world = [
        json.loads(line)
        for line in (out / "world" / "events.jsonl").read_text(encoding="utf-8").splitlines()
    ]
    return {"summary": summary, "world": world, "wall_s": wall}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="trial 2 once")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per trial (default 5)")
    parser.add_argument("--rate", type=float, default=10.0, help="the world's rate (default 10)")
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    args = parser.parse_args(argv)
    root = checkout("ros")
    why = _ros_here()
    if why is not None:
        print(f"ros: skipped: {why}")
        if args.json is not None:
            write_json(args.json, {"skipped": why})
        return 0
    trials = (2,) if args.quick else (1, 2)
    seeds = range(1, 1 + (args.seeds if args.seeds is not None else (1 if args.quick else 5)))
    runs: list[dict[str, Any]] = []
    pooled: dict[str, list[float]] = {
        "sensor_to_goal": [],
        "result_to_dispatch": [],
        "transport": [],
    }
    print(f"{'trial':<8}{'seed':>5}{'wall s':>8}{'sensor->goal ms':>18}{'result->goal ms':>18}")
    with tempfile.TemporaryDirectory(prefix="smtplan-bench-ros-") as tmp:
        for trial in trials:
            for seed in seeds:
                run = run_trial(root, trial, seed, args.rate, Path(tmp))
                lat = latencies(run["summary"], run["world"])
                for key, values in lat.items():
                    pooled[key] += values
                runs.append(
                    {
                        "trial": trial,
                        "seed": seed,
                        "wall_s": round(run["wall_s"], 2),
                        "dispatched": run["summary"]["dispatched"],
                        "solve_ms_median": run["summary"]["solve_ms_median"],
                        **lat,
                    }
                )
                print(
                    f"{trial:<8}{seed:>5}{run['wall_s']:>8.1f}"
                    f"{' '.join(f'{x:.1f}' for x in lat['sensor_to_goal']):>18}"
                    f"{' '.join(f'{x:.1f}' for x in lat['result_to_dispatch']):>18}"
                )
    result: dict[str, Any] = {
        "rate": args.rate,
        "end_ms": END_MS,
        "runs": runs,
        **{key: stats(values) for key, values in pooled.items()},
        "targets": [],
    }
    for key, label in (
        ("sensor_to_goal", "sensor message to goal"),
        ("result_to_dispatch", "result to the next dispatch"),
    ):
        s = result[key]
        ok = s["n"] > 0 and s["median_ms"] <= TARGET_MEDIAN_MS and s["p95_ms"] <= TARGET_P95_MS
        shown = f"{s['median_ms']:.1f} / {s['p95_ms']:.1f} ms" if s["n"] else "no samples"
        result["targets"].append(
            {
                "target": f"{label}: median <= {TARGET_MEDIAN_MS:g} ms, p95 <= "
                f"{TARGET_P95_MS:g} ms",
                "value": shown,
                "pass": ok,
            }
        )
        print(
            f"{label}: n={s['n']} median {s['median_ms']} ms, p95 {s['p95_ms']} ms "
            f"(target median <= {TARGET_MEDIAN_MS:g}, p95 <= {TARGET_P95_MS:g}): "
            f"{'PASS' if ok else 'MISS'}"
        )
    t = result["transport"]
    print(f"between the nodes: median {t['median_ms']} ms, max {t['max_ms']} ms")
    if args.json is not None:
        write_json(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
