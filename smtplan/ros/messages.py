"""smtplan's own ROS messages: the behaviour action, made from the ``.action`` file it ships.

``smtplan/ros/msg/Behaviour.action`` defines ``smtplan_msgs/Behaviour``, the action every
behaviour that is not a navigation is dispatched as.  Where a catkin workspace has built a
``smtplan_msgs`` package from that file its classes are used; elsewhere the classes are
generated at run time with ``genpy.dynamic`` from the same text: the three parts of the action
become the seven messages actionlib needs (``BehaviourAction``, ``...ActionGoal``, ``...Goal``,
...), derived as actionlib's own generator derives them, and their dependencies' definitions are
taken from the message classes installed with ROS.  Either way the types and their MD5 sums
are the same, so a robot whose node is built from the file talks to smtplan unchanged.

Call :func:`smtplan.ros.env.load_ros` before :func:`behaviour_types`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

__all__ = [
    "ACTION",
    "PACKAGE",
    "BehaviourTypes",
    "action_definition",
    "action_messages",
    "behaviour_types",
    "message_class",
]

#: the ROS package of smtplan's messages, and the action's name in it
PACKAGE = "smtplan_msgs"
ACTION = "Behaviour"

_SEPARATOR = "\n" + "=" * 80 + "\n"
#: the messages the action's definition refers to, with the types they refer to
_DEPENDENCIES = ("std_msgs/Header", "actionlib_msgs/GoalID", "actionlib_msgs/GoalStatus")


@dataclass(frozen=True)
class BehaviourTypes:
    """The classes of the behaviour action: the action (for actionlib) and its parts."""

    action: Any
    goal: Any
    result: Any
    feedback: Any


def action_definition() -> str:
    """The text of ``Behaviour.action`` as shipped with the package."""
    path = resources.files("smtplan.ros").joinpath("msg").joinpath(f"{ACTION}.action")
    return path.read_text("utf-8")


def action_messages(text: str, name: str = ACTION) -> dict[str, str]:
    """The seven message definitions of an action ``name`` whose ``.action`` text is ``text``
    (goal, result and feedback separated by ``---`` lines), keyed by their names.

    Raises
    ------
    ValueError
        The text does not have exactly three parts.
    """
    parts: list[list[str]] = [[]]
    for line in text.split("\n"):
        if line.startswith("---"):
            parts.append([])
        else:
            parts[-1].append(line)
    if len(parts) != 3:
        raise ValueError(f"{name}.action has {len(parts)} parts, not goal, result and feedback")
    goal, result, feedback = ("\n".join(p) + "\n" for p in parts)
    return {
        f"{name}Action": (
            f"{name}ActionGoal action_goal\n{name}ActionResult action_result\n"
            f"{name}ActionFeedback action_feedback\n"
        ),
        f"{name}Goal": goal,
        f"{name}ActionGoal": f"Header header\nactionlib_msgs/GoalID goal_id\n{name}Goal goal\n",
        f"{name}Result": result,
        f"{name}ActionResult": (
            f"Header header\nactionlib_msgs/GoalStatus status\n{name}Result result\n"
        ),
        f"{name}Feedback": feedback,
        f"{name}ActionFeedback": (
            f"Header header\nactionlib_msgs/GoalStatus status\n{name}Feedback feedback\n"
        ),
    }


def message_class(type_name: str) -> Any:
    """The installed class of a message type ``pkg/Name`` (None: no such class here)."""
    pkg, _, name = type_name.partition("/")
    if not pkg or not name:
        return None
    try:
        module = importlib.import_module(f"{pkg}.msg")
    except ImportError:
        return None
    cls = getattr(module, name, None)
    return cls if isinstance(cls, type) and hasattr(cls, "_type") else None


@cache
def behaviour_types() -> BehaviourTypes:
    """The behaviour action's classes: a catkin-built ``smtplan_msgs``'s, else generated."""
    built = message_class(f"{PACKAGE}/{ACTION}Action")
    if built is not None:
        return _types(lambda n: message_class(f"{PACKAGE}/{n}"))
    import genpy.dynamic

    texts = action_messages(action_definition())
    core = f"{ACTION}Action"
    sections = [texts[core]]
    sections += [f"MSG: {PACKAGE}/{n}\n{t}" for n, t in texts.items() if n != core]
    for dep in ("geometry_msgs/PoseStamped", *_DEPENDENCIES):
        cls = message_class(dep)
        assert cls is not None, f"{dep} is installed with ROS"
        sections.append(f"MSG: {dep}\n{cls._full_text}")
    classes = genpy.dynamic.generate_dynamic(f"{PACKAGE}/{core}", _SEPARATOR.join(sections))
    return _types(lambda n: classes[f"{PACKAGE}/{n}"])


def _types(get: Any) -> BehaviourTypes:
    return BehaviourTypes(
        *(get(f"{ACTION}{part}") for part in ("Action", "Goal", "Result", "Feedback"))
    )
