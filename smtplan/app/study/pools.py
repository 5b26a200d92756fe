"""Where a study's runs execute: this process, local processes, or Dask.

Each pool takes the study's :class:`~smtplan.app.study.execute.Job` and its tasks and calls
``done(record)`` for every run as it finishes, in whatever order they finish; the study
orders the records itself, so its files do not depend on the pool, the number of workers or
their order.

* ``serial``: one run after the other in this process;
* ``processes``: a :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes;
* ``dask``: the runs as Dask tasks, on a ``LocalCluster`` of ``workers`` single-threaded
  worker processes (default: one per core), or on the scheduler at ``scheduler``
  (``tcp://host:port``, started with ``dask scheduler`` and fed by ``dask worker``).  The job
  is sent to every worker once (``scatter``); each worker needs smtplan installed and the
  world file, if the scenario names one, at the same path.

Dask starts its workers with glibc's ``MALLOC_TRIM_THRESHOLD_`` set (to return memory to the
system sooner), which also turns off glibc's growing mmap threshold: every block of more than
128 KiB is then mapped and unmapped afresh, page faults and all (:mod:`smtplan.core.memory`).
A run makes Z3 contexts, and in such a process a run of the randomised study took 0.45-0.55 s
of CPU against 0.3 s in a plain one, so two workers did about the work of one.  A worker whose
thresholds were fixed sets them where a plain process's grow to, before its first run
(:func:`loosen_malloc`); the runs' results do not depend on it.

A local cluster runs without Dask's statistical profiler and with its periodic checks
slowed (:data:`QUIET_CLUSTER`); a scheduler started elsewhere keeps its own settings.

A run that raises inside :func:`execute` is already a record with its error.  A task that Dask
itself loses (a worker that dies) becomes such a record here, marked ``lost`` so that it is
not cached: run the study again and it is retried.

On Dask a task carries a few runs (:func:`batches`): the scheduler and the workers' event loops
spend about 10 ms of CPU on every task, which on a machine of two cores is taken from the
runs themselves (400 single-run tasks of the randomised study: 2 workers did 1.73-1.76 times
the work of one).  The batches shrink towards the end, so that no worker is left with a long
one while the other idles; their records arrive together, so a study stopped halfway redoes
at most the batches that were running.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from enum import StrEnum
from typing import Any

from smtplan.app.study.execute import Job, Task, execute
from smtplan.core.errors import SmtPlanError
from smtplan.core.memory import fixed_malloc_thresholds, keep_freed_memory

__all__ = [
    "QUIET_CLUSTER",
    "Pool",
    "dask_available",
    "default_pool",
    "fixed_malloc_thresholds",
    "local_cluster",
    "loosen_malloc",
    "run_tasks",
]

Done = Callable[[dict[str, Any]], None]


class Pool(StrEnum):
    """Where runs execute (see the module docstring)."""

    SERIAL = "serial"
    PROCESSES = "processes"
    DASK = "dask"


def dask_available() -> bool:
    """Whether Dask's distributed scheduler can be imported here."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def default_pool() -> Pool:
    """Dask when it is installed, else local processes."""
    return Pool.DASK if dask_available() else Pool.PROCESSES


def loosen_malloc() -> bool:
    """In a process whose malloc thresholds are fixed (see the module docstring), set them
    where a plain process's grow to (:func:`~smtplan.core.memory.keep_freed_memory`); once
    per process.  Return whether it did (never on a C library other than glibc)."""
    if not fixed_malloc_thresholds(os.environ):
        return False
    return keep_freed_memory(override=True)


def _execute_on_a_worker(job: Job, task: Task) -> dict[str, Any]:
    """:func:`execute` in a worker process, its malloc loosened first."""
    loosen_malloc()
    return execute(job, task)


#: the most runs one Dask task carries (see the module docstring)
MAX_BATCH = 8


def batches(tasks: Sequence[Task], workers: int) -> list[list[Task]]:
    """The tasks in order, cut into batches of at most :data:`MAX_BATCH` runs, each at most a
    quarter of what is left per worker (so the last ones are single runs)."""
    out: list[list[Task]] = []
    i, n = 0, len(tasks)
    while i < n:
        size = max(1, min(MAX_BATCH, (n - i) // (4 * max(1, workers))))
        out.append(list(tasks[i : i + size]))
        i += size
    return out


def _execute_batch_on_a_worker(job: Job, batch: Sequence[Task]) -> list[dict[str, Any]]:
    """:func:`execute` of every task of a batch in a worker process, its malloc loosened
    first."""
    loosen_malloc()
    return [execute(job, t) for t in batch]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run_tasks(
    job: Job,
    tasks: Sequence[Task],
    done: Done,
    *,
    pool: Pool,
    workers: int | None = None,
    scheduler: str | None = None,
) -> int:
    """Run ``tasks`` on ``pool``; return the number of workers that ran them.

    Raises
    ------
    SmtPlanError
        Dask asked for but not installed, or a scheduler that cannot be reached.
    """
    n = workers or _cores()
    if not tasks:
        return 0
    if pool is Pool.SERIAL:
        for t in tasks:
            done(execute(job, t))
        return 1
    if pool is Pool.PROCESSES:
        with ProcessPoolExecutor(max_workers=n) as ex:
            futures = [ex.submit(_execute_on_a_worker, job, t) for t in tasks]
            for f in as_completed(futures):
                done(f.result())
        return n
    return _run_dask(job, tasks, done, workers=n, scheduler=scheduler)


#: why a script's study must be under the main guard (Dask starts each local worker as a new
#: interpreter that imports the script again, as ``multiprocessing``'s spawn does)
_MAIN_GUARD = (
    "a script that runs a study on local Dask workers must call it under "
    '`if __name__ == "__main__":` (each worker starts by importing the script), '
    "or use pool='processes'"
)


def _refuse_inside_a_starting_worker() -> None:
    """Refuse to start a cluster while a worker process is importing the main script.

    Without the main guard, the script's ``study(...)`` runs again in every worker that
    starts; there it must stop at once, not start a cluster of its own.
    """
    import multiprocessing

    # the flag multiprocessing itself checks: set while a new process imports the main script
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise SmtPlanError(_MAIN_GUARD)


def _from_a_script() -> bool:
    """Whether the main module is a script file, which each local worker imports first (a
    module run with ``-m``, ``-c`` and a notebook are not imported again)."""
    import sys

    main = sys.modules.get("__main__")
    return getattr(main, "__spec__", None) is None and bool(getattr(main, "__file__", None))


#: the Dask settings of a local cluster's scheduler, nannies and workers: no statistical
#: profiler (it samples the running task's stack every 10 ms) and the event loops' periodic
#: checks (loop health, memory, system monitor) every second or two rather than every
#: 20-500 ms.  Nothing of a study reads what they gather (no dashboard), and on two cores
#: their wake-ups are taken from the runs: the randomised study's 200 runs took 8-10 % less
#: wall time on two workers without them (memory limits are enforced up to a second late).
QUIET_CLUSTER: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
}


def local_cluster(workers: int) -> Any:
    """A started Dask ``LocalCluster`` of ``workers`` single-threaded worker processes, with
    :data:`QUIET_CLUSTER`'s settings and no dashboard; the caller closes it.

    Raises
    ------
    RuntimeError
        The workers did not start (as ``LocalCluster`` raises it).
    """
    import logging

    import dask
    from distributed import LocalCluster

    # the nannies hand the settings in force when they are made to the workers they start
    with dask.config.set(QUIET_CLUSTER):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )


def _run_dask(
    job: Job, tasks: Sequence[Task], done: Done, *, workers: int, scheduler: str | None
) -> int:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise SmtPlanError(
            "running on Dask needs dask[distributed]: pip install 'smtplan[cluster]' "
            "(or use --pool processes)"
        ) from None
    cluster = None
    try:
        if scheduler is None:
            _refuse_inside_a_starting_worker()
            try:
                cluster = local_cluster(workers)
            except RuntimeError as exc:
                raise SmtPlanError(
                    f"the local Dask workers did not start ({' '.join(str(exc).split())})"
                    + (f"; {_MAIN_GUARD}" if _from_a_script() else "")
                ) from None
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout="5s")
            except (OSError, TimeoutError) as exc:
                raise SmtPlanError(
                    f"cannot reach the Dask scheduler at {scheduler}: {' '.join(str(exc).split())}"
                ) from None
    except SmtPlanError:
        if cluster is not None:
            cluster.close()
        raise
    try:
        n = len(client.scheduler_info().get("workers", {})) or workers
        shared = client.scatter(job, broadcast=True)
        groups = batches(tasks, n)
        futures = [
            client.submit(
                _execute_batch_on_a_worker,
                shared,
                batch,
                key=f"smtplan-runs-{batch[0].index}-{batch[-1].index}-{batch[0].key[:16]}",
                pure=False,
            )
            for batch in groups
        ]
        by_key = {f.key: batch for f, batch in zip(futures, groups, strict=True)}
        for f in dask_completed(futures):
            if f.status == "finished":
                for record in f.result():
                    done(record)
            else:
                lost = f.exception()
                for t in by_key[f.key]:
                    done(
                        {
                            "index": t.index,
                            "key": t.key,
                            "error": " ".join(f"{type(lost).__name__}: {lost}".split()),
                            "outcome": None,
                            "timing": {},
                            "lost": True,
                        }
                    )
            f.release()
        return n
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
