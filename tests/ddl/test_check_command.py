"""``smtplan check``: summaries of good domains, one-line errors for bad ones."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from smtplan.cli import main
from smtplan.ddl import load_domain
from smtplan.ddl.summary import summary_dict, summary_text
from tests.ddl.cases import DOMAINS, HOSPITAL_DOMAINS, DomainCounts

BAD = "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Head R::a)\n (Constraint Durration(Head)))\n"


@pytest.mark.parametrize("case", HOSPITAL_DOMAINS, ids=lambda c: c.file)
def test_check_hospital_domain_exits_0(
    case: DomainCounts, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["check", str(DOMAINS / case.file)]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert out.splitlines()[0] == (
        f"domain {case.name} ({DOMAINS / case.file}): {case.operators} operators, "
        f"{case.requirements} requirements, {case.constraints} constraints, "
        f"{case.resources} resources, {2 if 'norms' in case.file else 0} norms"
    )
    assert "sensors:\n  ChildLocation: Bedroom, Corridor, School\n" in out


@pytest.mark.parametrize("case", HOSPITAL_DOMAINS, ids=lambda c: c.file)
def test_check_json(case: DomainCounts, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(DOMAINS / case.file), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["name"] == case.name
    assert data["counts"]["operators"] == case.operators == len(data["operators"])
    assert data["counts"]["requirements"] == case.requirements
    assert data["counts"]["constraints"] == case.constraints
    assert sum(op["constraints"] for op in data["operators"]) == case.constraints
    assert [v["name"] for v in data["variables"]["context"]] == ["ChildState", "SocialContext"]
    assert data["variables"]["undeclared"] == []
    assert data["warnings"] == []


def test_json_summary_of_the_norms_domain() -> None:
    data = summary_dict(load_domain(DOMAINS / "hospital-norms.ddl"))
    assert data["norms"] == [
        {
            "name": "QuietNearSleepers",
            "context": "SocialContext::Silent",
            "scope": "ChildLocation::Bedroom",
            "forbidden": ["(Modality Sound)"],
            "obliged": [],
            "constraints": [],
            "weight": 10,
            "hard": False,
            "line": 36,
        },
        {
            "name": "WelcomeAtSchool",
            "context": "ChildState::InTheSchool",
            "scope": None,
            "forbidden": [],
            "obliged": ["RobotInteraction::Welcome"],
            "constraints": ["During(Obliged,Context)"],
            "weight": None,
            "hard": True,
            "line": 43,
        },
    ]
    assert data["costs"] == [{"value": "RobotInteraction::DisplayFollowMe", "cost": 3, "line": 34}]
    assert data["properties"][0] == {
        "value": "RobotInteraction::FollowMe",
        "attributes": {"Modality": "Sound"},
        "line": 30,
    }
    assert data["operators"][6] == {
        "index": 6,
        "kind": "Operator",
        "head": "RobotInteraction::FollowMe",
        "requirements": 2,
        "effects": 0,
        "constraints": 3,
        "resources": 0,
        "line": 95,
    }
    text = summary_text(load_domain(DOMAINS / "hospital-norms.ddl"))
    assert (
        "  QuietNearSleepers (soft, weight 10): context SocialContext::Silent; "
        "scope ChildLocation::Bedroom; forbids (Modality Sound)"
    ) in text.splitlines()


def test_summary_lists_undeclared_variables_warnings_and_ignored() -> None:
    from smtplan.ddl import parse_domain

    domain = parse_domain(
        "(Domain D)\n(Controllable X)\n(SimpleOperator (Head Robot::Go()) "
        "(RequiredResource arm(1)))\n(Resource arm 1)\n",
        "d.ddl",
    )
    data = summary_dict(domain)
    assert data["variables"]["undeclared"] == [
        {"name": "Robot", "values": ["Go()"], "declared_values": False, "line": None}
    ]
    assert data["ignored"] == [{"keyword": "Controllable", "line": 2}]
    assert [w["severity"] for w in data["warnings"]] == ["note", "warning"]
    json.dumps(data)  # JSON-able
    text = summary_text(domain)
    assert "undeclared variables:\n  Robot: Go() (values as used; none declared)" in text
    assert "ignored: Controllable (line 2)" in text


def test_check_bad_file_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.ddl"
    path.write_text(BAD)
    assert main(["check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == f"{path}:5:14: unknown relation type 'Durration'; did you mean 'Duration'?\n"


def test_check_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(tmp_path / "none.ddl")]) == 2
    assert capsys.readouterr().err == (f"smtplan: no such domain file: {tmp_path / 'none.ddl'}\n")


def test_check_through_a_real_process_has_no_traceback(tmp_path: Path) -> None:
    path = tmp_path / "bad.ddl"
    path.write_text(BAD)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.run(
        [sys.executable, "-m", "smtplan", "check", str(path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert (
        proc.stderr == f"{path}:5:14: unknown relation type 'Durration'; did you mean 'Duration'?\n"
    )


def test_check_reports_warnings_on_stderr_and_still_exits_0(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "w.ddl"
    path.write_text(
        "(Domain D)\n(Controllable X)\n(SimpleOperator (Head Robot::Go()) "
        "(RequiredResource arm(1)))\n(Resource arm 1)\n"
    )
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert len(lines) == 2
    assert all(line.startswith(f"{path}:") for line in lines)
    assert any("Controllable" in line for line in lines)
    assert any("Robot" in line for line in lines)
    assert "Traceback" not in err
    assert "undeclared variables" in out
