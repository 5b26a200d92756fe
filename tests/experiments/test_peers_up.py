"""The unified-planning side of the peers benchmark, run as the benchmark runs it: its worker
(``peers_up.py``, started by its path) in an interpreter with unified-planning, up-aries and
up-tamer, which the ``test`` extra installs (``SMTPLAN_UP_PYTHON`` names another one).

Each engine's plan passes UP's own validator, tells the skipping child to follow, and obeys the
sleeping-roommate norm (the spoken message needs a quiet room); an engine that minimises costs
speaks where it may, the display costing more.  What the worker cannot solve ends it with one
line and exit code 2, which the benchmark reports as the engine's error.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from smtplan.app.bench.peers import UP_WORKER, _up_available, problems, run_worker, up_side

ROOT = Path(__file__).resolve().parent.parent.parent
ENGINES = ("aries", "tamer")


@pytest.fixture(scope="module")
def python() -> str:
    python = os.environ.get("SMTPLAN_UP_PYTHON") or sys.executable
    if not _up_available(python):
        pytest.skip(
            f"unified-planning (with up-aries, up-tamer) is not importable by {python}: "
            "the test extra installs it (pip install -e '.[test]')"
        )
    return python


@pytest.fixture(scope="module")
def cases(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    tmp = tmp_path_factory.mktemp("peers-up")
    return {str(pr["name"]): pr for pr in problems(ROOT, False, tmp, 10_000)}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("name", ["trial 1", "trial 2", "K=2 B=2"])
def test_each_engine_plans_validly_and_keeps_the_norm(
    python: str, cases: dict[str, dict[str, Any]], name: str, engine: str
) -> None:
    case = cases[name]
    res, _, err = run_worker(python, case["situation"], engine, 1, 30.0, warm_s=None)
    assert res is not None, err
    assert res["engine"] == engine and len(res["solve_s"]) == 1
    (run,) = res["runs"]
    assert run["status"] in ("SOLVED_SATISFICING", "SOLVED_OPTIMALLY")
    assert run["valid"] is True and run["norm_ok"] is True
    if case["sleeping"]:
        assert run["behaviour"] == "display_follow_me"
    elif res["costs"]:
        assert run["behaviour"] == "say_follow_me"
    else:
        assert run["behaviour"] in ("say_follow_me", "display_follow_me")


def test_an_engine_s_side_times_it_in_process_and_as_whole_processes(
    python: str, cases: dict[str, dict[str, Any]]
) -> None:
    side = up_side(python, cases["trial 2"]["situation"], "tamer", 2, 1, 30.0)
    assert "error" not in side, side
    assert side["solved"] and side["valid"] and side["norm_ok"]
    assert len(side["solve_all_ms"]) == 2 and side["solve_ms"] > 0
    assert len(side["whole_all_s"]) == 1 and side["whole_s"] > side["import_s"] > 0
    # the warm-up solves, the two timed ones and the whole process's
    assert set(side["behaviours"]) == {"display_follow_me"} and len(side["behaviours"]) >= 4
    assert side["distinct_plans"] == 1


def test_an_engine_that_does_not_exist_is_the_engine_s_error(
    python: str, cases: dict[str, dict[str, Any]]
) -> None:
    side = up_side(python, cases["trial 2"]["situation"], "nosuch", 1, 1, 30.0)
    assert side["engine"] == "nosuch"
    assert set(side) == {"engine", "error"}
    assert ": unified-planning has no planner 'nosuch' (it has: tamer, aries" in side["error"]


def test_an_engine_that_is_no_planner_is_the_engine_s_error(
    python: str, cases: dict[str, dict[str, Any]]
) -> None:
    side = up_side(python, cases["trial 2"]["situation"], "sequential_plan_validator", 1, 1, 30.0)
    assert "has no planner 'sequential_plan_validator'" in side["error"]


def _worker(python: str, path: Path, engine: str = "aries") -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [python, str(UP_WORKER), str(path), engine, "--repeats", "1", "--no-warm"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


BAD_SITUATIONS = [
    ("bad.json", '{"name": ', "{path}:1:10: Expecting value"),
    ("list.json", "[1, 2]", "{path}: a situation is a JSON object"),
    (
        "empty.json",
        "{}",
        "{path}: the situation lacks what the problem needs: KeyError('description')",
    ),
    ("latin1.json", b"\xff\xfe{", None),  # not UTF-8: one line, whatever the decoder says
]


@pytest.mark.parametrize(("file", "text", "line"), BAD_SITUATIONS)
def test_a_situation_the_worker_cannot_solve_ends_it_with_one_line(
    python: str, tmp_path: Path, file: str, text: str | bytes, line: str | None
) -> None:
    path = tmp_path / file
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    out = _worker(python, path)
    assert out.returncode == 2 and out.stdout == ""
    lines = out.stderr.splitlines()
    assert len(lines) == 1, out.stderr
    if line is not None:
        assert lines[0] == line.format(path=path)
    else:
        assert lines[0].startswith(f"{path}: ")


def test_a_missing_situation_file_ends_the_worker_with_one_line(
    python: str, tmp_path: Path
) -> None:
    path = tmp_path / "nowhere.json"
    out = _worker(python, path)
    assert out.returncode == 2
    assert out.stderr.splitlines() == [
        f"{path}: [Errno 2] No such file or directory: {str(path)!r}"
    ]


def test_the_worker_prints_one_json_line(python: str, tmp_path: Path, cases: dict) -> None:
    path = tmp_path / "trial2.json"
    path.write_text(json.dumps(cases["trial 2"]["situation"]))
    out = _worker(python, path, "tamer")
    assert out.returncode == 0, out.stderr
    (line,) = out.stdout.splitlines()
    res = json.loads(line)
    assert res["engine"] == "tamer" and res["warm_solves"] == 0 and len(res["runs"]) == 1
