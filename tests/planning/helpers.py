"""Shared helpers for planner tests: plan a scenario file or inline TOML at a moment."""

from __future__ import annotations

from pathlib import Path

from smtplan.core.norms import NormMode
from smtplan.planning.plan import Plan
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SCENARIOS = HERE / "scenarios"
TRIALS = ROOT / "experiments" / "trials"
DOMAINS = ROOT / "domains"


def plan_file(
    path: Path | str,
    at: int | None = None,
    *,
    norms: str | None = None,
    domain: Path | str | None = None,
) -> Plan:
    scenario = load_scenario(path, domain=domain)
    return plan(problem_at(scenario, at, norms=NormMode(norms) if norms else None))


def plan_text(
    tmp_path: Path,
    text: str,
    at: int | None = None,
    *,
    norms: str | None = None,
    name: str = "scenario.toml",
) -> Plan:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return plan_file(p, at, norms=norms)


def ids(plan: Plan, ref: str) -> list[int]:
    var, value = ref.split("::", 1)
    return [a.id for a in plan.activities if a.ref.variable == var and a.ref.value == value]


def constraint(plan: Plan, type_: str, frm: int, to: int | None) -> bool:
    return any(c.spec.type == type_ and c.frm == frm and c.to == to for c in plan.constraints)
