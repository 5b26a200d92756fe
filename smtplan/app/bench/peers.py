"""smtplan side by side with unified-planning's temporal planners (up-aries, up-tamer).

The same plan-level problems are given to smtplan (``plan()`` on the snapshot problem, and
``python -m smtplan plan SCENARIO --at MS --json`` as a whole process) and, encoded in
unified-planning (UP) as temporal problems with durative actions, to the ``aries`` and
``tamer`` engines (``solve()`` in-process, and a script that imports UP and solves as a whole
process).  The problems:

* trials 1 and 2 of the paper at 2 s (the checkout's ``experiments/trials/trial{1,2}.toml``):
  Tom is in his bedroom skipping school, John asleep in trial 2; the robot must go and tell him
  to follow;
* generated hospitals (:func:`smtplan.app.hospitals.snapshot`): one child in its bedroom
  skipping school, every other child in the school to be welcomed, the roommates asleep as the
  seed says, B robots; grown until an engine fails or runs out of time.

The UP encoding (:func:`smtplan.app.bench.peers_up.build_problem`) has, per robot,
``move(r, to)`` (duration [1500, 120000]), ``say_follow_me(r, c, room)`` and
``display_follow_me(r, c, room)`` ([2000, 20000], after a move to the child's bedroom),
``welcome(r, c)`` ([1000, 20000], the child in the school), the durations given by the
generator's constants (those of the paper's domain); one interaction and one move at a time per
robot (``free_int``/``free_mov``), as smtplan's timelines.  The norm is a condition:
``say_follow_me`` needs ``not asleep(room)`` over all of it.  Displaying costs 3
(``MinimizeActionCosts``) where the engine supports action costs (aries); tamer does not, so it
gets the problem without the metric.  Moves have no origin, like smtplan's ``MoveTo`` (it has no
robot location either).

Compared per problem: the in-process solve time (median of ``--repeats``), the whole process
(``--runs`` subprocesses, the import of UP counted), the plan (valid? UP's ``PlanValidator``
and, for smtplan, :mod:`smtplan.app.validator`; does it respect the norm?  which interaction
behaviour?) and whether it is the same every run.  Targets, on trial 2: smtplan's step at least
3x faster than tamer's and 10x faster than aries' in-process *in every run*: the comparison is
made ``--rounds`` times (each a median of ``--repeats`` solves on both sides, after untimed
ones that warm the process for at least :data:`~smtplan.app.bench.timing.WARM_S` s of
solving, the UP side in a fresh worker) and the smallest ratio counts; a missed one says where
smtplan's solve goes (its phases timed on the same problem).  And the same plan every run.
(The whole ``smtplan plan`` has its own target, measured without UP by the step benchmark.)
Writes ``figures/peers.png`` of the checkout (a quick run: next to the JSON).

UP need not be installed in the project's interpreter: ``--up-python PATH`` (or the
environment variable ``SMTPLAN_UP_PYTHON``) runs the UP side in another one; without either,
and without UP here, the benchmark says so in one line and exits 0.

    python -m smtplan.app.bench.peers [--quick] [--up-python /tmp/upvenv/bin/python]
                                      [--json PATH]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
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

from smtplan.app import hospitals as hg
from smtplan.app.bench.common import (
    PhaseTimer,
    checkout,
    figures_dir,
    run_main,
    shares,
    timed_plans,
    where_text,
    write_json,
)
from smtplan.app.bench.targets import PEERS_ARIES, PEERS_TAMER, Target, verdict
from smtplan.app.bench.timing import WARM_S
from smtplan.app.checkout import find_checkout
from smtplan.app.validator import validate
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario

#: the UP side, run by its path in the interpreter that has UP
UP_WORKER = Path(__file__).resolve().with_name("peers_up.py")
ENGINES = ("aries", "tamer")

#: the speed-up targets on trial 2: engine -> its target
SPEEDUPS: dict[str, Target] = {"tamer": PEERS_TAMER, "aries": PEERS_ARIES}


def situation(
    name: str, description: dict[str, Any], skipping: int, in_school: Sequence[int]
) -> dict[str, Any]:
    """The plain data the UP side builds its problem from, with the domain's durations."""
    return {
        "name": name,
        "description": description,
        "skipping": skipping,
        "in_school": list(in_school),
        "durations": {"move": hg.MOVE_MS, "tell": hg.TELL_MS, "welcome": hg.WELCOME_MS},
        "display_cost": hg.DISPLAY_COST,
    }


def _up_available(python: str) -> bool:
    if python == sys.executable:
        return importlib.util.find_spec("unified_planning") is not None
    try:
        out = subprocess.run(
            [python, "-c", "import unified_planning, up_aries, up_tamer"],
            capture_output=True,
            timeout=60,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return False
    return out.returncode == 0


def run_worker(
    python: str,
    situation: dict[str, Any],
    engine: str,
    repeats: int,
    limit_s: float,
    warm_s: float | None = WARM_S,
) -> tuple[dict[str, Any] | None, float, str]:
    """Run the UP worker in a subprocess (``repeats`` timed solves after ``warm_s`` seconds of
    untimed ones, None: none); return its result, its wall time and an error."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(situation, fh)
        path = fh.name
    cmd = [python, str(UP_WORKER), path, engine]
    cmd += ["--repeats", str(repeats), "--limit-s", str(limit_s)]
    cmd += ["--no-warm"] if warm_s is None else ["--warm-s", str(warm_s)]
    t0 = time.perf_counter()
    # tamer ignores the solve's time limit: the process is stopped from outside
    wall_limit = limit_s * (repeats + 2) + (warm_s or 0.0) + 30
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=wall_limit, check=False)
    except subprocess.TimeoutExpired:
        return (
            None,
            time.perf_counter() - t0,
            f"no answer within {wall_limit:.0f} s (the engine ignores the {limit_s:.0f} s limit;"
            " process stopped)",
        )
    finally:
        os.unlink(path)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        tail = (out.stderr.strip().splitlines() or ["?"])[-1]
        return None, wall, tail
    return json.loads(out.stdout.strip().splitlines()[-1]), wall, ""


def _signature_smtplan(data: dict[str, Any]) -> str:
    return json.dumps({k: v for k, v in data.items() if k != "optimal"}, sort_keys=True)


def smtplan_side(
    scenario: Path,
    at: int,
    skipping: int | None,
    sleeping: bool,
    repeats: int,
    runs: int,
    limit_s: float,
) -> dict[str, Any]:
    """smtplan on the snapshot: in-process ``plan()`` and whole ``smtplan plan`` processes."""
    sc = load_scenario(scenario)
    problem = problem_at(sc, at)
    # the warm-up solves are not timed (as on the UP side)
    times, plans = timed_plans(problem, repeats, limit_s)
    sigs = {_signature_smtplan(p.to_json()) for p in plans}
    result = plans[-1]
    if sum(times) > limit_s:
        runs = min(runs, 1)
    in_process = len(sigs)
    data = result.to_json()
    data["horizon"] = result.horizon
    problems = validate(data, sc.domain)
    behaviour = None
    for a in result.activities:
        if not a.new or a.role.value != "actuator":
            continue
        value = a.ref.value
        mine = skipping is None or value.endswith(f"_{skipping}")
        if mine and value.startswith(("FollowMe", "DisplayFollowMe")):
            behaviour = value.split("_")[0]
    norm_ok = not (sleeping and behaviour == "FollowMe")
    whole: list[float] = []
    whole_sigs: set[str] = set()
    for _ in range(runs):
        cmd = [sys.executable, "-m", "smtplan", "plan", str(scenario), "--at", str(at), "--json"]
        t0 = time.perf_counter()
        # not from the checkout's root: `-m` would import smtplan from the working directory
        # first, bypassing the interpreter's own (installed or PYTHONPATH) smtplan
        out = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=scenario.parent)
        whole.append(time.perf_counter() - t0)
        if out.returncode == 0:
            whole_sigs.add(_signature_smtplan(json.loads(out.stdout)))
        else:
            whole_sigs.add(f"exit {out.returncode}: {out.stderr.strip()[-200:]}")
    return {
        "status": result.status,
        "optimal": result.optimal,
        "solve_ms": 1000 * statistics.median(times),
        "whole_s": statistics.median(whole) if whole else None,
        "whole_all_s": whole,
        "activities": len(result.activities),
        "behaviour": behaviour,
        "valid": not problems,
        "validation_problems": problems[:5],
        "norm_ok": norm_ok and not any("norm" in p for p in problems),
        "distinct_plans": len(sigs | whole_sigs),
        "distinct_in_process": in_process,
        "distinct_whole": len(whole_sigs),
        "plan": [f"{a.ref} start [{a.start[0]},{a.start[1]}]" for a in result.activities if a.new],
    }


def up_side(
    python: str, situation: dict[str, Any], engine: str, repeats: int, runs: int, limit_s: float
) -> dict[str, Any]:
    """One engine on a situation: in-process (one worker) and whole processes."""
    res, _, err = run_worker(python, situation, engine, repeats, limit_s)
    if res is None:
        return {"engine": engine, "error": err}
    sigs = {r["signature"] for r in res["runs"]}
    behaviours = [r["behaviour"] for r in res["runs"]]
    first = res["runs"][0] if res["runs"] else {}
    if first.get("status") not in ("SOLVED_SATISFICING", "SOLVED_OPTIMALLY"):
        runs = 0  # no plan: nothing to time as a whole process
    elif sum(res["solve_s"]) > limit_s:
        runs = min(runs, 1)
    whole, imports = [], [res["import_s"]]
    for _ in range(runs):
        # a whole process: the import, the problem and one solve, as a user meets them
        one, wall, err1 = run_worker(python, situation, engine, 1, limit_s, warm_s=None)
        if one is None:
            whole.append(wall)
            sigs.add(f"error: {err1}")
            continue
        whole.append(wall)
        imports.append(one["import_s"])
        sigs |= {r["signature"] for r in one["runs"]}
        behaviours += [r["behaviour"] for r in one["runs"]]
    last = res["runs"][-1] if res["runs"] else {}
    solved = last.get("status") in ("SOLVED_SATISFICING", "SOLVED_OPTIMALLY")
    return {
        "engine": engine,
        "versions": res["versions"],
        "costs": res["costs"],
        "status": last.get("status"),
        "solved": solved,
        "solve_ms": 1000 * statistics.median(res["solve_s"]) if res["solve_s"] else None,
        "solve_all_ms": [1000 * s for s in res["solve_s"]],
        "build_ms": 1000 * res["build_s"],
        "import_s": statistics.median(imports),
        "whole_s": statistics.median(whole) if whole else None,
        "whole_all_s": whole,
        "valid": all(r["valid"] for r in res["runs"]) if solved else None,
        "norm_ok": all(r["norm_ok"] for r in res["runs"]) if solved else None,
        "behaviours": behaviours,
        "distinct_plans": len(sigs),
        "plan": last.get("actions", []),
    }


def problems(root: Path, quick: bool, tmp: Path, limit_ms: int) -> list[dict[str, Any]]:
    """The problems: trials 1 and 2, then generated hospitals (smallest first)."""
    out = []
    for trial, sleeping in ((2, True),) if quick else ((1, False), (2, True)):
        out.append(
            {
                "name": f"trial {trial}",
                "scenario": root / "experiments" / "trials" / f"trial{trial}.toml",
                "at": 2000,
                "skipping": None,
                "sleeping": sleeping,
                "situation": situation(
                    f"trial{trial}",
                    {
                        "rooms": 1,
                        "robots": 1,
                        "children": [{"index": 1, "bedroom": 1}],
                        "sleeping": [1] if sleeping else [],
                    },
                    1,
                    (),
                ),
                "size": (1, 1),
            }
        )
    sizes = [(2, 1)] if quick else [(k, b) for k in (2, 4, 8, 16, 32) for b in (1, 2)]
    for k, b in sizes:
        gen = hg.snapshot(hg.spec_for(k, b), timeout_ms=limit_ms)
        _, path = gen.write(tmp)
        child = gen.episodes[0].child
        desc = gen.description
        out.append(
            {
                "name": f"K={k} B={b}",
                "scenario": path,
                "at": 1000,
                "skipping": child,
                "sleeping": desc.bedroom(child) in desc.sleeping,
                "situation": situation(
                    gen.spec.name.replace("-", "_"),
                    desc.to_dict(),
                    child,
                    [c.index for c in desc.children if c.index != child],
                ),
                "size": (k, b),
            }
        )
    return out


def _verdict(ok: bool | None) -> str:
    return "-" if ok is None else ("PASS" if ok else "MISS")


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """Bars of the in-process solve and the whole process per problem and planner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    names = [r["name"] for r in rows]
    planners = ["smtplan", *ENGINES]
    colours = {"smtplan": "tab:blue", "aries": "tab:orange", "tamer": "tab:green"}
    fig, axes = plt.subplots(2, 1, figsize=(max(7, 0.9 * len(names) + 2), 7), sharex=True)
    width = 0.8 / len(planners)
    for key, ax, scale, label in (
        ("solve_ms", axes[0], 1.0, "in-process solve (ms)"),
        ("whole_s", axes[1], 1.0, "whole process (s)"),
    ):
        for j, pl in enumerate(planners):
            xs, ys = [], []
            for i, r in enumerate(rows):
                side = r["smtplan"] if pl == "smtplan" else r.get(pl, {})
                v = side.get(key)
                if v is not None and (pl == "smtplan" or side.get("solved") or key == "whole_s"):
                    xs.append(i + (j - 1) * width)
                    ys.append(v * scale)
            ax.bar(xs, ys, width, label=pl, color=colours[pl])
            for i, r in enumerate(rows):
                side = r["smtplan"] if pl == "smtplan" else r.get(pl, {})
                if pl != "smtplan" and not side.get("solved"):
                    ax.annotate(
                        "no plan",
                        (i + (j - 1) * width, 0),
                        xycoords=("data", "axes fraction"),
                        xytext=(0, 3),
                        textcoords="offset points",
                        rotation=90,
                        ha="center",
                        va="bottom",
                        fontsize=7,
                        color=colours[pl],
                    )
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(
            FuncFormatter(lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "25" else "")
        )
        ax.set_ylabel(label)
        ax.grid(True, axis="y", which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("smtplan vs unified-planning (aries, tamer) on the same problems")
    axes[1].set_xticks(range(len(names)), names, rotation=30, ha="right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt_ms(v: float | None) -> str:
    return "-" if v is None else (f"{v:.1f} ms" if v < 1000 else f"{v / 1000:.2f} s")


def _fmt_s(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f} s"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the comparison (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="trial 2 and one small hospital")
    ap.add_argument("--up-python", help="an interpreter with unified-planning, up-aries, up-tamer")
    ap.add_argument("--repeats", type=int, default=5, help="in-process solves per problem")
    ap.add_argument("--runs", type=int, default=4, help="whole processes per problem")
    ap.add_argument(
        "--rounds", type=int, default=3, help="in-process comparisons of trial 2 (every run counts)"
    )
    ap.add_argument("--limit-s", type=float, default=30.0, help="time limit per solve")
    ap.add_argument("--json", type=Path)
    ap.add_argument(
        "--figures",
        type=Path,
        help="where peers.png goes (default: figures/; with --quick, next to the JSON)",
    )
    ap.add_argument("--plot-only", type=Path, metavar="JSON", help="redraw from a run's JSON")
    args = ap.parse_args(argv)
    if args.plot_only is not None:
        figures = figures_dir(args.figures, False, args.plot_only, find_checkout())
        assert figures is not None
        plot(json.loads(args.plot_only.read_text())["rows"], figures / "peers.png")
        print(f"wrote {figures / 'peers.png'}")
        return 0
    python = args.up_python or os.environ.get("SMTPLAN_UP_PYTHON") or sys.executable
    if not _up_available(python):
        print(
            f"peers: unified-planning (with up-aries, up-tamer) is not importable by {python}; "
            "skipped (pip install '.[peers]', or pass --up-python)"
        )
        return 0
    root = checkout("peers")
    repeats = 2 if args.quick else args.repeats
    runs = 1 if args.quick else args.runs
    rows: list[dict[str, Any]] = []
    failed: dict[tuple[str, int], int] = {}  # engine, robots -> the smallest K it failed
    versions: dict[str, str] = {}
    with tempfile.TemporaryDirectory(prefix="smtplan-peers-") as tmp:
        for pr in problems(root, args.quick, Path(tmp), int(args.limit_s * 1000)):
            row: dict[str, Any] = {"name": pr["name"], "size": pr["size"]}
            row["smtplan"] = smtplan_side(
                pr["scenario"],
                pr["at"],
                pr["skipping"],
                pr["sleeping"],
                repeats,
                runs,
                args.limit_s,
            )
            k, b = pr["size"]
            for engine in ENGINES:
                if failed.get((engine, b), 10**9) <= k:
                    row[engine] = {"engine": engine, "skipped": "failed on a smaller size"}
                    continue
                side = up_side(python, pr["situation"], engine, repeats, runs, args.limit_s)
                row[engine] = side
                versions.update(side.get("versions", {}))
                if not side.get("solved"):
                    failed[(engine, b)] = k
            if pr["name"] == "trial 2":
                row["smtplan"]["phase_shares"] = phase_shares(pr["scenario"], pr["at"], repeats)
                n = 2 if args.quick else args.rounds
                row["rounds"] = rounds(python, pr, row, n, repeats, args.limit_s)
            rows.append(row)
            _print_row(row)
    print(
        "versions: "
        + ", ".join(f"{p} {v}" for p, v in sorted(versions.items()))
        + f"; smtplan in {platform.python_version()}, {os.cpu_count()} cores"
    )
    targets = _targets(rows)
    for t in targets:
        print(f"target {t['target']}: {t['value']} {_verdict(t['pass'])}")
    figures = figures_dir(args.figures, args.quick, args.json, root)
    if figures is not None:
        plot(rows, figures / "peers.png")
        print(f"wrote {figures / 'peers.png'}")
    if args.json:
        write_json(
            args.json,
            {
                "benchmark": "peers",
                "versions": versions,
                "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
                "repeats": repeats,
                "runs": runs,
                "rounds": 2 if args.quick else args.rounds,
                "warm_s": WARM_S,
                "limit_s": args.limit_s,
                "rows": rows,
                "targets": targets,
            },
        )
    return 0


def _print_row(row: dict[str, Any]) -> None:
    s = row["smtplan"]
    print(
        f"{row['name']:<10} smtplan  solve {_fmt_ms(s['solve_ms']):>10}  whole "
        f"{_fmt_s(s['whole_s'])}  {s['behaviour'] or '-':<16} valid {s['valid']!s:<5} norm "
        f"{s['norm_ok']!s:<5} optimal {s['optimal']!s:<5} distinct plans {s['distinct_plans']}",
        flush=True,
    )
    for engine in ENGINES:
        e = row.get(engine, {})
        if "error" in e or "skipped" in e:
            print(f"{'':<10} {engine:<8} {e.get('error') or e.get('skipped')}", flush=True)
            continue
        speed = (
            f"smtplan {e['solve_ms'] / s['solve_ms']:.1f}x faster"
            if e.get("solved") and e.get("solve_ms")
            else ""
        )
        beh = ",".join(sorted({str(x) for x in e["behaviours"]}))
        print(
            f"{'':<10} {engine:<8} solve {_fmt_ms(e['solve_ms']):>10}  whole "
            f"{_fmt_s(e['whole_s'])} (import {e['import_s']:.2f} s)  {e['status']}  {beh:<16} "
            f"valid {e['valid']!s:<5} norm {e['norm_ok']!s:<5} costs {e['costs']!s:<5} "
            f"distinct plans {e['distinct_plans']}  {speed}",
            flush=True,
        )


def rounds(
    python: str, pr: dict[str, Any], row: dict[str, Any], n: int, repeats: int, limit_s: float
) -> list[dict[str, Any]]:
    """The in-process comparison of ``row`` made ``n`` times in all (its first is the row's
    own): per round, each side's median solve in ms (None: no plan)."""
    first = {"smtplan": row["smtplan"]["solve_ms"]}
    first.update(
        {e: row[e].get("solve_ms") if row.get(e, {}).get("solved") else None for e in ENGINES}
    )
    out = [first]
    problem = problem_at(load_scenario(pr["scenario"]), pr["at"])
    for _ in range(n - 1):
        times, _ = timed_plans(problem, repeats, limit_s)
        again: dict[str, Any] = {"smtplan": 1000 * statistics.median(times)}
        for engine in ENGINES:
            res, _, _ = run_worker(python, pr["situation"], engine, repeats, limit_s)
            last = res["runs"][-1] if res is not None and res["runs"] else {}
            solved = last.get("status") in ("SOLVED_SATISFICING", "SOLVED_OPTIMALLY")
            again[engine] = (
                1000 * statistics.median(res["solve_s"]) if res is not None and solved else None
            )
        out.append(again)
    return out


def phase_shares(scenario: Path, at: int, repeats: int) -> dict[str, float]:
    """Where smtplan's solve of the problem goes: its phases' shares over ``repeats`` solves."""
    problem = problem_at(load_scenario(scenario), at)
    timer = PhaseTimer()
    with timer.installed(), timer.measure() as phases:
        t0 = time.perf_counter()
        for _ in range(repeats):
            plan(problem)
        total = time.perf_counter() - t0
    return shares(phases, total)


def _targets(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    t2 = next((r for r in rows if r["name"] == "trial 2"), None)
    if t2 is not None:
        s = t2["smtplan"]
        made = t2.get("rounds") or [
            {"smtplan": s["solve_ms"], **{e: t2.get(e, {}).get("solve_ms") for e in ENGINES}}
        ]
        for engine, target in SPEEDUPS.items():
            ratios = [r[engine] / r["smtplan"] for r in made if r.get(engine) and r["smtplan"]]
            if not ratios:
                continue
            worst = min(ratios)
            shown = f"{worst:.2f}x"
            if len(ratios) > 1:
                shown += f" (the smallest of {len(ratios)} runs: {worst:.2f}-{max(ratios):.2f}x)"
            peer = statistics.median(r[engine] for r in made if r.get(engine))
            of = f"smtplan's {s['solve_ms']:.1f} ms solve"
            parts = [where_text(s.get("phase_shares", {}), of)]
            parts.append(f"{engine} takes {peer:.1f} ms")
            where = "; ".join(p for p in parts if p)
            out.append(verdict(target, shown, worst >= target.limits[0], where))
    same = all(r["smtplan"]["distinct_plans"] == 1 for r in rows)
    out.append(
        {
            "key": "peers-same",
            "target": "smtplan: the same plan every run (every problem)",
            "value": "yes" if same else "no",
            "pass": same,
        }
    )
    return out


if __name__ == "__main__":
    sys.exit(run_main(main))
