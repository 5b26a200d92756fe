"""`smtplan run` and `smtplan plan` at the command line: outputs and exit statuses."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.cli import main
from tests.execution.helpers import SCENARIOS, TRIALS

DEEP = """(Domain Deep)
(Actuator A)
(SimpleOperator (Head A::a0) (RequiredState r A::a1))
(SimpleOperator (Head A::a1) (RequiredState r A::a2))
(SimpleOperator (Head A::a2) (RequiredState r A::a3))
(SimpleOperator (Head A::a3) (RequiredState r A::a4))
"""


def test_a_run_that_cannot_go_on_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    (tmp_path / "deep.ddl").write_text(DEEP)
    (tmp_path / "s.toml").write_text(
        'domain = "deep.ddl"\nhorizon = 1000\nend = 900\n'
        '[planner]\nmax_depth = 2\n[[goal]]\nactivity = "A::a0"\n'
    )
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    # one line at the operator that recursed, naming the goal with its position
    line = (
        f"{tmp_path / 'deep.ddl'}:5:1: expansion depth bound 2 reached: goal A::a0 (s.toml:7) "
        "recursed through operator A::a2 (deep.ddl:5) along A::a0 -> A::a1 -> A::a2 -> "
        "A::a3; raise [planner] max_depth if the domain really needs deeper plans"
    )
    assert err == [line]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["error"] == line


def test_run_prints_a_summary_line(capsys: pytest.CaptureFixture) -> None:
    assert main(["run", str(TRIALS / "trial1.toml")]) == 0
    out = capsys.readouterr().out.strip()
    assert out.startswith(
        "trial 1: dispatched RobotMoveTo::Bedroom, RobotInteraction::FollowMe,"
        " EscortTo::School, RobotInteraction::Welcome; 4 succeeded, 0 failed"
    )


@pytest.mark.usefixtures("corpus_dir")
def test_plan_json_on_a_metacsp_domain(capsys: pytest.CaptureFixture) -> None:
    scen = SCENARIOS.parent.parent / "planning" / "scenarios" / "simple_planner.toml"
    assert main(["plan", str(scen), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "plan" and data["optimal"] is True
    values = sorted(f"{a['variable']}::{a['value']}" for a in data["activities"])
    assert values == [
        "LaserScanner1::On()",
        "LocalizationService::Localization()",
        "Robot1::MoveTo()",
        "Robot2::MoveTo()",
    ]
    assert main(["plan", str(scen)]) == 0
    text = capsys.readouterr().out
    assert "Robot1 (actuator)" in text and "During" in text
