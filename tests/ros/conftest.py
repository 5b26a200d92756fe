"""Fixtures of the ROS tests: whether ROS is here, a clean environment, no leftover processes.

The tests start every ROS process they need (a master on a free loopback port, the nodes)
as child processes and stop them; the pytest process itself never imports ROS, so the rest
of the suite runs as it would without it.  Without ROS every test here that needs it is
skipped with the command that installs it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from subprocess import CompletedProcess

import pytest

from smtplan.ros.master import spawn, stop

ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "experiments" / "trials"


def _ros_missing() -> str | None:
    """Why ROS cannot be imported here (its one line), or None when it can.

    Only that makes the tests skip: a check that fails otherwise (smtplan itself broken, say)
    lets them run and fail with what went wrong."""
    check = [sys.executable, "-m", "smtplan.ros.env", "--check"]
    out = subprocess.run(check, capture_output=True, text=True)
    unavailable = "smtplan: ROS 1 is not available here"
    if out.returncode == 1 and out.stderr.startswith(unavailable):
        return out.stderr.strip().removeprefix("smtplan: ")
    return None


ROS_MISSING = _ros_missing()
ROS_HERE = ROS_MISSING is None
requires_ros = pytest.mark.skipif(not ROS_HERE, reason=f"{ROS_MISSING} (the ROS tests need it)")


def _environ_has(pid: int, entry: bytes) -> bool:
    """Whether process ``pid`` was started with ``entry`` (``NAME=value``) in its environment
    (False for one that is gone or not ours to read)."""
    try:
        return entry in Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    except OSError:
        return False


def ros_processes(ros_home: Path | None = None) -> dict[int, str]:
    """The ROS processes running now (masters, rosout, roslaunch, smtplan's nodes), by pid;
    with ``ros_home``, only those started with it as ``ROS_HOME`` (a test's own, not those of
    whatever else runs on the machine meanwhile)."""
    out = subprocess.run(["ps", "-eo", "pid=,args="], capture_output=True, text=True).stdout
    found = {}
    mark = f"ROS_HOME={ros_home}".encode() if ros_home is not None else None
    for line in out.splitlines():
        pid, _, args = line.strip().partition(" ")
        words = args.split()
        ros = any(w.endswith(("roscore", "rosmaster", "rosout", "roslaunch")) for w in words[:2])
        ours = "smtplan" in args and any(w in ("ros", "ros-world", "ros-trial") for w in words)
        mine = mark is None or _environ_has(int(pid), mark)
        if (ros or ours) and int(pid) != os.getpid() and mine:
            found[int(pid)] = args
    return found


@pytest.fixture
def no_leftovers(ros_home: Path) -> Iterator[None]:
    """Fail if a ROS process the test started (with its ``ROS_HOME``) still runs after it."""
    before = set(ros_processes(ros_home))
    yield
    deadline = time.monotonic() + 10
    while True:
        left = {p: a for p, a in ros_processes(ros_home).items() if p not in before}
        if not left or time.monotonic() > deadline:
            break
        time.sleep(0.2)
    assert not left, f"processes left running: {left}"


@pytest.fixture
def ros_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """ROS's logs under the test's directory; no master or hostname from the environment."""
    home = tmp_path / "ros_home"
    home.mkdir()
    monkeypatch.setenv("ROS_HOME", str(home))
    for var in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_IP", "ROS_PACKAGE_PATH"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("PYTHONUNBUFFERED", "1")
    return home


def smtplan_cmd(*args: object) -> list[str]:
    """The command line of ``smtplan ARGS`` with this interpreter."""
    return [sys.executable, "-m", "smtplan", *(str(a) for a in args)]


def read_events(path: Path) -> list[dict[str, object]]:
    """The events of an ``events.jsonl`` (every line must be a whole JSON object)."""
    import json

    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


def wait_for(predicate: object, timeout_s: float, what: str) -> None:
    """Wait until ``predicate()`` holds (fail after ``timeout_s``)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():  # type: ignore[operator]
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.05)


def run_beside(robot: str, cmd: list[str], env: Mapping[str, str]) -> CompletedProcess[str]:
    """Run ``cmd`` (a planner node) to its end while the Python script ``robot`` plays the
    robot, in ``env`` (a master's); the robot is stopped after it."""
    robot_proc = spawn([sys.executable, "-c", robot], env)
    try:
        return subprocess.run(cmd, env=dict(env), capture_output=True, text=True, timeout=90)
    finally:
        stop(robot_proc)
