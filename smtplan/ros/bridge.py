"""The executive's sensor source and executor over ROS: topics in, actionlib goals out.

:class:`RosSensors` (a :class:`~smtplan.execution.interfaces.SensorSource`) subscribes to one
topic per sensor of the ``[ros]`` table and turns each message into a reading, stamped with the
run's time (ms) at which it arrived; a value the domain does not declare for the sensor is a
warning event, and the reading is dropped.  :class:`RosExecutor` (an
:class:`~smtplan.execution.interfaces.Executor`) sends each dispatched behaviour as an
actionlib goal: a navigation as a ``move_base_msgs/MoveBaseAction`` goal to its target pose,
every other behaviour as a goal of smtplan's ``smtplan_msgs/Behaviour`` action (its name,
arguments, target, minimum duration and timeout).  The result of a goal is its feedback:

========================  ==================================================================
actionlib result          feedback to the executive
========================  ==================================================================
SUCCEEDED                 SUCCEEDED
ABORTED, REJECTED         FAILED, with the server's reason
PREEMPTED, RECALLED       after smtplan cancelled it (a timeout, a moot behaviour): none, the
                          executive already ended it; otherwise FAILED ("pre-empted by the
                          robot")
LOST                      FAILED
========================  ==================================================================

ROS calls back on its own threads; both classes only queue what arrives, and hand it to the
executive in :meth:`poll`, on the executive's thread.  A message or result is handed over at
the first poll *after* the millisecond it arrived in, so that the executive sees it in the
past (an inference needs its evidence to have begun before now).  Both note the wall time of
what they take and send, for the node's latency figures (:class:`Latency`).

Both need ROS loaded (:func:`smtplan.ros.env.load_ros`) before they are made.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from smtplan.core.errors import TraceError
from smtplan.core.refs import ActivityRef, Reading
from smtplan.ddl import validate_reading
from smtplan.ddl.model import Domain
from smtplan.execution.events import EventLog
from smtplan.execution.interfaces import DispatchMessage, Feedback, FeedbackStatus
from smtplan.ros.config import Dispatch, Pose, RosConfig, Route, SensorTopic

__all__ = [
    "Input",
    "InputKind",
    "Latency",
    "RosExecutor",
    "RosSensors",
    "pose_stamped",
    "result_feedback",
]


class InputKind:
    """What woke the executive: a sensor message or a goal's result."""

    SENSOR = "sensor"
    RESULT = "result"


@dataclass(frozen=True)
class Input:
    """Something that arrived: its kind, what it was, its run time (ms) and wall time (s)."""

    kind: str
    label: str
    stamp: int
    wall: float


@dataclass
class Latency:
    """The node's reaction times: from an input taken to the goals it led to (wall ms)."""

    sensor_to_goal: list[float] = field(default_factory=list)
    result_to_dispatch: list[float] = field(default_factory=list)
    #: every sample: the input, the goal it led to, the latency (ms), how much of it the input
    #: waited for the step that took it (``wait_ms``; the rest is that step's and those up
    #: to the goal), the input's wall time; in order
    samples: list[dict[str, Any]] = field(default_factory=list)

    def add(self, cause: Input, goal: str, sent_wall: float, taken_wall: float) -> None:
        """Count ``goal``, sent at ``sent_wall``, as the reaction to ``cause``, which the step
        begun at ``taken_wall`` took (wall s)."""
        ms = round((sent_wall - cause.wall) * 1000, 3)
        kind = cause.kind
        (self.sensor_to_goal if kind == InputKind.SENSOR else self.result_to_dispatch).append(ms)
        self.samples.append(
            {
                "input": kind,
                "what": cause.label,
                "goal": goal,
                "ms": ms,
                "wait_ms": round(max(0.0, taken_wall - cause.wall) * 1000, 3),
                "wall": cause.wall,
            }
        )


def _ros_time_of_ms(rospy: Any, ms: int) -> Any:
    return rospy.Duration(ms // 1000, (ms % 1000) * 1_000_000)


def pose_stamped(pose: Pose, frame: str, stamp: Any) -> Any:
    """A ``geometry_msgs/PoseStamped`` of ``pose`` (x, y, yaw) in ``frame``."""
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    x, y, yaw = pose
    msg.pose.position.x, msg.pose.position.y = x, y
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


class RosSensors:
    """The sensors of the ``[ros]`` table as a sensor source (see the module docstring).

    Parameters
    ----------
    config:
        The topics.
    resolve:
        The class of a message type.
    stamp:
        The run's time (ms) of now, callable from any thread.
    domain, log:
        The domain whose values a reading must take, and the log that gets a warning for a
        value it does not declare (such a reading is dropped: the executive never sees it).
    notify:
        Called (on ROS's thread) after a message arrived.
    """

    def __init__(
        self,
        config: RosConfig,
        resolve: Callable[[str], Any],
        stamp: Callable[[], int],
        domain: Domain,
        log: EventLog,
        notify: Callable[[], None] = lambda: None,
    ) -> None:
        import rospy

        self._stamp = stamp
        self.domain = domain
        self.log = log
        self._notify = notify
        self._lock = threading.Lock()
        self._queue: list[tuple[Reading, Input]] = []
        self._last: dict[str, int] = {}
        #: what the last :meth:`poll` took
        self.taken: list[Input] = []
        self.subscribers = [
            rospy.Subscriber(s.topic, resolve(s.type), self._callback, callback_args=s)
            for s in config.sensors
        ]

    def _callback(self, msg: Any, spec: SensorTopic) -> None:
        wall = time.time()
        raw: Any = msg
        for part in spec.field_path.split("."):
            raw = getattr(raw, part)
        value = spec.value(raw)
        with self._lock:
            # one reading per sensor per millisecond: a second one is a millisecond later
            t = max(self._stamp(), self._last.get(spec.sensor, -1) + 1)
            self._last[spec.sensor] = t
            reading = Reading(t, spec.sensor, value, None, f"ROS {spec.topic}")
            self._queue.append(
                (reading, Input(InputKind.SENSOR, f"{spec.sensor}={value}", t, wall))
            )
        self._notify()

    def earliest(self) -> int | None:
        """The run time of the oldest reading not yet taken (None: none)."""
        with self._lock:
            return min((r.time for r, _ in self._queue), default=None)

    def poll(self, now: int) -> list[Reading]:
        """The readings that arrived before ``now`` and were not taken before."""
        with self._lock:
            due = [(r, i) for r, i in self._queue if r.time < now]
            self._queue = [(r, i) for r, i in self._queue if r.time >= now]
        self.taken = [i for _, i in due]
        out = []
        for r, _ in due:
            try:
                validate_reading(self.domain, r.sensor, r.value, r.source)
            except TraceError as exc:
                self.log.emit(
                    now, "warning", activity=f"{r.sensor}::{r.value}", text=f"{exc}: ignored"
                )
                continue
            out.append(r)
        return out

    def close(self) -> None:
        for sub in self.subscribers:
            sub.unregister()


@dataclass
class _Goal:
    """A goal sent: the client's handle, the behaviour, whether smtplan cancelled it."""

    handle: Any
    behaviour: ActivityRef
    route: Route
    cancelled: bool = False


class RosExecutor:
    """The robot behind actionlib servers, as the executive's executor (see the module doc).

    Parameters
    ----------
    config:
        The action namespaces and the frame.
    table:
        How each behaviour is dispatched (:func:`smtplan.ros.config.dispatch_table`).
    behaviour_action:
        The class of smtplan's behaviour action (:func:`smtplan.ros.messages.behaviour_types`).
    stamp:
        The run's time (ms) of now, callable from any thread.
    log:
        The event log, for what the executive does not see (a result after a cancel).
    notify:
        Called (on ROS's thread) after a result arrived.
    """

    def __init__(
        self,
        config: RosConfig,
        table: Mapping[ActivityRef, Dispatch],
        behaviour_action: Any,
        stamp: Callable[[], int],
        log: EventLog,
        notify: Callable[[], None] = lambda: None,
    ) -> None:
        import actionlib
        from move_base_msgs.msg import MoveBaseAction

        self.config = config
        self.table = dict(table)
        self._goal_class = behaviour_action().action_goal.goal.__class__
        self._stamp = stamp
        self._notify = notify
        self.log = log
        self.clients = {
            Route.MOVE_BASE: actionlib.ActionClient(config.move_base, MoveBaseAction),
            Route.BEHAVIOUR: actionlib.ActionClient(config.behaviour_action, behaviour_action),
        }
        self._lock = threading.Lock()
        self._goals: dict[int, _Goal] = {}
        self._results: list[tuple[int, int, str, Input]] = []
        self._warned: set[Route] = set()
        #: the servers that answered (see :meth:`wait_for_servers`)
        self.connected: set[Route] = set()
        #: what the last :meth:`poll` took, and the goals sent since :meth:`take_sent`
        self.taken: list[Input] = []
        self._sent: list[tuple[str, float]] = []

    def server(self, route: Route) -> str:
        """The namespace of the action server a route goes to."""
        return self.config.move_base if route is Route.MOVE_BASE else self.config.behaviour_action

    def wait_for_servers(self, timeout_s: float) -> list[Route]:
        """Wait (wall time) for both action servers; return the routes that did not answer."""
        waiters = {}
        for route, client in self.clients.items():
            th = threading.Thread(target=client.wait_for_server, daemon=True)
            th.start()
            waiters[route] = th
        deadline = time.monotonic() + timeout_s
        for route, th in waiters.items():
            th.join(max(0.0, deadline - time.monotonic()))
            if not th.is_alive():
                self.connected.add(route)
        return [r for r in waiters if r not in self.connected]

    # -- the Executor protocol -----------------------------------------------------------

    def target(self, behaviour: ActivityRef) -> tuple[float, float] | None:
        d = self.table.get(behaviour)
        return (d.pose[0], d.pose[1]) if d is not None and d.pose is not None else None

    def dispatch(self, message: DispatchMessage) -> None:
        import rospy

        d = self.table.get(message.behaviour) or Dispatch(Route.BEHAVIOUR)
        now = rospy.get_rostime()
        if d.route is Route.MOVE_BASE:
            from move_base_msgs.msg import MoveBaseGoal

            assert d.pose is not None  # dispatch_table refuses a navigation without one
            goal = MoveBaseGoal(target_pose=pose_stamped(d.pose, self.config.frame, now))
        else:
            goal = self._goal_class(
                name=str(message.behaviour),
                arguments=list(d.arguments),
                has_target=d.pose is not None,
                min_duration=_ros_time_of_ms(rospy, message.min_duration_ms),
                timeout=_ros_time_of_ms(rospy, message.timeout_ms),
            )
            if d.pose is not None:
                goal.target = pose_stamped(d.pose, self.config.frame, now)
        if d.route not in self.connected and d.route not in self._warned:
            self._warned.add(d.route)
            self.log.emit(
                message.time,
                "warning",
                activity=str(message.behaviour),
                text=f"no action server at {self.server(d.route)} answered: the goal waits "
                "for its timeout",
            )
        aid = message.activity_id
        handle = self.clients[d.route].send_goal(
            goal, transition_cb=lambda gh, aid=aid: self._transition(aid, gh)
        )
        with self._lock:
            self._goals[aid] = _Goal(handle, message.behaviour, d.route)
        self._sent.append((str(message.behaviour), time.time()))

    def cancel(self, activity_id: int, now: int) -> None:
        with self._lock:
            goal = self._goals.get(activity_id)
            if goal is None or goal.cancelled:
                return
            goal.cancelled = True
        goal.handle.cancel()

    def poll(self, now: int) -> list[Feedback]:
        with self._lock:
            due = [r for r in self._results if r[3].stamp < now]
            self._results = [r for r in self._results if r[3].stamp >= now]
        self.taken = []
        out: list[Feedback] = []
        for aid, status, reason, info in due:
            fb = self._feedback(aid, status, reason, info, now)
            if fb is not None:
                out.append(fb)
                self.taken.append(info)
        return out

    # -- results ---------------------------------------------------------------------------

    def _transition(self, aid: int, handle: Any) -> None:
        """A goal's state changed (a ROS thread): queue its result once it is done."""
        import actionlib

        if handle.get_comm_state() != actionlib.CommState.DONE:
            return
        wall = time.time()
        status = handle.get_goal_status()
        result = handle.get_result()
        reason = getattr(result, "reason", "") or handle.get_goal_status_text() or ""
        with self._lock:
            goal = self._goals.get(aid)
            if goal is None:
                return
            t = self._stamp()
            info = Input(InputKind.RESULT, f"{goal.behaviour}: {_status_name(status)}", t, wall)
            self._results.append((aid, status, reason, info))
        self._notify()

    def _feedback(
        self, aid: int, status: int, reason: str, info: Input, now: int
    ) -> Feedback | None:
        with self._lock:
            goal = self._goals.pop(aid, None)
        if goal is None:
            return None
        name = _status_name(status)
        outcome = result_feedback(name, goal.cancelled, reason, self.server(goal.route))
        if outcome is None:
            self.log.emit(
                now,
                "ros",
                what="cancelled",
                activity=str(goal.behaviour),
                id=aid,
                status=name,
                server=self.server(goal.route),
            )
            return None
        return Feedback(aid, outcome[0], info.stamp, outcome[1])

    def earliest(self) -> int | None:
        """The run time of the oldest result not yet taken (None: none)."""
        with self._lock:
            return min((r[3].stamp for r in self._results), default=None)

    def take_sent(self) -> list[tuple[str, float]]:
        """The goals sent since the last call: behaviour and wall time."""
        out, self._sent = self._sent, []
        return out

    def running(self) -> list[int]:
        """The activities whose goals have no result yet."""
        with self._lock:
            return list(self._goals)

    def close(self) -> None:
        for client in self.clients.values():
            client.stop()


def result_feedback(
    status: str, cancelled: bool, reason: str, server: str
) -> tuple[FeedbackStatus, str] | None:
    """The feedback of a goal's result (see the module docstring's table); None: none.

    Parameters
    ----------
    status:
        The result's actionlib status, by name (``SUCCEEDED``, ``ABORTED``, ...).
    cancelled:
        Whether smtplan cancelled the goal.
    reason:
        What the server said (the result's reason, else its status text).
    server:
        The action server's namespace, for the reason of a failure.
    """
    if status == "SUCCEEDED":
        return (FeedbackStatus.SUCCEEDED, "")
    if status in ("PREEMPTED", "RECALLED"):
        if cancelled:
            return None
        why = "pre-empted by the robot"
    elif status == "LOST":
        why = "the action server lost the goal"
    else:
        why = f"{status.lower()} by {server}"
    return (FeedbackStatus.FAILED, f"{why}: {reason}" if reason else why)


def _status_name(status: int) -> str:
    """The name of an actionlib goal status (``SUCCEEDED``, ``ABORTED``, ...)."""
    from actionlib_msgs.msg import GoalStatus

    for name in dir(GoalStatus):
        if name.isupper() and getattr(GoalStatus, name) == status:
            return str(name)
    return str(status)
