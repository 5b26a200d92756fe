"""The README's Performance section, written from the benchmarks' JSON.

The benchmark driver (:mod:`smtplan.app.bench.driver`) calls :func:`write` after a run, so every
table of the section is reproduced by ``smtplan bench``; it can also be run alone on results
already there.  It writes ``performance.md`` next to the JSON and, when the JSON is the
checkout's committed one (``experiments/results/bench``), the block between
``<!-- performance:start -->`` and ``<!-- performance:end -->`` of the README.  A benchmark
without its JSON is left out with a line saying so.  The machine and commit named at the top
are those the driver recorded in ``summary.json`` when it ran the benchmarks (this machine and
the checkout's commit for results without that record).

    python -m smtplan.app.bench.report [--dir experiments/results/bench] [--no-readme]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from smtplan.app.bench import peers, scaling
from smtplan.app.bench.common import run_main
from smtplan.app.bench.targets import HEADLINE, PLANNER_K
from smtplan.app.checkout import find_checkout, require_checkout

__all__ = ["END", "SECTIONS", "START", "machine_record", "report", "update_readme", "write"]

START, END = "<!-- performance:start -->", "<!-- performance:end -->"


def _load(d: Path, name: str) -> dict[str, Any] | None:
    path = d / f"{name}.json"
    if not path.exists():
        return None
    return json.loads(path.read_text())


def _ms(x: float | None, digits: int = 1) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _ok(flag: bool | None) -> str:
    return {True: "yes", False: "no", None: "-"}[flag]


def _command(name: str) -> str:
    return f"`smtplan bench {name}` (`python experiments/bench.py --only {name}`)"


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _ram_gb() -> str:
    try:
        return f"{os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GB RAM"
    except (ValueError, OSError, AttributeError):
        return "RAM unknown"


def _commit(root: Path | None) -> str:
    if root is None:
        return "unknown"
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        )
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return out.stdout.strip()


def machine_record(root: Path | None) -> dict[str, Any]:
    """This machine and the checkout's commit, as the driver records them with a run."""
    try:
        import z3

        z3v = z3.get_version_string()
    except ImportError:  # pragma: no cover - z3 is a dependency
        z3v = "?"
    return {
        "cpus": os.cpu_count(),
        "cpu": _cpu(),
        "ram": _ram_gb(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "z3": z3v,
        "commit": _commit(root),
    }


def _machine(d: Path, root: Path | None) -> str:
    """Where the numbers of ``d`` were measured: the run's record, else this machine."""
    m = dict(machine_record(root))
    summary = _load(d, "summary") or {}
    recorded = summary.get("machine")
    if recorded:
        m.update(recorded)
    else:
        scaling = (_load(d, "scaling") or {}).get("machine", {})
        m.update({k: scaling[k] for k in ("cpus", "platform", "python") if k in scaling})
    return (
        f"{m['cpus']} cores of {m['cpu']}, {m['ram']}, {m['platform']}, Python {m['python']}, "
        f"Z3 {m['z3']}, commit {m['commit']}"
    )


def _step_cell(r: dict[str, Any]) -> str:
    """A case's step: in a run, median / p95, and the fresh plan's median (older results
    have only the fresh one)."""
    cell = f"{_ms(r['median_ms'])} / {_ms(r['p95_ms'])} ms"
    if "fresh_median_ms" in r:
        cell += f" ({_ms(r['fresh_median_ms'])})"
    return cell


def _inference(data: dict[str, Any]) -> list[str]:
    every = (data.get("moments") or {}).get("every_ms")
    out = []
    if every is not None:
        first = data["moments"]["first_ms"]
        out.append(
            "One inference-and-planning step (context inference, goals, planning and scheduling, "
            f"exact bounds), in-process, with 0, 8, 32 and 128 extra irrelevant activities in the "
            f"network.  In a run: one `Planner` plans the same situation at {first}, "
            f"{first + every}, {first + 2 * every}, ... ms (the clock advances, no reading "
            "changes: after the first, each step takes the last step's candidates and SMT "
            "problem, moved to its moment, and only searches; a step after a change costs what "
            "`smtplan run`'s solves below show), "
            f"median / p95 over {data.get('repeats', '?')} steps, the first included; "
            f"in brackets the median of a fresh `plan` of the moment at {first} ms, from nothing "
            "each time (as `smtplan plan`)."
        )
    else:
        out.append(
            "One inference-and-planning step at 2 s, a fresh `plan` each time, median / p95 over "
            f"{data.get('repeats', 'repeated')} steps, with 0, 8, 32 and 128 extra irrelevant "
            "activities in the network."
        )
    out += [
        "",
        "| domain | trial | norms | +0 | +8 | +32 | +128 |",
        "|---|---|---|---|---|---|---|",
    ]
    rows: dict[tuple[str, int, str], dict[int, dict[str, Any]]] = {}
    for r in data.get("steps", []):
        rows.setdefault((r["domain"], r["trial"], r["norms"]), {})[r["extra"]] = r
    for (dom, trial, norms), by in rows.items():
        cells = [_step_cell(by[x]) if x in by else "-" for x in (0, 8, 32, 128)]
        out.append(f"| {dom} | {trial} | {norms} | " + " | ".join(cells) + " |")
    ch = data.get("choices")
    if ch:
        cases = "; ".join(
            f"{r['norms']} norms {_ms(r['median_ms'])} / {_ms(r['p95_ms'])} ms (fresh "
            f"{_ms(r['fresh_median_ms'])} ms)"
            for r in ch.get("cases", [])
        )
        plans = "; ".join(
            f"at {s['at'] / 1000:g} s under {s['norms']} norms "
            + ", ".join(b.split("::")[1] for b in s["behaviours"])
            for s in ch.get("situations", [])
        )
        out += [
            "",
            f"`domains/rounds.ddl` (`{ch['scenario']}`: a reminder spoken or displayed, the "
            "main corridor or the garden, knocking or not, each decided by a norm and the "
            f"costs), a step in a run: {cases}.  Its plans: {plans}.",
        ]
    run = data.get("run")
    if run:
        out += [
            "",
            "`smtplan run` of trial 2 on `hospital-norms.ddl` in-process (the app's run wiring, "
            f"no outputs): the summary's `solve_ms_median` in {run['runs']} runs: "
            + ", ".join(f"{m:.1f}" for m in run["solve_ms_medians"])
            + f" ms ({run['solves'][0]} solves a run).",
        ]
    proc = data.get("process")
    if proc:
        out += [
            "",
            f"The whole `smtplan plan` of trial 2 at 2 s as a process: {proc['whole_s']:.2f} s "
            f"(median of {proc['runs']}; a bare interpreter {proc['interpreter_s']:.2f} s, "
            f"importing the command line {proc['import_cli_s']:.2f} s).",
        ]
    lucia = data.get("lucia")
    if lucia:
        through = " through one `Planner`" if "phase_seconds" in lucia else ""
        out += [
            "",
            f"testProactivePlanningLucia.ddl with its two traces{through}, {lucia['ticks']} "
            f"ticks: {lucia['solves']} solves, median {_ms(lucia['solve_median_ms'])} ms, p95 "
            f"{_ms(lucia['solve_p95_ms'])} ms per solve; a tick without a solve "
            f"{_ms(lucia['tick_median_ms'], 3)} ms (the original: a median of 7-22 ms per "
            "tick on this run).",
        ]
    return out


def _warmed(data: dict[str, Any]) -> str:
    """The warm-up a benchmark's timed solves came after, in words (none recorded: ""): the
    run's, or its rows' (rows kept from an earlier run may have been timed otherwise)."""
    warm = data.get("warm_s")
    if warm is None:
        rows = data.get("rows", [])
        kinds = {r.get("warm_s") for r in rows}
        if not rows or kinds == {None}:
            return ""
        if len(kinds) > 1:
            return ", after untimed ones that warmed the process (in the rows that record it)"
        warm = kinds.pop()
    return f", after untimed ones that warmed the process for {warm:g} s of solving"


def _planner(data: dict[str, Any]) -> list[str]:
    out = [
        "The planner on testSimplePlanner.ddl generated with k robots, each with a MoveTo "
        "goal that needs the shared LocalizationService; median of 5 fresh solves"
        f"{_warmed(data)}, next to the original's measurements on this kind of machine (it has "
        "no plan at all from k = 260: its fixed capacity of 500 activities):",
        "",
        "| k | activities | smtplan | proven optimal | the original | target |",
        "|---|---|---|---|---|---|",
    ]
    for r in data.get("rows", []):
        orig = f"{r['original_ms']} ms" if r.get("original_ms") else "-"
        goal = PLANNER_K.get(r["k"])
        target = f"<= {goal.limits[0]:g} ms" if goal is not None else "-"
        out.append(
            f"| {r['k']} | {r['activities']} | {_ms(r['median_ms'])} ms | "
            f"{_ok(r.get('optimal'))} | {orig} | {target} |"
        )
    return out


def _scaling(data: dict[str, Any]) -> list[str]:
    out = [
        "Generated hospitals (`smtplan.app.hospitals`, seed "
        f"{data.get('seed', '?')}): K children, B robots, closed-loop runs; the latency of the "
        "inference-and-planning step when a child starts skipping school (median / p95 over "
        f"{data.get('samples', '?')} episodes), the activities in the network, the steps "
        "proven optimal within the limit, and peak memory.  Every plan of the run is checked "
        "by the independent validator (`smtplan.app.validator`).",
        "",
        "| K | B | median | p95 | activities | proven optimal | plans validated | peak RSS |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in data.get("rows", []):
        steps = r.get("episodes") or r.get("samples") or 0
        proven = f"{steps - r.get('not_optimal_steps', 0)}/{steps}"
        bad = r.get("validation_failures", 0)
        valid = f"{r.get('plans_validated', 0)}" + (f" ({bad} failed)" if bad else "")
        out.append(
            f"| {r['children']} | {r['robots']} | {_ms(r.get('median_ms'))} ms | "
            f"{_ms(r.get('p95_ms'))} ms | {_ms(r.get('activities'), 0)} | {proven} | {valid} | "
            f"{_ms(r.get('peak_rss_mb'), 0)} MB |"
        )
    exps = data.get("exponents", {})
    if exps:
        out += [
            "",
            "Fitted exponent of latency in activities, K = 8 to 64: "
            + ", ".join(f"B={b}: {_ms(e, 2)}" for b, e in exps.items())
            + " (below 1: growing less than linearly).",
        ]
    return out + _targets({"targets": _judged("scaling", data)})


def _peers(data: dict[str, Any]) -> list[str]:
    v = data.get("versions", {})
    out = [
        "The same plan-level problems in unified-planning "
        f"{v.get('unified-planning', '?')} (up-aries {v.get('up-aries', '?')}, up-tamer "
        f"{v.get('up-tamer', '?')}) as temporal problems; in-process solve time (median of "
        f"{data.get('repeats', '?')}{_warmed(data) or ', after an untimed solve'} on each side) "
        "and a whole process "
        f"(median of {data.get('runs', '?')} runs); limit {data.get('limit_s', '?')} s.  "
        "valid: the plan passes the validator; norm: it respects the sleeping norm.",
        "",
        "| problem | smtplan | aries | tamer | smtplan whole | aries whole | tamer whole | "
        "valid / norm (s, a, t) | interaction (s; a; t) | same plan every run (s, a, t) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data.get("rows", []):
        cells, whole, checks, acts, same = [], [], [], [], []
        for eng in ("smtplan", "aries", "tamer"):
            e = r.get(eng) or {}
            solved = e.get("status") == "plan" if eng == "smtplan" else e.get("solved")
            cells.append(f"{_ms(e.get('solve_ms'))} ms" if solved else _unsolved(e, data))
            whole.append(f"{_ms(e.get('whole_s'), 2)} s" if e.get("whole_s") else "-")
            checks.append(f"{_ok(e.get('valid'))}/{_ok(e.get('norm_ok'))}" if solved else "-")
            acts.append(_interaction(e) if solved else "-")
            n = e.get("distinct_plans")
            same.append("-" if not solved or n is None else ("yes" if n == 1 else f"no ({n})"))
        cols = [*cells, *whole, ", ".join(checks), "; ".join(acts), ", ".join(same)]
        out.append(f"| {r['name']} | " + " | ".join(cols) + " |")
    for r in data.get("rows", []):
        made = r.get("rounds") or []
        if len(made) > 1:
            out += [
                "",
                f"{r['name']}, in-process, {len(made)} runs (smtplan / aries / tamer, ms): "
                + "; ".join(
                    " / ".join(_ms(m.get(e)) for e in ("smtplan", "aries", "tamer")) for m in made
                )
                + ".",
            ]
    return out + _targets({"targets": _judged("peers", data)})


def _unsolved(e: dict[str, Any], data: dict[str, Any]) -> str:
    """Why an engine has no plan: the time limit, or an answer without one."""
    if not e:
        return "not run"
    if e.get("skipped"):
        return f"not run ({e['skipped']})"
    if e.get("error"):
        return str(e["error"])
    limit = data.get("limit_s")
    ms = e.get("solve_ms")
    if ms is not None and limit is not None and ms >= 1000 * limit * 0.99:
        return f"time-out ({limit:.0f} s)"
    return f"no plan ({e.get('status', '?')})"


def _interaction(e: dict[str, Any]) -> str:
    """The interaction behaviours a plan chose (smtplan's, or the peers' distinct ones)."""
    if "behaviour" in e:
        return str(e["behaviour"] or "-")
    kinds = sorted({b for b in e.get("behaviours", []) if "follow_me" in b})
    return "/".join(kinds) or "-"


#: the benchmarks whose JSON carries its targets, in the order of the other targets' table
_JUDGED = ("inference", "planner", "scaling", "peers", "chain", "closed_loop", "temporal", "study")


def _judged(name: str, data: dict[str, Any]) -> list[dict[str, Any]]:
    """A benchmark's targets: judged again from its rows where they are all it needs (the
    generated hospitals, the peers: so that results of an earlier version are judged by
    today's targets), else as the benchmark wrote them."""
    if name == "scaling" and data.get("rows"):
        ok = [r for r in data["rows"] if "error" not in r]
        exps = {int(b): e for b, e in (data.get("exponents") or {}).items()}
        return scaling.judge(ok, exps)
    if name == "peers" and data.get("rows"):
        return peers._targets(data["rows"])
    return list(data.get("targets", []))


def _verdicts(d: Path) -> list[dict[str, Any]]:
    """Every target of every benchmark: ``benchmark``, ``target``, ``value``, ``pass`` and
    where known ``key`` and ``where``."""
    out: list[dict[str, Any]] = []
    for name in _JUDGED:
        for t in _judged(name, _load(d, name) or {}):
            label = t["target"]
            if name == "temporal":
                label = (
                    f"{label} on a {t['network']} network of {t['points']} points <= {t['limit']}"
                )
            val = t["value"]
            shown = f"{val:.3g}" if isinstance(val, float) else str(val)
            out.append({**t, "benchmark": name, "target": label, "value": shown})
    for name, v in ((_load(d, "sim") or {}).get("variants") or {}).items():
        rate = v["summary"]["min_sim_s_per_wall_s"]
        out.append(
            {
                "benchmark": "sim",
                "target": f"{name}: >= 50x real time (slowest trial)",
                "value": f"{rate:.0f}x",
                "pass": rate >= 50,
            }
        )
    for t in (_load(d, "ros") or {}).get("targets", []):
        out.append({**t, "benchmark": "ros", "value": str(t["value"])})
    return out


def _verdict_word(passed: bool) -> str:
    return "met" if passed else "**missed**"


def _summary(d: Path) -> list[str]:
    rows = _verdicts(d)
    by_key = {r["key"]: r for r in rows if r.get("key")}
    head = [by_key.get(t.key) for t in HEADLINE]
    if not rows:
        return []
    measured = [r for r in head if r is not None]
    out = [
        "",
        f"### The cost of a planning step: {sum(bool(r['pass']) for r in measured)} of "
        f"{len(HEADLINE)} targets met",
        "",
        "Each missed target says where the time goes, as its benchmark measured it (the shares "
        "of a step's phases, or of a process).",
        "",
        "| benchmark | target | measured | | where the time goes |",
        "|---|---|---|---|---|",
    ]
    for t, r in zip(HEADLINE, head, strict=True):
        if r is None:
            missing = f"not measured (run `smtplan bench {t.benchmark}`)"
            out.append(f"| {t.benchmark} | {t.label} | {missing} | - | |")
            continue
        where = "-" if r["pass"] else r.get("where") or "-"
        out.append(
            f"| {t.benchmark} | {t.label} | {r['value']} | {_verdict_word(r['pass'])} | {where} |"
        )
    headline_keys = {t.key for t in HEADLINE}
    others = [r for r in rows if r.get("key") not in headline_keys]
    if others:
        met = sum(bool(r["pass"]) for r in others)
        out += [
            "",
            f"### Other targets: {met} of {len(others)} met",
            "",
            "| benchmark | target | measured | |",
            "|---|---|---|---|",
        ]
        out += [
            f"| {r['benchmark']} | {r['target']} | {r['value']} | {_verdict_word(r['pass'])} |"
            for r in others
        ]
    return out


def _temporal(data: dict[str, Any]) -> list[str]:
    out = [
        "The temporal core on random networks and plan-shaped networks: exact bounds from "
        "scratch, one incremental addition and removal, against scipy's Bellman-Ford (ref), "
        "and Z3's difference logic checking the same network.",
        "",
        "| measure | network | points | value | limit | |",
        "|---|---|---|---|---|---|",
    ]
    names = {
        "bounds": "bounds from scratch (s)",
        "bounds/ref": "bounds / Bellman-Ford",
        "add": "add a constraint (s)",
        "remove": "remove a constraint (s)",
        "z3": "Z3 check (s)",
    }
    for t in data.get("targets", []):
        val = t["value"]
        shown = f"{val:.3g}" if isinstance(val, float) else str(val)
        out.append(
            f"| {names.get(t['target'], t['target'])} | {t['network']} | {t['points']} | "
            f"{shown} | {t['limit']} | {'PASS' if t['pass'] else 'MISS'} |"
        )
    return out


def _chain(data: dict[str, Any]) -> list[str]:
    out = [
        "A chain of activities (a duration each, each after the previous) posted one constraint "
        "at a time, its bounds asked for at the end, after every addition, or the chain built "
        "backwards; every row's bounds checked against a recomputation.",
        "",
        "| build | activities | seconds | per constraint | bounds agree |",
        "|---|---|---|---|---|",
    ]
    for r in data.get("rows", []):
        out.append(
            f"| {r['mode']} | {r['activities']} | {r['seconds']:.3f} | "
            f"{r['per_constraint_us']:.0f} us | {_ok(r['agree'])} |"
        )
    return out + _targets(data)


def _closed_loop(data: dict[str, Any]) -> list[str]:
    r = data.get("long_run") or {}
    if not r:
        return ["(no long run in the results)"]
    return [
        f"A {r['hours']:.0f} h closed-loop run of the hospital (a child skips school every "
        f"10 minutes): {r['ticks']} ticks in {r['wall_s']:.1f} s, "
        f"{r['sim_s_per_wall_s']:.0f} simulated s per wall s; the median tick in the first "
        f"hour {r['first_hour_median_ms']:.4f} ms, in the last {r['last_hour_median_ms']:.4f} "
        f"ms; p99 {r['first_hour_p99_ms']:.1f} and {r['last_hour_p99_ms']:.1f} ms; "
        f"{r['solves']} solves, {r['live_activities_at_end']} live activities at the end, peak "
        f"RSS {r['peak_rss_mb']:.0f} MB.",
    ]


def _sim(data: dict[str, Any]) -> list[str]:
    out = [
        f"The simulated hospital, {data.get('seeds', '?')} seeded trials per variant "
        "(driven by a script, and with the planner in the loop as `smtplan run --sim`):",
        "",
        "| variant | trials succeeded | simulated s per wall s (median) | slowest trial |",
        "|---|---|---|---|",
    ]
    for name, v in data.get("variants", {}).items():
        s = v["summary"]
        out.append(
            f"| {name} | {s['succeeded']}/{s['trials']} | {s['sim_s_per_wall_s']:.0f} | "
            f"{s['min_sim_s_per_wall_s']:.0f} |"
        )
    return out


def _targets(data: dict[str, Any]) -> list[str]:
    ts = data.get("targets") or []
    if not ts:
        return []
    return [
        "",
        "Targets: "
        + "; ".join(f"{t['target']}: {t['value']} {'PASS' if t['pass'] else 'MISS'}" for t in ts)
        + ".",
    ]


def _ros(data: dict[str, Any]) -> list[str]:
    if "skipped" in data:
        return [f"Not measured: {data['skipped']}."]
    runs = data.get("runs", [])
    trials = sorted({r["trial"] for r in runs})
    out = [
        f"The planner node's reactions through a real ROS master (`smtplan ros-trial`: the "
        f"master, the world node at {data['rate']:g}x real time and the planner node, three "
        f"processes), {len(runs)} run{'s' if len(runs) > 1 else ''} of "
        f"trial{'s' if len(trials) > 1 else ''} "
        f"{' and '.join(map(str, trials))} to {data['end_ms'] / 1000:g} s, wall time from "
        "the message to the goal sent:",
        "",
        "| latency | samples | median | p95 | max | target |",
        "|---|---|---|---|---|---|",
    ]
    names = {
        "sensor_to_goal": "sensor message published → goal sent",
        "result_to_dispatch": "result received → next goal sent",
        "transport": "sensor message published → received (between the nodes)",
    }
    for key, label in names.items():
        s = data[key]
        target = "-" if key == "transport" else "median <= 20 ms, p95 <= 50 ms"
        out.append(
            f"| {label} | {s['n']} | {_ms(s['median_ms'])} ms | {_ms(s['p95_ms'])} ms | "
            f"{_ms(s['max_ms'])} ms | {target} |"
        )
    solves = [r["solve_ms_median"] for r in runs]
    if solves:
        out += [
            "",
            f"Most of a reaction is the planning step it makes (a solve's median in these runs: "
            f"{min(solves):.1f}-{max(solves):.1f} ms).",
        ]
    return out + _targets(data)


def _study(data: dict[str, Any]) -> list[str]:
    ov = data.get("overhead", {})
    load = data.get("load_average")
    busy = (
        f"  The machine's load average was {load[0]:.1f} when it ran (other work shares the cores)."
        if load
        else ""
    )
    lines = [
        f"A {data['runs']}-run study (the randomised study, {data['situations']} situations "
        "under hard and soft norms, in the simulated hospital) run in one process and on a "
        f"Dask `LocalCluster` of {data['workers']} single-threaded workers (its start "
        "included), without cache or figures; and the cluster's overhead per task, measured "
        f"with {ov.get('tasks', '?')} tasks that do nothing (worker time per task).{busy}",
        "",
        "| | wall | runs per s | the same runs.csv |",
        "|---|---|---|---|",
        f"| serial | {data['serial_s']:.1f} s | {data['serial_runs_per_s']:.2f} | - |",
        f"| LocalCluster, {data['workers']} workers | {data['cluster_s']:.1f} s | "
        f"{data['cluster_runs_per_s']:.2f} | {_ok(data.get('same_csv'))} |",
        "",
        f"Throughput ratio {data['ratio']:.2f}x; overhead per task "
        f"{ov.get('per_task_ms', float('nan')):.1f} ms.",
    ]
    return lines + _targets(data)


#: (benchmark, heading, table) in the order of the section
SECTIONS: tuple[tuple[str, str, Callable[[dict[str, Any]], list[str]]], ...] = (
    ("inference", "A planning step", _inference),
    ("planner", "The planner alone", _planner),
    ("scaling", "Generated hospitals", _scaling),
    ("peers", "Peers: unified-planning's aries and tamer", _peers),
    ("temporal", "The temporal core", _temporal),
    ("chain", "A network built one constraint at a time", _chain),
    ("closed_loop", "Long runs", _closed_loop),
    ("sim", "The simulated world", _sim),
    ("ros", "Through ROS", _ros),
    ("study", "Studies on Dask", _study),
)


def report(d: Path, root: Path | None = None) -> str:
    """The Performance section's body (Markdown) from the JSON in ``d``.

    ``root`` is the checkout whose commit is named when the results carry no record of theirs
    (default: :func:`~smtplan.app.checkout.find_checkout`).
    """
    lines = [
        f"Measured on {_machine(d, root if root is not None else find_checkout())}.  "
        "`smtplan bench` (or `python experiments/bench.py`) re-runs every benchmark and rewrites "
        "this section; each table names its own command.",
    ]
    lines += _summary(d)
    for name, title, fn in SECTIONS:
        lines += ["", f"### {title}", ""]
        data = _load(d, name)
        if data is None:
            lines.append(f"Not measured: no `{name}.json` (run {_command(name)}).")
            continue
        lines += fn(data)
        lines += ["", f"Command: {_command(name)}."]
    return "\n".join(lines) + "\n"


def update_readme(body: str, readme: Path) -> bool:
    """Replace the README's performance block; return whether it has one."""
    text = readme.read_text()
    pattern = re.compile(re.escape(START) + r".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        return False
    readme.write_text(pattern.sub(lambda _: f"{START}\n{body}{END}", text))
    return True


def write(d: Path, readme: Path | None = None, root: Path | None = None) -> str:
    """Write ``performance.md`` into ``d`` and, when given, the ``readme``'s section.

    Returns the section's body; says on stdout what it wrote (on stderr a README without
    the block, which is left alone).
    """
    body = report(d, root)
    (d / "performance.md").write_text("# Performance\n\n" + body)
    print(f"wrote {d / 'performance.md'}")
    if readme is not None:
        if update_readme(body, readme):
            print(f"updated the Performance section of {readme}")
        else:
            print(f"{readme} has no {START} block; left alone", file=sys.stderr)
    return body


def main(argv: Sequence[str] | None = None) -> int:
    """Write the report from results already there (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--dir", type=Path, help="where the JSON results are (default: the checkout's)")
    ap.add_argument("--no-readme", action="store_true", help="only write performance.md")
    args = ap.parse_args(argv)
    root = find_checkout()
    committed = None if root is None else root / "experiments" / "results" / "bench"
    if args.dir is None:
        args.dir = require_checkout("the benchmark report") / "experiments" / "results" / "bench"
    readme = None
    if not args.no_readme and committed is not None and args.dir.resolve() == committed.resolve():
        readme = committed.parents[2] / "README.md"
    write(args.dir, readme, root)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
