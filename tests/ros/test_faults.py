"""Faults through a real ROS master: the world node killed mid-run, a sensor message with a
value the domain does not declare, no master at all."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from smtplan.ros.master import Roscore, free_port, master_uri, set_param, spawn, stop
from tests.ros.conftest import TRIALS, read_events, requires_ros, smtplan_cmd, wait_for

pytestmark = [requires_ros, pytest.mark.slow]

TRIAL2 = TRIALS / "trial2.toml"


def test_the_world_node_killed_mid_run(tmp_path: Path, ros_home: Path, no_leftovers: None) -> None:
    out = tmp_path / "out"
    with Roscore(log=tmp_path / "roscore.log") as core:
        set_param("/use_sim_time", True, core.uri)
        env = core.env()
        world = spawn(smtplan_cmd("ros-world", TRIAL2, "--rate", 25, "--out", out / "world"), env)
        # past the navigation's timeout (120 s): it times out, is planned and sent again
        planner = spawn(smtplan_cmd("ros", TRIAL2, "--out", out, "--end", 130000), env)
        try:
            taken = out / "world" / "events.jsonl"
            wait_for(
                lambda: taken.is_file() and '"what": "goal"' in taken.read_text(),
                60,
                "the world to take the first goal",
            )
            os.killpg(world.pid, signal.SIGKILL)  # no chance to say goodbye
            world.wait()
            assert planner.wait(90) == 0
        finally:
            stop(planner)
            stop(world)
    evs = read_events(out / "events.jsonl")  # every line whole
    warnings = [e["text"] for e in evs if e["type"] == "warning"]
    assert any(w.startswith("/clock stopped at ") for w in warnings), warnings
    timeouts = [e for e in evs if e["type"] == "timeout"]
    assert [e["activity"] for e in timeouts] == ["RobotMoveTo::Bedroom"]
    assert any(e["type"] == "replan" and e["activity"] == "RobotMoveTo::Bedroom" for e in evs)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] == ["RobotMoveTo::Bedroom"] and not summary["interrupted"]
    assert summary["dispatched"] == ["RobotMoveTo::Bedroom", "RobotMoveTo::Bedroom"]
    assert summary["sim_time_ms"] == 130000 and summary["ros"]["clock_stalled_at"] is not None
    # the killed world's log is whole up to the kill: it had taken the goal
    world_events = read_events(out / "world" / "events.jsonl")
    assert [e["behaviour"] for e in world_events if e.get("what") == "goal"] == [
        "RobotMoveTo::Bedroom"
    ]


PUBLISH = """
import sys, time
from smtplan.ros.env import load_ros
load_ros()
import rospy
from std_msgs.msg import String
rospy.init_node("probe", disable_signals=True)
pubs = {n: rospy.Publisher("/smtplan/sensors/" + n, String, queue_size=10, latch=True)
        for n in ("ChildLocation", "OtherChild")}
while any(p.get_num_connections() == 0 for p in pubs.values()):
    time.sleep(0.05)
pubs["OtherChild"].publish("None")
pubs["ChildLocation"].publish("Bedroom")
time.sleep(1.0)
pubs["ChildLocation"].publish("Garden")
time.sleep(1.0)
rospy.signal_shutdown("done")
"""


def test_an_undeclared_value_is_a_warning(
    tmp_path: Path, ros_home: Path, no_leftovers: None
) -> None:
    out = tmp_path / "out"
    with Roscore(log=tmp_path / "roscore.log") as core:
        set_param("/use_sim_time", False, core.uri)  # the wall clock: no world here
        env = core.env()
        probe = spawn([sys.executable, "-c", PUBLISH], env)
        try:
            planner = subprocess.run(
                smtplan_cmd("ros", TRIAL2, "--out", out, "--end", 4000, "--wait-s", 0.5),
                env=env,
                capture_output=True,
                text=True,
                timeout=60,
            )
            assert probe.wait(30) == 0
        finally:
            stop(probe)
    assert planner.returncode == 0, planner.stderr
    evs = read_events(out / "events.jsonl")
    warnings = [e for e in evs if e["type"] == "warning"]
    assert {
        "activity": "ChildLocation::Garden",
        "text": "ROS /smtplan/sensors/ChildLocation: Garden is not a declared value of sensor "
        "ChildLocation (Bedroom, Corridor, School): ignored",
    }.items() <= next(w for w in warnings if w.get("activity") == "ChildLocation::Garden").items()
    assert [e["activity"] for e in evs if e["type"] == "reading"] == [
        "OtherChild::None",
        "ChildLocation::Bedroom",
    ] or [e["activity"] for e in evs if e["type"] == "reading"] == [
        "ChildLocation::Bedroom",
        "OtherChild::None",
    ]
    # no robot here: its goals wait for their timeouts, and the run ends as planned
    assert any("no action server at /move_base" in w["text"] for w in warnings)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_time_ms"] == 4000 and not summary["interrupted"]
    assert summary["dispatched"] == ["RobotMoveTo::Bedroom"]


@pytest.mark.parametrize("command", ["ros", "ros-world"])
def test_no_master_is_one_line(command: str, ros_home: Path, no_leftovers: None) -> None:
    port = free_port()
    env = {**os.environ, "ROS_MASTER_URI": master_uri(port)}
    out = subprocess.run(
        smtplan_cmd(command, TRIAL2), env=env, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 1
    assert out.stderr == (
        f"smtplan: cannot reach the ROS master at {master_uri(port)} (Connection refused): "
        "start roscore, or point ROS_MASTER_URI at a running master\n"
    )
    assert out.stdout == ""


@pytest.mark.parametrize("command", ["ros", "ros-world", "ros-trial"])
def test_a_mistake_in_the_ros_table_comes_before_any_master(
    command: str, tmp_path: Path, ros_home: Path, no_leftovers: None
) -> None:
    bad = tmp_path / "bad.toml"
    text = TRIAL2.read_text(encoding="utf-8").replace(
        "../../domains", str(TRIALS.parents[1] / "domains")
    )
    bad.write_text(text + '\n[[ros.sensor]]\nname = "Tom"\n', encoding="utf-8")
    line = len(bad.read_text().splitlines())
    env = {**os.environ, "ROS_MASTER_URI": master_uri(free_port())}  # nothing answers there
    out = subprocess.run(smtplan_cmd(command, bad), env=env, capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr == (
        f"{bad}:{line}:1: Tom is not a sensor of domain Hospital (sensors: ChildLocation, "
        "OtherChild)\n"
    )
