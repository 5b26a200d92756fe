"""The summary of a run (``summary.json``): what was dispatched and came of it, the norm
violations, the replans, the goals and inferences, and the loop's timing."""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from smtplan.execution.feedback import Outcomes
from smtplan.execution.records import ActivityRecord, GoalRecord, RecordStatus
from smtplan.planning.problem import Origin
from smtplan.planning.violations import Violation

__all__ = ["summarize"]


def _ms(seconds: Sequence[float], f: Any) -> float:
    return round(1000 * f(seconds), 3) if seconds else 0.0


def summarize(
    *,
    now: int,
    dispatched: Sequence[str],
    outcomes: Outcomes,
    violations: Sequence[Violation],
    solves: int,
    goals: Mapping[str, GoalRecord],
    records: Iterable[ActivityRecord],
    tick_seconds: Sequence[float],
    solve_seconds: Sequence[float],
) -> dict[str, Any]:
    """The ``summary.json`` object (without what the run wiring adds: the scenario, the norm
    mode, the world, whether the run was interrupted)."""
    recs = list(records)
    return {
        "dispatched": list(dispatched),
        "succeeded": list(outcomes.succeeded),
        "failed": list(outcomes.failed),
        "violations": len(violations),
        "violation_ms": sum(v.duration_ms for v in violations),
        "replans": outcomes.replans,
        "solves": solves,
        "sim_time_ms": now,
        "goals": {k: g.status.value for k, g in goals.items()},
        "inferences": [
            r.label
            for r in recs
            if r.origin is Origin.INFERRED and r.status is RecordStatus.INFERRED
        ],
        "retracted": [r.label for r in recs if r.status is RecordStatus.RETRACTED],
        "explanations": list(outcomes.explanations),
        "ticks": len(tick_seconds),
        "tick_ms_median": _ms(tick_seconds, statistics.median),
        "tick_ms_max": _ms(tick_seconds, max),
        "solve_ms_median": _ms(solve_seconds, statistics.median),
        "violation_list": [v.to_json() for v in violations],
    }
