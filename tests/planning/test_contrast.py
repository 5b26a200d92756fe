"""Contrastive queries: --drop-norm and --harden re-solve and say what changes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.cli import main
from smtplan.core.errors import SmtPlanError
from smtplan.planning.contrast import contrast
from smtplan.planning.snapshot import problem_at
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import DOMAINS, TRIALS


def _trial2(norms: str | None = None):
    sc = load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl")
    from smtplan.core.norms import NormMode

    return problem_at(sc, 2000, norms=NormMode(norms) if norms else None)


def test_dropping_the_sleeping_norm_explains_why_the_robot_displays() -> None:
    c = contrast(_trial2(), drop=["QuietNearSleepers"])
    assert c.differs
    assert c.added == ("RobotInteraction::FollowMe",)
    assert c.removed == ("RobotInteraction::DisplayFollowMe",)
    assert c.verdict == (
        "so QuietNearSleepers is why the plan has "
        "RobotInteraction::DisplayFollowMe rather than RobotInteraction::FollowMe"
    )
    assert (c.base.cost_behaviours, c.alternative.cost_behaviours) == (3, 0)


def test_hardening_a_cheap_soft_norm_changes_the_plan(tmp_path: Path) -> None:
    problem = _trial2("soft")
    from dataclasses import replace

    cheap = replace(
        problem, settings=replace(problem.settings, norm_weights=(("QuietNearSleepers", 2),))
    )
    c = contrast(cheap, harden=["QuietNearSleepers"])
    assert c.removed == ("RobotInteraction::FollowMe",) and c.base.cost_violations == 2
    assert c.added == ("RobotInteraction::DisplayFollowMe",)
    assert c.alternative.violations == ()


def test_a_norm_that_does_not_matter_changes_nothing() -> None:
    sc = load_scenario(TRIALS / "trial1.toml", domain=DOMAINS / "hospital-norms.ddl")
    c = contrast(problem_at(sc, 2000), drop=["QuietNearSleepers"])
    assert not c.differs
    assert "the plan is the same" in c.to_text()


def test_an_unknown_norm_is_an_error() -> None:
    with pytest.raises(
        SmtPlanError,
        match=r"no norm 'Nope' in domain HospitalNorms \(norms: "
        r"QuietNearSleepers, WelcomeAtSchool\)",
    ):
        contrast(_trial2(), drop=["Nope"])


def test_cli_contrast(capsys: pytest.CaptureFixture[str]) -> None:
    args = [
        "plan",
        str(TRIALS / "trial2.toml"),
        "--at",
        "2000",
        "--domain",
        str(DOMAINS / "hospital-norms.ddl"),
        "--drop-norm",
        "QuietNearSleepers",
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "Without QuietNearSleepers:" in out and "+ RobotInteraction::FollowMe" in out
    assert main([*args, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["added"] == ["RobotInteraction::FollowMe"] and data["differs"] is True
    assert data["base"]["status"] == "plan"


def test_when_only_the_costs_differ_the_verdict_names_the_costs() -> None:
    from dataclasses import replace

    from smtplan.planning.contrast import Contrast

    base = contrast(_trial2(), drop=["QuietNearSleepers"]).base
    dearer = replace(base, cost_violations=base.cost_violations + 5)
    dropped = Contrast(base, dearer, "without N", added=(), removed=(), dropped=("N",))
    assert dropped.differs
    assert dropped.verdict == (
        f"so N is why the plan, with the same behaviours, is {base.status}, costs "
        f"{base.cost_violations} + {base.cost_behaviours} (violations + behaviours) rather than "
        f"{base.status}, costs {base.cost_violations + 5} + {base.cost_behaviours}"
    )
    hardened = Contrast(base, dearer, "with N hard", added=(), removed=(), hardened=("N",))
    assert "nothing more" not in hardened.verdict
    assert hardened.verdict.startswith("with N hard the plan would keep its behaviours and be ")
