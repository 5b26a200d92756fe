"""Every benchmark of the project in one command (issue 9; ``smtplan bench`` calls this).

Runs, each as a subprocess with ``--json experiments/results/bench/<name>.json`` (with
``--quick``, which is passed on: ``experiments/results/bench-quick/``, not committed, so
that small sizes never replace the README's numbers), printing its output as it comes:

* ``bench_temporal.py``   the temporal core against scipy's Bellman-Ford (issue 3)
* ``bench_planner.py``    the planner on testSimplePlanner with k robots (issue 4)
* ``bench_inference.py``  the latency of one inference-and-planning step (issue 5)
* ``bench_closed_loop.py`` long closed-loop runs (issue 6)
* ``bench_sim.py``        the simulated hospital (issue 7)
* ``bench_scaling.py``    generated hospitals, K children and B robots (issue 9)
* ``peers.py``            smtplan against unified-planning's aries and tamer (issue 9)

A script that does not exist (yet) is skipped with a message.  At the end a summary: which
ran, how long each took, its exit status, and every target it printed as missed (its lines
with ``MISS``); it is also written to ``summary.json`` next to the results (a run with
``--only`` or ``--skip`` updates the entries of the benchmarks it ran).  The exit status is 1
when a script failed (a non-zero exit: a crash, or an invalid plan found by the scaling
runs), else 0; missed targets are reported, not failures.
``--quick`` is what CI runs to keep the scripts alive (a few minutes on 2 cores).  Last,
``perf_report.py`` writes ``performance.md`` next to the results and, after a full run into
the default directory, the README's Performance section: every table there comes from here.

    python experiments/bench.py [--quick] [--only scaling peers] [--out DIR]
                                [--up-python /tmp/upvenv/bin/python]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = ROOT / "experiments" / "results" / "bench"
QUICK = ROOT / "experiments" / "results" / "bench-quick"  # not committed: small sizes only

_PASS = re.compile(r"\bPASS\b")
_MISS = re.compile(r"\bMISS\b")

#: (name, script) in the order they run.
BENCHMARKS: tuple[tuple[str, str], ...] = (
    ("temporal", "bench_temporal.py"),
    ("planner", "bench_planner.py"),
    ("inference", "bench_inference.py"),
    ("closed_loop", "bench_closed_loop.py"),
    ("sim", "bench_sim.py"),
    ("scaling", "bench_scaling.py"),
    ("peers", "peers.py"),
)


@dataclass
class Outcome:
    """What one benchmark did."""

    name: str
    script: str
    status: str  # "ok", "failed", "skipped", "timeout"
    seconds: float = 0.0
    returncode: int | None = None
    json: str | None = None
    passes: int = 0
    misses: list[str] = field(default_factory=list)
    note: str = ""


def _shown(path: Path) -> str:
    """The path relative to the checkout when it is inside it."""
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def run_one(
    name: str, script: str, quick: bool, out: Path, timeout_s: float | None, extra: list[str]
) -> Outcome:
    """Run one benchmark script, streaming its output; collect its PASS/MISS lines."""
    path = HERE / script
    if not path.exists():
        print(f"== {name}: {script} does not exist; skipped", flush=True)
        return Outcome(name, script, "skipped", note="script not found")
    target = out / f"{name}.json"
    cmd = [sys.executable, str(path), "--json", str(target), *extra]
    if quick:
        cmd.append("--quick")
    print(f"== {name}: {' '.join(cmd[1:])}", flush=True)
    t0 = time.perf_counter()
    passes, misses = 0, []
    # the scripts must not depend on the caller's working directory
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        bufsize=1,
    )
    assert proc.stdout is not None
    killed = threading.Event()

    def kill() -> None:
        killed.set()
        proc.kill()

    watchdog = threading.Timer(timeout_s, kill) if timeout_s is not None else None
    if watchdog is not None:
        watchdog.start()
    try:
        for line in proc.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            if _MISS.search(line):
                misses.append(" ".join(line.split()))
            passes += len(_PASS.findall(line))
        proc.wait()
    except KeyboardInterrupt:
        proc.kill()
        raise
    finally:
        if watchdog is not None:
            watchdog.cancel()
    seconds = time.perf_counter() - t0
    status = "timeout" if killed.is_set() else ("ok" if proc.returncode == 0 else "failed")
    return Outcome(
        name,
        script,
        status,
        seconds,
        proc.returncode,
        _shown(target) if target.exists() else None,
        passes,
        misses,
    )


def _write_summary(path: Path, outcomes: list[Outcome], quick: bool) -> None:
    """Write the summary; a partial run (``--only``/``--skip``) updates its own entries."""
    entries: dict[str, dict] = {}
    if path.exists():
        try:
            entries = {b["name"]: b for b in json.loads(path.read_text())["benchmarks"]}
        except (json.JSONDecodeError, KeyError, TypeError):
            entries = {}
    for o in outcomes:
        entries[o.name] = {**asdict(o), "quick": quick}
    order = [n for n, _ in BENCHMARKS]
    ordered = sorted(
        entries.values(), key=lambda b: order.index(b["name"]) if b["name"] in order else len(order)
    )
    path.write_text(json.dumps({"benchmarks": ordered}, indent=2))


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks and print the summary."""
    names = [n for n, _ in BENCHMARKS]
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (CI; a few minutes)")
    ap.add_argument("--only", nargs="+", choices=names, help="run only these")
    ap.add_argument("--skip", nargs="+", choices=names, default=[], help="do not run these")
    ap.add_argument(
        "--out",
        type=Path,
        help=f"where the JSON results go (default: {_shown(OUT)}; with --quick, {_shown(QUICK)})",
    )
    ap.add_argument("--timeout-s", type=float, help="stop a benchmark after this long")
    ap.add_argument("--up-python", help="the interpreter with unified-planning (for peers)")
    args = ap.parse_args(argv)
    args.out = (args.out or (QUICK if args.quick else OUT)).resolve()
    args.out.mkdir(parents=True, exist_ok=True)
    chosen = [(n, s) for n, s in BENCHMARKS if (not args.only or n in args.only)]
    chosen = [(n, s) for n, s in chosen if n not in args.skip]
    env_up = args.up_python or os.environ.get("SMTPLAN_UP_PYTHON")
    outcomes = []
    t0 = time.perf_counter()
    for name, script in chosen:
        extra = ["--up-python", env_up] if name == "peers" and env_up else []
        outcomes.append(run_one(name, script, args.quick, args.out, args.timeout_s, extra))
        print(flush=True)
    total = time.perf_counter() - t0
    print("== summary" + (" (--quick)" if args.quick else ""))
    for o in outcomes:
        line = f"{o.name:<12} {o.status:<8} {o.seconds:7.1f} s"
        if o.status == "skipped":
            line += f"  {o.note}"
        else:
            line += f"  exit {o.returncode}  {o.passes} PASS, {len(o.misses)} MISS"
            if o.json:
                line += f"  -> {o.json}"
        print(line)
        for m in o.misses:
            print(f"    MISS: {m}")
    print(f"total {total:.1f} s")
    _write_summary(args.out / "summary.json", outcomes, args.quick)
    # the README's Performance section from the JSON (a quick run writes only performance.md)
    report = [sys.executable, str(HERE / "perf_report.py"), "--dir", str(args.out)]
    reported = subprocess.run(report + (["--no-readme"] if args.quick else []), check=False)
    failed = any(o.status in ("failed", "timeout") for o in outcomes)
    return 1 if failed or reported.returncode != 0 else 0


if __name__ == "__main__":
    sys.exit(main())
