"""Scenarios made in code: built from the keys of a scenario file, or changed, and checked.

:func:`build_scenario` turns the keys of a scenario file, given as Python values, into a
:class:`~smtplan.scenario.model.Scenario` through the one scenario reader
(:func:`~smtplan.scenario.loader.scenario_from_data`), so a scenario made in code is checked
exactly as a file is.  :func:`replace_scenario` changes some of a scenario's keys the same
way: the scenario is written back as the keys of a file, the changes applied, and the result
read again; the fields the changes touch come from that reading, the others keep their
positions in the original file.  The public API (:mod:`smtplan.api`) and the studies
(:mod:`smtplan.app.study`) build and change their scenarios here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from smtplan.core.norms import NormMode
from smtplan.core.refs import Reading
from smtplan.ddl import load_domain
from smtplan.ddl.model import Domain
from smtplan.scenario.loader import scenario_from_data
from smtplan.scenario.model import Scenario

__all__ = ["REPLACEABLE", "ReadingsArg", "build_scenario", "replace_scenario", "scenario_data"]

ReadingsArg = Mapping[str, Sequence[Sequence[Any]]] | Iterable[Reading]


def build_scenario(
    domain: Domain | str | Path,
    *,
    horizon: int,
    tick: int = 1000,
    end: int | None = None,
    readings: ReadingsArg = (),
    facts: Sequence[str | Mapping[str, Any]] = (),
    goals: Sequence[str | Mapping[str, Any]] = (),
    norms: NormMode | str = NormMode.HARD,
    weights: Mapping[str, float] | None = None,
    schedule: Sequence[tuple[int, str, bool] | Mapping[str, Any]] = (),
    planner: Mapping[str, Any] | None = None,
    executor: Mapping[str, Any] | None = None,
    sim: Mapping[str, Any] | None = None,
    seed: int = 0,
    name: str = "scenario",
    description: str = "",
    base: str | Path = ".",
) -> Scenario:
    """Build a scenario in code, checked as a scenario file is.

    Parameters
    ----------
    domain:
        The domain, or the path of its file.
    horizon, tick, end:
        In ms, as the file's keys.
    readings:
        ``{sensor: [(ms, "Value"), (ms, "Value", expected_end), ...]}``, or :class:`Reading`
        objects.
    facts, goals:
        ``"Var::Value"``, or the file's tables as dicts (``{"activity": "Var::Value",
        "constraints": ["Deadline[0,60000]"], "at": 0}``).
    norms, weights, schedule:
        The norm mode; weights of named norms (replacing the domain's); switches
        ``(at_ms, norm, enabled)`` or ``{"at": ms, "disable": "Norm"}``.
    planner, executor, sim:
        The ``[planner]``, ``[executor]`` and ``[sim]`` tables as dicts.
    base:
        The folder that paths in the tables (traces, the world file) are relative to.

    Raises
    ------
    SmtPlanError
        For anything a scenario file could not say (the message names the key).
    """
    dom = domain if isinstance(domain, Domain) else load_domain(domain)
    data: dict[str, Any] = {
        "name": name,
        "description": description,
        "horizon": horizon,
        "tick": tick,
        "seed": seed,
        "norms": _norms_table(norms, weights or {}, schedule),
        "sensor": _sensor_tables(readings),
        "fact": [_activity_table(f) for f in facts],
        "goal": [_activity_table(g) for g in goals],
    }
    if end is not None:
        data["end"] = end
    for key, table in (("planner", planner), ("executor", executor), ("sim", sim)):
        if table is not None:
            data[key] = dict(table)
    return scenario_from_data(data, dom, base=base, name="<code>")


#: what :func:`replace_scenario` can change (the keywords of :func:`build_scenario`)
REPLACEABLE = (
    "horizon",
    "tick",
    "end",
    "readings",
    "facts",
    "goals",
    "norms",
    "weights",
    "schedule",
    "planner",
    "executor",
    "sim",
    "seed",
    "name",
    "description",
)


def replace_scenario(sc: Scenario, **changes: Any) -> Scenario:
    """A copy of ``sc`` with ``changes``, checked as a scenario file is.

    The keys are those of :func:`build_scenario`.  ``weights`` replaces the scenario's weights (the
    norms it leaves out keep the domain's); ``planner``, ``executor`` and ``sim`` are merged
    into the scenario's tables (a key given replaces that key).  What is not changed keeps
    its positions in the scenario's file.

    Raises
    ------
    TypeError
        For a key that is not one of :func:`build_scenario`'s.
    SmtPlanError
        For a value a scenario file could not have.
    """
    unknown = sorted(set(changes) - set(REPLACEABLE))
    if unknown:
        raise TypeError(
            f"replace() cannot change {', '.join(unknown)}; it changes {', '.join(REPLACEABLE)}"
        )
    data = scenario_data(sc)
    if {"norms", "weights", "schedule"} & set(changes):
        mode = changes.get("norms", sc.norms)
        weights = changes.get("weights", dict(sc.norm_weights))
        schedule = changes.get("schedule", [(e.at, e.norm, e.enabled) for e in sc.norm_events])
        data["norms"] = _norms_table(mode, weights, schedule)
    if "readings" in changes:
        data["sensor"] = _sensor_tables(changes["readings"])
    if "facts" in changes:
        data["fact"] = [_activity_table(f) for f in changes["facts"]]
    if "goals" in changes:
        data["goal"] = [_activity_table(g) for g in changes["goals"]]
    for key in ("planner", "executor", "sim"):
        if key in changes:
            data[key] = {**data.get(key, {}), **dict(changes[key])}
    for key in ("horizon", "tick", "end", "seed", "name", "description"):
        if key in changes:
            data[key] = changes[key]
    base = Path(sc.path).parent
    new = scenario_from_data(data, sc.domain, base=base, name=Path(sc.path).name)
    # the fields a change touches come from the new reading, the others keep their positions
    touched: dict[str, Any] = {}
    if "norms" in changes or "weights" in changes or "schedule" in changes:
        touched.update(norms=new.norms, norm_weights=new.norm_weights, norm_events=new.norm_events)
    if "readings" in changes:
        touched.update(sensors=new.sensors)
    if "facts" in changes:
        touched.update(facts=new.facts)
    if "goals" in changes:
        touched.update(goals=new.goals)
    settings = sc.settings
    if "planner" in changes:
        settings = new.settings
    settings = dataclasses.replace(settings, norm_weights=new.norm_weights)
    touched["settings"] = settings
    if "executor" in changes:
        touched.update(
            default_timeout_ms=new.default_timeout_ms, memory_ms=new.memory_ms, faults=new.faults
        )
    if "sim" in changes:
        touched.update(sim=new.sim)
    for key in ("horizon", "tick", "end", "seed", "name", "description"):
        if key in changes:
            touched[key] = getattr(new, key)
    if "readings" in changes:
        touched["diagnostics"] = new.diagnostics
    return dataclasses.replace(sc, **touched)


def _norms_table(
    mode: NormMode | str,
    weights: Mapping[str, float],
    schedule: Iterable[tuple[int, str, bool] | Mapping[str, Any]],
) -> dict[str, Any]:
    events = []
    for ev in schedule:
        if isinstance(ev, Mapping):
            events.append(dict(ev))
        else:
            at, norm, enabled = ev
            events.append({"at": at, ("enable" if enabled else "disable"): norm})
    table: dict[str, Any] = {"mode": str(mode), "weights": dict(weights)}
    if events:
        table["schedule"] = events
    return table


def _sensor_tables(readings: ReadingsArg) -> list[dict[str, Any]]:
    by: dict[str, list[list[Any]]] = {}
    if isinstance(readings, Mapping):
        for sensor, items in readings.items():
            by[sensor] = [list(item) for item in items]
    else:
        for r in readings:
            if not isinstance(r, Reading):
                raise TypeError(
                    "readings must be {sensor: [(ms, value), ...]} or Reading objects, "
                    f"got {type(r).__name__}"
                )
            item: list[Any] = [r.time, r.value]
            if r.expected_end is not None:
                item.append(r.expected_end)
            by.setdefault(r.sensor, []).append(item)
    return [{"name": name, "readings": items} for name, items in by.items()]


def _activity_table(item: str | Mapping[str, Any]) -> dict[str, Any]:
    return {"activity": item} if isinstance(item, str) else dict(item)


def scenario_data(sc: Scenario) -> dict[str, Any]:
    """The scenario as the keys of a file (traces as their readings), to be read again."""
    s = sc.settings
    planner: dict[str, Any] = {
        "timeout_ms": s.timeout_ms,
        "max_depth": s.max_depth,
        "explain": s.explain,
        "infer": s.infer,
        "unavailable": sorted(str(r) for r in s.unavailable),
        "shared_timelines": sorted(s.shared_timelines),
    }
    executor: dict[str, Any] = {
        "default_timeout_ms": sc.default_timeout_ms,
        "memory_ms": sc.memory_ms,
        "fault": [
            {"behaviour": str(f.behaviour), "kind": f.kind}
            | ({"times": f.times} if f.times is not None else {})
            for f in sc.faults
        ],
    }
    data: dict[str, Any] = {
        "name": sc.name,
        "description": sc.description,
        "horizon": sc.horizon,
        "tick": sc.tick,
        "seed": sc.seed,
        "norms": _norms_table(
            sc.norms, dict(sc.norm_weights), [(e.at, e.norm, e.enabled) for e in sc.norm_events]
        ),
        "sensor": [
            {
                "name": spec.name,
                "readings": [
                    [r.time, r.value, *([r.expected_end] if r.expected_end is not None else [])]
                    for r in spec.readings
                ],
            }
            for spec in sc.sensors
        ],
        "fact": [
            {"activity": str(f.ref), "constraints": [str(c) for c in f.constraints]}
            for f in sc.facts
        ],
        "goal": [
            {"activity": str(g.ref), "constraints": [str(c) for c in g.constraints], "at": g.at}
            for g in sc.goals
        ],
        "planner": planner,
        "executor": executor,
    }
    if sc.end is not None:
        data["end"] = sc.end
    if sc.sim is not None:
        table: dict[str, Any] = {
            st.key: list(st.value) if isinstance(st.value, tuple) else st.value
            for st in sc.sim.settings
        }
        if sc.sim.world is not None:
            table["world"] = str(Path(sc.sim.world).resolve())
        if sc.sim.seed is not None:
            table["seed"] = sc.sim.seed
        data["sim"] = table
    return data
