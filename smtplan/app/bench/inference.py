"""Latency of one inference-and-planning step.

For trials 1 and 2 of the paper on both hospital encodings, hard and soft norms: the in-process
time of one step (context inference, goal posting, planning and scheduling, exact bounds) at
2 s, median and p95 over repeated steps; the same with 8, 32 and 128 extra irrelevant
activities in the network; and a tick-by-tick closed-loop run of testProactivePlanningLucia.ddl
with its two traces (30 ticks).  The original, measured on this kind of machine, takes a median
of 7-22 ms per tick on that run (20-43 ms cold, up to 199 ms).  Targets: median <= 5 ms and
p95 <= 20 ms per step.  The trials and the Lucia scenario are the checkout's
(``experiments/trials``, ``tests/execution/scenarios``).

    python -m smtplan.app.bench.inference [--quick] [--steps 200] [--json PATH]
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

from smtplan.app.bench.common import LUCIA, checkout, percentile, run_main, write_json
from smtplan.core.errors import ScenarioError
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.problem import Existing, Origin, Problem, Status
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario


def with_extra(problem: Problem, n: int) -> Problem:
    """The problem with ``n`` extra activities that nothing needs (past, on another timeline)."""
    extra = tuple(
        Existing(
            id=10_000 + i,
            ref=ActivityRef("Ward", f"Visit{i}"),
            status=Status.OBSERVED,
            origin=Origin.OBSERVED,
            start=(10 * i, 10 * i),
            end=(10 * i + 5, 10 * i + 5),
            why=Why("fact", f"visit {i}"),
        )
        for i in range(n)
    )
    return replace(problem, existing=problem.existing + extra)


def stats(times: Sequence[float]) -> tuple[float, float]:
    """The median and p95 of ``times`` (seconds), in ms."""
    ms = [1000 * t for t in times]
    return statistics.median(ms), percentile(ms, 0.95)


def step_latency(root: Path, steps: int) -> list[dict[str, Any]]:
    """A step's latency on the paper's trials, both domains and norm modes, extra activities."""
    rows = []
    for domain in ("hospital", "hospital-norms"):
        for trial in (1, 2):
            sc = load_scenario(
                root / "experiments" / "trials" / f"trial{trial}.toml",
                domain=root / "domains" / f"{domain}.ddl",
            )
            for mode in (NormMode.HARD, NormMode.SOFT):
                for extra in (0, 8, 32, 128):
                    pr = with_extra(problem_at(sc, 2000, norms=mode), extra)
                    plan(pr)  # warm up
                    times = []
                    for _ in range(steps):
                        t0 = time.perf_counter()
                        plan(pr)
                        times.append(time.perf_counter() - t0)
                    med, p95 = stats(times)
                    rows.append(
                        {
                            "domain": domain,
                            "trial": trial,
                            "norms": mode.value,
                            "extra": extra,
                            "median_ms": round(med, 2),
                            "p95_ms": round(p95, 2),
                        }
                    )
                    ok = "PASS" if med <= 5 and p95 <= 20 else "MISS"
                    print(
                        f"{domain:15s} trial {trial} {mode.value:4s} +{extra:3d} extra  "
                        f"median {med:6.2f} ms  p95 {p95:6.2f} ms  {ok}",
                        flush=True,
                    )
    return rows


def lucia(root: Path, ticks: int = 30) -> dict[str, Any] | None:
    """A tick-by-tick closed-loop run of the Lucia traces (None: the corpus is not there)."""
    try:
        sc = load_scenario(root / LUCIA)
    except ScenarioError as exc:  # the meta-CSP corpus is not next to this checkout
        print(f"Lucia run skipped: {exc}")
        return None
    cfg = ExecutiveConfig.from_scenario(sc)
    ex = Executive(cfg, ScriptedSensors(sc.readings()), BuiltinExecutor(), planner=plan)
    for t in range(0, ticks * sc.tick + 1, sc.tick):
        ex.step(t)
    med, p95 = stats(ex.tick_seconds)
    solve_med, solve_p95 = stats(ex.solve_seconds) if ex.solve_seconds else (0.0, 0.0)
    print(
        f"Lucia, {len(ex.tick_seconds)} ticks: tick median {med:.3f} ms, p95 {p95:.2f} ms, "
        f"max {1000 * max(ex.tick_seconds):.2f} ms; {ex.solves} solves, median "
        f"{solve_med:.2f} ms, p95 {solve_p95:.2f} ms (original: median 7-22 ms per tick)"
    )
    return {
        "ticks": len(ex.tick_seconds),
        "tick_median_ms": round(med, 3),
        "tick_p95_ms": round(p95, 3),
        "tick_max_ms": round(1000 * max(ex.tick_seconds), 3),
        "solves": ex.solves,
        "solve_median_ms": round(solve_med, 3),
        "solve_p95_ms": round(solve_p95, 3),
        "dispatched": ex.dispatched,
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="few steps (for CI)")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    root = checkout("inference")
    repeats = 5 if args.quick else args.steps
    rows = step_latency(root, repeats)
    luc = lucia(root)
    if args.json:
        result = {"benchmark": "inference-step", "repeats": repeats, "steps": rows, "lucia": luc}
        write_json(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
