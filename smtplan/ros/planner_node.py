"""``smtplan ros``: the planner and executive as a ROS node.

The node subscribes to the sensors' topics, follows ROS time (so ``use_sim_time`` and
``/clock`` work), and runs the executive of ``smtplan run`` against them
(:class:`~smtplan.ros.bridge.RosSensors`) and the robot's action servers
(:class:`~smtplan.ros.bridge.RosExecutor`).  It publishes the current plan and the timelines
so far on latched topics (JSON in ``std_msgs/String``: the plan as ``plan --json`` prints it,
the timelines as :func:`timelines_json` writes them), and writes the same ``events.jsonl``
and ``summary.json`` (and ``timeline.png``) as ``smtplan run``, the summary with a ``ros``
entry (the master, the clock, the node's latencies).

The loop steps the executive at the scenario's ticks of the run's time (ms since the node
started, :class:`~smtplan.ros.clock.RunClock`) and, in between, as soon as something happens:
a sensor message or a goal's result (taken in the millisecond after it arrived), a planned
behaviour's earliest start, a running goal's timeout.  So a reaction does not wait for the
next tick, and the latencies are those of the planner, not of the tick.  The executive may
run :data:`LEAD_MS` ahead of ROS time, so that what arrived is taken at once: a simulated
clock moves in the simulator's steps (20 ms of its time in smtplan's world), and waiting for
the next one to show the millisecond after a message would add a step to every reaction.
The latched topics are published when the loop is idle, after every step that was due: a
goal is never held up by them.  The node plans through one
:class:`~smtplan.planning.solve.Planner` for the whole run (what it keeps between steps
serves every step), closed when the node closes.  The run ends at
``--end`` (or the scenario's end, else its horizon), at Ctrl-C or SIGTERM, or when ROS shuts
the node down; the goals still running are then cancelled and the outputs written (a run that
did not reach its end is marked ``interrupted``, exit status 130).
"""

from __future__ import annotations

import json
import signal
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.app.run import RunResult, build_world, run_summary, write_outputs
from smtplan.core.errors import SmtPlanError
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.events import EventLog
from smtplan.execution.executive import Executive
from smtplan.execution.runrecord import RunRecord
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import Planner
from smtplan.ros.bridge import Input, Latency, RosExecutor, RosSensors
from smtplan.ros.clock import RunClock
from smtplan.ros.config import (
    Dispatch,
    RosConfig,
    check_sensor_types,
    dispatch_table,
    read_ros_config,
)
from smtplan.ros.env import load_ros
from smtplan.ros.master import check_master
from smtplan.ros.messages import behaviour_types, message_class
from smtplan.scenario.model import Scenario

__all__ = [
    "LEAD_MS",
    "MasterWatch",
    "NodeFailed",
    "PlannerOptions",
    "dispatch_plan",
    "run_planner_node",
    "timelines_json",
]

#: how long (wall s) a simulated clock may stay silent before the run goes on without it
STALL_S = 2.0
#: the longest the loop sleeps at once (wall s): it wakes at once on a message or result
_IDLE_S = 0.05
#: how often the loop looks at a simulated clock that advances without telling it (wall s)
_SIM_POLL_S = 0.001
#: how often (wall s) the node asks whether the master still answers
MASTER_POLL_S = 1.0
#: how far (ms) the executive may run ahead of ROS time to take what arrived at once
LEAD_MS = 1


class NodeFailed(SmtPlanError):
    """A ROS node could not start or go on although its input was fine (exit status 1)."""

    exit_status = 1


@dataclass(frozen=True)
class PlannerOptions:
    """The options of ``smtplan ros`` (those of ``smtplan run`` that apply, and ROS's).

    Attributes
    ----------
    out:
        Where ``events.jsonl``, ``summary.json`` and ``timeline.png`` go (None: nowhere).
    norms:
        The norm mode; None: the scenario's.
    end:
        Stop at this run time (ms); None: the scenario's end, else its horizon.
    name:
        The node's name.
    wait_s:
        How long (wall s) to wait for the action servers and, under ``use_sim_time``, for
        ``/clock``.
    ros_args:
        ROS remappings and special arguments (``name:=value``), as roslaunch passes them.
    timeline:
        Whether to draw ``timeline.png``.
    """

    out: Path | None = None
    norms: NormMode | None = None
    end: int | None = None
    name: str = "smtplan"
    wait_s: float = 30.0
    ros_args: tuple[str, ...] = ()
    timeline: bool = True


def timelines_json(record: RunRecord) -> dict[str, Any]:
    """The timelines of a run so far, as the node publishes them: every timeline in the order
    shown with its activities (value, state, bounds), and the violations that happened."""
    by_name: dict[str, list[dict[str, Any]]] = {name: [] for name, _ in record.timelines}
    for a in record.activities:
        by_name.setdefault(a.ref.variable, []).append(
            {
                "id": a.id,
                "value": a.ref.value,
                "status": a.status.value,
                "start": list(a.start),
                "end": list(a.end),
                "ongoing": a.ongoing,
            }
        )
    roles = dict(record.timelines)
    return {
        "now": record.now,
        "horizon": record.horizon,
        "timelines": [
            {"name": name, "role": roles[name].value if name in roles else "", "activities": acts}
            for name, acts in by_name.items()
        ],
        "violations": [v.to_json() for v in record.violations],
    }


def init_node(name: str, ros_args: Sequence[str]) -> tuple[Any, str]:
    """Load ROS, check the master and register the node; return ``rospy`` and the master's URI.

    Raises
    ------
    RosUnavailable, MasterUnreachable
        No ROS here, no master there (one line each).
    """
    load_ros()
    master = check_master()
    import rospy

    # signals stay ours: Ctrl-C ends the run cleanly (outputs written), not rospy's thread
    rospy.init_node(name, argv=[name, *ros_args], anonymous=False, disable_signals=True)
    return rospy, master


def sigterm_as_interrupt() -> None:
    """Make SIGTERM (roslaunch, a process manager) stop the run as Ctrl-C does."""

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)


class _Node:
    """The node's state while it runs (see the module docstring)."""

    def __init__(
        self,
        scenario: Scenario,
        options: PlannerOptions,
        rospy: Any,
        master: str,
        plan: tuple[RosConfig, dict[ActivityRef, Dispatch]],
    ) -> None:
        from std_msgs.msg import String

        self.scenario = scenario
        self.options = options
        self.rospy = rospy
        self.config, self.table = plan
        self.outdir = options.out
        if self.outdir is not None:
            self.outdir.mkdir(parents=True, exist_ok=True)
        self.log = EventLog(self.outdir / "events.jsonl" if self.outdir is not None else None)
        for diag in scenario.diagnostics:
            self.log.emit(0, "warning", text=str(diag))
        #: the run's planner: every step plans through it (closed in :meth:`close`)
        self.planner = Planner()
        try:
            # the first solve loads and warms the solver: done before the robot can start
            self.planner(problem_at(scenario, 0, norms=options.norms))
        except BaseException:
            self.planner.close()
            raise
        self.sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.clock = RunClock(rospy.get_time, stall_s=STALL_S if self.sim_time else None)
        self.wake = threading.Event()
        self.sensors = RosSensors(
            self.config, message_class, self._stamp, scenario.domain, self.log, self.wake.set
        )
        self.executor = RosExecutor(
            self.config, self.table, behaviour_types().action, self._stamp, self.log, self.wake.set
        )
        self.plan_pub = rospy.Publisher(self.config.plan_topic, String, queue_size=1, latch=True)
        self.timelines_pub = rospy.Publisher(
            self.config.timelines_topic, String, queue_size=1, latch=True
        )
        self.latency = Latency()
        #: the last input taken and not yet followed by a goal: it, the step's time and wall
        self._cause: tuple[Input, int, float] | None = None
        self._published_plan: Any = None
        self._published_events = -1
        self._stall_logged = False
        self._start_wall = 0.0
        self.master = master
        self.ex: Executive | None = None
        self.watch = MasterWatch(master, self._stamp)

    def _stamp(self) -> int:
        """The run's time of now, from any thread (0 before the run starts)."""
        if self.clock.origin is None:
            return 0
        return self.clock.ms_of(self.rospy.get_time())

    # -- start -------------------------------------------------------------------------------

    def connect(self) -> None:
        """Wait for the action servers and (under ``use_sim_time``) for the clock."""
        missing = self.executor.wait_for_servers(self.options.wait_s)
        for route in missing:
            self.log.emit(
                0,
                "warning",
                text=f"no action server at {self.executor.server(route)} after "
                f"{self.options.wait_s:g} s: its goals will time out",
            )
        deadline = time.monotonic() + self.options.wait_s
        while self.rospy.get_time() == 0.0:
            if time.monotonic() > deadline or self.rospy.is_shutdown():
                raise NodeFailed(
                    f"use_sim_time is set but no /clock arrived within {self.options.wait_s:g} s"
                )
            time.sleep(0.005)

    # -- the loop ----------------------------------------------------------------------------

    def run(self, end: int) -> bool:
        """Run the executive to ``end`` (ms); whether it got there."""
        cfg = ExecutiveConfig.from_scenario(self.scenario, self.options.norms)
        ex = self.ex = Executive(cfg, self.sensors, self.executor, self.log, planner=self.planner)
        self.clock.start()
        self._start_wall = time.time()
        self.watch.start()
        next_tick = 0
        last = -1
        while not self.rospy.is_shutdown():
            # cleared before looking: what arrives from now on ends the wait below at once
            self.wake.clear()
            now = self.clock.now_ms()
            self._stall_warning(now)
            self._master_warning(now)
            due = max(min(next_tick, self._next_due(ex, last), end), last + 1)
            if due > now + LEAD_MS:
                # idle: the topics catch up with the steps made
                self._publish(ex)
                self.wake.wait(self._sleep_s(due - now - LEAD_MS))
                continue
            t = min(max(now, due), end)
            self._step(ex, t)
            last = t
            while next_tick <= t:
                next_tick += cfg.tick
            if t >= end:
                self._publish(ex)
                return True
        return False

    def _sleep_s(self, ms: int) -> float:
        if self.sim_time:
            return _SIM_POLL_S
        return min(_IDLE_S, max(ms, 1) / 1000)

    def _next_due(self, ex: Executive, last: int) -> int:
        """The next run time something is due besides a tick: an input to take, a planned
        behaviour's earliest start, a running goal's timeout."""
        times = [
            t + 1 for t in (self.sensors.earliest(), self.executor.earliest()) if t is not None
        ]
        if ex.network is not None:
            for aid in ex.pending:
                lo, _ = ex.network.start_bounds(aid)
                if lo > last:
                    times.append(lo)
        times += [m.time + m.timeout_ms for m in ex.running.values()]
        return min(times, default=sys.maxsize)

    def _step(self, ex: Executive, t: int) -> None:
        began = time.time()
        ex.step(t)
        taken = [*self.sensors.taken, *self.executor.taken]
        if taken:
            self._cause = (max(taken, key=lambda i: i.wall), t, began)
        sent = self.executor.take_sent()
        if sent and self._cause is not None:
            cause, taken_at, taken_wall = self._cause
            # a goal sent within a tick of the input it followed is the reaction to it (later,
            # it was scheduled to start then); an input that arrived before the run started
            # (a latched message) waited for the run, not for the planner
            if t - taken_at <= ex.cfg.tick and cause.wall >= self._start_wall:
                for goal, wall in sent:
                    self.latency.add(cause, goal, wall, taken_wall)
            self._cause = None

    def _stall_warning(self, now: int) -> None:
        stalled = self.clock.stalled
        if stalled is not None and not self._stall_logged:
            self._stall_logged = True
            self.log.emit(
                now,
                "warning",
                text=f"/clock stopped at {stalled} ms: the run goes on at the rate it last "
                f"ran ({self.clock.rate:.3g}x the wall clock)",
            )
        elif stalled is None:
            self._stall_logged = False

    def _master_warning(self, now: int) -> None:
        for at, lost in self.watch.take_changes():
            if lost:
                text = (
                    f"the ROS master at {self.master} stopped answering at {at} ms: the run "
                    "goes on over the connections made (no node can join it)"
                )
            else:
                text = f"the ROS master at {self.master} answers again at {at} ms"
            self.log.emit(now, "warning", text=text)

    def _publish(self, ex: Executive) -> None:
        from std_msgs.msg import String

        if ex.plan is not None and ex.plan is not self._published_plan:
            self._published_plan = ex.plan
            self.plan_pub.publish(String(json.dumps(ex.plan.to_json())))
        if len(self.log.events) != self._published_events:
            self._published_events = len(self.log.events)
            self.timelines_pub.publish(String(json.dumps(timelines_json(ex.run_record()))))

    # -- the end -----------------------------------------------------------------------------

    def stop_goals(self) -> None:
        """Cancel the goals still running (the robot should not go on by itself)."""
        ex = self.ex
        if ex is None:
            return
        for aid in list(ex.running):
            self.executor.cancel(aid, ex.now)
            self.log.emit(ex.now, "ros", what="cancel", id=aid, reason="the run ended")

    def ros_summary(self) -> dict[str, Any]:
        lat = self.latency
        return {
            "node": self.rospy.get_name(),
            "master": self.master,
            "use_sim_time": self.sim_time,
            "clock_rate": round(self.clock.rate, 3),
            "clock_stalled_at": self.clock.stalled,
            "master_lost_at": self.watch.lost_at,
            "servers": {
                r.value: {
                    "namespace": self.executor.server(r),
                    "connected": r in self.executor.connected,
                }
                for r in self.executor.clients
            },
            "latency": {
                "sensor_to_goal_ms": lat.sensor_to_goal,
                "result_to_dispatch_ms": lat.result_to_dispatch,
                "samples": lat.samples,
            },
        }

    def close(self) -> None:
        self.watch.stop()
        if not self.watch.lost:
            # unregistering asks the master; without one it could only warn, once a topic
            self.sensors.close()
            self.executor.close()
        self.planner.close()
        self.log.close()


class MasterWatch:
    """Whether the ROS master still answers, asked every :data:`MASTER_POLL_S` on a thread of
    its own (the loop never waits for it).

    A node keeps its connections to the other nodes when the master goes away, so the run goes
    on; the node says when it went away and, if it does, when it came back.
    """

    def __init__(self, uri: str, stamp: Any, poll_s: float = MASTER_POLL_S) -> None:
        self.uri = uri
        self._stamp = stamp
        self._poll_s = poll_s
        self._lock = threading.Lock()
        self._changes: list[tuple[int, bool]] = []
        self._done = threading.Event()
        self._thread: threading.Thread | None = None
        #: whether the master did not answer the last time it was asked
        self.lost = False
        #: the run's time (ms) at which it first stopped answering (None: it never did)
        self.lost_at: int | None = None

    def start(self) -> None:
        self._thread = threading.Thread(target=self._watch, name="master-watch", daemon=True)
        self._thread.start()

    def _watch(self) -> None:
        while not self._done.wait(self._poll_s):
            try:
                check_master(self.uri, timeout_s=self._poll_s)
                lost = False
            except SmtPlanError:
                lost = True
            if lost != self.lost:
                at = self._stamp()
                with self._lock:
                    self.lost = lost
                    if lost and self.lost_at is None:
                        self.lost_at = at
                    self._changes.append((at, lost))

    def take_changes(self) -> list[tuple[int, bool]]:
        """The changes since the last call: the run's time (ms), and whether it was lost."""
        with self._lock:
            out, self._changes = self._changes, []
        return out

    def stop(self) -> None:
        self._done.set()
        if self._thread is not None:
            self._thread.join(2 * self._poll_s)


def dispatch_plan(scenario: Scenario) -> tuple[RosConfig, dict[ActivityRef, Dispatch]]:
    """The ``[ros]`` table of ``scenario``, its sensors' types checked, and how each behaviour
    is dispatched (targets from the scenario's world, when it has a ``[sim]`` table).

    Raises
    ------
    SmtPlanError
        A mistake in ``[ros]`` or in the world (placed in the scenario or the world file).
    """
    config = read_ros_config(scenario)
    check_sensor_types(config, message_class)
    world = build_world(scenario) if scenario.sim is not None else None

    def action(ref: ActivityRef) -> str | None:
        spec = world.config.binding.action(ref) if world is not None else None
        return spec.action if spec is not None else None

    table = dispatch_table(
        config,
        scenario.domain,
        world_action=action if world is not None else None,
        world_target=world.target if world is not None else None,
    )
    return config, table


def run_planner_node(scenario: Scenario, options: PlannerOptions = PlannerOptions()) -> RunResult:
    """Run the planner node on ``scenario`` until its end (see the module docstring).

    Raises
    ------
    SmtPlanError
        No ROS, no master, a mistake in ``[ros]``, no clock (one line each).
    """
    load_ros()
    plan = dispatch_plan(scenario)  # a mistake in [ros] is reported before ROS is reached
    rospy, master = init_node(options.name, options.ros_args)
    sigterm_as_interrupt()
    node = _Node(scenario, options, rospy, master, plan)
    end = options.end
    if end is None:
        end = scenario.end if scenario.end is not None else scenario.horizon
    reached = False
    error: str | None = None
    try:
        node.connect()
        reached = node.run(end)
    except KeyboardInterrupt:
        pass
    except SmtPlanError as exc:
        error = str(exc)
        node.log.emit(node.ex.now if node.ex else 0, "error", text=error)
        raise
    finally:
        interrupted = not reached and error is None
        if interrupted:
            node.log.emit(node.ex.now if node.ex else 0, "warning", text="interrupted")
        node.stop_goals()
        summary: dict[str, Any] = {}
        if node.ex is not None:
            summary = run_summary(
                node.ex, scenario, interrupted=interrupted, error=error, sim=False
            )
            summary["ros"] = node.ros_summary()
            if node.outdir is not None:
                write_outputs(
                    node.outdir, node.ex, summary, scenario.name, timeline=options.timeline
                )
        node.close()
        # let the cancels go out before the node's connections close
        time.sleep(0.2)
        rospy.signal_shutdown("the run ended")
    if node.ex is None:  # stopped while waiting for the servers or the clock
        raise KeyboardInterrupt
    return RunResult(node.ex, summary, node.outdir)
