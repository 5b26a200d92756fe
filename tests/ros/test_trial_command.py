"""``smtplan ros-trial`` (a master and both nodes in one command) and the launch file: trial 2
with the norms off speaks; Ctrl-C stops everything and keeps the outputs; roslaunch runs the
same trial and stops by itself."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from smtplan.app.run import run_scenario
from smtplan.core.norms import NormMode
from smtplan.ros.env import package_path
from smtplan.ros.master import free_port, master_uri, stop
from smtplan.scenario.loader import load_scenario
from tests.ros.conftest import TRIALS, read_events, requires_ros, smtplan_cmd, wait_for

pytestmark = [requires_ros, pytest.mark.slow]

TRIAL2 = TRIALS / "trial2.toml"
#: the domain with first-class norms: with them off nothing else keeps the robot quiet
NORMS = TRIALS.parents[1] / "domains" / "hospital-norms.ddl"
END = 36000


def test_trial2_with_the_norms_off_speaks(
    tmp_path: Path, ros_home: Path, no_leftovers: None
) -> None:
    expected = run_scenario(
        load_scenario(TRIAL2, domain=NORMS), sim=True, norms=NormMode.OFF, end=END, timeline=False
    ).summary
    assert "RobotInteraction::FollowMe" in expected["dispatched"]
    out = tmp_path / "out"
    done = subprocess.run(
        smtplan_cmd(
            "ros-trial", TRIAL2, "--domain", NORMS, "--norms", "off", "--out", out, "--end", END
        ),
        capture_output=True,
        text=True,
        timeout=90,
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["norms"] == "off"
    assert summary["dispatched"] == expected["dispatched"]
    assert summary["violations"] == expected["violations"] == 1
    assert done.stdout.splitlines() == [
        f"trial 2: dispatched {', '.join(expected['dispatched'])}; 4 succeeded, 0 failed, "
        f"1 violation(s), 0 replan(s), simulated 36.0 s; outputs in {out}"
    ]
    assert (out / "world" / "summary.json").is_file() and (out / "roscore.log").is_file()


def test_ctrl_c_stops_every_process(tmp_path: Path, ros_home: Path, no_leftovers: None) -> None:
    out = tmp_path / "out"
    trial = subprocess.Popen(
        smtplan_cmd("ros-trial", TRIAL2, "--out", out),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        events = out / "events.jsonl"
        wait_for(lambda: events.is_file() and '"dispatch"' in events.read_text(), 60, "a dispatch")
        os.killpg(trial.pid, signal.SIGINT)  # what a terminal sends its foreground group
        stdout, stderr = trial.communicate(timeout=60)
    finally:
        stop(trial)
    assert trial.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert stdout.startswith("trial 2: dispatched RobotMoveTo::Bedroom")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] and summary["dispatched"][0] == "RobotMoveTo::Bedroom"
    evs = read_events(out / "events.jsonl")
    assert evs[-1]["type"] == "ros" and evs[-1]["what"] == "cancel"  # the robot was stopped
    assert {"type": "warning", "text": "interrupted"}.items() <= evs[-2].items()


def test_roslaunch_runs_the_trial(tmp_path: Path, ros_home: Path, no_leftovers: None) -> None:
    out = tmp_path / "out"
    port = free_port()
    env = {
        **os.environ,
        "ROS_PACKAGE_PATH": package_path(),
        "ROS_MASTER_URI": master_uri(port),
        "ROS_IP": "127.0.0.1",
    }
    done = subprocess.run(
        [
            "roslaunch",
            "-p",
            str(port),
            "smtplan",
            "trial.launch",
            f"scenario:={TRIAL2}",
            f"python:={sys.executable}",
            f"planner_args:=--out {out} --end {END}",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dispatched"] == [
        "RobotMoveTo::Bedroom",
        "RobotInteraction::DisplayFollowMe",
        "EscortTo::School",
        "RobotInteraction::Welcome",
    ]
    assert not summary["interrupted"] and summary["ros"]["node"] == "/smtplan"
