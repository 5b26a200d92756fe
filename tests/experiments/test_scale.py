"""Planning generated hospitals: the same problem gets the same plan in every solve and in
forked workers, the plan ends as early as it can, and the scaling benchmark's fit."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from smtplan.app import hospitals as hg
from smtplan.app.bench import scaling as bench_scaling
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario


@pytest.mark.parametrize(
    ("children", "robots"), [(4, 2), pytest.param(8, 2, marks=pytest.mark.slow)]
)
def test_the_same_problem_gets_the_same_plan_every_time(
    tmp_path: Path, children: int, robots: int
) -> None:
    # these hospitals have many equally good plans (which robot, which order); planning one
    # repeatedly in one process must not let earlier solves pick among them
    snap = hg.snapshot(hg.spec_for(children, robots))
    _, path = snap.write(tmp_path)
    problem = problem_at(load_scenario(path), 1000)
    answers = {json.dumps(plan(problem).to_json(), sort_keys=True) for _ in range(6)}
    assert len(answers) == 1


def _plan_json(problem: Any) -> str:
    return json.dumps(plan(problem).to_json(), sort_keys=True)


@pytest.mark.slow
def test_a_forked_worker_plans_like_its_parent(tmp_path: Path) -> None:
    # the next Z3 context is made on a background thread; a fork right after a solve (the
    # experiments' process pool) must neither hang nor change the answer
    import multiprocessing

    snap = hg.snapshot(hg.spec_for(4, 2))
    _, path = snap.write(tmp_path)
    problem = problem_at(load_scenario(path), 1000)
    mine = _plan_json(problem)
    with multiprocessing.get_context("fork").Pool(2) as pool:
        theirs = pool.map(_plan_json, [problem] * 4, chunksize=1)
    assert set(theirs) == {mine}


def test_the_plan_ends_as_early_as_the_critical_path_allows(tmp_path: Path) -> None:
    # one robot, one child skipping school, one in the school: the robot goes to the bedroom
    # (1.5 s) and says FollowMe (2 s), which cannot end before 4501; welcoming the other child
    # fits in while it travels, so the earliest plan ends there (welcoming first ends at 5501)
    snap = hg.snapshot(hg.spec_for(2, 1))
    _, path = snap.write(tmp_path)
    p = plan(problem_at(load_scenario(path), 1000))
    ends = {str(a.ref): a.end[0] for a in p.activities if a.new and a.role.name == "ACTUATOR"}
    assert max(ends.values()) == ends["Interaction_1::FollowMe_1"] == 4501
    assert ends["Interaction_1::Welcome_2"] <= 2501


def test_the_scaling_exponent_is_the_slope_in_log_log() -> None:
    rows = [
        {"children": k, "robots": 2, "activities": 4 * k + 7, "median_ms": 0.5 * (4 * k + 7) ** 1.5}
        for k in (1, 4, 8, 16, 32, 64)
    ]
    rows[0]["median_ms"] = rows[1]["median_ms"] = 1000.0  # outside K = 8..64: not fitted
    rows.append({"children": 16, "robots": 4, "activities": 71, "median_ms": 50.0})
    assert bench_scaling.fit_exponent(rows, 2) == pytest.approx(1.5)
    assert bench_scaling.fit_exponent(rows, 4) is None  # one point
    assert bench_scaling.fit_exponent(rows, 8) is None
