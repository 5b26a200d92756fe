"""How smtplan reaches ROS, what it says without it, and the behaviour action's messages.

Everything that imports ROS runs in a child process, so the test process stays as it would
be without ROS.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from smtplan.ros.env import DEBIAN_DIST_PACKAGES, apt_line, package_path
from tests.ros.conftest import ROOT, TRIALS, requires_ros

NO_ROS = {"SMTPLAN_ROS_PYTHONPATH": "/nonexistent"}


def python(code: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        cwd=ROOT,
    )


def ros_without_help() -> bool:
    """Whether rospy imports without smtplan's help (a sourced ROS setup.bash)."""
    return python("import rospy").returncode == 0


def test_the_readme_installs_the_packages() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert apt_line() in readme


def test_the_package_list_and_the_launch_package() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "smtplan.ros.env"], capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == apt_line().split()[4:]
    assert (Path(package_path()) / "package.xml").is_file()
    assert (Path(package_path()) / "trial.launch").is_file()
    assert os.access(Path(package_path()) / "nodes" / "smtplan_node", os.X_OK)


def test_the_package_list_needs_only_the_standard_library() -> None:
    # .ci/run reads it with the system's Python before the environment exists
    out = subprocess.run(
        [sys.executable, "-S", "-m", "smtplan.ros.env"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == apt_line().split()[4:]
    assert "smtplan.ros.env" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_smtplan_works_without_ros() -> None:
    if ros_without_help():
        pytest.skip("ROS is importable here without smtplan's help: cannot hide it")
    code = (
        "import sys, smtplan.cli, smtplan.ros.commands, smtplan.ros.planner_node, "
        "smtplan.ros.world_node, smtplan.ros.trial\n"
        "smtplan.cli.build_parser()\n"
        "from smtplan.ros.env import ros_available\n"
        "print(ros_available(), 'rospy' in sys.modules)"
    )
    out = python(code, NO_ROS)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False"]


def test_without_ros_the_commands_say_what_to_install() -> None:
    if ros_without_help():
        pytest.skip("ROS is importable here without smtplan's help: cannot hide it")
    for cmd in ("ros", "ros-world"):
        out = subprocess.run(
            [sys.executable, "-m", "smtplan", cmd, str(TRIALS / "trial2.toml")],
            capture_output=True,
            text=True,
            env={**os.environ, **NO_ROS},
        )
        assert out.returncode == 1
        assert out.stderr == (
            "smtplan: ROS 1 is not available here (cannot import rospy); install it with: "
            f"{apt_line()}\n"
        )


@requires_ros
def test_ros_comes_after_the_environment() -> None:
    code = (
        "import json, site, sys\n"
        "from smtplan.ros.env import load_ros\n"
        "load_ros()\n"
        "import rosbag, cffi, rospy\n"
        "print(json.dumps([sys.path, site.getsitepackages(), rospy.__file__]))"
    )
    out = python(code)
    assert out.returncode == 0, out.stderr
    path, sites, rospy_file = json.loads(out.stdout)
    if not rospy_file.startswith(DEBIAN_DIST_PACKAGES):
        pytest.skip(f"rospy comes from {rospy_file} here, not from Debian's packages")
    debian = path.index(DEBIAN_DIST_PACKAGES)
    assert all(path.index(s) < debian for s in sites if s in path)


@requires_ros
def test_the_behaviour_action_is_generated() -> None:
    code = (
        "import io, json\n"
        "from smtplan.ros.env import load_ros\n"
        "load_ros()\n"
        "from smtplan.ros.messages import behaviour_types\n"
        "t = behaviour_types()\n"
        "goal = t.goal(name='RobotInteraction::Welcome', arguments=['a=1'], has_target=True)\n"
        "goal.target.pose.position.x = 2.5\n"
        "buf = io.BytesIO(); goal.serialize(buf)\n"
        "back = t.goal().deserialize(buf.getvalue())\n"
        "action = t.action()\n"
        "print(json.dumps([t.action._type, t.goal._type, t.result._type, t.feedback._type,\n"
        "    type(action.action_goal)._type, list(t.goal.__slots__), back.name,\n"
        "    back.target.pose.position.x, list(back.arguments), t.goal._md5sum]))"
    )
    out = python(code)
    assert out.returncode == 0, out.stderr
    types = json.loads(out.stdout)
    assert types[:5] == [
        "smtplan_msgs/BehaviourAction",
        "smtplan_msgs/BehaviourGoal",
        "smtplan_msgs/BehaviourResult",
        "smtplan_msgs/BehaviourFeedback",
        "smtplan_msgs/BehaviourActionGoal",
    ]
    assert types[5] == ["name", "arguments", "has_target", "target", "min_duration", "timeout"]
    assert types[6:9] == ["RobotInteraction::Welcome", 2.5, ["a=1"]]
    # the sum of the shipped definition: a changed .action file must change it on purpose
    assert types[9] == "e625af82c3880e365550be35731ea326"


GENACTION = Path("/usr/lib/actionlib_msgs/genaction.py")


def test_the_messages_are_those_actionlib_derives(tmp_path: Path) -> None:
    from smtplan.ros.messages import action_definition, action_messages

    if not GENACTION.is_file():
        pytest.skip(f"actionlib's generator ({GENACTION}) is not installed here")
    action = tmp_path / "Behaviour.action"
    action.write_text(action_definition(), encoding="utf-8")
    subprocess.run(
        # its first argument is read as the package and as the file
        ["/usr/bin/python3", str(GENACTION), str(action), str(action), "-o", str(tmp_path / "msg")],
        check=True,
        capture_output=True,
    )
    ours = action_messages(action_definition())
    for name, text in ours.items():
        theirs = (tmp_path / "msg" / f"{name}.msg").read_text(encoding="utf-8")
        assert (
            theirs.splitlines()[1:] == ["", *text.splitlines()]
            or theirs.splitlines()[1:] == text.splitlines()
        ), name


def test_an_action_needs_three_parts() -> None:
    from smtplan.ros.messages import action_messages

    with pytest.raises(ValueError, match="has 2 parts"):
        action_messages("string a\n---\nstring b\n")
