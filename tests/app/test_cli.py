"""The command line tells the truth: each case with its exact output and exit status.

Option values checked at the command line (one line each), errors as JSON with ``--json``,
the planned moment and the moot goals said, a norm mode that changes nothing said, ``--at``
outside the scenario refused, one true line for each reason ``--view`` cannot open, complete
run outputs whatever stops the run, the keyboard mode's live status, progress that suits a
log, the registration of subcommands, and docs/cli.md naming every flag of every command.
"""

from __future__ import annotations

import argparse
import ast
import io
import json
import os
import re
from pathlib import Path
from typing import Any

import pytest

from smtplan import cli
from smtplan.app.progress import Progress
from smtplan.app.run import run_scenario
from smtplan.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[2]
TRIAL2 = ROOT / "experiments" / "trials" / "trial2.toml"
HOSPITAL = ROOT / "domains" / "hospital.ddl"


def _main(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = cli.main(argv)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# -- option values -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (
            ["plan", "T", "--at", "-5"],
            "smtplan plan: argument --at: must be a time in the scenario, 0 ms or later, got -5",
        ),
        (["plan", "T", "--at", "x"], "smtplan plan: argument --at: must be an integer, got 'x'"),
        (
            ["plan", "T", "--timeout", "0"],
            "smtplan plan: argument --timeout: must be 1 or more, got 0",
        ),
        (
            ["plan", "T", "--norms", "loud"],
            "smtplan plan: argument --norms: invalid choice: 'loud' (choose from 'hard', 'soft', "
            "'off')",
        ),
        (
            ["run", "T", "--seed", "-1"],
            "smtplan run: argument --seed: must be from 0 to 4294967295, got -1",
        ),
        (["run", "T", "--end", "-1"], "smtplan run: argument --end: must be 0 or more, got -1"),
        (["run", "a\0b"], "smtplan run: argument SCENARIO.toml: is not a usable path: 'a\\x00b'"),
        (["run", "T", "--out", ""], "smtplan run: argument --out: must not be empty"),
        (
            ["study", "S", "--workers", "0"],
            "smtplan study: argument --workers: must be 1 or more, got 0",
        ),
        (
            ["study", "S", "--scheduler", "localhost:8786"],
            "smtplan study: argument --scheduler: must be an address such as tcp://HOST:8786, "
            "got 'localhost:8786'",
        ),
        (
            ["study", "S", "--pool", "threads"],
            "smtplan study: argument --pool: invalid choice: 'threads' (choose from 'dask', "
            "'processes', 'serial')",
        ),
        (
            ["experiments", "--study", "-1"],
            "smtplan experiments: argument --study: must be 0 or more, got -1",
        ),
        (
            ["experiments", "--workers", "0"],
            "smtplan experiments: argument --workers: must be 1 or more, got 0",
        ),
        (["plan"], "smtplan plan: the following arguments are required: SCENARIO.toml"),
        (
            ["bench", "nope"],
            "smtplan: no benchmark 'nope'; the benchmarks: temporal, chain, planner, inference, "
            "closed_loop, sim, scaling, peers, ros, study",
        ),
    ],
)
def test_every_option_value_is_checked_in_one_line(
    argv: list[str], line: str, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [str(TRIAL2) if a == "T" else a for a in argv]
    assert _main(argv, capsys) == (2, "", line + "\n")


def test_errors_are_json_on_stdout_with_json(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = _main(["plan", str(TRIAL2), "--at", "700000", "--json"], capsys)
    line = "smtplan: --at 700000 is outside the scenario's time, 0 to its horizon 600000 ms"
    assert (status, err) == (2, line + "\n")
    assert json.loads(out) == {
        "error": {
            "message": "--at 700000 is outside the scenario's time, 0 to its horizon 600000 ms",
            "file": None,
            "line": None,
            "col": None,
            "exit_status": 2,
            "text": line,
        }
    }
    # an error with a position, and a command line that does not parse
    status, out, err = _main(["check", str(ROOT / "pyproject.toml"), "--json"], capsys)
    data = json.loads(out)["error"]
    assert status == 2 and err == data["text"] + "\n"
    assert (data["file"], data["line"], data["col"]) == (str(ROOT / "pyproject.toml"), 1, 1)
    status, out, err = _main(["plan", str(TRIAL2), "--json", "--at", "x"], capsys)
    assert status == 2 and json.loads(out)["error"]["text"] == err.strip()


# -- plan says what it planned -----------------------------------------------------------------


def test_plan_says_the_default_moment_and_the_moot_goals(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, out, err = _main(["plan", str(TRIAL2)], capsys)
    assert status == 0 and out.startswith("status: plan   now: 45000 ms")
    assert err.splitlines() == [
        "note: planned at 45000 ms, the time of the last reading (the default moment; --at MS "
        "plans another)",
        "note: at 45000 ms these goals are moot, their context having ended: "
        "RobotInteraction::DisplayFollowMe (ChildState::SkippingSchool ended by 20000 ms)",
    ]
    status, out, err = _main(["plan", str(TRIAL2), "--at", "2000"], capsys)
    assert (status, err) == (0, "")
    assert "DisplayFollowMe" in out


def test_a_norm_mode_that_changes_nothing_is_said(capsys: pytest.CaptureFixture[str]) -> None:
    warning = (
        f"{TRIAL2.parent}/../../domains/hospital.ddl:8:1: warning: domain Hospital declares no "
        "SocialNorm, so the norm mode off changes nothing (a norm written into its operators "
        "applies in every mode)"
    )
    status, out, err = _main(["plan", str(TRIAL2), "--at", "2000", "--norms", "off"], capsys)
    assert status == 0 and err.splitlines() == [warning]
    assert "DisplayFollowMe" in out  # the norm inside the operators still applies
    status, out, err = _main(["run", str(TRIAL2), "--norms", "off", "--end", "2000"], capsys)
    assert status == 0 and err.splitlines() == [warning]
    norms = ROOT / "domains" / "hospital-norms.ddl"
    argv = ["plan", str(TRIAL2), "--at", "2000", "--norms", "off", "--domain", str(norms)]
    assert _main(argv, capsys)[2] == ""


# -- --view: one true line for each reason -----------------------------------------------------


@pytest.mark.parametrize(
    ("env", "backend", "argv", "line"),
    [
        (
            {"DISPLAY": ":0"},
            "tkagg",
            [],
            "smtplan: --view shows the simulated world: use it with --sim",
        ),
        (
            {},
            "agg",
            ["--sim"],
            "smtplan: --view needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set",
        ),
        (
            {"DISPLAY": ":99"},
            "agg",
            ["--sim"],
            "smtplan: --view cannot open a window: no display answers at ':99'",
        ),
        (
            {"DISPLAY": ":0", "MPLBACKEND": "agg"},
            "agg",
            ["--sim"],
            "smtplan: --view needs a window, and MPLBACKEND='agg' draws into files only",
        ),
    ],
)
def test_view_says_in_one_line_why_it_cannot_open(
    env: dict[str, str],
    backend: str,
    argv: list[str],
    line: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    for key in ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND"):
        monkeypatch.delenv(key, raising=False)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    monkeypatch.setattr("sys.platform", "linux")
    monkeypatch.setattr("matplotlib.get_backend", lambda: backend)
    out = tmp_path / "out"
    status, stdout, err = _main(["run", str(TRIAL2), "--view", "--out", str(out), *argv], capsys)
    assert (status, stdout, err) == (2, "", line + "\n")
    assert not out.exists()  # the run never started


# -- a run's outputs, whatever ends it ---------------------------------------------------------


def _outputs(out: Path) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    events = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    return events, json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize(
    ("text", "argv", "line"),
    [
        # the scenario's domain cannot be read, the world refuses the [sim] table, the TOML
        # does not parse (the readers' messages are theirs: here, that the run leaves its
        # outputs and says why in one line), and an --end after the horizon
        ('domain = "nowhere.ddl"\nhorizon = 1000\n', [], None),
        ('domain = "{hospital}"\nhorizon = 1000\n[sim]\nbroken = ["teleport"]\n', ["--sim"], None),
        ('domain = "{hospital}"\nhorizon = [\n', [], None),
        (
            'domain = "{hospital}"\nhorizon = 1000\n',
            ["--end", "5000"],
            "smtplan: end 5000 is outside the scenario's time, 0 to its horizon 1000 ms",
        ),
    ],
)
def test_a_run_that_cannot_start_leaves_complete_outputs(
    text: str,
    argv: list[str],
    line: str | None,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("s.toml").write_text(text.format(hospital=HOSPITAL))
    status, out, err = _main(["run", "s.toml", "--out", "o", *argv], capsys)
    assert (status, out) == (2, "")
    events, summary = _outputs(tmp_path / "o")
    (printed,) = err.splitlines()
    assert printed == (line or summary["error"])
    if line is None:
        assert printed.startswith("s.toml:")
    assert events[-1]["type"] == "error" and events[-1]["text"] == summary["error"]
    assert summary["state"] == "failed" and summary["dispatched"] == []
    assert summary["scenario"] == "s" and summary["interrupted"] is False


def test_a_run_into_a_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "o").write_text("")
    status, _, err = _main(["run", str(TRIAL2), "--out", str(tmp_path / "o")], capsys)
    assert (status, err) == (2, f"smtplan: the output folder {tmp_path / 'o'} is a file\n")


def test_a_finished_run_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _main(["run", str(TRIAL2), "--out", str(tmp_path), "--end", "3000"], capsys)
    assert status == 0 and out.startswith("trial 2: dispatched RobotMoveTo::Bedroom;")
    _, summary = _outputs(tmp_path)
    assert summary["state"] == "finished" and summary["sim_time_ms"] == 3000
    assert not (tmp_path / ".summary.json.tmp").exists()


# -- the keyboard mode's live status -----------------------------------------------------------


def test_the_keyboard_mode_shows_what_the_run_does(tmp_path: Path) -> None:
    scenario = tmp_path / "kb.toml"
    scenario.write_text(f'domain = "{HOSPITAL}"\nhorizon = 600000\ntick = 1000\nend = 6000\n')
    r, w = os.pipe()
    os.write(w, b"1n")
    os.close(w)
    status = io.StringIO()
    with os.fdopen(r, "rb") as stream:
        run_scenario(
            load_scenario(scenario),
            sensors="keyboard",
            keyboard_stream=stream,
            status_stream=status,
            timeline=False,
        )
    now = "ChildLocation=Bedroom OtherChild=None"
    assert status.getvalue().splitlines() == [
        "keys: 1 Bedroom  2 Corridor  3 School  s Sleeping  n None  q quit  (one reading per "
        "sensor per tick: the last key wins)",
        f"t=0.0 s | {now} | next: nothing | robot: idle | violations: 0",
        f"t=1.0 s | {now} | next: RobotInteraction::FollowMe from 2.5 s | robot: "
        "RobotMoveTo::Bedroom | violations: 0",
        f"t=3.0 s | {now} | next: RobotInteraction::FollowMe from 3.0 s | robot: idle | "
        "violations: 0",
        f"t=4.0 s | {now} | next: nothing | robot: RobotInteraction::FollowMe | violations: 0",
        f"t=6.0 s | {now} | next: nothing | robot: idle | violations: 0",
    ]


def test_readings_out_of_order_are_sorted_with_a_warning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = tmp_path / "order.toml"
    scenario.write_text(
        f'domain = "{HOSPITAL}"\nhorizon = 60000\n\n[[sensor]]\nname = "ChildLocation"\n'
        'readings = [[5000, "Corridor"], [0, "Bedroom"], [3000, "School"]]\n'
    )
    status, out, err = _main(["plan", str(scenario), "--at", "6000", "--json"], capsys)
    assert status == 0
    assert err.splitlines()[0] == (
        f"{scenario}:6:33: warning: the reading of ChildLocation at 0 ms comes after the "
        "reading at 5000 ms (line 6, column 13) in the file; readings are sorted by time"
    )
    starts = [a["start"][0] for a in json.loads(out)["activities"] if a["origin"] == "observed"]
    assert starts == [0, 3000, 5000]


def test_what_a_run_leaves_out_of_the_scenario_is_said(tmp_path: Path) -> None:
    scenario = tmp_path / "unused.toml"
    scenario.write_text(
        f'domain = "{HOSPITAL}"\nhorizon = 600000\nend = 2000\n\n'
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"]]\n\n'
        '[[executor.fault]]\nbehaviour = "RobotMoveTo::Bedroom"\nkind = "fail"\n'
    )
    sc = load_scenario(scenario)
    r, w = os.pipe()
    os.write(w, b"q")
    os.close(w)
    lines: list[str] = []
    with os.fdopen(r, "rb") as stream:
        result = run_scenario(
            sc,
            sensors="keyboard",
            keyboard_stream=stream,
            status_stream=io.StringIO(),
            timeline=False,
            on_warning=lines.append,
        )
    keyboard = (
        f"{scenario}:5:1: warning: the scenario's scripted readings are not used with "
        "--sensors keyboard: the keys are the readings"
    )
    assert lines == [keyboard]
    assert [e["text"] for e in result.events if e["type"] == "warning"] == [keyboard]
    lines.clear()
    run_scenario(sc, sim=True, end=1000, timeline=False, on_warning=lines.append)
    assert lines == [
        f"{scenario}:10:1: warning: [[executor.fault]] is not used with --sim: the simulated "
        "world carries out the behaviours"
    ]
    lines.clear()
    run_scenario(sc, end=1000, timeline=False, on_warning=lines.append)
    assert lines == []  # scripted, without the world: every part is used


# -- progress ----------------------------------------------------------------------------------


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_off_a_terminal_is_a_line_every_few_seconds() -> None:
    clock, log = _Clock(), io.StringIO()
    bar = Progress(5, log, label="runs", every_s=5.0, clock=clock)
    for dt in (1, 1, 4, 1):  # at 1, 2, 6, 7 s
        clock.t += dt
        bar.advance()
    clock.t += 1
    bar.advance(note="1 failed")
    bar.finish(note="1 failed")
    assert "\r" not in log.getvalue()
    assert log.getvalue() == "3/5 runs  6 s\n5/5 runs, 1 failed  8 s\n"


def test_progress_on_a_terminal_is_a_bar_rewritten_in_place() -> None:
    clock, tty = _Clock(), _Terminal()
    bar = Progress(2, tty, clock=clock)
    clock.t += 3
    bar.advance()
    clock.t += 3
    bar.advance()
    bar.finish()
    half, full = "#" * 15 + "." * 15, "#" * 30
    assert tty.getvalue() == (
        f"\r[{half}] 1/2 runs  3 s\r[{full}] 2/2 runs  6 s\r[{full}] 2/2 runs  6 s\n"
    )
    quiet = Progress(2, None)
    quiet.advance()
    quiet.finish()


# -- the command line's structure --------------------------------------------------------------


def test_the_command_line_goes_through_the_api() -> None:
    tree = ast.parse((ROOT / "smtplan" / "cli.py").read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("smtplan"):
            imported |= {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            imported |= {a.name for a in node.names if a.name.startswith("smtplan")}
    # the ROS commands are a layer of their own (smtplan.ros, over the application)
    assert imported == {
        "smtplan.__version__",
        "smtplan.api",
        "smtplan.core.errors.SmtPlanError",
        "smtplan.ros.commands.add_commands",
    }


def test_another_module_adds_a_subcommand_with_one_function(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def hello(args: argparse.Namespace) -> int:
        print(f"hello {args.name} {args.times}")
        return 3

    def add_commands(sub: cli.Subcommands) -> None:
        p = sub.add_parser("hello", help="say hello")
        p.add_argument("name", type=cli.path_arg)
        p.add_argument("--times", type=cli.positive, default=1)
        p.set_defaults(func=hello)

    monkeypatch.setattr(cli, "COMMANDS", (*cli.COMMANDS, add_commands))
    assert _main(["hello", "you", "--times", "2"], capsys) == (3, "hello you 2\n", "")
    assert _main(["hello", "you", "--times", "0"], capsys) == (
        2,
        "",
        "smtplan hello: argument --times: must be 1 or more, got 0\n",
    )


def _flags() -> dict[str, list[str]]:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = {}
    for name, p in sub.choices.items():
        out[name] = [
            s for a in p._actions for s in a.option_strings if s not in ("-h", "--help")
        ] + [a.metavar for a in p._actions if not a.option_strings and a.metavar]
    return out


def test_docs_cli_describes_every_flag_of_every_command() -> None:
    text = (ROOT / "docs" / "cli.md").read_text()
    sections = dict(re.findall(r"^## `smtplan ([\w-]+)[^`]*`\n(.*?)(?=^## |\Z)", text, re.S | re.M))
    for command, flags in _flags().items():
        assert command in sections, command
        table = sections[command]
        for flag in flags:
            assert re.search(rf"^\| `{re.escape(flag)}[ `\\]", table, re.M), (command, flag)


# -- an obligation on a context inferred from a later reading ------------------------------------

_LATE_CONTEXT_DOMAIN = """(Domain R)
(Sensor S (Values v w))
(ContextVariable C (Values c))
(Actuator A0 (Values a0v0))
(Operator (Head C::c) (RequiredState req1 S::v) (Constraint During(Head, req1)))
(SocialNorm N (Context C::c) (Obliged A0::a0v0) (Constraint During(Obliged, Context)) (Weight 3))
(Operator (Head A0::a0v0) (Constraint Duration[1000, 5000](Head)))
"""


@pytest.mark.parametrize("norms", ["hard", "soft", "off"])
@pytest.mark.parametrize("at", [30000, 45000])
def test_an_obligation_on_a_context_of_a_later_reading_plans(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], norms: str, at: int
) -> None:
    # regression: Z3 failed with "unknown constant" when a norm's Context was inferred from a
    # reading (40 s) after or before the moment planned, with or without --harden
    (tmp_path / "d.ddl").write_text(_LATE_CONTEXT_DOMAIN)
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'domain = "d.ddl"\nhorizon = 100000\n\n[[sensor]]\nname = "S"\nreadings = [[40000, "v"]]\n'
    )
    args = ["plan", str(scenario), "--at", str(at), "--norms", norms, "--json"]
    status, out, err = _main(args, capsys)
    assert (status, err) == (0, "")
    planned = [a["value"] for a in json.loads(out)["activities"] if a["origin"] == "planned"]
    # the obligation is due once the context is inferred (after the reading), except under off
    assert planned == (["a0v0"] if at > 40000 and norms != "off" else [])
    status, out, err = _main([*args[:-1], "--harden", "N"], capsys)
    assert status == 0 and "With N hard:" in out
