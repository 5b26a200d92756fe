"""Helpers for closed-loop tests: run a scenario file or inline TOML with the built-in executor."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from smtplan.app.run import RunResult, run_scenario
from smtplan.core.norms import NormMode
from smtplan.scenario.loader import load_scenario

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SCENARIOS = HERE / "scenarios"
TRIALS = ROOT / "experiments" / "trials"
DOMAINS = ROOT / "domains"


def run_file(
    path: Path | str,
    *,
    domain: Path | str | None = None,
    norms: str | None = None,
    out: Path | None = None,
    **kw: Any,
) -> RunResult:
    scenario = load_scenario(path, domain=domain)
    return run_scenario(
        scenario,
        out,
        norms=NormMode(norms) if norms else None,
        status_stream=io.StringIO(),
        timeline=out is not None,
        **kw,
    )


def run_text(tmp_path: Path, text: str, **kw: Any) -> RunResult:
    p = tmp_path / "scenario.toml"
    p.write_text(text, encoding="utf-8")
    return run_file(p, **kw)


def events(result: RunResult, *types: str) -> list[dict[str, Any]]:
    return result.executive.log.of_type(*types)


def first(result: RunResult, type_: str, activity: str) -> dict[str, Any]:
    for e in result.executive.log.events:
        if e["type"] == type_ and e.get("activity") == activity:
            return e
    raise AssertionError(f"no {type_} event for {activity}")
