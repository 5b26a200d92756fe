"""``plan --at T`` and a run stopped at ``T`` see the same observations (one rule for both)."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import pytest

from smtplan.app.run import run_scenario
from smtplan.execution.executive import Executive
from smtplan.planning.problem import Existing
from smtplan.planning.snapshot import problem_at
from smtplan.scenario.loader import load_scenario
from tests.execution.helpers import DOMAINS, TRIALS

TIMES = (0, 1000, 2000, 19000, 20000, 21000, 44000, 45000, 46000, 60000)

PREDICTED = f"""domain = "{DOMAINS / "hospital.ddl"}"
horizon = 600000
end = 60000
[[sensor]]
name = "ChildLocation"
readings = [[0, "Bedroom"], [5000, "Bedroom"], [20000, "Corridor"], [45000, "School"]]
[[sensor]]
name = "OtherChild"
readings = [[0, "Sleeping", 30000], [10000, "Sleeping"], [40000, "None"]]
"""


def _seen(e: Existing) -> tuple[Any, ...]:
    """An observation without its id (ids differ: the run numbers plans' steps too)."""
    return (e.ref, e.start, e.end, e.ongoing, e.expected_end, e.status, e.origin, e.why)


def _check(ex: Executive, path: Path, checked: list[int]) -> bool:
    if ex.now not in TIMES:
        return False
    snapshot = problem_at(load_scenario(path), ex.now)
    planned = [_seen(e) for e in snapshot.existing]
    run = [_seen(o.existing(ex.now)) for o in ex.intake.timelines.all()]
    assert run == planned, ex.now
    # the live network holds those of them that are recent, as the run's planner sees them
    live = [_seen(e) for e in ex.problem().existing if ex.intake.observation(e.id) is not None]
    assert live and set(live) <= set(planned), ex.now
    assert {s for s in planned if s[3]} <= set(live), ex.now  # every ongoing one
    checked.append(ex.now)
    return False


@pytest.mark.slow
@pytest.mark.parametrize("name", ["trial1", "trial2", "norms_off", "screen_broken", "predicted"])
def test_plan_at_and_a_run_stopped_there_see_the_same_observations(
    tmp_path: Path, name: str
) -> None:
    path = TRIALS / f"{name}.toml"
    if name == "predicted":
        path = tmp_path / "predicted.toml"
        path.write_text(PREDICTED, encoding="utf-8")
    checked: list[int] = []
    run_scenario(
        load_scenario(path),
        None,
        end=max(TIMES),
        timeline=False,
        status_stream=io.StringIO(),
        stop=lambda ex: _check(ex, path, checked),
    )
    assert checked == list(TIMES)
