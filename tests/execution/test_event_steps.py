"""Steps that are not a tick apart (a node that steps when a message arrives): the loop does
what the tick-by-tick loop does, logs each norm switch once, and replans once more only a tick
after a change."""

from __future__ import annotations

from pathlib import Path

from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCHEDULED = ROOT / "docs" / "examples" / "trial2-scheduled.toml"


def executive(path: Path) -> Executive:
    scenario = load_scenario(path)
    return Executive(
        ExecutiveConfig.from_scenario(scenario),
        ScriptedSensors(scenario.readings()),
        BuiltinExecutor(),
        planner=plan,
    )


def run(ex: Executive, times: list[int]) -> Executive:
    for t in times:
        ex.step(t)
    return ex


def test_extra_steps_change_nothing_but_their_own_time() -> None:
    ticks = list(range(0, 100_001, 1000))
    # between the ticks, steps a millisecond after each and in the middle of some
    extra = sorted({*ticks, *(t + 1 for t in ticks), *range(500, 100_000, 7000)})
    regular, irregular = run(executive(SCHEDULED), ticks), run(executive(SCHEDULED), extra)
    assert irregular.dispatched == regular.dispatched
    assert irregular.succeeded == regular.succeeded

    def switches(ex: Executive) -> list[tuple[int, str, bool]]:
        return [(e["t"], e["norm"], e["enabled"]) for e in ex.log.of_type("norm")]

    # each switch logged once, at the first step at or after it
    assert (
        switches(irregular)
        == switches(regular)
        == [
            (60000, "QuietNearSleepers", False),
            (90000, "QuietNearSleepers", True),
        ]
    )


def test_the_retry_waits_a_tick() -> None:
    ex = run(executive(SCHEDULED), [0, 1])
    solves = ex.solves
    ex.step(2)  # nothing new, and less than a tick after the change at 1: no replan
    assert ex.solves == solves
    ex.step(1001)  # a tick after it: the one retry
    assert ex.solves == solves + 1
    ex.step(1002)
    assert ex.solves == solves + 1
