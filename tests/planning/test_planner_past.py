"""A run's planner keeps the settled past's part of its networks: the plans stay the fresh ones.

Steps of a run share their passive past (activities nothing can touch any more); the
:class:`~smtplan.planning.solve.Planner` keeps its part of the plan networks from one step to
the next.  Whether the part is reused, rebuilt (the past changed) or absent, every plan must be
the one a fresh :func:`~smtplan.planning.solve.plan` gives, bounds and all.
"""

from __future__ import annotations

import json

import pytest

from smtplan.app.bench.inference import with_extra
from smtplan.core.norms import NormMode
from smtplan.planning.plan import Plan
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import Planner, plan
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import DOMAINS, TRIALS


def _json(p: Plan) -> str:
    j = p.to_json()
    j.pop("solve_seconds", None)
    j.pop("stats", None)
    return json.dumps(j, sort_keys=True)


@pytest.mark.parametrize("mode", [NormMode.HARD, NormMode.SOFT])
@pytest.mark.parametrize("trial", [1, 2])
def test_a_run_with_a_growing_and_settled_past_gives_the_fresh_plans(
    trial: int, mode: NormMode
) -> None:
    sc = load_scenario(TRIALS / f"trial{trial}.toml", domain=DOMAINS / "hospital-norms.ddl")
    # the past stays (reused), grows (rebuilt), vanishes and comes back
    counts = [8, 8, 8, 12, 12, 0, 0, 12, 12]
    problems = [
        with_extra(problem_at(sc, 2000 + 1500 * i, norms=mode), n) for i, n in enumerate(counts)
    ]
    planner = Planner()
    try:
        kept = [_json(planner(p)) for p in problems]
    finally:
        planner.close()
    assert kept == [_json(plan(p)) for p in problems]
    # the visits are in every plan that has them, with their exact bounds
    last = json.loads(kept[-1])
    visits = [a for a in last["activities"] if a["variable"] == "Ward"]
    assert len(visits) == 12
