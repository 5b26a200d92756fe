"""The paper's trials through a real ROS master: the world node and the planner node as
separate processes dispatch what ``smtplan run --sim`` dispatches, in under 60 s each; the
world's bag is readable by rosbag's tools."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import pytest

from smtplan.app.bench.ros import latencies
from smtplan.app.run import run_scenario
from smtplan.ros.master import Roscore, set_param, spawn, stop
from smtplan.scenario.loader import load_scenario
from tests.ros.conftest import TRIALS, read_events, requires_ros, smtplan_cmd

#: far enough for the whole story: the welcome is over by about 34 s
END = 36000

pytestmark = [requires_ros, pytest.mark.slow]


@pytest.mark.parametrize(
    ("trial", "interaction"),
    [("trial1", "RobotInteraction::FollowMe"), ("trial2", "RobotInteraction::DisplayFollowMe")],
)
def test_a_trial_through_ros_dispatches_as_run_sim(
    trial: str, interaction: str, tmp_path: Path, ros_home: Path, no_leftovers: None
) -> None:
    scenario = TRIALS / f"{trial}.toml"
    expected = run_scenario(load_scenario(scenario), sim=True, end=END, timeline=False)
    assert interaction in expected.summary["dispatched"]
    out, bag = tmp_path / "out", tmp_path / "run.bag"
    t0 = time.monotonic()
    with Roscore(log=tmp_path / "roscore.log") as core:
        set_param("/use_sim_time", True, core.uri)
        env = core.env()
        with (tmp_path / "world.log").open("wb") as log:
            world = spawn(
                smtplan_cmd(
                    "ros-world", scenario, "--rate", 10, "--out", out / "world", "--record", bag
                ),
                env,
                stdout=log,
                stderr=subprocess.STDOUT,
            )
        try:
            planner = subprocess.run(
                smtplan_cmd("ros", scenario, "--out", out, "--end", END),
                env=env,
                capture_output=True,
                text=True,
                timeout=60,
            )
        finally:
            world_status = stop(world)
    wall = time.monotonic() - t0
    assert planner.returncode == 0, planner.stderr
    assert world_status == 0, (tmp_path / "world.log").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dispatched"] == expected.summary["dispatched"]
    assert summary["succeeded"] == summary["dispatched"] and summary["failed"] == []
    assert summary["violations"] == 0 and not summary["interrupted"]
    # on the world's /clock, faster than real time
    assert summary["ros"]["use_sim_time"] and summary["ros"]["clock_stalled_at"] is None
    assert summary["ros"]["clock_rate"] > 2
    assert all(s["connected"] for s in summary["ros"]["servers"].values())
    assert wall < 60, f"{trial} took {wall:.1f} s of wall time"
    assert planner.stdout.startswith(f"trial {trial[-1]}: dispatched RobotMoveTo::Bedroom, ")
    assert (out / "timeline.png").is_file() and (out / "world" / "trajectory.csv").is_file()
    # the world served each goal it was sent and told each result
    world_events = read_events(out / "world" / "events.jsonl")
    goals = [e["behaviour"] for e in world_events if e.get("what") == "goal"]
    assert goals == summary["dispatched"]
    results = [e["status"] for e in world_events if e.get("what") == "result"]
    assert results == ["SUCCEEDED"] * len(goals)
    # every reaction to a message is measured from the world's publishing it (stamped before
    # it went out), and its wait for the step that took it is part of it
    samples = summary["ros"]["latency"]["samples"]
    lat = latencies(summary, world_events)
    assert len(lat["sensor_to_goal"]) == sum(s["input"] == "sensor" for s in samples) > 0
    assert all(0 <= s["wait_ms"] <= s["ms"] for s in samples), samples
    # the bag: rosbag's own tool reads it, with the sensors, the pose and the action traffic
    info = subprocess.run(["rosbag", "info", "--yaml", str(bag)], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    topics = {t.split("topic: ")[1].strip() for t in info.stdout.splitlines() if "topic: " in t}
    assert {
        "/smtplan/sensors/ChildLocation",
        "/smtplan/sensors/OtherChild",
        "/odom",
        "/tf",
        "/tf_static",
        "/move_base/goal",
        "/move_base/result",
        "/smtplan/behaviour/goal",
        "/smtplan/behaviour/result",
    } <= topics
