"""The targets of the cost of a planning step: what each benchmark checks, in one place.

Each :class:`Target` names the benchmark that measures it, the words of the README's targets
table and its limits; the benchmark module judges its figures against the limits and writes a
:func:`verdict` into its JSON (``targets``), the report lists the verdicts in the order of
:data:`HEADLINE` (a target whose benchmark has not run yet is listed as not measured).  Targets
of other benchmarks (the temporal core, the simulated world, ROS, Dask) are their modules' own.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = [
    "CHAIN",
    "CHOICES",
    "HEADLINE",
    "LOOP_MEMORY",
    "LOOP_RATIO",
    "LUCIA_SOLVE",
    "PEERS_ARIES",
    "PEERS_TAMER",
    "PLANNER_K",
    "RUN_SOLVE",
    "SCALING_K64",
    "SCALING_K128",
    "STEP",
    "STEP_EXTRA",
    "WHOLE_PLAN",
    "Target",
    "verdict",
]


@dataclass(frozen=True)
class Target:
    """One target: its key in the JSON, the benchmark that measures it, its words, its limits.

    ``limits`` are the numbers the words name, in their order (a median and a p95, a ratio,
    seconds, megabytes).
    """

    key: str
    benchmark: str
    label: str
    limits: tuple[float, ...]


STEP = Target(
    "step",
    "inference",
    "a planning step in a run, the paper's trials, both domains: median <= 2 ms, p95 <= 5 ms",
    (2.0, 5.0),
)
STEP_EXTRA = Target(
    "step+128", "inference", "the same with 128 irrelevant activities: median <= 4 ms", (4.0,)
)
RUN_SOLVE = Target(
    "run",
    "inference",
    "`smtplan run` of trial 2 on hospital-norms.ddl: the summary's solve_ms_median <= 3 ms",
    (3.0,),
)
CHOICES = Target(
    "choices",
    "inference",
    "a step on rounds.ddl (three choice points per goal), median <= 10 ms",
    (10.0,),
)
#: testSimplePlanner with k robots: k -> the limit in ms
PLANNER_K: dict[int, Target] = {
    k: Target(f"planner-k{k}", "planner", f"testSimplePlanner, k = {k}: <= {ms} ms", (ms,))
    for k, ms in ((16, 20), (64, 50), (256, 200), (1000, 1500))
}
LUCIA_SOLVE = Target(
    "lucia", "inference", "Lucia run: a solve's median <= 2 ms, p95 <= 5 ms", (2.0, 5.0)
)
SCALING_K64 = Target(
    "scaling-64-8",
    "scaling",
    "generated hospital K = 64, B = 8: closed-loop step median <= 150 ms",
    (150.0,),
)
SCALING_K128 = Target(
    "scaling-128-16",
    "scaling",
    "generated hospital K = 128, B = 16: median <= 1 s, every plan validated",
    (1000.0,),
)
PEERS_TAMER = Target(
    "peers-tamer", "peers", "trial 2 in-process: >= 3x faster than tamer in every run", (3.0,)
)
PEERS_ARIES = Target(
    "peers-aries", "peers", "trial 2 in-process: >= 10x faster than aries in every run", (10.0,)
)
CHAIN = Target(
    "chain",
    "chain",
    "STN chain of 5,000 activities, one constraint at a time: <= 5 s",
    (5.0,),
)
WHOLE_PLAN = Target(
    "whole-plan", "inference", "whole `smtplan plan` on trial 2 (a process): <= 0.25 s", (0.25,)
)
LOOP_RATIO = Target(
    "loop-ratio",
    "closed_loop",
    "24 h closed loop: the last hour's median tick <= 1.2x the first's",
    (1.2,),
)
LOOP_MEMORY = Target("loop-memory", "closed_loop", "24 h closed loop: memory <= 150 MB", (150.0,))

#: the targets of the cost of a step, in the order of the README's table
HEADLINE: tuple[Target, ...] = (
    STEP,
    STEP_EXTRA,
    RUN_SOLVE,
    CHOICES,
    *PLANNER_K.values(),
    LUCIA_SOLVE,
    SCALING_K64,
    SCALING_K128,
    PEERS_TAMER,
    PEERS_ARIES,
    CHAIN,
    WHOLE_PLAN,
    LOOP_RATIO,
    LOOP_MEMORY,
)


def verdict(target: Target, value: str, passed: bool, where: str | None = None) -> dict[str, Any]:
    """The JSON record of a target judged: its key and words, the figure, met or not, and
    where the time goes as the benchmark measured it (the report shows it for a missed one)."""
    record: dict[str, Any] = {
        "key": target.key,
        "target": target.label,
        "value": value,
        "pass": passed,
    }
    if where:
        record["where"] = where
    return record
