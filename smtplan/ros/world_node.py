"""``smtplan ros-world``: the simulated hospital as a ROS node, in the place of the robot's node.

It runs the pymunk world of ``smtplan run --sim`` (:class:`~smtplan.sim.world.SimWorld`, built
from the scenario's ``[sim]`` table) on its own clock and speaks ROS as a robot does:

- it publishes ``/clock`` (``rosgraph_msgs/Clock``) at every step of the world, ``--rate``
  times faster than real time (it sets ``/use_sim_time``, so nodes started after it follow
  it), and paces itself to the wall clock at that rate (a rate it cannot keep makes it run as
  fast as it can);
- it publishes the sensors on their topics of the ``[ros]`` table (latched: a node that starts
  later gets the current values), each when its value changes;
- it publishes the robot's pose as ``nav_msgs/Odometry`` (``odom_topic``, every 100 ms of world
  time) and as a tf transform ``odom`` → ``base_link`` (with ``map`` → ``odom`` the identity on
  ``/tf_static``);
- it serves ``move_base`` (``move_base_msgs/MoveBaseAction``: the robot drives to the goal's
  pose with the world's ``move_to`` action) and smtplan's behaviour action (the behaviour named
  in the goal, as the world file binds it), several goals at a time; a cancelled goal is
  stopped and reported PREEMPTED, a finished one SUCCEEDED or ABORTED with its reason.

By default it waits until a client is connected to every sensor topic and both actions (the
planner node) before its clock starts, so a trial starts at time 0 for both; ``--no-wait``
starts at once.  ``--out DIR`` writes ``events.jsonl`` (the world's events as ``smtplan run
--sim`` writes them, and ``ros`` events for every sensor message published, goal received and
result sent, each with its wall time), ``trajectory.csv`` and ``summary.json``; ``--record
FILE.bag`` writes what it publishes and every goal and result (not ``/clock``) to a bag that
rosbag's tools read.  It runs until ``--end`` (world ms), Ctrl-C, SIGTERM or ROS's shutdown.
"""

from __future__ import annotations

import json
import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.app.run import WorldStream, build_world
from smtplan.core.refs import ActivityRef
from smtplan.execution.events import EventLog
from smtplan.execution.interfaces import DispatchMessage, FeedbackStatus
from smtplan.ros.bridge import pose_stamped
from smtplan.ros.config import RosConfig, Route, SensorTopic, check_sensor_types, read_ros_config
from smtplan.ros.master import set_param
from smtplan.ros.messages import behaviour_types, message_class
from smtplan.ros.planner_node import init_node, sigterm_as_interrupt
from smtplan.scenario.model import Scenario

__all__ = ["ODOM_FRAME", "ROBOT_FRAME", "WorldOptions", "run_world_node"]

#: the frames of the robot's odometry
ODOM_FRAME = "odom"
ROBOT_FRAME = "base_link"
#: the longest the loop sleeps at once (wall s), so goals are taken promptly
_NAP_S = 0.02


@dataclass(frozen=True)
class WorldOptions:
    """The options of ``smtplan ros-world``.

    Attributes
    ----------
    rate:
        How many times faster than real time the world runs (1: real time).
    seed:
        The world's seed; None: the scenario's.
    end:
        Stop at this world time (ms); None: run until stopped.
    out:
        Where ``events.jsonl``, ``trajectory.csv`` and ``summary.json`` go (None: nowhere).
    record:
        A bag file to record to (None: none).
    wait:
        Start the clock only once a planner is connected.
    name:
        The node's name.
    ros_args:
        ROS remappings and special arguments (``name:=value``).
    odom_period_ms:
        How often the pose is published (world ms).
    """

    rate: float = 1.0
    seed: int | None = None
    end: int | None = None
    out: Path | None = None
    record: Path | None = None
    wait: bool = True
    name: str = "smtplan_world"
    ros_args: tuple[str, ...] = ()
    odom_period_ms: int = 100


def _ros_time(rospy: Any, ms: int) -> Any:
    return rospy.Time(ms // 1000, (ms % 1000) * 1_000_000)


def _ms(duration: Any) -> int:
    return round(duration.to_sec() * 1000)


def _set_field(msg: Any, path: str, text: str) -> None:
    """Set the (nested) field ``path`` of ``msg`` to ``text`` read as the field's type.

    Raises
    ------
    ValueError
        ``text`` is not a value of the field's type.
    """
    *outer, last = path.split(".")
    for part in outer:
        msg = getattr(msg, part)
    kind = msg._slot_types[list(msg.__slots__).index(last)]
    value: Any = text
    if kind == "bool":
        if text not in ("true", "false"):
            raise ValueError(f"{text!r} is not true or false")
        value = text == "true"
    elif kind.startswith(("int", "uint")):
        value = int(text)
    elif kind.startswith("float"):
        value = float(text)
    setattr(msg, last, value)


class _WorldNode:
    """The node's state while it runs (see the module docstring)."""

    def __init__(
        self, scenario: Scenario, options: WorldOptions, rospy: Any, config: RosConfig, world: Any
    ) -> None:
        import actionlib
        from move_base_msgs.msg import MoveBaseAction
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from tf2_msgs.msg import TFMessage

        self.rospy = rospy
        self.options = options
        self.config = config
        self.world = world
        self.types = behaviour_types()
        self.outdir = options.out
        if self.outdir is not None:
            self.outdir.mkdir(parents=True, exist_ok=True)
        self.log = EventLog(self.outdir / "events.jsonl" if self.outdir is not None else None)
        self.stream = WorldStream(
            self.world, self.log, self.outdir / "trajectory.csv" if self.outdir else None
        )
        self.bag: Any = None
        if options.record is not None:
            import rosbag

            options.record.parent.mkdir(parents=True, exist_ok=True)
            self.bag = rosbag.Bag(str(options.record), "w")
        reported = set(self.world.sensor_names)
        self.sensor_pubs = {
            s.sensor: (
                s,
                rospy.Publisher(s.topic, message_class(s.type), queue_size=10, latch=True),
            )
            for s in self.config.sensors
            if s.sensor in reported
        }
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.odom_pub = rospy.Publisher(self.config.odom_topic, Odometry, queue_size=10)
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=10)
        self.tf_static_pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        self._lock = threading.Lock()
        self._inbox: list[tuple[str, Route, Any]] = []
        self.servers = {
            Route.MOVE_BASE: actionlib.ActionServer(
                self.config.move_base,
                MoveBaseAction,
                lambda gh: self._post("goal", Route.MOVE_BASE, gh),
                lambda gh: self._post("cancel", Route.MOVE_BASE, gh),
                auto_start=False,
            ),
            Route.BEHAVIOUR: actionlib.ActionServer(
                self.config.behaviour_action,
                self.types.action,
                lambda gh: self._post("goal", Route.BEHAVIOUR, gh),
                lambda gh: self._post("cancel", Route.BEHAVIOUR, gh),
                auto_start=False,
            ),
        }
        for server in self.servers.values():
            server.start()
        self._next_id = 0
        self._running: dict[int, tuple[Any, Route]] = {}
        self._ids: dict[str, int] = {}
        self._last_odom: tuple[int, float, float, float] | None = None
        self.counts = {"published": 0, "goals": 0, "results": 0}
        self._navigations = [
            (ActivityRef.parse(name), t)
            for name, spec in self.world.config.binding.behaviours
            if spec.action == "move_to"
            and (t := self.world.target(ActivityRef.parse(name))) is not None
        ]

    # -- ROS threads -------------------------------------------------------------------------

    def _post(self, kind: str, route: Route, handle: Any) -> None:
        with self._lock:
            self._inbox.append((kind, route, handle))

    # -- publishing --------------------------------------------------------------------------

    def _out(self, pub: Any, msg: Any, *, record: bool = True) -> None:
        pub.publish(msg)
        if record and self.bag is not None:
            self.bag.write(pub.resolved_name, msg, _ros_time(self.rospy, self.world.now))

    def _event(self, what: str, wall: float | None = None, /, **fields: Any) -> None:
        """A ``ros`` event at the wall time ``wall`` (s; None: now)."""
        wall = time.time() if wall is None else wall
        self.log.emit(self.world.now, "ros", what=what, wall=round(wall, 6), **fields)

    def publish_readings(self) -> None:
        for reading in self.world.take_readings():
            entry = self.sensor_pubs.get(reading.sensor)
            if entry is None:
                continue
            spec, pub = entry
            msg = pub.data_class()
            try:
                _set_field(msg, spec.field_path, spec.raw(reading.value))
            except ValueError as exc:
                self.log.emit(
                    self.world.now,
                    "warning",
                    sensor=spec.sensor,
                    text=f"cannot publish {reading.value!r} as {spec.type}.{spec.field_path}: "
                    f"{exc}",
                )
                continue
            # the wall time before publishing: the planner may have the message before
            # publish returns (rospy yields the rest of the thread's quantum to send it)
            wall = time.time()
            self._out(pub, msg)
            self.counts["published"] += 1
            self._event(
                "published", wall, sensor=spec.sensor, value=reading.value, topic=spec.topic
            )

    def publish_clock(self) -> None:
        from rosgraph_msgs.msg import Clock

        self._out(self.clock_pub, Clock(clock=_ros_time(self.rospy, self.world.now)), record=False)

    def publish_static(self) -> None:
        from geometry_msgs.msg import TransformStamped
        from tf2_msgs.msg import TFMessage

        t = TransformStamped()
        t.header.frame_id = self.config.frame
        t.header.stamp = _ros_time(self.rospy, self.world.now)
        t.child_frame_id = ODOM_FRAME
        t.transform.rotation.w = 1.0
        self._out(self.tf_static_pub, TFMessage([t]))

    def publish_pose(self) -> None:
        from geometry_msgs.msg import TransformStamped
        from nav_msgs.msg import Odometry
        from tf2_msgs.msg import TFMessage

        now = self.world.now
        x, y = self.world.position("robot")
        yaw = self.world.angle("robot")
        stamp = _ros_time(self.rospy, now)
        odom = Odometry()
        odom.header.frame_id, odom.header.stamp = ODOM_FRAME, stamp
        odom.child_frame_id = ROBOT_FRAME
        odom.pose.pose = pose_stamped((x, y, yaw), ODOM_FRAME, stamp).pose
        if self._last_odom is not None:
            t0, x0, y0, yaw0 = self._last_odom
            dt = (now - t0) / 1000
            if dt > 0:
                odom.twist.twist.linear.x = (
                    (x - x0) * math.cos(yaw) + (y - y0) * math.sin(yaw)
                ) / dt
                turn = (yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi
                odom.twist.twist.angular.z = turn / dt
        self._last_odom = (now, x, y, yaw)
        self._out(self.odom_pub, odom)
        tf = TransformStamped()
        tf.header.frame_id, tf.header.stamp = ODOM_FRAME, stamp
        tf.child_frame_id = ROBOT_FRAME
        tf.transform.translation.x, tf.transform.translation.y = x, y
        tf.transform.rotation = odom.pose.pose.orientation
        self._out(self.tf_pub, TFMessage([tf]))

    # -- goals and results -------------------------------------------------------------------

    def take_goals(self) -> None:
        with self._lock:
            inbox, self._inbox = self._inbox, []
        for kind, route, handle in inbox:
            if kind == "goal":
                self._start(route, handle)
            else:
                self._cancel(handle)

    def _start(self, route: Route, handle: Any) -> None:
        goal = handle.get_goal()
        self.counts["goals"] += 1
        self._record_goal(route, handle)
        now = self.world.now
        if route is Route.MOVE_BASE:
            pose = goal.target_pose
            frame = pose.header.frame_id.lstrip("/")
            if frame not in ("", self.config.frame.lstrip("/")):
                self._reject(handle, route, f"targets must be in the {self.config.frame} frame")
                return
            target = (pose.pose.position.x, pose.pose.position.y)
            if not self._navigations:
                self._reject(handle, route, "this world binds no behaviour to move_to")
                return
            ref = min(self._navigations, key=lambda n: math.dist(n[1], target))[0]
            message = DispatchMessage(self._new_id(), ref, now, 0, 0, target)
        else:
            try:
                ref = ActivityRef.parse(goal.name)
            except ValueError:
                self._reject(handle, route, f"{goal.name!r} is not Variable::Value")
                return
            target = None
            if goal.has_target:
                target = (goal.target.pose.position.x, goal.target.pose.position.y)
            message = DispatchMessage(
                self._new_id(), ref, now, _ms(goal.timeout), _ms(goal.min_duration), target
            )
        handle.set_accepted()
        self._running[message.activity_id] = (handle, route)
        self._ids[handle.get_goal_id().id] = message.activity_id
        self._event(
            "goal",
            server=self._namespace(route),
            behaviour=str(message.behaviour),
            id=message.activity_id,
            **({"target": [round(c, 4) for c in message.target]} if message.target else {}),
        )
        self.world.dispatch(message)

    def _namespace(self, route: Route) -> str:
        return self.config.move_base if route is Route.MOVE_BASE else self.config.behaviour_action

    def _new_id(self) -> int:
        self._next_id += 1
        return self._next_id

    def _result(self, route: Route, reason: str = "") -> Any:
        if route is Route.MOVE_BASE:
            from move_base_msgs.msg import MoveBaseResult

            return MoveBaseResult()
        return self.types.result(reason=reason)

    def _reject(self, handle: Any, route: Route, reason: str) -> None:
        handle.set_rejected(self._result(route, reason), text=reason)
        self._sent(handle, route, "REJECTED", reason)

    def _cancel(self, handle: Any) -> None:
        aid = self._ids.get(handle.get_goal_id().id)
        entry = self._running.pop(aid, None) if aid is not None else None
        if entry is None:
            return
        self.world.cancel(aid, self.world.now)
        _, route = entry
        handle.set_canceled(self._result(route, "cancelled"), text="cancelled by the client")
        self._sent(handle, route, "PREEMPTED", "cancelled by the client", aid)

    def send_results(self) -> None:
        for fb in self.world.take_feedback():
            entry = self._running.pop(fb.activity_id, None)
            if entry is None:
                continue
            handle, route = entry
            if fb.status is FeedbackStatus.SUCCEEDED:
                handle.set_succeeded(self._result(route))
                self._sent(handle, route, "SUCCEEDED", "", fb.activity_id)
            else:
                handle.set_aborted(self._result(route, fb.reason), text=fb.reason)
                self._sent(handle, route, "ABORTED", fb.reason, fb.activity_id)

    def _record_goal(self, route: Route, handle: Any) -> None:
        if self.bag is not None:
            self.bag.write(
                f"{self._namespace(route)}/goal", handle.goal, _ros_time(self.rospy, self.world.now)
            )

    def _sent(
        self, handle: Any, route: Route, status: str, reason: str, aid: int | None = None
    ) -> None:
        self.counts["results"] += 1
        self._event(
            "result",
            server=self._namespace(route),
            status=status,
            **({"id": aid} if aid is not None else {}),
            **({"reason": reason} if reason else {}),
        )
        if self.bag is not None:
            server = self.servers[route]
            msg = server.ActionResult()
            msg.header.stamp = _ros_time(self.rospy, self.world.now)
            msg.status = handle.get_goal_status()
            msg.result = self._result(route, reason)
            self.bag.write(
                f"{self._namespace(route)}/result", msg, _ros_time(self.rospy, self.world.now)
            )

    # -- the loop ----------------------------------------------------------------------------

    def planner_connected(self) -> bool:
        """Whether a client listens to every sensor and both actions."""
        return all(pub.get_num_connections() > 0 for _, pub in self.sensor_pubs.values()) and all(
            s.goal_sub.get_num_connections() > 0 for s in self.servers.values()
        )

    def run(self) -> bool:
        """Step the world until its end or ROS's shutdown; whether it reached its end."""
        rospy, options = self.rospy, self.options
        self.publish_static()
        self.publish_readings()
        self.publish_pose()
        self.stream.flush()
        while options.wait and not self.planner_connected():
            if rospy.is_shutdown():
                return False
            time.sleep(0.01)
        dt = self.world.config.dt_ms
        wall0, sim0 = time.monotonic(), self.world.now
        next_odom = self.world.now + options.odom_period_ms
        while not rospy.is_shutdown():
            if options.end is not None and self.world.now >= options.end:
                return True
            ahead = wall0 + (self.world.now + dt - sim0) / (1000 * options.rate) - time.monotonic()
            if ahead > 0:
                time.sleep(min(ahead, _NAP_S))
                continue
            self.take_goals()
            self.world.advance_to(self.world.now + dt)
            self.publish_clock()
            self.publish_readings()
            self.send_results()
            if self.world.now >= next_odom:
                self.publish_pose()
                next_odom += options.odom_period_ms
            self.stream.flush()
        return False

    def close(self, reached: bool) -> dict[str, Any]:
        """Abort what still runs, close the bag and write the outputs; the summary."""
        for aid, (handle, route) in list(self._running.items()):
            with_reason = "the world node stopped"
            handle.set_aborted(self._result(route, with_reason), text=with_reason)
            self._sent(handle, route, "ABORTED", with_reason, aid)
        self._running.clear()
        if self.bag is not None:
            self.bag.close()
        summary = {
            "world": self.world.summary(),
            "interrupted": not reached,
            "ros": {"rate": self.options.rate, **self.counts},
        }
        self.stream.close()
        if self.outdir is not None:
            (self.outdir / "summary.json").write_text(
                json.dumps(summary, indent=2) + "\n", encoding="utf-8"
            )
        self.log.close()
        return summary


def run_world_node(scenario: Scenario, options: WorldOptions = WorldOptions()) -> dict[str, Any]:
    """Run the world node on ``scenario`` until it ends (see the module docstring); its summary.

    Raises
    ------
    SmtPlanError
        No ROS, no master, a mistake in the scenario, its world or ``[ros]`` (one line each).
    """
    from smtplan.ros.env import load_ros
    from smtplan.ros.master import check_master

    load_ros()
    # mistakes in [ros] or the world are reported before ROS is reached
    config = read_ros_config(scenario)
    check_sensor_types(config, message_class)
    world = build_world(scenario, options.seed)
    # the world's clock is the run's: nodes that start after it follow it
    set_param("/use_sim_time", True, check_master())
    rospy, _ = init_node(options.name, options.ros_args)
    sigterm_as_interrupt()
    node = _WorldNode(scenario, options, rospy, config, world)
    reached = False
    try:
        reached = node.run()
    except KeyboardInterrupt:
        pass
    finally:
        summary = node.close(reached)
        time.sleep(0.2)  # the last results and messages go out before the connections close
        rospy.signal_shutdown("the world stopped")
    return summary


def sensor_message(spec: SensorTopic, value: str) -> Any:
    """A message of ``spec``'s type that carries the domain value ``value`` (for tests and
    other publishers: the inverse of the planner's reading of it)."""
    msg = message_class(spec.type)()
    _set_field(msg, spec.field_path, spec.raw(value))
    return msg
