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
from tests.ros.conftest import (
    TRIALS,
    read_events,
    requires_ros,
    run_beside,
    smtplan_cmd,
    wait_for,
)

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


def test_the_master_going_away_mid_run(tmp_path: Path, ros_home: Path, no_leftovers: None) -> None:
    out = tmp_path / "out"
    core = Roscore(log=tmp_path / "roscore.log").start()
    try:
        set_param("/use_sim_time", True, core.uri)
        env = core.env()
        world = spawn(smtplan_cmd("ros-world", TRIAL2, "--rate", 10, "--out", out / "world"), env)
        planner = subprocess.Popen(
            smtplan_cmd("ros", TRIAL2, "--out", out, "--end", 36000),
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        try:
            events = out / "events.jsonl"
            wait_for(
                lambda: events.is_file() and '"dispatch"' in events.read_text(),
                60,
                "the first goal",
            )
            core.stop()  # the nodes keep the connections they made
            stdout, stderr = planner.communicate(timeout=90)
        finally:
            stop(planner)
            stop(world)
    finally:
        core.stop()
    assert planner.returncode == 0, stderr
    # rospy's warnings about the master would only repeat the event; what may be printed is
    # rospy's warning about a peer that was connecting to this node as roscore went (its rosout
    # subscribing to the node's log: seen once in a CI run), which it gives as it happens
    connecting = (
        "Inbound TCP/IP connection failed: connection from sender terminated before handshake "
        "header received"
    )
    assert [line for line in stderr.splitlines() if connecting not in line] == []
    assert len(stdout.splitlines()) == 1 and stdout.startswith("trial 2: dispatched ")
    evs = read_events(out / "events.jsonl")
    lost = [e for e in evs if e["type"] == "warning" and "stopped answering" in e["text"]]
    assert len(lost) == 1, lost
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ros"]["master_lost_at"] is not None and not summary["interrupted"]
    # the story went on over the connections the nodes had made
    assert "RobotInteraction::DisplayFollowMe" in summary["dispatched"]
    assert summary["failed"] == [] and summary["sim_time_ms"] == 36000


DROPPING_ROBOT = """
import time
from smtplan.ros.env import load_ros
load_ros()
import actionlib, rospy
from move_base_msgs.msg import MoveBaseAction
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
rospy.init_node("dropping_robot", disable_signals=True)
goals = []
def on_goal(handle):
    handle.set_accepted()
    goals.append(handle)
    if len(goals) > 1:  # the first goal is dropped: no result, its cancel ignored
        handle.set_succeeded()
server = actionlib.ActionServer("/move_base", MoveBaseAction, on_goal, lambda h: None,
                                auto_start=False)
server.start()
clock = rospy.Publisher("/clock", Clock, queue_size=10)
sensors = {n: rospy.Publisher("/smtplan/sensors/" + n, String, queue_size=10, latch=True)
           for n in ("ChildLocation", "OtherChild")}
sensors["ChildLocation"].publish("Bedroom")
sensors["OtherChild"].publish("None")
ms = 0
while clock.get_num_connections() == 0:
    time.sleep(0.01)
while not rospy.is_shutdown():  # about 50 times real time, until stopped
    clock.publish(Clock(rospy.Time(ms // 1000, (ms % 1000) * 1000000)))
    ms += 20
    time.sleep(0.0004)
"""


def test_a_dropped_goal_times_out_and_is_sent_again(
    tmp_path: Path, ros_home: Path, no_leftovers: None
) -> None:
    out = tmp_path / "out"
    with Roscore(log=tmp_path / "roscore.log") as core:
        set_param("/use_sim_time", True, core.uri)
        planner = run_beside(
            DROPPING_ROBOT,
            smtplan_cmd("ros", TRIAL2, "--out", out, "--end", 125000, "--wait-s", 5),
            core.env(),
        )
    assert planner.returncode == 0, planner.stderr
    assert len(planner.stdout.splitlines()) == 1
    evs = read_events(out / "events.jsonl")
    timeouts = [e for e in evs if e["type"] == "timeout"]
    assert [e["activity"] for e in timeouts] == ["RobotMoveTo::Bedroom"]
    assert timeouts[0]["t"] >= 120000  # the upper bound of the navigation's duration
    assert any(e["type"] == "replan" and e["activity"] == "RobotMoveTo::Bedroom" for e in evs)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dispatched"][:2] == ["RobotMoveTo::Bedroom", "RobotMoveTo::Bedroom"]
    assert summary["failed"] == ["RobotMoveTo::Bedroom"]
    # the goal sent again reached the robot, which answered it
    assert "RobotMoveTo::Bedroom" in summary["succeeded"], evs
    assert not summary["interrupted"]
