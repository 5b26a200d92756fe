"""The planner of a run keeps its solver: the same plans as fresh steps, deterministically.

A :class:`~smtplan.planning.solve.Planner` answers every step over exactly that step's problem,
so on the paper's trials (where every step's optimum is unique up to the plan JSON) its plans
are those of a fresh :func:`~smtplan.planning.solve.plan` at every moment; the same sequence of
problems gives the same plans in another process; successive moments share their assertions.
"""

from __future__ import annotations

import json
import multiprocessing
from pathlib import Path
from typing import Any

import pytest

from smtplan.core.norms import NormMode
from smtplan.planning.plan import Plan
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import Planner, plan
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import DOMAINS, SCENARIOS, TRIALS


def _json(p: Plan) -> str:
    j = p.to_json()
    j.pop("solve_seconds", None)
    j.pop("stats", None)
    return json.dumps(j, sort_keys=True)


def _moments(path: Path, domain: Path | None, mode: NormMode, moments: range) -> list[str]:
    sc = load_scenario(path, domain=domain)
    planner = Planner()
    try:
        return [_json(planner(problem_at(sc, t, norms=mode))) for t in moments]
    finally:
        planner.close()


CASES = [
    (TRIALS / f"trial{trial}.toml", DOMAINS / f"{domain}.ddl")
    for domain in ("hospital", "hospital-norms")
    for trial in (1, 2)
] + [(SCENARIOS / "causal_planning.toml", None), (SCENARIOS / "proactive_offline.toml", None)]


@pytest.mark.parametrize("mode", [NormMode.HARD, NormMode.SOFT, NormMode.OFF])
@pytest.mark.parametrize(("path", "domain"), CASES, ids=lambda c: getattr(c, "stem", None))
def test_a_run_s_planner_gives_the_fresh_plans(
    path: Path, domain: Path | None, mode: NormMode
) -> None:
    moments = range(0, 30000, 1500)
    sc = load_scenario(path, domain=domain)
    fresh = [_json(plan(problem_at(sc, t, norms=mode))) for t in moments]
    assert _moments(path, domain, mode, moments) == fresh


def _in_child(args: tuple[str, str, str]) -> list[str]:
    path, domain, mode = args
    return _moments(Path(path), Path(domain), NormMode(mode), range(0, 20000, 700))


@pytest.mark.slow
def test_the_same_moments_give_the_same_plans_in_another_process() -> None:
    args = (str(TRIALS / "trial2.toml"), str(DOMAINS / "hospital-norms.ddl"), "soft")
    here = _in_child(args)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        (there,) = pool.map(_in_child, [args])
    assert here == there


def test_successive_moments_share_their_assertions() -> None:
    sc = load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl")
    planner = Planner()
    planner(problem_at(sc, 2000))
    first: dict[str, Any] = planner.reuse
    for t in range(2100, 3100, 100):
        planner(problem_at(sc, t))
    after = planner.reuse
    # each later moment parses only what says "now" is a new moment (and bounds at it)
    assert after["parsed"] - first["parsed"] <= 3 * 10
    assert after["reused"] - first["reused"] >= 10 * 0.9 * first["parsed"]
    assert after["rebuilds"] == 1
    planner.close()


def test_a_fresh_planner_keeps_nothing() -> None:
    sc = load_scenario(TRIALS / "trial1.toml", domain=DOMAINS / "hospital.ddl")
    planner = Planner(fresh=True)
    a = planner(problem_at(sc, 2000))
    assert _json(a) == _json(plan(problem_at(sc, 2000)))
    assert planner.reuse == {"parsed": 0, "reused": 0, "rebuilds": 0, "steps_moved": 0}
