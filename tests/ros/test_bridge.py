"""What a goal's actionlib result tells the executive, the latency record, the timelines the
node publishes (no ROS needed)."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.execution.interfaces import FeedbackStatus
from smtplan.ros.bridge import Input, InputKind, Latency, result_feedback
from smtplan.ros.planner_node import timelines_json

OK, FAILED = FeedbackStatus.SUCCEEDED, FeedbackStatus.FAILED


@pytest.mark.parametrize(
    ("status", "cancelled", "reason", "expected"),
    [
        ("SUCCEEDED", False, "", (OK, "")),
        ("SUCCEEDED", True, "", (OK, "")),
        ("ABORTED", False, "stuck", (FAILED, "aborted by /move_base: stuck")),
        ("REJECTED", False, "", (FAILED, "rejected by /move_base")),
        ("PREEMPTED", True, "cancelled", None),
        ("RECALLED", True, "", None),
        ("PREEMPTED", False, "", (FAILED, "pre-empted by the robot")),
        ("LOST", False, "", (FAILED, "the action server lost the goal")),
    ],
)
def test_results_as_feedback(
    status: str, cancelled: bool, reason: str, expected: tuple[FeedbackStatus, str] | None
) -> None:
    assert result_feedback(status, cancelled, reason, "/move_base") == expected


def test_latency_by_kind_of_input() -> None:
    lat = Latency()
    sensor = Input(InputKind.SENSOR, "ChildLocation=Corridor", 20400, 10.0)
    lat.add(sensor, "EscortTo::School", 10.0125, 10.002)
    result = Input(InputKind.RESULT, "RobotMoveTo::Bedroom: SUCCEEDED", 12800, 20.0)
    lat.add(result, "X::Y", 20.004, 20.0)
    assert lat.sensor_to_goal == [12.5] and lat.result_to_dispatch == [4.0]
    assert [s["goal"] for s in lat.samples] == ["EscortTo::School", "X::Y"]
    # how long each input waited for the step that took it: part of its latency
    assert [s["wait_ms"] for s in lat.samples] == [2.0, 0.0]


def test_timelines_of_a_run() -> None:
    from smtplan.app.run import run_scenario
    from smtplan.scenario.loader import load_scenario

    trials = Path(__file__).resolve().parents[2] / "experiments" / "trials"
    result = run_scenario(load_scenario(trials / "trial2.toml"), end=3000)
    data = timelines_json(result.executive.run_record())
    assert data["now"] == 3000 and data["horizon"] == 600000 and data["violations"] == []
    rows = {t["name"]: t for t in data["timelines"]}
    assert rows["ChildLocation"]["role"] == "sensor"
    assert [a["value"] for a in rows["ChildLocation"]["activities"]] == ["Bedroom"]
    assert [a["status"] for a in rows["RobotMoveTo"]["activities"]] == ["finished"]
