"""The planner node's loop through a real ROS master, against a robot that only keeps the
clock and takes goals: one planner for the whole run, and a message taken at once, not at the
simulated clock's next step."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from smtplan.ros.master import Roscore, set_param
from tests.ros.conftest import TRIALS, read_events, requires_ros, run_beside, smtplan_cmd

pytestmark = [requires_ros, pytest.mark.slow]

#: the ROS time (ms) at which the robot below says the child is in the corridor
CORRIDOR_AT = 2500
#: how far the robot's clock moves at once (ms), every 20 ms of wall time
CLOCK_STEP = 100

#: a robot that accepts every goal and never finishes one; its clock runs at 5x real time
BUSY_ROBOT = f"""
import time
from smtplan.ros.env import load_ros
load_ros()
import actionlib, rospy
from move_base_msgs.msg import MoveBaseAction
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from smtplan.ros.messages import behaviour_types
rospy.init_node("busy_robot", disable_signals=True)
servers = [
    actionlib.ActionServer(ns, action, lambda h: h.set_accepted(), lambda h: None,
                           auto_start=False)
    for ns, action in (("/move_base", MoveBaseAction),
                       ("/smtplan/behaviour", behaviour_types().action))
]
for server in servers:
    server.start()
clock = rospy.Publisher("/clock", Clock, queue_size=10)
sensors = {{n: rospy.Publisher("/smtplan/sensors/" + n, String, queue_size=10, latch=True)
           for n in ("ChildLocation", "OtherChild")}}
sensors["ChildLocation"].publish("Bedroom")
sensors["OtherChild"].publish("Sleeping")
ms = 0
# the clock starts once the planner listens to it and to both servers' goals (as the world's)
while clock.get_num_connections() == 0 or any(
    s.goal_sub.get_num_connections() == 0 for s in servers
):
    time.sleep(0.01)
while not rospy.is_shutdown():
    clock.publish(Clock(rospy.Time(ms // 1000, (ms % 1000) * 1000000)))
    if ms == {CORRIDOR_AT}:
        time.sleep(0.005)  # after the clock has shown it
        sensors["ChildLocation"].publish("Corridor")
    ms += {CLOCK_STEP}
    time.sleep(0.02)
"""

#: ``smtplan ARGS`` with every Planner the node makes recorded: [calls, closes] each
RECORDING_NODE = """
import json, sys
import smtplan.ros.planner_node as node
from smtplan.cli import main
made = []
class Recording(node.Planner):
    def __init__(self):
        super().__init__()
        self.calls, self.closes = 0, 0
        made.append(self)
    def __call__(self, problem):
        self.calls += 1
        return super().__call__(problem)
    def close(self):
        self.closes += 1
        super().close()
node.Planner = Recording
status = main(sys.argv[2:])
with open(sys.argv[1], "w") as f:
    json.dump([[p.calls, p.closes] for p in made], f)
sys.exit(status)
"""


def test_one_planner_per_run_and_messages_taken_at_once(
    tmp_path: Path, ros_home: Path, no_leftovers: None
) -> None:
    out, made = tmp_path / "out", tmp_path / "planners.json"
    with Roscore(log=tmp_path / "roscore.log") as core:
        set_param("/use_sim_time", True, core.uri)
        node_args = smtplan_cmd("ros", TRIALS / "trial2.toml", "--out", out, "--end", 4000)
        planner = run_beside(
            BUSY_ROBOT,
            [sys.executable, "-c", RECORDING_NODE, str(made), *node_args[3:]],
            core.env(),
        )
    assert planner.returncode == 0, planner.stderr
    summary = json.loads((out / "summary.json").read_text())
    # one planner: the warming solve before the run, then every step of the run; closed once
    assert json.loads(made.read_text()) == [[summary["solves"] + 1, 1]]
    # the message came after the clock showed CORRIDOR_AT: the executive took it in the
    # millisecond after it arrived, not when the clock next moved (CLOCK_STEP later)
    corridor = [
        e
        for e in read_events(out / "events.jsonl")
        if e["type"] == "reading" and e["activity"] == "ChildLocation::Corridor"
    ]
    assert len(corridor) == 1, corridor
    assert corridor[0]["t"] - corridor[0]["time"] < CLOCK_STEP, corridor
