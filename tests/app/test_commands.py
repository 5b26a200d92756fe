"""The library side of ``plan`` and ``run``: requests, answers, the errors of a run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from smtplan.app import commands
from smtplan.app.commands import PlanRequest, RunFailed, RunRequest
from smtplan.app.run import RunResult
from smtplan.cli import main
from smtplan.core.errors import (
    InfeasibleError,
    PlanningError,
    ScenarioError,
    SmtPlanError,
    SourcePos,
)
from smtplan.core.norms import NormMode
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[2]
TRIAL2 = ROOT / "experiments" / "trials" / "trial2.toml"
NORMS_DDL = ROOT / "domains" / "hospital-norms.ddl"


@pytest.fixture(scope="module")
def trial2() -> Any:
    return load_scenario(TRIAL2, domain=NORMS_DDL)


def test_the_problem_is_the_scenarios_at_the_moment_mode_and_limit(trial2: Any) -> None:
    default = commands.problem_for(trial2)
    assert default == problem_at(trial2)
    asked = commands.problem_for(trial2, PlanRequest(at=2000, norms=NormMode.SOFT, timeout_ms=77))
    assert asked.now == 2000 and asked.settings.timeout_ms == 77
    assert asked.norms is NormMode.SOFT
    assert asked.settings.timeout_ms != default.settings.timeout_ms


def test_a_plain_request_is_the_plan_of_the_moment(trial2: Any) -> None:
    answer = commands.plan_scenario(trial2, PlanRequest(at=2000))
    assert answer.contrast is None
    expected = plan(problem_at(trial2, 2000))
    assert answer.to_json() == expected.to_json()
    assert answer.to_text() == expected.to_text()


def test_dropping_a_norm_answers_the_contrastive_question(trial2: Any) -> None:
    answer = commands.plan_scenario(trial2, PlanRequest(at=2000, drop=("QuietNearSleepers",)))
    assert answer.contrast is not None
    assert answer.contrast.added == ("RobotInteraction::FollowMe",)
    assert answer.to_json() == answer.contrast.to_json()
    assert answer.to_text() == f"{answer.plan.to_text()}\n\n{answer.contrast.to_text()}"


def test_the_plan_command_prints_the_answer(
    trial2: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["plan", str(TRIAL2), "--domain", str(NORMS_DDL), "--at", "2000", "--json"]
    assert main([*argv, "--harden", "QuietNearSleepers"]) == 0
    printed = json.loads(capsys.readouterr().out)
    request = PlanRequest(at=2000, harden=("QuietNearSleepers",))
    assert printed == commands.plan_scenario(trial2, request).to_json()


def _result(**summary: Any) -> RunResult:
    base = {
        "dispatched": ["A::a", "B::b"],
        "succeeded": ["A::a"],
        "failed": ["B::b"],
        "violations": 2,
        "replans": 3,
        "sim_time_ms": 12_340,
        "scenario": "trial 2",
    }
    return RunResult(executive=None, summary={**base, **summary})  # type: ignore[arg-type]


def test_the_line_that_sums_a_run_up_and_its_exit_status(trial2: Any) -> None:
    result = _result()
    assert commands.run_line(result) == (
        "trial 2: dispatched A::a, B::b; 1 succeeded, 1 failed, 2 violation(s), 3 replan(s), "
        "simulated 12.3 s"
    )
    result.out = Path("/o")
    assert commands.run_line(result).endswith("simulated 12.3 s; outputs in /o")
    assert commands.run_line(_result(dispatched=[])).startswith("trial 2: dispatched nothing;")
    assert commands.run_status(_result()) == 0
    assert commands.run_status(_result(interrupted=True)) == 130


@pytest.mark.parametrize(
    "error",
    [PlanningError("bound reached"), InfeasibleError("no schedule", pos=SourcePos("f", 1, 2))],
)
def test_a_run_that_cannot_go_on_is_a_failed_run(
    trial2: Any, monkeypatch: pytest.MonkeyPatch, error: Exception
) -> None:
    def stopped(*args: Any, **kwargs: Any) -> RunResult:
        raise error

    monkeypatch.setattr("smtplan.app.run.run_scenario", stopped)
    with pytest.raises(RunFailed) as failed:
        commands.run_request(trial2)
    assert failed.value.exit_status == 1
    assert str(failed.value) == str(error) and failed.value.__cause__ is error


def test_bad_input_met_during_a_run_stays_bad_input(
    trial2: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    def bad(*args: Any, **kwargs: Any) -> RunResult:
        raise ScenarioError("no such trace", SourcePos("s.toml", 3, 1))

    monkeypatch.setattr("smtplan.app.run.run_scenario", bad)
    with pytest.raises(ScenarioError, match=r"^s\.toml:3:1: no such trace$"):
        commands.run_request(trial2)


def test_the_request_reaches_the_run(trial2: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    seen: dict[str, Any] = {}

    def record(scenario: Any, out: Any, **kwargs: Any) -> RunResult:
        seen.update(kwargs, out=out)
        return _result()

    monkeypatch.setattr("smtplan.app.run.run_scenario", record)
    request = RunRequest(
        out="o", sensors="keyboard", sim=True, norms=NormMode.OFF, seed=4, realtime=True, end=9
    )
    commands.run_request(trial2, request)
    assert seen == {
        "out": "o",
        "view": None,
        "domain": None,
        "sensors": "keyboard",
        "executor": None,
        "sim": True,
        "norms": NormMode.OFF,
        "seed": 4,
        "realtime": True,
        "end": 9,
        "on_warning": None,
        "stop": None,
        "status_stream": None,
    }


def test_a_live_view_needs_a_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    with pytest.raises(SmtPlanError) as err:
        commands.run_request(load_scenario(TRIAL2), RunRequest(view=True, sim=True))
    assert str(err.value) == (
        "--view needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set"
    )


def test_planning_imports_none_of_the_runs_wiring() -> None:
    # `smtplan plan` is a whole process per call: it loads the planner, not the executive
    script = (
        "import sys, smtplan.app.commands; "
        "print(sorted(m for m in sys.modules if m.startswith(('smtplan.app.run', "
        "'smtplan.execution', 'smtplan.sim', 'smtplan.viz', 'matplotlib', 'pymunk'))))"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.stdout.strip() == "[]", out.stderr


_LIBRARIES_OF_A_RUN = ("matplotlib", "pymunk")


def test_a_whole_plan_process_loads_neither_matplotlib_nor_pymunk() -> None:
    # the process `smtplan plan` is, from start to exit: its modules at exit, and every module
    # Python reports importing (-X importtime lists each import on stderr)
    argv = ["plan", str(TRIAL2), "--at", "10000", "--json"]
    script = (
        "import atexit, json, runpy, sys\n"
        "atexit.register(lambda: print('MODULES', json.dumps(sorted({m.split('.')[0] "
        "for m in sys.modules})), file=sys.stderr))\n"
        f"sys.argv = ['smtplan', *{argv!r}]\n"
        "runpy.run_module('smtplan', run_name='__main__')\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["status"] == "plan"
    (line,) = [x for x in out.stderr.splitlines() if x.startswith("MODULES ")]
    loaded = set(json.loads(line.removeprefix("MODULES ")))
    assert "z3" in loaded  # the check sees the planner's own libraries
    assert loaded.isdisjoint(_LIBRARIES_OF_A_RUN), sorted(loaded & set(_LIBRARIES_OF_A_RUN))

    timed = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "smtplan", *argv],
        capture_output=True,
        text=True,
    )
    assert timed.returncode == 0, timed.stderr
    imported = {
        row.rsplit("|", 1)[-1].strip().split(".")[0]
        for row in timed.stderr.splitlines()
        if row.startswith("import time:") and "|" in row
    }
    assert "z3" in imported
    assert imported.isdisjoint(_LIBRARIES_OF_A_RUN), sorted(imported & set(_LIBRARIES_OF_A_RUN))
