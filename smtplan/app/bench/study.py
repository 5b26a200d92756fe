"""Benchmark studies on Dask: a 400-run study in this process against a ``LocalCluster``, and
the cluster's overhead per task.

The study is the randomised study of the experiments (``experiments/studies/randomised.toml``,
the hospital in the simulated world) with 200 situations under hard and soft norms: 400
runs.  It runs once serially (``--pool serial``) and once on a ``LocalCluster`` with one
single-threaded worker process per core, both without cache or figures; the throughput ratio
is the serial wall time over the cluster's, the cluster's start included.  Both must write
the same ``runs.csv``.  The overhead per task is measured apart, with tasks that do nothing:
the worker time each takes (wall time x workers / tasks), the study's job sent once as in a
study.  Targets: a ratio >= 1.8 with 2 workers, an overhead <= 20 ms.

Usage::

    python -m smtplan.app.bench.study            # 400 runs (a few minutes on 2 cores)
    python -m smtplan.app.bench.study --quick    # 20 runs
    python -m smtplan.app.bench.study --json results/study.json
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smtplan.app.bench.common import checkout, run_main, write_json
from smtplan.app.experiments.runner import STUDY
from smtplan.app.study import Study, read_study, run_study
from smtplan.app.study.execute import Job, Task
from smtplan.app.study.pools import dask_available, local_cluster
from smtplan.app.study.spec import Axis

__all__ = ["main", "measure_overhead", "the_study"]

RATIO_TARGET = 1.8
OVERHEAD_TARGET_MS = 20.0


def the_study(root: Path, situations: int) -> Study:
    """The randomised study with ``situations`` situations under hard and soft norms."""
    spec = read_study(root / STUDY)
    norms = Axis("norms", ("hard", "soft"), ("hard", "soft"))
    return dataclasses.replace(spec, situations=situations, axes=(norms,))


def _touch(job: Job, task: Task) -> int:
    """A task that does nothing (but receive the job, as a study's task does)."""
    return task.index


def measure_overhead(job: Job, tasks: int, workers: int) -> dict[str, float]:
    """The worker time per task of tasks that do nothing, on a fresh local cluster as a study
    starts it (:func:`~smtplan.app.study.pools.local_cluster`)."""
    from distributed import Client, wait

    with local_cluster(workers) as cluster, Client(cluster) as client:
        shared = client.scatter(job, broadcast=True)
        warm = [
            client.submit(_touch, shared, Task(-i - 1, None, (), ""), pure=False)
            for i in range(2 * workers)
        ]
        wait(warm)
        t0 = time.perf_counter()
        futures = [
            client.submit(_touch, shared, Task(i, None, (), ""), pure=False) for i in range(tasks)
        ]
        wait(futures)
        wall = time.perf_counter() - t0
    return {
        "tasks": tasks,
        "wall_s": round(wall, 3),
        "per_task_ms": round(1000 * wall * workers / tasks, 3),
    }


def _target(name: str, value: float | str, ok: bool) -> dict[str, Any]:
    return {"target": name, "value": value, "pass": ok}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="20 runs instead of 400")
    parser.add_argument(
        "--situations",
        type=int,
        default=None,
        help="situations, each under hard and soft norms (default 200)",
    )
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    args = parser.parse_args(argv)
    if not dask_available():
        print("study: skipped: dask[distributed] is not installed (pip install -e '.[cluster]')")
        return 0
    situations = args.situations or (10 if args.quick else 200)
    root = checkout("study")
    study = the_study(root, situations)
    workers = (
        len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    )
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        t0 = time.perf_counter()
        serial = run_study(study, out / "serial", pool="serial", cache=False, figures=False)
        serial_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        local = run_study(
            study, out / "cluster", pool="dask", workers=workers, cache=False, figures=False
        )
        cluster_s = time.perf_counter() - t0
        same = (out / "serial" / "runs.csv").read_bytes() == (
            out / "cluster" / "runs.csv"
        ).read_bytes()
    runs = len(serial.rows)
    job = Job(study.scenario, study.sim, study.success, study.fixed)
    overhead = measure_overhead(job, 400 if not args.quick else 100, workers)
    work_s = sum(r.record.get("timing", {}).get("wall_seconds", 0.0) for r in serial.rows)
    ratio = serial_s / cluster_s
    per_run_ms = 1000 * serial_s / runs
    print(f"{runs} runs ({situations} situations x hard, soft) of the randomised study")
    print(
        f"  serial:          {serial_s:7.1f} s   {runs / serial_s:6.2f} runs/s "
        f"({per_run_ms:.0f} ms a run)"
    )
    print(
        f"  LocalCluster({local.workers}): {cluster_s:7.1f} s   {runs / cluster_s:6.2f} runs/s "
        f"(its start included)"
    )
    print(f"  the same runs.csv: {'yes' if same else 'NO'}")
    print(
        f"  overhead per task (tasks that do nothing, {overhead['tasks']}): "
        f"{overhead['per_task_ms']:.1f} ms"
    )
    targets = [
        _target(
            f"throughput {workers} workers / serial >= {RATIO_TARGET}x",
            round(ratio, 2),
            ratio >= RATIO_TARGET,
        ),
        _target(
            f"cluster overhead per task <= {OVERHEAD_TARGET_MS:.0f} ms",
            overhead["per_task_ms"],
            overhead["per_task_ms"] <= OVERHEAD_TARGET_MS,
        ),
        _target("the same runs.csv serially and on the cluster", "yes" if same else "no", same),
    ]
    for t in targets:
        print(f"  {t['target']}: {t['value']} {'PASS' if t['pass'] else 'MISS'}")
    if args.json is not None:
        write_json(
            args.json,
            {
                "runs": runs,
                "situations": situations,
                "workers": local.workers,
                "quick": args.quick,
                "serial_s": round(serial_s, 2),
                "cluster_s": round(cluster_s, 2),
                "serial_runs_per_s": round(runs / serial_s, 3),
                "cluster_runs_per_s": round(runs / cluster_s, 3),
                "run_ms_mean": round(per_run_ms, 1),
                "run_work_s": round(work_s, 2),
                "ratio": round(ratio, 3),
                "overhead": overhead,
                "same_csv": same,
                "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
                "targets": targets,
            },
        )
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(run_main(main))
