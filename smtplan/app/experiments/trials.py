"""The trials of the experiments: what to run, how to run one, what to measure.

A :class:`TrialSpec` names a scenario file, the domain to run it on, the norm mode, the seed of
the simulated world and its overrides.  :func:`run_trial` runs it in the closed loop in the
simulated hospital, stops once the episode is over (every goal met or dropped, nothing left to
do, Tom in the school) or at the scenario's end, and returns a JSON-ready record: the outcome
(which interaction behaviour informed Tom, whether he reached the school and when, whether the
robot woke John), the norm violations, the replans and planning latencies, and the data the
figures are drawn from: the timeline, from the run's record (each behaviour's window as it
was first planned and each violation's times), the readings the scenario file scripts (which
``--sim`` does not replay: the world reports its own), and, when asked, the trajectories and
the timeline as it was recorded every ``frame_ms`` of the run (an animation's frames).
"""

from __future__ import annotations

import statistics
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from smtplan.app.experiments.figures import timeline_json
from smtplan.app.paper import INTERACTIONS
from smtplan.app.run import NullStream, run_scenario
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.execution.executive import Executive
from smtplan.execution.records import GoalStatus
from smtplan.scenario.loader import load_scenario
from smtplan.viz.timeline import timeline_from_run

__all__ = ["TrialSpec", "episode_over", "run_trial", "timeline_to_json"]


@dataclass(frozen=True)
class TrialSpec:
    """One run of the experiments (see the module docstring)."""

    name: str
    scenario: str
    domain: str | None = None
    norms: str | None = None
    seed: int = 1
    sim: dict[str, Any] = field(default_factory=dict)
    weights: dict[str, int] = field(default_factory=dict)
    group: str = "paper"
    label: str = ""
    keep_trajectory: bool = False
    end: int | None = None
    #: keep the timeline as recorded every this many ms of the run (0: none), for animations
    frame_ms: int = 0

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def episode_over(ex: Executive) -> bool:
    """Whether a hospital episode is over: Tom is in the school and nothing is left to do."""
    if ex.running or ex.pending:
        return False
    if not ex.goals or any(g.status is GoalStatus.PENDING for g in ex.goals.values()):
        return False
    loc = ex.current_reading.get("ChildLocation")
    return loc is not None and ex.records[loc].ref.value == "School"


def timeline_to_json(ex: Executive, title: str) -> dict[str, Any]:
    """The timeline of a run as plain data (what the timeline figures are drawn from).

    ``bars`` carry the planned windows the executive recorded (``planned_at``, ``plan_start``,
    ``plan_end``, ``plan_latest_end``); ``violations`` are the norm violations with their
    times in ms (``norm``, ``activity``, ``start``, ``end``, ``weight``, ``mode``).
    """
    return timeline_json(timeline_from_run(ex.run_record(), title=title))


def run_trial(spec: TrialSpec, root: Path) -> dict[str, Any]:
    """Run one trial in the simulated world and measure it."""
    scenario = load_scenario(
        root / spec.scenario, domain=(root / spec.domain) if spec.domain else None
    )
    if spec.weights:
        merged = dict(scenario.norm_weights)
        merged.update(spec.weights)
        weights = tuple(sorted(merged.items()))
        scenario = replace(
            scenario,
            norm_weights=weights,
            settings=replace(scenario.settings, norm_weights=weights),
        )
    norms = NormMode(spec.norms) if spec.norms else None
    frames: list[dict[str, Any]] = []

    def stop(ex: Executive) -> bool:
        if spec.frame_ms and ex.now % spec.frame_ms == 0:
            frames.append(timeline_to_json(ex, ""))
        return episode_over(ex)

    t0 = time.perf_counter()
    result = run_scenario(
        scenario,
        None,
        sim=True,
        norms=norms,
        seed=spec.seed,
        sim_overrides=spec.sim or None,
        timeline=False,
        stop=stop,
        end=spec.end,
        status_stream=NullStream(),  # the experiments print their own progress
    )
    wall = time.perf_counter() - t0
    ex = result.executive
    world = result.world
    events = world.events() if world is not None else []
    school = next(
        (r.start[0] for r in ex.records.values() if str(r.ref) == "ChildLocation::School"), None
    )
    interaction = next((a for a in ex.succeeded if a in INTERACTIONS), None)
    woken = [e for e in events if e["type"] == "john_woke" and e.get("cause") == "sound"]
    solve_ms = [1000 * x for x in ex.solve_seconds]
    tom_room = world.room_of("Tom") if world is not None else None
    world_file = scenario.sim.world if scenario.sim is not None else None
    record: dict[str, Any] = {
        "trial": spec.to_json(),
        "scenario": scenario.name,
        "description": scenario.description,
        "domain": scenario.domain.name,
        "domain_file": _relative(scenario.domain.source, root),
        "world_file": _relative(world_file, root) if world_file is not None else None,
        "norms": (norms or scenario.norms).value,
        "interaction": interaction,
        "dispatched": list(ex.dispatched),
        "succeeded": list(ex.succeeded),
        "failed": list(ex.failed),
        "success": tom_room == "School",
        "tom_room": tom_room,
        "time_to_school_ms": school,
        "john_woken": bool(woken),
        "john_woken_at": woken[0]["t"] if woken else None,
        "violations": len(ex.violations),
        "violation_ms": sum(v.duration_ms for v in ex.violations),
        "violation_weight": sum(v.weight or 0 for v in ex.violations),
        "behaviour_cost": sum(scenario.domain.cost(ActivityRef.parse(a)) for a in ex.succeeded),
        "replans": ex.replans,
        "solves": ex.solves,
        "plan_ms_median": round(statistics.median(solve_ms), 3) if solve_ms else 0.0,
        "plan_ms_p95": round(sorted(solve_ms)[int(0.95 * (len(solve_ms) - 1))], 3)
        if solve_ms
        else 0.0,
        "sim_time_ms": ex.now,
        "wall_seconds": round(wall, 3),
        "explanations": list(ex.explanations),
        "timeline": timeline_to_json(ex, spec.label or scenario.name),
        "scripted_readings": {
            s.name: [[r.time, r.value] for r in s.readings] for s in scenario.sensors
        },
    }
    if frames:
        end = record["timeline"]
        record["frames"] = frames if frames[-1]["now"] == end["now"] else [*frames, end]
    if spec.keep_trajectory and world is not None:
        record["trajectory"] = [
            [s.t_ms, s.body, round(s.x, 3), round(s.y, 3)] for s in world.trajectory()
        ]
    return record


def _relative(path: str, root: Path) -> str:
    """A file's path relative to the checkout (as records store them), else as given."""
    try:
        return Path(path).resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return path
