"""Every benchmark of the project in one command (``smtplan bench``).

Runs each benchmark of :data:`BENCHMARKS` as a subprocess (``python -m MODULE --json
DIR/NAME.json``; its own process, so that its peak memory is its own and a time limit can stop
it), printing its output as it comes.  DIR is ``experiments/results/bench`` of the checkout
(with ``--quick``, which is passed on: ``experiments/results/bench-quick``, not committed, so
that small sizes never replace the README's numbers); outside a checkout ``smtplan-bench``
(``smtplan-bench-quick``) in the current directory, and the benchmarks that run the project's
trials are skipped with a line saying so.

At the end a summary: which ran, how long each took, its exit status, and every target it
printed as missed (its lines with ``MISS``); it is also written to ``summary.json`` next to the
results, with the machine and the commit measured (a run with ``--only`` or ``--skip`` updates
the entries of the benchmarks it ran).  The exit status is 1 when a benchmark failed (a non-zero
exit: a crash, or an invalid plan found by the scaling runs), else 0; missed targets are
reported, not failures.  ``--quick`` is what CI runs to keep the benchmarks alive (a minute or
two on 2 cores).  Last, :mod:`smtplan.app.bench.report` writes ``performance.md`` next to the
results and, after a full run into the checkout's default directory, the README's Performance
section: every table there comes from here.

    smtplan bench [--quick] [NAME ...] [--up-python PATH]
    python -m smtplan.app.bench.driver [--quick] [--only NAME ...] [--skip NAME ...]
                                       [--out DIR] [--timeout-s S] [--up-python PATH]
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
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from smtplan.app.bench import report
from smtplan.app.bench.common import run_main
from smtplan.app.checkout import find_checkout
from smtplan.core.errors import SmtPlanError

__all__ = [
    "BENCHMARKS",
    "BenchStatus",
    "Benchmark",
    "Outcome",
    "default_out",
    "main",
    "run_benchmarks",
]

_PASS = re.compile(r"\bPASS\b")
_MISS = re.compile(r"\bMISS\b")


@dataclass(frozen=True)
class Benchmark:
    """One benchmark: its name, the module that runs it, and what it measures.

    ``needs_checkout``: it runs the project's trials (``experiments/trials``, ``domains/``),
    which only a checkout has.
    """

    name: str
    module: str
    measures: str
    needs_checkout: bool = False


#: The benchmarks, in the order they run.
BENCHMARKS: tuple[Benchmark, ...] = (
    Benchmark("temporal", "smtplan.app.bench.temporal", "the temporal core against Bellman-Ford"),
    Benchmark("chain", "smtplan.app.bench.chain", "a network built one constraint at a time"),
    Benchmark("planner", "smtplan.app.bench.planner", "the planner on k robots"),
    Benchmark("inference", "smtplan.app.bench.inference", "one planning step", True),
    Benchmark("closed_loop", "smtplan.app.bench.closed_loop", "long closed-loop runs", True),
    Benchmark("sim", "smtplan.app.bench.sim", "the simulated hospital", True),
    Benchmark("scaling", "smtplan.app.bench.scaling", "generated hospitals, K and B"),
    Benchmark("peers", "smtplan.app.bench.peers", "unified-planning's aries and tamer", True),
    Benchmark("ros", "smtplan.app.bench.ros", "the planner node through a ROS master", True),
    Benchmark("study", "smtplan.app.bench.study", "studies serially and on Dask", True),
)

NAMES: tuple[str, ...] = tuple(b.name for b in BENCHMARKS)


class BenchStatus(StrEnum):
    """How a benchmark ended: it ran to its end (``ok``; missed targets are not failures), it
    exited with an error, it could not run here, or it was stopped at its time limit."""

    OK = "ok"
    FAILED = "failed"
    SKIPPED = "skipped"
    TIMEOUT = "timeout"


@dataclass
class Outcome:
    """What one benchmark did (``script``: the module it ran)."""

    name: str
    script: str
    status: BenchStatus
    seconds: float = 0.0
    returncode: int | None = None
    json: str | None = None
    passes: int = 0
    misses: list[str] = field(default_factory=list)
    note: str = ""


def default_out(root: Path | None, quick: bool) -> Path:
    """Where the JSON goes by default: the checkout's results, else the current directory."""
    if root is None:
        return Path.cwd() / ("smtplan-bench-quick" if quick else "smtplan-bench")
    return root / "experiments" / "results" / ("bench-quick" if quick else "bench")


def _shown(path: Path, root: Path | None) -> str:
    """The path relative to the checkout when it is inside it."""
    if root is not None and path.is_relative_to(root):
        return str(path.relative_to(root))
    return str(path)


def missing_checkout(bench: Benchmark) -> str:
    """The line that says why ``bench`` cannot run outside a checkout."""
    return (
        f"needs experiments/trials and domains/ of a smtplan checkout "
        f"(run smtplan bench from the root of one to measure {bench.measures})"
    )


def run_one(
    bench: Benchmark,
    quick: bool,
    out: Path,
    timeout_s: float | None,
    extra: Sequence[str],
    root: Path | None,
) -> Outcome:
    """Run one benchmark, streaming its output; collect its PASS/MISS lines."""
    if bench.needs_checkout and root is None:
        note = missing_checkout(bench)
        print(f"== {bench.name}: skipped: {note}", flush=True)
        return Outcome(bench.name, bench.module, BenchStatus.SKIPPED, note=note)
    target = out / f"{bench.name}.json"
    cmd = [sys.executable, "-m", bench.module, "--json", str(target), *extra]
    if quick:
        cmd.append("--quick")
    print(f"== {bench.name}: {' '.join(cmd[1:])}", flush=True)
    t0 = time.perf_counter()
    passes, misses = 0, []
    # from the checkout's root, where the benchmarks find its trials (elsewhere: here)
    proc = subprocess.Popen(
        cmd,
        cwd=root,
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
    if killed.is_set():
        status = BenchStatus.TIMEOUT
    else:
        status = BenchStatus.OK if proc.returncode == 0 else BenchStatus.FAILED
    return Outcome(
        bench.name,
        bench.module,
        status,
        seconds,
        proc.returncode,
        _shown(target, root) if target.exists() else None,
        passes,
        misses,
    )


def _extra(bench: Benchmark, up_python: str | None) -> list[str]:
    """The options a benchmark gets besides ``--json`` and ``--quick``."""
    return ["--up-python", up_python] if bench.name == "peers" and up_python else []


def write_summary(
    path: Path, outcomes: Sequence[Outcome], quick: bool, machine: dict[str, Any]
) -> None:
    """Write the summary; a partial run (``--only``/``--skip``) updates its own entries."""
    entries: dict[str, dict[str, Any]] = {}
    if path.exists():
        try:
            entries = {b["name"]: b for b in json.loads(path.read_text())["benchmarks"]}
        except (json.JSONDecodeError, KeyError, TypeError):
            entries = {}
    for o in outcomes:
        entries[o.name] = {**asdict(o), "quick": quick}
    ordered = sorted(
        entries.values(),
        key=lambda b: NAMES.index(b["name"]) if b["name"] in NAMES else len(NAMES),
    )
    path.write_text(json.dumps({"benchmarks": ordered, "machine": machine}, indent=2))


def _summary_lines(outcomes: Sequence[Outcome], quick: bool, total: float) -> list[str]:
    lines = ["== summary" + (" (--quick)" if quick else "")]
    for o in outcomes:
        line = f"{o.name:<12} {o.status:<8} {o.seconds:7.1f} s"
        if o.status is BenchStatus.SKIPPED:
            line += f"  {o.note}"
        else:
            line += f"  exit {o.returncode}  {o.passes} PASS, {len(o.misses)} MISS"
            if o.json:
                line += f"  -> {o.json}"
        lines.append(line)
        lines += [f"    MISS: {m}" for m in o.misses]
    lines.append(f"total {total:.1f} s")
    return lines


def run_benchmarks(
    *,
    quick: bool = False,
    only: Sequence[str] = (),
    skip: Sequence[str] = (),
    out: Path | None = None,
    timeout_s: float | None = None,
    up_python: str | None = None,
    root: Path | None = None,
) -> int:
    """Run the chosen benchmarks, print the summary, write the report; return the exit status.

    Parameters
    ----------
    quick:
        Small sizes (CI); the results go to the quick directory unless ``out`` is given.
    only, skip:
        Names of :data:`BENCHMARKS` to run (default: all) and to leave out.
    out:
        Where the JSON goes (default: :func:`default_out`).
    timeout_s:
        Stop a benchmark after this long (status ``timeout``).
    up_python:
        An interpreter with unified-planning for the peers benchmark (default: the
        environment's ``SMTPLAN_UP_PYTHON``, else this one).
    root:
        The checkout (default: :func:`~smtplan.app.checkout.find_checkout`).

    Raises
    ------
    SmtPlanError
        A name that is not a benchmark's.
    """
    for name in (*only, *skip):
        if name not in NAMES:
            raise SmtPlanError(f"no benchmark {name!r}; the benchmarks: {', '.join(NAMES)}")
    root = root if root is not None else find_checkout()
    out = (out or default_out(root, quick)).resolve()
    out.mkdir(parents=True, exist_ok=True)
    chosen = [b for b in BENCHMARKS if (not only or b.name in only) and b.name not in skip]
    env_up = up_python or os.environ.get("SMTPLAN_UP_PYTHON")
    outcomes = []
    t0 = time.perf_counter()
    for bench in chosen:
        outcomes.append(run_one(bench, quick, out, timeout_s, _extra(bench, env_up), root))
        print(flush=True)
    print("\n".join(_summary_lines(outcomes, quick, time.perf_counter() - t0)))
    write_summary(out / "summary.json", outcomes, quick, report.machine_record(root))
    # the README's Performance section from the JSON (a quick run writes only performance.md)
    readme = None
    if not quick and root is not None and out == default_out(root, False).resolve():
        readme = root / "README.md"
    report.write(out, readme)
    failed = any(o.status in (BenchStatus.FAILED, BenchStatus.TIMEOUT) for o in outcomes)
    return 1 if failed else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmarks (the command line of this module)."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (CI; a minute or two)")
    ap.add_argument("--only", nargs="+", choices=NAMES, default=[], help="run only these")
    ap.add_argument("--skip", nargs="+", choices=NAMES, default=[], help="do not run these")
    ap.add_argument(
        "--out",
        type=Path,
        help="where the JSON results go (default: experiments/results/bench of the checkout; "
        "with --quick, experiments/results/bench-quick)",
    )
    ap.add_argument("--timeout-s", type=float, help="stop a benchmark after this long")
    ap.add_argument("--up-python", help="the interpreter with unified-planning (for peers)")
    args = ap.parse_args(argv)
    return run_benchmarks(
        quick=args.quick,
        only=args.only,
        skip=args.skip,
        out=args.out,
        timeout_s=args.timeout_s,
        up_python=args.up_python,
    )


if __name__ == "__main__":
    sys.exit(run_main(main))
