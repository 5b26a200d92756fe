"""The cost of one inference-and-planning step, measured five ways.

``steps``
    Trials 1 and 2 of the paper on both hospital encodings, hard and soft norms, with 0, 8,
    32 and 128 extra irrelevant activities in the network.  *In a run*: one
    :class:`~smtplan.planning.solve.Planner` plans the same situation at successive moments
    (2000, 2050, 2100, ... ms: the clock advances, no reading changes), as a run's planner
    sees it tick after tick: median and p95 over the steps (the first included).  *Fresh*:
    ``plan`` on the problem at 2 s, from nothing each time (one moment, as ``smtplan plan``).
    Targets: in a run, a median <= 2 ms and p95 <= 5 ms without extra activities, a median
    <= 4 ms with 128.
``choices``
    The same on ``domains/rounds.ddl`` (``experiments/trials/rounds.toml``: a reminder that
    can be spoken or displayed, reached by two routes, with or without knocking), hard and
    soft norms; and the plans it makes in its three situations.  Target: a median <= 10 ms.
``run``
    ``smtplan run`` of trial 2 on ``hospital-norms.ddl``, in-process through the app's run
    wiring (:func:`~smtplan.app.run.run_scenario`, no outputs written): the summary's
    ``solve_ms_median``, per run.  Target: <= 3 ms.
``process``
    The whole ``smtplan plan`` of trial 2 at 2 s as a process (``python -m smtplan plan
    --json``), wall time, beside a bare interpreter and one that only imports the command
    line.  Target: <= 0.25 s.
``lucia``
    A tick-by-tick closed-loop run of testProactivePlanningLucia.ddl with its two traces
    (30 ticks) through one Planner.  The original, measured on this kind of machine, takes a
    median of 7-22 ms per tick on that run (20-43 ms cold, up to 199 ms).  Target: a solve's
    median <= 2 ms, p95 <= 5 ms.

Each missed target says where the time goes: the phases of the steps (Z3's parse, checks and
models, encoding, unrolling, the plan's network), timed in a second pass of the same steps so
that the timing does not slow the figures.  The trials and scenarios are the checkout's
(``experiments/trials``, ``domains``, ``tests/execution/scenarios``).  ``--parts`` runs some
parts; the JSON keeps the other parts of an earlier run.

    python -m smtplan.app.bench.inference [--quick] [--steps 200] [--parts run process]
                                          [--json PATH]
"""

from __future__ import annotations

import argparse
import io
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import (
    LUCIA,
    PhaseTimer,
    checkout,
    percentile,
    read_json,
    run_main,
    shares,
    where_text,
    write_json,
)
from smtplan.app.bench.targets import (
    CHOICES,
    LUCIA_SOLVE,
    RUN_SOLVE,
    STEP,
    STEP_EXTRA,
    WHOLE_PLAN,
    verdict,
)
from smtplan.app.run import RunResult, run_scenario
from smtplan.core.errors import ScenarioError
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.why import Why
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Existing, Origin, Problem, Status
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import Planner, plan
from smtplan.scenario.loader import load_scenario
from smtplan.scenario.model import Scenario

PARTS = ("steps", "choices", "run", "process", "lucia")
EXTRAS = (0, 8, 32, 128)
#: the first moment of a run's steps and the clock's advance between them (ms)
FIRST_MS, EVERY_MS = 2000, 50
#: the situations of rounds.toml: busy corridor, closed door, roommate asleep; the corridor
#: clear; the roommate awake and the door open
ROUNDS_MOMENTS = (2000, 31000, 61000)
ROUNDS = Path("experiments") / "trials" / "rounds.toml"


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


def moments(steps: int) -> list[int]:
    """The moments a run's steps plan at: FIRST_MS, then every EVERY_MS."""
    return [FIRST_MS + EVERY_MS * i for i in range(steps)]


def in_a_run(problems: Sequence[Problem]) -> list[float]:
    """Plan ``problems`` one after another through one Planner; the seconds of each."""
    planner = Planner()
    times = []
    try:
        for pr in problems:
            t0 = time.perf_counter()
            planner(pr)
            times.append(time.perf_counter() - t0)
    finally:
        planner.close()
    return times


def fresh(problem: Problem, repeats: int) -> list[float]:
    """``plan`` the one problem ``repeats`` times from nothing (after one to warm up)."""
    plan(problem)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        plan(problem)
        times.append(time.perf_counter() - t0)
    return times


def phases_of(step: Callable[[], object], timer: PhaseTimer) -> tuple[dict[str, float], float]:
    """The phase seconds of running ``step`` with the timer installed, and its seconds."""
    with timer.installed(), timer.measure() as phases:
        t0 = time.perf_counter()
        step()
        total = time.perf_counter() - t0
    return dict(phases), total


def measure_case(
    sc: Scenario, mode: NormMode, extra: int, steps: int, timer: PhaseTimer
) -> dict[str, Any]:
    """One case: its steps in a run and fresh, and the phases of the run's steps."""
    problems = [with_extra(problem_at(sc, t, norms=mode), extra) for t in moments(steps)]
    run_times = in_a_run(problems)
    fresh_times = fresh(problems[0], steps)
    phases, total = phases_of(lambda: in_a_run(problems[: max(5, steps // 4)]), timer)
    med, p95 = stats(run_times)
    fmed, fp95 = stats(fresh_times)
    return {
        "norms": mode.value,
        "extra": extra,
        "median_ms": round(med, 3),
        "p95_ms": round(p95, 3),
        "first_ms": round(1000 * run_times[0], 3),
        "fresh_median_ms": round(fmed, 3),
        "fresh_p95_ms": round(fp95, 3),
        "phase_seconds": {k: round(v, 6) for k, v in phases.items()},
        "phase_total_s": round(total, 6),
    }


def step_latency(root: Path, steps: int, timer: PhaseTimer) -> list[dict[str, Any]]:
    """A step's latency on the paper's trials, both domains and norm modes, extra activities.

    A short run before the first case, untimed, warms the process (the interpreter's
    specialised code, Z3's library, the domains' templates): the first case would otherwise
    pay what every later one has been spared, and a run's first step is reported apart.
    """
    rows = []
    warm = load_scenario(
        root / "experiments" / "trials" / "trial1.toml", domain=root / "domains" / "hospital.ddl"
    )
    in_a_run([problem_at(warm, t, norms=NormMode.HARD) for t in moments(20)])
    for domain in ("hospital", "hospital-norms"):
        for trial in (1, 2):
            sc = load_scenario(
                root / "experiments" / "trials" / f"trial{trial}.toml",
                domain=root / "domains" / f"{domain}.ddl",
            )
            for mode in (NormMode.HARD, NormMode.SOFT):
                for extra in EXTRAS:
                    row = {"domain": domain, "trial": trial}
                    row.update(measure_case(sc, mode, extra, steps, timer))
                    rows.append(row)
                    print(
                        f"{domain:15s} trial {trial} {mode.value:4s} +{extra:3d} extra  in a run "
                        f"median {row['median_ms']:6.2f} ms p95 {row['p95_ms']:6.2f} ms "
                        f"(first {row['first_ms']:6.2f})  fresh median "
                        f"{row['fresh_median_ms']:6.2f} ms p95 {row['fresh_p95_ms']:6.2f} ms",
                        flush=True,
                    )
    return rows


def behaviours(p: Plan) -> list[str]:
    """The robot's behaviours a plan adds, in start order (its choices)."""
    new = [a for a in p.activities if a.new and a.role is Role.ACTUATOR]
    return [str(a.ref) for a in sorted(new, key=lambda a: (a.start[0], str(a.ref)))]


def choices(root: Path, steps: int, timer: PhaseTimer) -> dict[str, Any]:
    """The step on rounds.ddl in a run and fresh, and the plans of its three situations."""
    sc = load_scenario(root / ROUNDS)
    cases = []
    for mode in (NormMode.HARD, NormMode.SOFT):
        row = measure_case(sc, mode, 0, steps, timer)
        cases.append(row)
        print(
            f"rounds.ddl {mode.value:4s}  in a run median {row['median_ms']:6.2f} ms p95 "
            f"{row['p95_ms']:6.2f} ms  fresh median {row['fresh_median_ms']:6.2f} ms",
            flush=True,
        )
    situations = []
    for at in ROUNDS_MOMENTS:
        for mode in (NormMode.HARD, NormMode.OFF):
            p = plan(problem_at(sc, at, norms=mode))
            situations.append(
                {"at": at, "norms": mode.value, "status": p.status, "behaviours": behaviours(p)}
            )
            print(f"rounds.ddl at {at} ms, norms {mode.value}: {', '.join(behaviours(p))}")
    return {"scenario": str(ROUNDS), "cases": cases, "situations": situations}


def run_trial(root: Path, runs: int, timer: PhaseTimer) -> dict[str, Any]:
    """``smtplan run`` of trial 2 on hospital-norms.ddl in-process: each run's summary."""
    scenario = root / "experiments" / "trials" / "trial2.toml"
    domain = root / "domains" / "hospital-norms.ddl"

    def once() -> RunResult:
        return run_scenario(scenario, domain=domain, timeline=False, status_stream=io.StringIO())

    once()  # warm up (imports, the first Z3 context)
    medians, solves = [], []
    for _ in range(runs):
        summary = once().summary
        medians.append(summary["solve_ms_median"])
        solves.append(summary["solves"])
    with timer.installed(), timer.measure() as phases:
        timed = once()
    print(
        "smtplan run trial 2 on hospital-norms.ddl: solve_ms_median per run "
        + ", ".join(f"{m:.2f}" for m in medians)
        + f" ms ({solves[0]} solves a run)",
        flush=True,
    )
    return {
        "runs": runs,
        "solve_ms_medians": medians,
        "solves": solves,
        "phase_seconds": {k: round(v, 6) for k, v in phases.items()},
        "phase_total_s": round(sum(timed.executive.solve_seconds), 6),
    }


def _wall(cmd: Sequence[str], cwd: Path, runs: int) -> tuple[list[float], list[str]]:
    """The wall seconds of ``runs`` runs of ``cmd`` (after one to warm the disk cache), and
    what each printed.

    The processes may write and read Python's bytecode cache, as an installed package's do
    (an environment with ``PYTHONDONTWRITEBYTECODE`` set would compile every module at every
    start: a third more on importing the command line); the first run writes it.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(cmd, cwd=cwd, capture_output=True, check=False, env=env)
    times, outs = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False, env=env)
        times.append(time.perf_counter() - t0)
        if done.returncode != 0:
            tail = (done.stderr.strip().splitlines() or ["?"])[-1]
            raise ScenarioError(f"{' '.join(cmd[1:])} failed (exit {done.returncode}): {tail}")
        outs.append(done.stdout)
    return times, outs


#: a process that prints how long importing the command line takes it
IMPORT_CLI = (
    "import time; t = time.perf_counter(); import smtplan.cli; print(time.perf_counter() - t)"
)


def whole_process(root: Path, runs: int) -> dict[str, Any]:
    """The whole ``smtplan plan`` of trial 2 at 2 s as a process, and its parts: a bare
    interpreter's start and the import of the command line (timed inside its process)."""
    scenario = root / "experiments" / "trials" / "trial2.toml"
    # not from the checkout's root: `-m` would import smtplan from the working directory first
    cwd = scenario.parent
    whole, _ = _wall(
        [sys.executable, "-m", "smtplan", "plan", str(scenario), "--at", "2000", "--json"],
        cwd,
        runs,
    )
    bare, _ = _wall([sys.executable, "-c", "pass"], cwd, runs)
    _, printed = _wall([sys.executable, "-c", IMPORT_CLI], cwd, runs)
    imports = [float(out.strip().splitlines()[-1]) for out in printed]
    row = {
        "runs": runs,
        "whole_s": round(statistics.median(whole), 4),
        "whole_all_s": [round(x, 4) for x in whole],
        "interpreter_s": round(statistics.median(bare), 4),
        "import_cli_s": round(statistics.median(imports), 4),
    }
    print(
        f"smtplan plan trial 2 (a process): {row['whole_s']:.3f} s (a bare interpreter "
        f"{row['interpreter_s']:.3f} s, importing smtplan.cli {row['import_cli_s']:.3f} s)",
        flush=True,
    )
    return row


def lucia(root: Path, ticks: int = 30, timer: PhaseTimer | None = None) -> dict[str, Any] | None:
    """A tick-by-tick closed-loop run of the Lucia traces through one Planner (None: the
    corpus is not there)."""
    try:
        sc = load_scenario(root / LUCIA)
    except ScenarioError as exc:  # the meta-CSP corpus is not next to this checkout
        print(f"Lucia run skipped: {exc}")
        return None

    def run() -> Executive:
        cfg = ExecutiveConfig.from_scenario(sc)
        planner = Planner()
        ex = Executive(cfg, ScriptedSensors(sc.readings()), BuiltinExecutor(), planner=planner)
        try:
            for t in range(0, ticks * sc.tick + 1, sc.tick):
                ex.step(t)
        finally:
            planner.close()
        return ex

    ex = run()
    med, p95 = stats(ex.tick_seconds)
    solve_med, solve_p95 = stats(ex.solve_seconds) if ex.solve_seconds else (0.0, 0.0)
    phases: dict[str, float] = {}
    solve_total = 0.0
    if timer is not None:
        with timer.installed(), timer.measure() as measured:
            timed = run()
        phases, solve_total = dict(measured), sum(timed.solve_seconds)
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
        "phase_seconds": {k: round(v, 6) for k, v in phases.items()},
        "phase_total_s": round(solve_total, 6),
    }


# -- the targets ---------------------------------------------------------------------------


def where_of(rows: Sequence[Mapping[str, Any]], of: str) -> str:
    """Where the time of the rows' timed steps goes, all of them together."""
    phases: dict[str, float] = {}
    total = 0.0
    for r in rows:
        for k, v in r.get("phase_seconds", {}).items():
            phases[k] = phases.get(k, 0.0) + v
        total += r.get("phase_total_s", 0.0)
    return where_text(shares(phases, total), of)


def _span(values: Sequence[float]) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.1f} ms" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f}-{hi:.1f} ms"


def judge(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The targets met or missed by the parts measured (a part not measured is left out)."""
    out = []
    steps = data.get("steps") or []
    for target, extra in ((STEP, 0), (STEP_EXTRA, 128)):
        mine = [r for r in steps if r["extra"] == extra]
        if not mine:
            continue
        medians = [r["median_ms"] for r in mine]
        p95s = [r["p95_ms"] for r in mine]
        fresh_medians = [r["fresh_median_ms"] for r in mine]
        passed = max(medians) <= target.limits[0]
        shown = f"median {_span(medians)}"
        if len(target.limits) > 1:
            passed = passed and max(p95s) <= target.limits[1]
            shown += f", p95 up to {max(p95s):.1f} ms"
        cases = f"{len(mine)} case" + ("s" if len(mine) > 1 else "")
        shown += f" ({cases}; fresh plan: median {_span(fresh_medians)})"
        where = where_of(mine, f"a {statistics.median(medians):.1f} ms step")
        out.append(verdict(target, shown, passed, where))
    run = data.get("run")
    if run:
        medians = run["solve_ms_medians"]
        med = statistics.median(medians)
        passed = med <= RUN_SOLVE.limits[0]
        shown = f"{med:.1f} ms (median of {len(medians)} runs: {_span(medians)})"
        out.append(verdict(RUN_SOLVE, shown, passed, where_of([run], "a run's solves")))
    ch = data.get("choices")
    if ch and ch.get("cases"):
        cases = ch["cases"]
        medians = [r["median_ms"] for r in cases]
        shown = ", ".join(
            f"{r['norms']} {r['median_ms']:.1f} ms (fresh {r['fresh_median_ms']:.1f})"
            for r in cases
        )
        passed = max(medians) <= CHOICES.limits[0]
        where = where_of(cases, f"a {statistics.median(medians):.1f} ms step")
        out.append(verdict(CHOICES, shown, passed, where))
    proc = data.get("process")
    if proc:
        whole, bare, imp = proc["whole_s"], proc["interpreter_s"], proc["import_cli_s"]
        passed = whole <= WHOLE_PLAN.limits[0]
        rest = max(0.0, whole - bare - imp)
        where = (
            f"of {whole:.2f} s: the interpreter {bare:.2f} s, importing smtplan's command line "
            f"{imp:.2f} s, reading the scenario, planning and printing {rest:.2f} s"
        )
        out.append(verdict(WHOLE_PLAN, f"{whole:.2f} s", passed, where))
    luc = data.get("lucia")
    if luc:
        med, p95 = luc["solve_median_ms"], luc["solve_p95_ms"]
        passed = med <= LUCIA_SOLVE.limits[0] and p95 <= LUCIA_SOLVE.limits[1]
        where = where_of([luc], f"its {luc['solves']} solves")
        out.append(verdict(LUCIA_SOLVE, f"{med:.1f} / {p95:.1f} ms", passed, where))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="few steps and runs (for CI)")
    ap.add_argument("--steps", type=int, default=200, help="steps per case")
    ap.add_argument("--runs", type=int, default=5, help="runs of trial 2 (run)")
    ap.add_argument("--processes", type=int, default=10, help="smtplan plan processes")
    ap.add_argument("--parts", nargs="+", choices=PARTS, default=list(PARTS))
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    root = checkout("inference")
    steps = 5 if args.quick else args.steps
    timer = PhaseTimer()
    data: dict[str, Any] = {"benchmark": "inference-step"}
    earlier = read_json(args.json)
    data.update({k: v for k, v in earlier.items() if k in (*PARTS, "repeats", "moments")})
    if "steps" in args.parts:
        data["steps"] = step_latency(root, steps, timer)
        data["repeats"] = steps
        data["moments"] = {"first_ms": FIRST_MS, "every_ms": EVERY_MS}
    if "choices" in args.parts:
        data["choices"] = choices(root, steps, timer)
    if "run" in args.parts:
        data["run"] = run_trial(root, 1 if args.quick else args.runs, timer)
    if "process" in args.parts:
        data["process"] = whole_process(root, 2 if args.quick else args.processes)
    if "lucia" in args.parts:
        data["lucia"] = lucia(root, timer=timer)
    data["targets"] = judge(data)
    for t in data["targets"]:
        print(f"target {t['target']}: {t['value']} {'PASS' if t['pass'] else 'MISS'}")
        if not t["pass"] and t.get("where"):
            print(f"  where the time goes, {t['where']}")
    if args.json:
        write_json(args.json, data)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
