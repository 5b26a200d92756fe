"""The paper's expected sequences, and finding the checkout."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.app import paper
from smtplan.app.checkout import find_checkout, require_checkout
from smtplan.core.errors import SmtPlanError
from smtplan.ddl import load_domain

ROOT = Path(__file__).resolve().parents[2]


def test_each_trial_tells_tom_its_own_way_within_one_procedure() -> None:
    assert paper.EXPECTED[1] == (
        "RobotMoveTo::Bedroom",
        "RobotInteraction::FollowMe",
        "EscortTo::School",
        "RobotInteraction::Welcome",
    )
    assert paper.EXPECTED[2] == paper.procedure("RobotInteraction::DisplayFollowMe")
    assert tuple(paper.INTERACTION.values()) == paper.INTERACTIONS
    assert [s.wait_for for s in paper.STEPS] == ["", "", "Corridor", "School"]


@pytest.mark.parametrize("domain", ["hospital.ddl", "hospital-norms.ddl"])
def test_every_expected_behaviour_is_one_the_domains_have(domain: str) -> None:
    dom = load_domain(ROOT / "domains" / domain)
    values = {f"{v.name}::{x}" for v in dom.variables for x in (v.values or ())}
    assert {b for seq in paper.EXPECTED.values() for b in seq} <= values


def test_the_checkout_is_found_where_its_trials_are(tmp_path: Path) -> None:
    assert find_checkout(tmp_path, ROOT) == ROOT
    assert find_checkout(tmp_path) is None
    (tmp_path / "experiments" / "trials").mkdir(parents=True)
    assert find_checkout(tmp_path, ROOT) == tmp_path
    assert find_checkout() is not None  # the tests run in a checkout


def test_without_a_checkout_one_line_says_what_to_do(tmp_path: Path) -> None:
    with pytest.raises(SmtPlanError) as err:
        require_checkout("the sim benchmark", tmp_path)
    assert str(err.value) == (
        "run the sim benchmark from the root of the smtplan checkout (no experiments/trials here)"
    )
