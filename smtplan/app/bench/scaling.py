"""How far does the planner scale?  Generated hospitals in the closed loop.

For K = 1, 2, 4, 8, 16, 32, 64 children and B = 1, 2, 4, 8 robots (R = ceil(K/2) bedrooms,
:mod:`smtplan.app.hospitals`), the closed loop (the executive, scripted sensors, the
built-in executor) runs a scenario in which the children arrive in the school one by one and
are welcomed, and then, once everyone is there, one child at a time skips school.  Measured
per size, over ``--samples`` children starting to skip (default 12):

* the latency of *the* inference-and-planning step: the tick at which the executive infers
  ``ChildState_k::SkippingSchool`` and plans the robot's interaction (the solve, and the whole
  tick): median and p95;
* the number of activities in the network of that step's plan, and whether the plan was proven
  optimal within the planner's time limit (``--timeout-ms``);
* the other replans of the episode (after the move, the escort, the welcome): their median;
* the peak memory (maximum resident set) of the process running that size;
* where the step's time goes (unrolling, encoding, Z3, building the plan's network);
* every plan the loop adopted, checked by the independent validator
  (:mod:`smtplan.app.validator`): every instance must pass.

Each size runs in its own subprocess (so the peak memory is that size's), its closed loop
planning through one :class:`~smtplan.planning.solve.Planner`; a full run also measures K = 128
with B = 16 (over at most 4 children skipping: each row records its ``samples``). Targets: K = 64
with B = 8 at a median step of <= 150 ms; K = 128 with B = 16 at <= 1 s with every plan validated;
K = 32 with B = 4 at <= 200 ms; cost growing no faster than linearly in the number of activities
between K = 8 and K = 64 (the exponent of a least-squares fit of log(latency) against
log(activities), per B). A missed step target says where the step's time goes (its median
phases). A run of some sizes (``--children``, ``--robots``) replaces their rows in the JSON and
keeps the others. Writes ``figures/scaling_children.png`` and ``figures/scaling_robots.png`` of
the checkout (a quick run, or one outside a checkout: next to the JSON). Needs nothing but the
package.

    python -m smtplan.app.bench.scaling [--quick] [--children 1 2 4] [--robots 1 2]
                                        [--samples 12] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import (
    PhaseTimer,
    figures_dir,
    merge_rows,
    peak_rss_mb,
    percentile,
    read_json,
    run_main,
    shares,
    where_text,
    write_json,
)
from smtplan.app.bench.targets import SCALING_K64, SCALING_K128, Target, verdict
from smtplan.app.checkout import find_checkout

CHILDREN = (1, 2, 4, 8, 16, 32, 64)
ROBOTS = (1, 2, 4, 8)
#: sizes measured besides the grid CHILDREN x ROBOTS (a full run)
EXTRA_SIZES = ((128, 16),)
#: at most this many children skip in a size this large (an episode of K = 128, B = 16 is
#: about two minutes of closed loop on 2 cores: twelve would take most of the wall limit)
SAMPLES_CAP = {(128, 16): 4}
TARGET = {"children": 32, "robots": 4, "median_ms": 200.0}
#: the targets of the cost of a step: (K, B) -> its target
STEP_TARGETS: dict[tuple[int, int], Target] = {(64, 8): SCALING_K64, (128, 16): SCALING_K128}
FIT_RANGE = (8, 64)


# -- one size (runs in a subprocess) ----------------------------------------------------------


def run_size(
    children: int, robots: int, samples: int, seed: int, timeout_ms: int, workdir: Path
) -> dict[str, Any]:
    """Run one size in this process and return its row (see the module docstring)."""
    from smtplan.app import hospitals as hg
    from smtplan.app.validator import plan_json, validate
    from smtplan.execution.config import ExecutiveConfig
    from smtplan.execution.executive import Executive
    from smtplan.execution.executors import BuiltinExecutor
    from smtplan.execution.sensors import ScriptedSensors
    from smtplan.planning.solve import Planner
    from smtplan.scenario.loader import load_scenario

    spec = hg.spec_for(children, robots, seed=seed)
    gen = hg.generate(spec, episodes=samples, timeout_ms=timeout_ms)
    _, scenario_path = gen.write(workdir)
    sc = load_scenario(scenario_path)
    planner = Planner()  # one per run: a step's cost may follow what changed since the last
    ex = Executive(
        ExecutiveConfig.from_scenario(sc),
        ScriptedSensors(sc.readings()),
        BuiltinExecutor(),
        planner=planner,
    )
    timer = PhaseTimer()
    timer.install()
    episodes = list(gen.episodes)
    steps: list[dict[str, Any]] = []
    others: list[float] = []
    validated = 0
    problems: list[str] = []
    ep_i = 0
    waiting: int | None = None  # the child whose skipping step has not come yet
    wall0 = time.perf_counter()
    t = 0
    while t <= gen.end:
        if ep_i < len(episodes) and t >= episodes[ep_i].start:
            waiting = episodes[ep_i].child
            ep_i += 1
        n = len(ex.solve_seconds)
        with timer.measure() as phases:
            ex.step(t)
        if len(ex.solve_seconds) > n:
            p = ex.plan
            assert p is not None
            found = validate(plan_json(p), sc.domain)
            validated += 1
            problems += [f"t={t}: {x}" for x in found]
            if waiting is not None and any(
                a.new
                and a.ref.variable == f"ChildState_{waiting}"
                and a.ref.value == "SkippingSchool"
                for a in p.activities
            ):
                steps.append(
                    {
                        "t": t,
                        "child": waiting,
                        "solve_ms": 1000 * ex.solve_seconds[-1],
                        "tick_ms": 1000 * ex.tick_seconds[-1],
                        "activities": len(p.activities),
                        "live": len(ex.problem().existing),
                        "optimal": p.optimal,
                        "status": p.status,
                        "behaviour": next(
                            (
                                a.ref.value
                                for a in p.activities
                                if a.new and a.ref.variable.startswith("Interaction_")
                            ),
                            None,
                        ),
                        "phases_ms": {k: 1000 * v for k, v in phases.items()},
                    }
                )
                sleeps = gen.description.bedroom(waiting) in gen.description.sleeping
                steps[-1]["expected"] = f"{'DisplayFollowMe' if sleeps else 'FollowMe'}_{waiting}"
                waiting = None
            elif episodes and t >= episodes[0].start:
                others.append(1000 * ex.solve_seconds[-1])
        t += sc.tick
    wall = time.perf_counter() - wall0
    timer.uninstall()
    planner.close()
    solve = [s["solve_ms"] for s in steps]
    tick = [s["tick_ms"] for s in steps]
    phase_names = sorted({k for s in steps for k in s["phases_ms"]})
    return {
        "children": children,
        "robots": robots,
        "rooms": spec.rooms,
        "seed": seed,
        "samples": len(steps),
        "episodes": len(episodes),
        "median_ms": statistics.median(solve) if solve else None,
        "p95_ms": percentile(solve, 0.95) if solve else None,
        "tick_median_ms": statistics.median(tick) if tick else None,
        "tick_p95_ms": percentile(tick, 0.95) if tick else None,
        "activities": statistics.median([s["activities"] for s in steps]) if steps else None,
        "optimal": all(s["optimal"] for s in steps) and bool(steps),
        "not_optimal_steps": sum(not s["optimal"] for s in steps),
        "behaviours": sorted({s["behaviour"] or "-" for s in steps}),
        # the norm forbids FollowMe next to a sleeping roommate; otherwise FollowMe costs less
        "behaviour_mismatches": sum(s["behaviour"] != s["expected"] for s in steps),
        "other_replans_median_ms": statistics.median(others) if others else None,
        "other_replans_max_ms": max(others) if others else None,
        "phases_median_ms": {
            k: statistics.median([s["phases_ms"].get(k, 0.0) for s in steps]) for k in phase_names
        },
        "solves": ex.solves,
        "plans_validated": validated,
        "validation_problems": problems[:20],
        "validation_failures": len(problems),
        "peak_rss_mb": peak_rss_mb(),
        "wall_s": wall,
        "sim_s": gen.end / 1000,
        "steps": steps,
    }


# -- the driver ---------------------------------------------------------------------------------


def measure(
    children: int, robots: int, samples: int, seed: int, timeout_ms: int, limit_s: float
) -> dict[str, Any]:
    """Run one size in a subprocess (its own peak memory); return its row."""
    with tempfile.TemporaryDirectory(prefix="smtplan-scaling-") as tmp:
        cmd = [
            sys.executable,
            "-m",
            __name__ if __name__ != "__main__" else "smtplan.app.bench.scaling",
            "--one",
            str(children),
            str(robots),
            "--samples",
            str(samples),
            "--seed",
            str(seed),
            "--timeout-ms",
            str(timeout_ms),
            "--workdir",
            tmp,
        ]
        try:
            out = subprocess.run(cmd, capture_output=True, text=True, timeout=limit_s, check=False)
        except subprocess.TimeoutExpired:
            return {"children": children, "robots": robots, "error": f"over {limit_s:.0f} s"}
    if out.returncode != 0:
        tail = (out.stderr.strip().splitlines() or ["?"])[-1]
        return {"children": children, "robots": robots, "error": tail}
    return json.loads(out.stdout.strip().splitlines()[-1])


def fit_exponent(rows: Sequence[dict[str, Any]], robots: int) -> float | None:
    """The slope of log(median) against log(activities) for K in FIT_RANGE at ``robots``."""
    pts = [
        (math.log(r["activities"]), math.log(r["median_ms"]))
        for r in rows
        if r.get("robots") == robots
        and FIT_RANGE[0] <= r.get("children", 0) <= FIT_RANGE[1]
        and r.get("median_ms")
        and r.get("activities")
    ]
    if len(pts) < 2:
        return None
    mx = statistics.fmean(x for x, _ in pts)
    my = statistics.fmean(y for _, y in pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0:
        return None
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def _row_line(r: dict[str, Any]) -> str:
    if "error" in r:
        return f"K={r['children']:3d} B={r['robots']}  ERROR {r['error']}"
    ph = r["phases_median_ms"]
    z3_ms = sum(v for k, v in ph.items() if k.startswith("z3"))
    valid = "valid" if r["validation_failures"] == 0 else f"{r['validation_failures']} INVALID"
    if r.get("behaviour_mismatches"):
        valid += f", {r['behaviour_mismatches']} unexpected behaviour(s)"
    return (
        f"K={r['children']:3d} B={r['robots']}  step {r['median_ms']:8.1f} ms (p95 "
        f"{r['p95_ms']:8.1f}, tick {r['tick_median_ms']:8.1f})  acts {r['activities']:5.0f}  "
        f"opt {'yes' if r['optimal'] else 'NO '}  replans {r['other_replans_median_ms'] or 0:7.1f}"
        f" ms  unroll {ph.get('unroll', 0) + ph.get('prune', 0):6.1f} encode "
        f"{ph.get('encode', 0):6.1f} z3 {z3_ms:6.1f} build {ph.get('build', 0):6.1f}  "
        f"rss {r['peak_rss_mb']:5.0f} MB  {r['plans_validated']} plans {valid}"
    )


def _plain_log_labels(ax: Any, formatter: Any) -> None:
    """Label a log y axis 20, 30, 100 instead of 2x10^1 (minor ticks too)."""
    ax.yaxis.set_major_formatter(formatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(formatter(lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "236" else ""))


def plot(rows: Sequence[dict[str, Any]], children_png: Path, robots_png: Path) -> None:
    """Draw latency against K (one line per B) and against B (one line per K)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    ok = [r for r in rows if "error" not in r and r.get("median_ms")]
    ks = sorted({r["children"] for r in ok})
    bs = sorted({r["robots"] for r in ok})
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for b in bs:
        pts = sorted((r["children"], r["median_ms"], r["p95_ms"]) for r in ok if r["robots"] == b)
        if not pts:
            continue
        x = [p[0] for p in pts]
        line = ax.plot(x, [p[1] for p in pts], marker="o", label=f"B = {b} robot(s), median")[0]
        ax.plot(x, [p[2] for p in pts], ls=":", color=line.get_color(), lw=1)
    if max(ks) >= TARGET["children"]:
        ax.axhline(TARGET["median_ms"], color="grey", ls="--", lw=1)
        ax.plot([TARGET["children"]], [TARGET["median_ms"]], marker="*", ms=12, color="grey")
        ax.annotate(
            f"target: K={TARGET['children']}, B={TARGET['robots']} <= {TARGET['median_ms']:.0f} ms",
            (TARGET["children"], TARGET["median_ms"]),
            textcoords="offset points",
            xytext=(-160, 8),
            fontsize=8,
            color="grey",
        )
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(ks, [str(k) for k in ks])
    _plain_log_labels(ax, FuncFormatter)
    ax.set_xlabel("children K (bedrooms R = ceil(K/2))")
    ax.set_ylabel("inference-and-planning step (ms)")
    ax.set_title("Latency of the step when a child starts skipping school\n(dotted: p95)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    children_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(children_png, dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k in ks:
        by_b = sorted((r["robots"], r["median_ms"]) for r in ok if r["children"] == k)
        if by_b:
            ax.plot([p[0] for p in by_b], [p[1] for p in by_b], marker="o", label=f"K = {k}")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(bs, [str(b) for b in bs])
    _plain_log_labels(ax, FuncFormatter)
    ax.set_xlabel("robots B")
    ax.set_ylabel("inference-and-planning step, median (ms)")
    ax.set_title("Latency of the skipping-school step against the number of robots")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(robots_png, dpi=120)
    plt.close(fig)


def machine() -> dict[str, Any]:
    """Where the numbers come from."""
    return {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Run the scaling benchmark (or, with ``--one``, one size; used internally)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a few small sizes (for CI)")
    ap.add_argument("--children", type=int, nargs="+", help=f"K values (default {CHILDREN})")
    ap.add_argument("--robots", type=int, nargs="+", help=f"B values (default {ROBOTS})")
    ap.add_argument("--samples", type=int, default=12, help="children skipping, per size")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout-ms", type=int, default=10_000, help="the planner's time limit")
    ap.add_argument("--limit-s", type=float, default=1800.0, help="wall limit per size")
    ap.add_argument("--json", type=Path)
    ap.add_argument(
        "--figures",
        type=Path,
        help="where the plots go (default: figures/; with --quick, next to the JSON)",
    )
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--plot-only", type=Path, metavar="JSON", help="redraw from a run's JSON")
    ap.add_argument("--one", type=int, nargs=2, metavar=("K", "B"), help=argparse.SUPPRESS)
    ap.add_argument("--workdir", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.plot_only is not None:
        rows = [r for r in json.loads(args.plot_only.read_text())["rows"] if "error" not in r]
        figures = figures_dir(args.figures, False, args.plot_only, find_checkout())
        assert figures is not None
        plot(rows, figures / "scaling_children.png", figures / "scaling_robots.png")
        print(f"wrote {figures / 'scaling_children.png'} and scaling_robots.png")
        return 0
    if args.one is not None:
        workdir = args.workdir or Path(tempfile.mkdtemp(prefix="smtplan-scaling-"))
        k, b = args.one
        row = run_size(k, b, args.samples, args.seed, args.timeout_ms, workdir)
        print(json.dumps(row))
        return 0
    sizes = _sizes(args.children, args.robots, args.quick)
    samples = 3 if args.quick and args.samples == 12 else args.samples
    print(
        f"closed-loop skipping-school step, {samples} samples per size, planner time limit "
        f"{args.timeout_ms} ms, seed {args.seed}, {os.cpu_count()} cores",
        flush=True,
    )
    measured = []
    for k, b in sizes:
        n = min(samples, SAMPLES_CAP.get((k, b), samples))
        row = measure(k, b, n, args.seed, args.timeout_ms, args.limit_s)
        measured.append(row)
        print(_row_line(row), flush=True)
    # sizes measured before and not now are kept (a run of some sizes updates its rows)
    earlier = read_json(args.json)
    same_setup = all(
        earlier.get(k) == v
        for k, v in (("samples", samples), ("seed", args.seed), ("timeout_ms", args.timeout_ms))
    )
    rows = merge_rows(
        earlier.get("rows", []) if same_setup else [],
        measured,
        lambda r: (r["children"], r["robots"]),
    )
    ok = [r for r in rows if "error" not in r]
    exps = {b: fit_exponent(ok, b) for b in sorted({r["robots"] for r in ok})}
    targets = judge(ok, exps)
    for t in targets:
        print(f"target {t['target']}: {t['value']} {'PASS' if t['pass'] else 'MISS'}")
    invalid = sum(r.get("validation_failures", 0) for r in measured if "error" not in r)
    plans = sum(r.get("plans_validated", 0) for r in measured if "error" not in r)
    print(
        f"validator: {plans} plans checked, {invalid} problem(s)"
        + ("" if invalid == 0 else " (see the JSON: validation_problems)")
    )
    errors = [r for r in measured if "error" in r]
    figures = figures_dir(args.figures, args.quick, args.json, find_checkout())
    if not args.no_plots and ok and figures is not None:
        plot(ok, figures / "scaling_children.png", figures / "scaling_robots.png")
        print(f"wrote {figures / 'scaling_children.png'} and scaling_robots.png")
    if args.json:
        write_json(
            args.json,
            {
                "benchmark": "scaling",
                "machine": machine(),
                "samples": samples,
                "timeout_ms": args.timeout_ms,
                "seed": args.seed,
                "rows": rows,
                "exponents": {str(b): e for b, e in exps.items()},
                "targets": targets,
            },
        )
    return 1 if invalid or errors else 0


def _sizes(
    children: Sequence[int] | None, robots: Sequence[int] | None, quick: bool
) -> list[tuple[int, int]]:
    """The sizes to run: the grid given (default: CHILDREN x ROBOTS and EXTRA_SIZES; quick:
    a few small ones)."""
    ks = children or ([1, 2, 4] if quick else list(CHILDREN))
    bs = robots or ([1, 2] if quick else list(ROBOTS))
    grid = [(k, b) for k in ks for b in bs]
    if children is None and robots is None and not quick:
        grid += [s for s in EXTRA_SIZES if s not in grid]
    return grid


def row_where(row: dict[str, Any]) -> str:
    """Where a size's skipping-school step goes (its median phases, of its median step)."""
    total = row.get("median_ms") or 0.0
    return where_text(shares(row.get("phases_median_ms", {}), total), f"a {total:.0f} ms step")


def judge(ok: Sequence[dict[str, Any]], exps: dict[int, float | None]) -> list[dict[str, Any]]:
    """The targets met or missed by the rows measured (those of sizes not measured are left
    out): the step targets, K = 32 with B = 4, and the exponents."""
    by_size = {(r["children"], r["robots"]): r for r in ok}
    targets = []
    for size, target in STEP_TARGETS.items():
        r = by_size.get(size)
        if r is None or r.get("median_ms") is None:
            continue
        valid = r.get("validation_failures", 0) == 0 and r.get("plans_validated", 0) > 0
        passed = r["median_ms"] <= target.limits[0] and (target is not SCALING_K128 or valid)
        shown = f"{r['median_ms']:.0f} ms"
        if target is SCALING_K128:
            bad = r.get("validation_failures", 0)
            shown += f", {r.get('plans_validated', 0)} plans validated" + (
                f" ({bad} problems)" if bad else ""
            )
        targets.append(verdict(target, shown, passed, row_where(r)))
    r = by_size.get((int(TARGET["children"]), int(TARGET["robots"])))
    if r is not None and r.get("median_ms") is not None:
        targets.append(
            {
                "target": f"K={TARGET['children']} B={TARGET['robots']} median <= "
                f"{TARGET['median_ms']:.0f} ms",
                "value": round(r["median_ms"], 1),
                "pass": r["median_ms"] <= TARGET["median_ms"],
                "where": row_where(r),
            }
        )
    for b, e in exps.items():
        if e is None:
            continue
        targets.append(
            {
                "target": f"B={b}: exponent of latency in activities, K={FIT_RANGE[0]}.."
                f"{FIT_RANGE[1]}, <= 1",
                "value": round(e, 2),
                "pass": e <= 1.0,
            }
        )
    return targets


if __name__ == "__main__":
    sys.exit(run_main(main))
