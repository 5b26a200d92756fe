"""Benchmark the simulated hospital: simulated seconds per wall second for a whole trial.

A trial is the paper's (§4.1) run in the world, first alone, driven by a script instead
of the planner, then with the planner in the loop (the executive, as ``smtplan run
--sim``, on the checkout's ``experiments/trials``).  The scripted driver follows the paper's
procedure (:data:`smtplan.app.paper.STEPS`): move to the bedroom, tell Tom (FollowMe, or
DisplayFollowMe for trial 2), wait until the ChildLocation sensor reads Corridor, escort
him to the schoolroom, say Welcome; each behaviour for the shortest time the domain allows.
It talks to the world only through the executive's interfaces (a ``SensorSource`` and an
``Executor``) in ticks of simulated time, as the executive does.

Prints, per trial variant, simulated seconds per wall second and physics steps per second
(CPU time is reported too: it does not count other processes on the machine).

Usage::

    python -m smtplan.app.bench.sim            # 20 seeds per trial
    python -m smtplan.app.bench.sim --quick    # 3 seeds per trial, a few seconds
    python -m smtplan.app.bench.sim --json results/sim.json
"""

from __future__ import annotations

import argparse
import io
import platform
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import pymunk

from smtplan.app.bench.common import checkout, run_main, write_json
from smtplan.app.experiments.trials import episode_over
from smtplan.app.hospitals import ESCORT_MS, MOVE_MS, TELL_MS, WELCOME_MS
from smtplan.app.paper import INTERACTION, STEPS
from smtplan.app.run import run_scenario
from smtplan.core.refs import ActivityRef, Reading
from smtplan.execution.interfaces import (
    DispatchMessage,
    Executor,
    Feedback,
    FeedbackStatus,
    SensorSource,
)
from smtplan.scenario.loader import load_scenario
from smtplan.sim.world import SimWorld

#: each step's (shortest duration, time limit) in ms, as the domain states them
TIMING: tuple[tuple[int, int], ...] = (MOVE_MS, TELL_MS, ESCORT_MS, WELCOME_MS)


class Driver(Protocol):
    """Decides what to dispatch, tick by tick, from the readings and feedback of the tick."""

    @property
    def done(self) -> bool: ...

    def step(
        self, now: int, readings: list[Reading], feedback: list[Feedback]
    ) -> list[DispatchMessage]: ...


@dataclass
class LoopResult:
    """How a closed loop ended: the simulated time it took and whether the driver finished."""

    sim_ms: int
    ticks: int
    done: bool


def run_loop(
    executor: Executor,
    sensors: SensorSource,
    driver: Driver,
    *,
    tick_ms: int = 1000,
    horizon_ms: int = 600_000,
) -> LoopResult:
    """Run the closed loop: each tick poll sensors and feedback, then dispatch.

    Parameters
    ----------
    executor, sensors:
        The world's two faces (for the simulated world, ``world.executor`` and
        ``world.sensors``).
    driver:
        The decision maker: the scripted trial here, the executive later.
    tick_ms:
        The loop's period in simulated milliseconds (the executive's default is 1000).
    horizon_ms:
        Give up at this simulated time.
    """
    now, ticks = 0, 0
    while now <= horizon_ms and not driver.done:
        # the executive's order: feedback and readings of the tick, then decisions
        readings = sensors.poll(now)
        feedback = executor.poll(now)
        for message in driver.step(now, readings, feedback):
            executor.dispatch(message)
        ticks += 1
        now += tick_ms
    return LoopResult(now - tick_ms, ticks, driver.done)


@dataclass
class ScriptedTrial:
    """The paper's trial as a fixed sequence of dispatches, each after the last succeeded.

    Parameters
    ----------
    target:
        The executor's ``target`` (navigation goals for the dispatch messages).
    tell:
        The interaction behaviour that tells Tom to come (trial 1 speaks, trial 2 displays).
    """

    target: Callable[[ActivityRef], tuple[float, float] | None]
    tell: str = INTERACTION[1]
    dispatched: list[str] = field(default_factory=list)
    failure: str = ""
    _stage: int = 0
    _location: str = ""
    _finished: bool = False

    def _plan(self) -> list[tuple[str, int, int, str]]:
        """(behaviour, min_duration_ms, timeout_ms, ChildLocation to wait for) per step."""
        return [
            (step.behaviour or self.tell, low, high, step.wait_for)
            for step, (low, high) in zip(STEPS, TIMING, strict=True)
        ]

    @property
    def done(self) -> bool:
        return self._finished

    def step(
        self, now: int, readings: list[Reading], feedback: list[Feedback]
    ) -> list[DispatchMessage]:
        """Dispatch the next behaviour once the last one succeeded and the child is there."""
        for r in readings:
            if r.sensor == "ChildLocation":
                self._location = r.value
        # stages alternate: even = next behaviour not yet dispatched, odd = it is running
        for fb in feedback:
            if fb.status is FeedbackStatus.FAILED:
                self.failure = f"{self.dispatched[-1]} failed: {fb.reason}"
                self._finished = True
                return []
            self._stage += 1  # the running behaviour succeeded
            if self._stage == 2 * len(self._plan()):
                self._finished = True
                return []
        if self._stage % 2 == 1:
            return []  # a behaviour is running
        behaviour, min_ms, timeout_ms, wait_for = self._plan()[self._stage // 2]
        if wait_for and self._location != wait_for:
            return []
        ref = ActivityRef.parse(behaviour)
        self._stage += 1
        self.dispatched.append(behaviour)
        return [DispatchMessage(self._stage, ref, now, timeout_ms, min_ms, self.target(ref))]


@dataclass
class TrialResult:
    trial: int
    seed: int
    ok: bool
    sim_s: float
    wall_s: float
    cpu_s: float
    steps: int
    failure: str = ""

    @property
    def sim_per_wall(self) -> float:
        return self.sim_s / self.wall_s


def bench_trial(trial: int, seed: int, *, tick_ms: int = 1000) -> TrialResult:
    """Run one scripted trial in a fresh world and time it (world construction included)."""
    # the world's construction (file, space, maps) is part of a trial's cost
    wall0, cpu0 = time.perf_counter(), time.process_time()
    world = SimWorld.load(seed=seed)
    driver = ScriptedTrial(world.executor.target, INTERACTION[trial])
    result = run_loop(world.executor, world.sensors, driver, tick_ms=tick_ms)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    ok = result.done and not driver.failure and world.room_of("Tom") == "School"
    return TrialResult(trial, seed, ok, world.now / 1000, wall, cpu, world.steps, driver.failure)


def bench_planned_trial(root: Path, trial: int, seed: int) -> TrialResult:
    """Run one trial with the planner in the loop (the executive drives the world)."""
    scenario = load_scenario(root / "experiments" / "trials" / f"trial{trial}.toml")
    wall0, cpu0 = time.perf_counter(), time.process_time()
    result = run_scenario(
        scenario,
        None,
        sim=True,
        seed=seed,
        timeline=False,
        stop=episode_over,
        status_stream=io.StringIO(),
    )
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    world = result.world
    assert world is not None
    ok = world.room_of("Tom") == "School" and not result.summary["failed"]
    return TrialResult(
        trial,
        seed,
        ok,
        world.now / 1000,
        wall,
        cpu,
        world.steps,
        "" if ok else f"dispatched {result.summary['dispatched']}",
    )


def summarise(results: Sequence[TrialResult]) -> dict[str, float]:
    """Return the aggregate speed figures of a set of trials."""
    # ratios of sums, not means of ratios: short and long trials weigh by their length
    sim = sum(r.sim_s for r in results)
    wall = sum(r.wall_s for r in results)
    cpu = sum(r.cpu_s for r in results)
    steps = sum(r.steps for r in results)
    return {
        "trials": len(results),
        "succeeded": sum(r.ok for r in results),
        "sim_s_per_trial": statistics.mean(r.sim_s for r in results),
        "sim_s_per_wall_s": sim / wall,
        "sim_s_per_cpu_s": sim / cpu,
        "steps_per_wall_s": steps / wall,
        "min_sim_s_per_wall_s": min(r.sim_per_wall for r in results),
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark (the command line of this module)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="3 seeds per trial (seconds)")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per trial (default 20)")
    parser.add_argument("--tick", type=int, default=1000, help="loop tick in ms (default 1000)")
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    args = parser.parse_args(argv)
    seeds = args.seeds if args.seeds is not None else (3 if args.quick else 20)
    root = checkout("sim")

    measured: dict[str, dict[str, Any]] = {}
    print(
        f"{'variant':<28}{'ok':>6}{'sim s':>9}{'sim s/wall s':>14}{'sim s/cpu s':>13}"
        f"{'steps/s':>10}"
    )
    all_ok = True
    # (name, key, trial, with the planner)
    variants = [
        (f"trial {t} ({INTERACTION[t].split('::')[1]})", f"trial{t}", t, False) for t in (1, 2)
    ] + [(f"trial {t} + planner", f"trial{t}-planner", t, True) for t in (1, 2)]
    for name, key, trial, planned in variants:
        results = [
            bench_planned_trial(root, trial, seed)
            if planned
            else bench_trial(trial, seed, tick_ms=args.tick)
            for seed in range(seeds)
        ]
        summary = summarise(results)
        all_ok &= summary["succeeded"] == len(results)
        print(
            f"{name:<28}{summary['succeeded']:>3}/{len(results):<2}"
            f"{summary['sim_s_per_trial']:>9.1f}{summary['sim_s_per_wall_s']:>14.0f}"
            f"{summary['sim_s_per_cpu_s']:>13.0f}{summary['steps_per_wall_s']:>10.0f}"
        )
        for r in results:
            if not r.ok:
                print(f"  seed {r.seed}: {r.failure or 'did not finish'}")
        measured[key] = {"summary": summary, "runs": [asdict(r) for r in results]}
    if args.json is not None:
        write_json(
            args.json,
            {
                "benchmark": "sim",
                "mode": "quick" if args.quick else "full",
                "seeds": seeds,
                "tick_ms": args.tick,
                "python": platform.python_version(),
                "pymunk": pymunk.version,
                "machine": platform.machine(),
                "variants": measured,
            },
        )
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(run_main(main))
