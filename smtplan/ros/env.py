"""Reaching ROS 1 from smtplan's environment, and saying what to install when it is missing.

Debian (bookworm) packages ROS 1 as pure-Python modules for the system's Python 3.11 in
``/usr/lib/python3/dist-packages``.  A virtual environment does not see that directory, and it
must not be put *in front of* the environment's own packages (as ``PYTHONPATH`` would put it):
there Debian's older ``_cffi_backend`` shadows the environment's ``cffi`` and ``import rosbag``
fails.  So the one way smtplan reaches ROS is :func:`load_ros`: when ``rospy`` cannot be
imported as things stand (a sourced ``setup.bash`` of a ROS installation makes it importable),
it *appends* the directories of ``SMTPLAN_ROS_PYTHONPATH`` (``:``-separated; by default
Debian's ``dist-packages``) to the end of ``sys.path``, after every package of the
environment.  Nothing else in smtplan imports ROS before calling it, and without ROS the rest
of smtplan imports and works.

``python -m smtplan.ros.env`` prints the Debian packages the ROS commands need (``.ci/run``
installs them with it); ``--check`` says whether ROS can be loaded here; ``--package-path``
prints the directory of the ROS package ``smtplan`` (its launch file), for ``ROS_PACKAGE_PATH``.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Sequence

from smtplan.core.errors import SmtPlanError

__all__ = [
    "DEBIAN_DIST_PACKAGES",
    "DEBIAN_PACKAGES",
    "RosUnavailable",
    "apt_line",
    "load_ros",
    "package_path",
    "ros_available",
    "ros_paths",
]

#: where Debian installs the system Python's packages (ROS 1 among them)
DEBIAN_DIST_PACKAGES = "/usr/lib/python3/dist-packages"

#: the Debian packages the ROS commands and their tests need
DEBIAN_PACKAGES: tuple[str, ...] = (
    "ros-core",
    "python3-rospy",
    "python3-actionlib",
    "python3-move-base-msgs",
    "python3-geometry-msgs",
    "python3-nav-msgs",
    "python3-std-msgs",
    "python3-tf2-msgs",
    "python3-rosgraph-msgs",
    "python3-rosbag",
    "python3-genpy",
)

#: the modules smtplan's ROS nodes import
_MODULES = (
    "rospy",
    "actionlib",
    "genpy.dynamic",
    "rosbag",
    "rosgraph",
    "std_msgs.msg",
    "geometry_msgs.msg",
    "nav_msgs.msg",
    "move_base_msgs.msg",
    "tf2_msgs.msg",
    "rosgraph_msgs.msg",
    "actionlib_msgs.msg",
)


class RosUnavailable(SmtPlanError):
    """ROS 1 cannot be imported here (exit status 1: the input may be fine)."""

    exit_status = 1


def apt_line() -> str:
    """The command that installs :data:`DEBIAN_PACKAGES`."""
    return "sudo apt-get install -y " + " ".join(DEBIAN_PACKAGES)


def ros_paths() -> tuple[str, ...]:
    """The directories :func:`load_ros` appends to ``sys.path`` when ROS is not importable."""
    given = os.environ.get("SMTPLAN_ROS_PYTHONPATH")
    if given is None:
        return (DEBIAN_DIST_PACKAGES,)
    return tuple(p for p in given.split(os.pathsep) if p)


def _importable(names: Sequence[str]) -> str | None:
    """The first of ``names`` that cannot be imported, or None."""
    for name in names:
        try:
            importlib.import_module(name)
        except ImportError:
            return name
    return None


def load_ros() -> None:
    """Make ROS 1 importable (see the module docstring); idempotent.

    Raises
    ------
    RosUnavailable
        A module of ROS is still missing: the message names it and the packages to install.
    """
    if _importable(("rospy",)) is not None:
        for path in ros_paths():
            if path not in sys.path:
                # appended, never inserted: the environment's own packages come first
                sys.path.append(path)
        importlib.invalidate_caches()
    missing = _importable(_MODULES)
    if missing is not None:
        raise RosUnavailable(
            f"ROS 1 is not available here (cannot import {missing}); install it with: {apt_line()}"
        )


def ros_available() -> bool:
    """Whether :func:`load_ros` succeeds here."""
    try:
        load_ros()
    except RosUnavailable:
        return False
    return True


def package_path() -> str:
    """The directory of the ROS package ``smtplan`` (its ``package.xml`` and launch file)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "launch")


def main(argv: Sequence[str] | None = None) -> int:
    """Print the Debian packages (``--check``: whether ROS loads; ``--package-path``)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args == ["--package-path"]:
        print(package_path())
        return 0
    if args == ["--check"]:
        try:
            load_ros()
        except RosUnavailable as exc:
            print(f"smtplan: {exc}", file=sys.stderr)
            return 1
        rospy = importlib.import_module("rospy")
        print(f"ROS 1 found: rospy from {os.path.dirname(str(rospy.__file__))}")
        return 0
    if args:
        print("usage: python -m smtplan.ros.env [--check | --package-path]", file=sys.stderr)
        return 2
    print(" ".join(DEBIAN_PACKAGES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
