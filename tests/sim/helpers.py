"""Driving the simulated world in tests: dispatch a behaviour, wait for its feedback."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from smtplan.core.refs import ActivityRef
from smtplan.execution.interfaces import DispatchMessage, Feedback
from smtplan.scenario.simtable import SimSetting, sim_table_from
from smtplan.sim.world import SimWorld


def settings(**values: Any) -> tuple[SimSetting, ...]:
    """The world settings of a ``[sim]`` table with these values (checked as a scenario's)."""
    return sim_table_from(values, Path(".")).settings


def dispatch(
    world: SimWorld,
    aid: int,
    behaviour: str,
    *,
    min_ms: int = 0,
    timeout_ms: int = 180_000,
    target: tuple[float, float] | None = None,
) -> None:
    """Dispatch ``behaviour`` (``Var::Value``) now, with the executor's own target."""
    ref = ActivityRef.parse(behaviour)
    goal = target if target is not None else world.executor.target(ref)
    world.executor.dispatch(DispatchMessage(aid, ref, world.now, timeout_ms, min_ms, goal))


def feedback_of(world: SimWorld, aid: int, limit_ms: int = 200_000, tick: int = 100) -> Feedback:
    """Poll the executor every ``tick`` ms until activity ``aid`` reports (or fail)."""
    end = world.now + limit_ms
    while world.now < end:
        for fb in world.executor.poll(world.now + tick):
            if fb.activity_id == aid:
                return fb
    raise AssertionError(f"no feedback for activity {aid} by {end} ms")


def run(world: SimWorld, aid: int, behaviour: str, **kwargs: Any) -> Feedback:
    """Dispatch a behaviour and wait for its feedback."""
    limit = kwargs.pop("limit_ms", 200_000)
    dispatch(world, aid, behaviour, **kwargs)
    return feedback_of(world, aid, limit)


def tell_and_escort(world: SimWorld, tell: str = "RobotInteraction::FollowMe") -> list[Feedback]:
    """Run the paper's trial in the world alone: move, tell, wait, escort, welcome."""
    out = [run(world, 1, "RobotMoveTo::Bedroom", min_ms=1500)]
    out.append(run(world, 2, tell, min_ms=2000))
    assert world.run_until(lambda w: w.room_of("Tom") == "Corridor", world.now + 60_000)
    out.append(run(world, 3, "EscortTo::School", min_ms=3000))
    out.append(run(world, 4, "RobotInteraction::Welcome", min_ms=1000))
    return out
