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

Each size runs in its own subprocess (so the peak memory is that size's).  Targets: K = 32
with B = 4 at a median step of <= 200 ms; cost growing no faster than linearly in the number
of activities between K = 8 and K = 64 (the exponent of a least-squares fit of
log(latency) against log(activities), per B).  Writes ``figures/scaling_children.png`` and
``figures/scaling_robots.png`` of the checkout (a quick run, or one outside a checkout: next
to the JSON).  Needs nothing but the package.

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
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import (
    figures_dir,
    peak_rss_mb,
    percentile,
    run_main,
    write_json,
)
from smtplan.app.checkout import find_checkout

CHILDREN = (1, 2, 4, 8, 16, 32, 64)
ROBOTS = (1, 2, 4, 8)
TARGET = {"children": 32, "robots": 4, "median_ms": 200.0}
FIT_RANGE = (8, 64)


# -- one size (runs in a subprocess) ----------------------------------------------------------


class PhaseTimer:
    """Time the planner's phases by wrapping its functions (what exists is wrapped).

    The phases are smtplan's ``unroll``/``prune`` (candidate activities), ``encode`` (the Z3
    problem as text), Z3's ``from_string``/``check``/``model`` and the plan's ``build`` (the
    chosen network and its bounds).  Whatever the planner no longer has is skipped.
    """

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self._undo: list[Callable[[], None]] = []

    def _wrap(self, owner: Any, name: str, phase: str) -> None:
        original = getattr(owner, name, None)
        if original is None:
            return
        totals = self.totals

        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                totals[phase] = totals.get(phase, 0.0) + time.perf_counter() - t0

        setattr(owner, name, timed)
        self._undo.append(lambda: setattr(owner, name, original))

    def install(self) -> None:
        """Wrap the phases."""
        import z3

        from smtplan.planning import build, solve

        self._wrap(solve, "unroll", "unroll")
        self._wrap(solve, "prune", "prune")
        self._wrap(solve, "encode", "encode")
        self._wrap(build, "build", "build")
        self._wrap(z3.Solver, "from_string", "z3_parse")
        # the planner checks and reads models through Z3's C API (smtplan.encode.smt calls
        # these module functions), the Python methods are left for other callers
        self._wrap(z3, "Z3_solver_check_assumptions", "z3_check")
        self._wrap(z3.Solver, "check", "z3_check")
        self._wrap(z3, "Z3_solver_get_model", "z3_model")
        self._wrap(z3, "Z3_model_to_string", "z3_model")
        self._wrap(z3, "Z3_model_eval", "z3_model")
        self._wrap(z3.Solver, "model", "z3_model")

    def uninstall(self) -> None:
        """Restore the wrapped functions."""
        while self._undo:
            self._undo.pop()()

    @contextmanager
    def measure(self) -> Iterator[dict[str, float]]:
        """Collect the phase times of the code inside the block into the yielded dict."""
        self.totals.clear()
        out: dict[str, float] = {}
        try:
            yield out
        finally:
            out.update(self.totals)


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
    from smtplan.planning.solve import plan
    from smtplan.scenario.loader import load_scenario

    spec = hg.spec_for(children, robots, seed=seed)
    gen = hg.generate(spec, episodes=samples, timeout_ms=timeout_ms)
    _, scenario_path = gen.write(workdir)
    sc = load_scenario(scenario_path)
    ex = Executive(
        ExecutiveConfig.from_scenario(sc),
        ScriptedSensors(sc.readings()),
        BuiltinExecutor(),
        planner=plan,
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
    verdict = ""
    if r["children"] == TARGET["children"] and r["robots"] == TARGET["robots"]:
        ok = r["median_ms"] <= TARGET["median_ms"]
        verdict = f"  target <= {TARGET['median_ms']:.0f} ms {'PASS' if ok else 'MISS'}"
    valid = "valid" if r["validation_failures"] == 0 else f"{r['validation_failures']} INVALID"
    if r.get("behaviour_mismatches"):
        valid += f", {r['behaviour_mismatches']} unexpected behaviour(s)"
    return (
        f"K={r['children']:3d} B={r['robots']}  step {r['median_ms']:8.1f} ms (p95 "
        f"{r['p95_ms']:8.1f}, tick {r['tick_median_ms']:8.1f})  acts {r['activities']:5.0f}  "
        f"opt {'yes' if r['optimal'] else 'NO '}  replans {r['other_replans_median_ms'] or 0:7.1f}"
        f" ms  unroll {ph.get('unroll', 0) + ph.get('prune', 0):6.1f} encode "
        f"{ph.get('encode', 0):6.1f} z3 {z3_ms:6.1f} build {ph.get('build', 0):6.1f}  "
        f"rss {r['peak_rss_mb']:5.0f} MB  {r['plans_validated']} plans {valid}{verdict}"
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
    children = args.children or ([1, 2, 4] if args.quick else list(CHILDREN))
    robots = args.robots or ([1, 2] if args.quick else list(ROBOTS))
    samples = 3 if args.quick and args.samples == 12 else args.samples
    print(
        f"closed-loop skipping-school step, {samples} samples per size, planner time limit "
        f"{args.timeout_ms} ms, seed {args.seed}, {os.cpu_count()} cores",
        flush=True,
    )
    rows = []
    for k in children:
        for b in robots:
            row = measure(k, b, samples, args.seed, args.timeout_ms, args.limit_s)
            rows.append(row)
            print(_row_line(row), flush=True)
    ok = [r for r in rows if "error" not in r]
    exps = {b: fit_exponent(ok, b) for b in robots}
    targets = []
    target_row = next(
        (r for r in ok if r["children"] == TARGET["children"] and r["robots"] == TARGET["robots"]),
        None,
    )
    if target_row is not None:
        passed = target_row["median_ms"] <= TARGET["median_ms"]
        targets.append(
            {
                "target": f"K={TARGET['children']} B={TARGET['robots']} median <= "
                f"{TARGET['median_ms']:.0f} ms",
                "value": round(target_row["median_ms"], 1),
                "pass": passed,
            }
        )
        print(
            f"target K={TARGET['children']} B={TARGET['robots']}: median "
            f"{target_row['median_ms']:.1f} ms <= {TARGET['median_ms']:.0f} ms: "
            f"{'PASS' if passed else 'MISS'}"
        )
    for b, e in exps.items():
        if e is None:
            continue
        passed = e <= 1.0
        targets.append(
            {
                "target": f"B={b}: exponent of latency in activities, K={FIT_RANGE[0]}.."
                f"{FIT_RANGE[1]}, <= 1",
                "value": round(e, 2),
                "pass": passed,
            }
        )
        print(
            f"B={b}: latency ~ activities^{e:.2f} for K = {FIT_RANGE[0]}..{FIT_RANGE[1]} "
            f"(target <= 1.00): {'PASS' if passed else 'MISS'}"
        )
    invalid = sum(r.get("validation_failures", 0) for r in ok)
    plans = sum(r.get("plans_validated", 0) for r in ok)
    print(
        f"validator: {plans} plans checked, {invalid} problem(s)"
        + ("" if invalid == 0 else " (see the JSON: validation_problems)")
    )
    errors = [r for r in rows if "error" in r]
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


if __name__ == "__main__":
    sys.exit(run_main(main))
