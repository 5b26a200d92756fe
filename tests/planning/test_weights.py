"""Decimal weights and costs: read exactly, weighed exactly against each other, written as
numbers (an integer when integral)."""

from __future__ import annotations

import json
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import pytest

from smtplan.core.errors import DDLSemanticError
from smtplan.core.norms import NormMode, exact, number_json, number_text, scale
from smtplan.ddl import parse_domain
from smtplan.ddl.formatter import format_domain
from smtplan.ddl.summary import summary_dict, summary_text
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import DOMAINS, TRIALS

NORMS = (DOMAINS / "hospital-norms.ddl").read_text(encoding="utf-8")


def _domain(weight: str, cost: str) -> str:
    text = NORMS.replace("(Weight 10)", f"(Weight {weight})")
    return text.replace(
        "(Cost RobotInteraction::DisplayFollowMe 3)",
        f"(Cost RobotInteraction::DisplayFollowMe {cost})",
    )


def test_numbers_are_exact_decimals() -> None:
    assert (
        exact("2.5") == Fraction(5, 2) and type(exact("3")) is int and exact("2.50") == exact("2.5")
    )
    assert type(exact(Fraction(6, 2))) is int
    assert [number_text(x) for x in (3, Fraction(5, 2), Fraction(1, 8), Fraction(1, 3))] == [
        "3",
        "2.5",
        "0.125",
        "0.333333333333",
    ]
    assert [number_json(x) for x in (3, Fraction(5, 2), None)] == [3, 2.5, None]
    assert type(number_json(Fraction(4, 2))) is int
    assert scale([1, Fraction(5, 2), Fraction(1, 4), None]) == 4


def test_weights_and_costs_are_read_as_exact_decimals() -> None:
    dom = parse_domain(_domain("2.5", "0.75"), "h.ddl")
    norm = dom.norm("QuietNearSleepers")
    assert norm is not None and norm.weight == Fraction(5, 2)
    assert dom.costs[0].cost == Fraction(3, 4)
    # the formatted domain reads back into an equal model, and check --json has numbers
    assert parse_domain(format_domain(dom), "again.ddl") == dom
    assert "(Weight 2.5)" in format_domain(dom)
    summary = json.loads(json.dumps(summary_dict(dom)))
    assert summary["costs"][0]["cost"] == 0.75
    assert [n["weight"] for n in summary["norms"]] == [2.5, None]
    assert "soft, weight 2.5" in summary_text(dom)
    assert parse_domain(_domain("10", "3"), "h.ddl").costs[0].cost == 3


@pytest.mark.parametrize("bad", ["-1", "2.5.1", "1e3", ".5", "2.", "2.1234567", "1" * 13, "0x10"])
def test_a_weight_is_a_non_negative_decimal(bad: str) -> None:
    text = _domain(bad, "3")
    line = text[: text.index(f"(Weight {bad})")].count("\n") + 1
    with pytest.raises(DDLSemanticError) as err:
        parse_domain(text, "h.ddl")
    assert str(err.value) == (
        f"h.ddl:{line}:11: the weight of norm QuietNearSleepers must be a non-negative number "
        f"(at most 12 digits and 6 decimals), got '{bad}'"
    )


@pytest.mark.parametrize(
    ("cost", "said"),
    [("2.6", "RobotInteraction::FollowMe"), ("2.4", "RobotInteraction::DisplayFollowMe")],
)
def test_decimal_weights_and_costs_are_weighed_exactly(
    tmp_path: Path, cost: str, said: str
) -> None:
    # breaking QuietNearSleepers costs 2.5; displaying costs 2.6 (speak) or 2.4 (display)
    (tmp_path / "h.ddl").write_text(_domain("2.5", cost), encoding="utf-8")
    scenario = load_scenario(TRIALS / "trial2.toml", domain=tmp_path / "h.ddl")
    p = plan(problem_at(scenario, 2000, norms=NormMode.SOFT))
    assert p.optimal
    assert [str(a.ref) for a in p.activities if a.ref.variable == "RobotInteraction"] == [said]
    data = p.to_json()
    if said.endswith("::FollowMe"):
        assert data["cost"] == {"violations": 2.5, "behaviours": 0}
        assert [v["weight"] for v in data["violations"]] == [2.5]
        assert "QuietNearSleepers (weight 2.5)" in p.to_text()
    else:
        assert data["cost"] == {"violations": 0, "behaviours": 2.4}
        assert "behaviours 2.4" in p.to_text()
    json.dumps(data)


def test_scenario_weights_may_be_decimals(tmp_path: Path) -> None:
    # the scenario's weight (2.5) takes the place of the domain's (10): speaking is cheaper
    scenario = load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl")
    problem = problem_at(scenario, 2000, norms=NormMode.SOFT)
    weights = (("QuietNearSleepers", Fraction(5, 2)),)
    p = plan(replace(problem, settings=replace(problem.settings, norm_weights=weights)))
    assert p.cost_violations == Fraction(5, 2) and p.cost_behaviours == 0
