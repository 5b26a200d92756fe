"""Apply a run's settings (``norms``, ``seed``, ``weights.NORM``, ...) to a study's base
scenario: what the scenario becomes, and how the run is started."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smtplan.app.scenarios import replace_scenario, scenario_data
from smtplan.core.errors import ScenarioError
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.core.words import echo
from smtplan.ddl.model import CostDecl
from smtplan.scenario.model import Scenario
from smtplan.scenario.simtable import sim_table_from

__all__ = ["RunOptions", "apply_settings"]


@dataclass(frozen=True)
class RunOptions:
    """How a run starts: its norm mode, the world's seed and overrides, its end."""

    norms: NormMode | None = None
    seed: int | None = None
    sim: dict[str, Any] = field(default_factory=dict)
    end: int | None = None


def apply_settings(base: Scenario, values: Mapping[str, Any]) -> tuple[Scenario, RunOptions]:
    """The scenario and run options of one run.

    Raises
    ------
    ScenarioError
        A value the scenario cannot take (without a position: the caller places it).
    """
    sc = base
    norms: NormMode | None = None
    seed: int | None = None
    end: int | None = None
    sim: dict[str, Any] = {}
    weights: dict[str, Any] = {}
    costs: dict[ActivityRef, Any] = {}
    readings: dict[str, Any] = {}
    planner: dict[str, Any] = {}
    for key, value in values.items():
        prefix, _, name = key.partition(".")
        if key == "norms":
            norms = NormMode(value)
        elif key == "seed":
            seed = value
        elif key == "end":
            end = value
        elif prefix == "sim":
            sim[name] = value
        elif prefix == "weights":
            weights[name] = value
        elif prefix == "costs":
            costs[ActivityRef.parse(name)] = value
        elif prefix == "readings":
            readings[name] = value
        elif prefix == "planner":
            planner[name] = value
        else:
            raise ScenarioError(f"unknown setting {echo(key)}")
    if end is not None and not 0 <= end <= base.horizon:
        raise ScenarioError(f"end must be between 0 and the horizon ({base.horizon} ms)")
    changes: dict[str, Any] = {}
    if weights:
        changes["weights"] = {**dict(base.norm_weights), **weights}
    if readings:
        current = {
            s["name"]: s["readings"]
            for s in scenario_data(base)["sensor"]
            if s["name"] not in readings
        }
        changes["readings"] = {**current, **readings}
    if planner:
        changes["planner"] = planner
    if changes:
        sc = replace_scenario(sc, **changes)
    if costs:
        for cost in costs.values():
            if not isinstance(cost, int) or isinstance(cost, bool) or cost < 0:
                raise ScenarioError(f"a cost must be a non-negative integer, got {echo(cost)}")
        kept = tuple(c for c in sc.domain.costs if c.ref not in costs)
        new = tuple(CostDecl(ref, costs[ref]) for ref in sorted(costs, key=str))
        sc = dataclasses.replace(sc, domain=dataclasses.replace(sc.domain, costs=kept + new))
    if sim:
        sim_table_from(sim, Path(base.path).parent)  # checks the values (the world is built later)
    return sc, RunOptions(norms, seed, sim, end)
