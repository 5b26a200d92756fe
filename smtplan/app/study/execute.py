"""One run of a study: its settings applied to the base scenario, the closed loop, what it
measured.

:func:`execute` is what a worker runs (a Dask task, a pool process, or this process): it
takes the study's :class:`Job` (shared by every run, sent to each worker once) and one
:class:`Task`, and returns the run's record as plain data: the outcome (deterministic for the
run's inputs) and the timings (which are not), or the error that stopped it.  A run that
raises is a record with its error, never an exception, so the rest of the study goes on.

A run stops when its episode is over: nothing runs or waits to be dispatched, every goal is
met or dropped (at least one was posted), and, when the study names a ``success``
observation, it has been observed; else at the scenario's end.  It succeeded when that
observation was made (its time is the time to success), or, without one, when every goal was
met (the time to success is when the last one was).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from smtplan.app.run import NullStream, run_scenario
from smtplan.app.study.apply import apply_settings
from smtplan.core.errors import SmtPlanError
from smtplan.core.refs import ActivityRef
from smtplan.execution.executive import Executive
from smtplan.execution.records import GoalStatus, RecordStatus
from smtplan.scenario.model import Scenario

__all__ = ["Job", "Task", "execute", "stop_when_over"]


@dataclass(frozen=True)
class Job:
    """What every run of a study shares: the base scenario, whether it runs in the simulated
    world, the observation that means success, and the settings every run takes."""

    scenario: Scenario
    sim: bool = False
    success: ActivityRef | None = None
    fixed: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class Task:
    """One run: its index, its situation (``[random]``; None without one), its settings in
    column order, and the key its result is cached under."""

    index: int
    situation: int | None
    values: tuple[tuple[str, Any], ...]
    key: str


def _observed(ex: Executive, ref: ActivityRef) -> int | None:
    """When ``ref`` was first observed (None: not yet)."""
    times = [
        r.start[0] or 0
        for r in ex.records.values()
        if r.ref == ref and r.status is RecordStatus.OBSERVED
    ]
    return min(times) if times else None


def stop_when_over(success: ActivityRef | None) -> Callable[[Executive], bool]:
    """The stop test of a study's runs (see the module docstring)."""

    def over(ex: Executive) -> bool:
        if ex.running or ex.pending:
            return False
        if not ex.goals or any(g.status is GoalStatus.PENDING for g in ex.goals.values()):
            return False
        return success is None or _observed(ex, success) is not None

    return over


def _goal_times(ex: Executive) -> dict[str, int]:
    """When each goal met was met, by the behaviour that met it: the end of the last finished
    activity that served the goal (a goal with alternatives is named by the one used)."""
    out: dict[str, int] = {}
    for key, g in ex.goals.items():
        if g.status is not GoalStatus.ACHIEVED:
            continue
        done = [
            r
            for r in ex.records.values()
            if r.status is RecordStatus.FINISHED and key in r.goal_keys() and r.end[0] is not None
        ]
        if done:
            last = max(done, key=lambda r: (r.end[0] or 0, r.id))
            name, at = str(last.ref), last.end[0] or 0
            out[name] = min(out.get(name, at), at)
    return dict(sorted(out.items()))


def _woken(world: Any) -> int:
    """How many people the robot's sounds woke in the simulated world."""
    if world is None:
        return 0
    return sum(
        1
        for e in world.events()
        if str(e.get("type", "")).endswith("_woke") and e.get("cause") == "sound"
    )


def _p95(values: list[float]) -> float:
    return sorted(values)[int(0.95 * (len(values) - 1))]


def execute(job: Job, task: Task) -> dict[str, Any]:
    """Run one task of a study; return its record (see the module docstring)."""
    t0 = time.perf_counter()
    try:
        sc, opts = apply_settings(job.scenario, dict((*job.fixed, *task.values)))
        result = run_scenario(
            sc,
            None,
            sim=job.sim,
            norms=opts.norms,
            seed=opts.seed,
            sim_overrides=opts.sim or None,
            timeline=False,
            stop=stop_when_over(job.success),
            end=opts.end,
            status_stream=NullStream(),  # a study prints its own progress
        )
    except (SmtPlanError, Exception) as exc:  # a failed run is a row: the study goes on
        text = (
            " ".join(f"{type(exc).__name__}: {exc}".split())
            if not isinstance(exc, SmtPlanError)
            else " ".join(str(exc).split())
        )
        return {
            "index": task.index,
            "key": task.key,
            "error": text,
            "outcome": None,
            "timing": {"wall_seconds": round(time.perf_counter() - t0, 3)},
        }
    ex = result.executive
    success_at = _observed(ex, job.success) if job.success is not None else None
    goals = _goal_times(ex)
    if job.success is not None:
        success = success_at is not None
    else:
        # success is every goal met; its time, when the last of them was
        success = bool(ex.goals) and all(g.status is GoalStatus.ACHIEVED for g in ex.goals.values())
        success_at = max(goals.values()) if success and goals else None
    solve_ms = [1000 * s for s in ex.solve_seconds]
    outcome = {
        "success": success,
        "time_to_success_ms": success_at,
        "goals": goals,
        "violations": len(ex.violations),
        "violation_weight": sum(v.weight or 0 for v in ex.violations),
        "violation_ms": sum(v.duration_ms for v in ex.violations),
        "woken": _woken(result.world),
        "replans": ex.replans,
        "solves": ex.solves,
        "sim_time_ms": ex.now,
        "dispatched": list(ex.dispatched),
    }
    timing = {
        "solve_ms_median": round(statistics.median(solve_ms), 3) if solve_ms else 0.0,
        "solve_ms_p95": round(_p95(solve_ms), 3) if solve_ms else 0.0,
        "wall_seconds": round(time.perf_counter() - t0, 3),
    }
    return {
        "index": task.index,
        "key": task.key,
        "error": None,
        "outcome": outcome,
        "timing": timing,
    }
