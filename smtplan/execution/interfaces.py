"""What the executive exchanges with the world and is given: readings, dispatch messages,
feedback, and the planner.

Sensor sources (scripted readings, ``.st`` traces, the keyboard, the simulated world) implement
:class:`SensorSource`; executors (the built-in one, the simulated world, later a ROS bridge)
implement :class:`Executor`.  Both work on the simulated clock, in integer milliseconds.  A
:class:`Planner` turns the live network into a plan (the run wiring passes
:func:`smtplan.planning.solve.plan`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable

from smtplan.core.refs import ActivityRef, Reading
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Problem

__all__ = [
    "DispatchMessage",
    "Executor",
    "Feedback",
    "FeedbackStatus",
    "Planner",
    "SensorSource",
]


@dataclass(frozen=True)
class DispatchMessage:
    """What the planner sends to the robot when a behaviour starts (the paper's ROS message).

    ``target`` is the navigation goal in world coordinates (metres) when the behaviour is a
    navigation, ``timeout_ms`` the upper bound of the behaviour's duration (or the default),
    ``min_duration_ms`` its lower bound.
    """

    activity_id: int
    behaviour: ActivityRef
    time: int
    timeout_ms: int
    min_duration_ms: int = 0
    target: tuple[float, float] | None = None


class FeedbackStatus(StrEnum):
    SUCCEEDED = "SUCCEEDED"
    FAILED = "FAILED"


@dataclass(frozen=True)
class Feedback:
    """The robot's report on a dispatched behaviour, at ``time`` (ms)."""

    activity_id: int
    status: FeedbackStatus
    time: int
    reason: str = ""


@runtime_checkable
class SensorSource(Protocol):
    """Gives the readings that are due at ``now`` and were not given before, in time order."""

    def poll(self, now: int) -> list[Reading]: ...


@runtime_checkable
class Executor(Protocol):
    """Carries out dispatched behaviours and reports on them."""

    def target(self, behaviour: ActivityRef) -> tuple[float, float] | None:
        """World coordinates of a navigation behaviour's goal, or None."""
        ...

    def dispatch(self, message: DispatchMessage) -> None:
        """Start a behaviour (``message.time`` is now)."""
        ...

    def cancel(self, activity_id: int, now: int) -> None:
        """Stop a behaviour early (after a timeout or when it became moot)."""
        ...

    def poll(self, now: int) -> list[Feedback]:
        """Advance to ``now`` and return the feedback produced since the last call."""
        ...


class Planner(Protocol):
    """Plans one problem: the live network at one moment, to a plan."""

    def __call__(self, problem: Problem, /) -> Plan: ...
