"""The robot's behaviours: what a dispatched domain behaviour does in the world.

Each behaviour is started at dispatch (:meth:`Behaviour.begin`, which may fail at once),
stepped after every physics step (:meth:`Behaviour.step`) until it returns an outcome, and
ended (:meth:`Behaviour.end`) when it finishes or is cancelled.  None reports success before
``min_end`` (the dispatch time plus the message's ``min_duration_ms``).

- ``move_to(room)`` or ``move_to(place)``: drive to the room's robot spot, or to the place (or
  to the message's target); succeed on arrival; fail when no path exists or when the robot
  makes no progress for the world's ``stuck_timeout_ms`` (blocked by an obstacle, pinned by a
  child).
- ``say(message, loudness)``: a sound lasting ``max(min_duration_ms, duration_ms)``.
- ``display(message)``: turn to the nearest awake person and show the message as long.
- ``knock(room)``: fail at once unless the robot stands outside the room within ``reach`` of
  one of its doors; else knock (a short sound in the room) for ``duration_ms`` (1 s).
- ``wait``: do nothing in the world for ``max(min_duration_ms, duration_ms)``.
- ``escort(room, child)``: fail at once unless the child has reacted to the come message;
  drive to him until within ``join_distance``, then lead him to the room's robot spot,
  stopping while he is more than ``wait_distance`` behind; succeed when robot and child are
  both inside the room (by their radius), fail if he stays more than ``lost_distance`` away
  for ``lost_ms``.

Behaviours that use the robot's base (moving or turning it) exclude each other: a new one
pre-empts the running one, which then fails; one refused at once (:meth:`Behaviour.refuse`)
pre-empts nothing.  :class:`RunningBehaviours` keeps the behaviours in progress, their dispatch
timeouts and the feedback they produce; a world action that is broken fails at once.

A behaviour sees the world only through :class:`WorldOps` (the world's frozen description,
the robot's body and path planner, the rooms of bodies, the line of sight, the sound, the
screen and the world's event record) and the child it escorts only through :class:`ChildOps`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Collection
from typing import Any, Protocol

from smtplan.core.refs import ActivityRef
from smtplan.execution.interfaces import DispatchMessage, Feedback, FeedbackStatus
from smtplan.sim.binding import ActionSpec, Binding
from smtplan.sim.bodies import Mover
from smtplan.sim.children import TomState
from smtplan.sim.geometry import Point
from smtplan.sim.layout import ROBOT, WorldConfig

__all__ = [
    "Behaviour",
    "ChildOps",
    "Display",
    "Escort",
    "Knock",
    "MoveTo",
    "Outcome",
    "RunningBehaviours",
    "Say",
    "Wait",
    "WorldOps",
    "make_behaviour",
]

Event = dict[str, Any]


class ChildOps(Protocol):
    """What a behaviour may see and do of the child it talks to (Tom implements it)."""

    @property
    def name(self) -> str: ...
    @property
    def state(self) -> TomState: ...
    @property
    def waiting_for_robot(self) -> bool: ...
    @property
    def position(self) -> Point: ...
    @property
    def destination(self) -> Point: ...
    @property
    def radius(self) -> float: ...

    def follow(self, leader: Mover, now: int) -> list[Event]: ...
    def release(self, now: int, room: str | None) -> list[Event]: ...


class WorldOps(Protocol):
    """What a behaviour may see and do of the world it acts in (the world implements it)."""

    @property
    def config(self) -> WorldConfig: ...
    @property
    def robot(self) -> Mover: ...
    @property
    def child(self) -> ChildOps: ...

    def robot_path(self, goal: Point) -> list[Point] | None: ...
    def nearest_room(self, p: Point) -> str: ...
    def room_of(self, body: str) -> str: ...
    def line_of_sight(self, a: Point, b: Point) -> bool: ...
    def nearest_awake_child(self) -> Point | None: ...
    def knock(self, activity_id: int, room: str, loudness: float, now: int) -> None: ...
    def emit(self, events: Collection[Event]) -> None: ...
    def start_sound(
        self, activity_id: int, message: str, loudness: float, now: int, until: int
    ) -> None: ...
    def stop_sound(self, activity_id: int) -> None: ...
    def show(self, activity_id: int, message: str, now: int) -> None: ...
    def hide(self, activity_id: int) -> None: ...


Outcome = tuple[FeedbackStatus, str]

#: how far the escort's meeting target may move (metres) before the robot re-plans
_REPLAN_DISTANCE = 0.2


def _ok() -> Outcome:
    return (FeedbackStatus.SUCCEEDED, "")


def _fail(reason: str) -> Outcome:
    return (FeedbackStatus.FAILED, reason)


class _Progress:
    """Watch a remaining distance: no decrease by ``step`` metres for ``bound`` ms is stuck."""

    def __init__(self, now: int, remaining: float, step: float, bound: int) -> None:
        self.step = step
        self.bound = bound
        self.reset(now, remaining)

    def reset(self, now: int, remaining: float) -> None:
        self.best = remaining
        self.since = now

    def stuck(self, now: int, remaining: float) -> bool:
        # progress is measured against the best so far, so sliding to and fro along an
        # obstacle, or creeping by millimetres, does not count as getting anywhere
        if remaining < self.best - self.step:
            self.reset(now, remaining)
        return now - self.since >= self.bound


class Behaviour(ABC):
    """A running behaviour of the robot.

    Parameters
    ----------
    world:
        The world it acts in.
    activity_id:
        The planner's activity it carries out.
    spec:
        The world action and its parameters.
    min_end:
        The earliest time (ms) it may report success.
    target:
        A navigation goal given by the dispatch message, if any.
    """

    #: whether it moves or turns the robot (such behaviours pre-empt each other)
    uses_base = False

    def __init__(
        self,
        world: WorldOps,
        activity_id: int,
        spec: ActionSpec,
        min_end: int,
        target: Point | None = None,
    ) -> None:
        self.world = world
        self.activity_id = activity_id
        self.spec = spec
        self.min_end = min_end
        self.target = target

    def refuse(self, now: int) -> Outcome | None:
        """Return the outcome of a behaviour that cannot start at all, before it pre-empts."""
        return None

    def begin(self, now: int) -> Outcome | None:
        """Start at ``now``; return an outcome to finish at once."""
        return None

    @abstractmethod
    def step(self, now: int) -> Outcome | None:
        """Advance after a physics step; return an outcome when finished."""

    @abstractmethod
    def end(self, now: int) -> None:
        """Stop (finished, failed, pre-empted or cancelled) and release what it holds."""

    def _where(self) -> str:
        x, y = self.world.robot.position
        return f"({x:.2f}, {y:.2f})"


class MoveTo(Behaviour):
    """Drive to a room's robot spot; succeed on arrival."""

    uses_base = True

    def refuse(self, now: int) -> Outcome | None:
        w = self.world
        assert self.target is not None
        if w.config.room_at(self.target) is None:
            return _fail(
                f"target ({self.target[0]:.2f}, {self.target[1]:.2f}) is outside the building"
            )
        self._path = w.robot_path(self.target)
        if self._path is None:
            return _fail(f"no path from {w.room_of(ROBOT)} to {w.nearest_room(self.target)}")
        return None

    def begin(self, now: int) -> Outcome | None:
        w = self.world
        assert self._path is not None  # refuse() planned it
        w.robot.follow(self._path, w.config.robot.max_speed, w.config.robot.arrive_tolerance)
        self._progress = _Progress(
            now, w.robot.remaining(), w.config.stuck_progress, w.config.stuck_timeout_ms
        )
        return None

    def step(self, now: int) -> Outcome | None:
        robot = self.world.robot
        if robot.moving:
            remaining = robot.remaining()
            # the map may not know an obstacle (a [[wall]], a child in the way): the only
            # sign is that the robot stops getting closer
            if self._progress.stuck(now, remaining):
                return _fail(
                    f"stuck: no progress for {self._progress.bound / 1000:g} s at "
                    f"{self._where()}, {remaining:.2f} m from the goal"
                )
            return None
        # arrived early: hold still until the planned minimum duration has passed
        return _ok() if now >= self.min_end else None

    def end(self, now: int) -> None:
        self.world.robot.stop()


class Say(Behaviour):
    """Make a sound of a loudness for a while; the world decides who hears it."""

    def begin(self, now: int) -> Outcome | None:
        spec = self.spec
        speaking = spec.duration_ms or self.world.config.robot.speaking_ms
        # the sound lasts as long as the plan says it does, and at least its speaking time
        self.until = max(self.min_end, now + speaking)
        assert spec.message is not None
        self.world.start_sound(self.activity_id, spec.message, spec.loudness, now, self.until)
        return None

    def step(self, now: int) -> Outcome | None:
        return _ok() if now >= self.until else None

    def end(self, now: int) -> None:
        self.world.stop_sound(self.activity_id)


class Display(Behaviour):
    """Show a message on the screen, turned towards the nearest awake child."""

    uses_base = True

    def begin(self, now: int) -> Outcome | None:
        showing = self.spec.duration_ms or self.world.config.robot.display_ms
        self.until = max(self.min_end, now + showing)
        assert self.spec.message is not None
        self.world.show(self.activity_id, self.spec.message, now)
        # the screen is on from the start, but is readable only once it faces the child
        self._face()
        return None

    def step(self, now: int) -> Outcome | None:
        if now >= self.until:
            return _ok()
        self._face()  # keep facing the child, who may be moving
        return None

    def _face(self) -> None:
        w = self.world
        me = w.robot.position
        p = w.nearest_awake_child()
        if p is not None:  # in a world without people the screen stays as it is
            w.robot.face(math.atan2(p[1] - me[1], p[0] - me[0]))

    def end(self, now: int) -> None:
        self.world.hide(self.activity_id)
        self.world.robot.stop()


class Escort(Behaviour):
    """Fetch the child, then lead him into the room (he follows the robot)."""

    uses_base = True

    def refuse(self, now: int) -> Outcome | None:
        tom = self.world.child
        if tom.waiting_for_robot:
            return None
        why = {
            TomState.PLAYING: "he was never told to come",
            TomState.TOLD: "he has not reacted yet",
        }.get(tom.state, "he is already at his seat")
        return _fail(f"{tom.name} is not waiting for the robot ({why})")

    def begin(self, now: int) -> Outcome | None:
        w = self.world
        assert self.target is not None and self.spec.room is not None
        self.room = w.config.room(self.spec.room)
        self.phase = "meet"
        self._meet_goal: Point | None = None
        self._lost_since: int | None = None
        self._waiting = False
        self._progress = _Progress(
            now, math.inf, w.config.stuck_progress, w.config.stuck_timeout_ms
        )
        return self._plan_meet(now)

    def _plan_meet(self, now: int) -> Outcome | None:
        w = self.world
        # head for where he is going, not where he is: a walking child is a moving target,
        # but his waiting place is fixed, so the path (and the stuck watch) stay valid
        goal = w.child.destination
        if self._meet_goal is not None and math.dist(goal, self._meet_goal) < _REPLAN_DISTANCE:
            return None
        path = w.robot_path(goal)
        if path is None:
            return _fail(f"no path to {w.child.name} in {w.room_of(w.child.name)}")
        self._meet_goal = goal
        w.robot.follow(path, w.config.robot.max_speed, w.config.robot.arrive_tolerance)
        self._progress.reset(now, w.robot.remaining())
        return None

    def _lead(self, now: int) -> Outcome | None:
        w = self.world
        if self.phase == "meet":
            self.phase = "lead"
            w.emit(w.child.follow(w.robot, now))
        assert self.target is not None
        path = w.robot_path(self.target)
        if path is None:
            return _fail(f"no path from {w.room_of(ROBOT)} to {self.room.name}")
        w.robot.follow(path, w.config.robot.max_speed, w.config.robot.arrive_tolerance)
        self._progress.reset(now, w.robot.remaining())
        self._waiting = False
        return None

    def step(self, now: int) -> Outcome | None:
        w = self.world
        robot, tom = w.robot, w.child
        gap = math.dist(robot.position, tom.position)
        if self.phase == "meet":
            # he joins once he is close and can see the robot (not through a wall)
            if gap <= w.config.escort.join_distance and w.line_of_sight(
                robot.position, tom.position
            ):
                return self._lead(now)
            outcome = self._plan_meet(now)
            if outcome is not None:
                return outcome
            if robot.moving and self._progress.stuck(now, robot.remaining()):
                return _fail(f"stuck on the way to {tom.name}: no progress at {self._where()}")
            return None
        # leading: watch that he keeps up
        esc = w.config.escort
        if gap > esc.lost_distance:
            self._lost_since = now if self._lost_since is None else self._lost_since
            if now - self._lost_since >= esc.lost_ms:
                return _fail(
                    f"lost {tom.name}: more than {esc.lost_distance:g} m behind for "
                    f"{esc.lost_ms / 1000:g} s"
                )
        else:
            self._lost_since = None
        radius = w.config.robot.radius
        # both wholly inside (by their radius), not merely over the threshold
        inside = (
            self.room.depth(robot.position) >= radius
            and self.room.depth(tom.position) >= tom.radius
        )
        if inside and now >= self.min_end:
            return _ok()
        if gap > esc.wait_distance and robot.moving:
            # stop and wait for him; waiting is not being stuck
            self._waiting = True
            robot.stop()
        elif self._waiting and gap <= esc.wait_distance:
            self._waiting = False
            return self._lead(now)
        if self._waiting:
            self._progress.reset(now, self._progress.best)
        elif robot.moving and self._progress.stuck(now, robot.remaining()):
            return _fail(f"stuck while escorting {tom.name}: no progress at {self._where()}")
        return None

    def end(self, now: int) -> None:
        w = self.world
        w.robot.stop()
        w.emit(w.child.release(now, w.room_of(w.child.name)))


class Knock(Behaviour):
    """Knock at a door of a room from outside it (a short sound in the room)."""

    def refuse(self, now: int) -> Outcome | None:
        w = self.world
        room = self.spec.room
        assert room is not None
        if w.room_of(ROBOT) == room:
            return _fail(f"the robot is already inside {room}")
        me = w.robot.position
        nearest = min(math.dist(me, d.at) for d in w.config.doors_of(room))
        if nearest > self.spec.reach:
            return _fail(
                f"not at a door of {room}: the nearest is {nearest:.2f} m away "
                f"(reach {self.spec.reach:g} m)"
            )
        return None

    def begin(self, now: int) -> Outcome | None:
        assert self.spec.room is not None
        self.until = max(self.min_end, now + (self.spec.duration_ms or 1000))
        self.world.knock(self.activity_id, self.spec.room, self.spec.loudness, now)
        return None

    def step(self, now: int) -> Outcome | None:
        return _ok() if now >= self.until else None

    def end(self, now: int) -> None:
        return None


class Wait(Behaviour):
    """Do nothing in the world for a while (a behaviour with no physical effect)."""

    def begin(self, now: int) -> Outcome | None:
        self.until = max(self.min_end, now + (self.spec.duration_ms or 0))
        return None

    def step(self, now: int) -> Outcome | None:
        return _ok() if now >= self.until else None

    def end(self, now: int) -> None:
        return None


_KINDS: dict[str, type[Behaviour]] = {
    "display": Display,
    "escort": Escort,
    "knock": Knock,
    "move_to": MoveTo,
    "say": Say,
    "wait": Wait,
}


def make_behaviour(
    world: WorldOps, activity_id: int, spec: ActionSpec, min_end: int, target: Point | None
) -> Behaviour:
    """Create the behaviour object for a world action."""
    return _KINDS[spec.action](world, activity_id, spec, min_end, target)


#: what a broken action's immediate failure says (by the part that broke)
_BROKEN = {
    "display": "screen broken",
    "escort": "base broken",
    "knock": "arm broken",
    "move_to": "base broken",
    "say": "speaker broken",
    "wait": "robot broken",
}


class RunningBehaviours:
    """The robot's behaviours in progress, their dispatch timeouts and their feedback.

    Parameters
    ----------
    world:
        The world they act in.
    binding:
        The world actions of the domain's behaviours.
    broken:
        World actions that fail at once.
    """

    def __init__(self, world: WorldOps, binding: Binding, broken: frozenset[str]) -> None:
        self.world = world
        self.binding = binding
        self.broken = broken
        self._running: dict[int, Behaviour] = {}
        self._deadlines: dict[int, tuple[int, int] | None] = {}  # (at, timeout)
        self._feedback: list[Feedback] = []

    def target(self, behaviour: ActivityRef) -> Point | None:
        """Return the navigation goal of a move or escort behaviour, None for the others."""
        spec = self.binding.action(behaviour)
        if spec is None or spec.action not in ("move_to", "escort"):
            return None
        config = self.world.config
        if spec.place is not None:
            return config.place(spec.place)
        assert spec.room is not None
        return config.place(config.room(spec.room).robot_spot)

    def start(self, message: DispatchMessage, now: int) -> bool:
        """Start a behaviour at ``now``; return whether it runs (else its feedback is kept).

        Raises
        ------
        ValueError
            If the activity is already running (dispatched twice).
        """
        aid = message.activity_id
        if aid in self._running:
            raise ValueError(f"activity {aid} is already running")
        spec = self.binding.action(message.behaviour)
        if spec is None:
            self._feedback.append(
                Feedback(
                    aid, FeedbackStatus.FAILED, now, f"no world action for {message.behaviour}"
                )
            )
            return False
        # a broken part fails at once, like a robot whose screen is dead
        if spec.action in self.broken:
            self._feedback.append(Feedback(aid, FeedbackStatus.FAILED, now, _BROKEN[spec.action]))
            return False
        target = message.target if message.target is not None else self.target(message.behaviour)
        # durations count from the dispatch time, not from the (earlier) step it landed on
        min_end = message.time + max(0, message.min_duration_ms)
        behaviour = make_behaviour(self.world, aid, spec, min_end, target)
        refused = behaviour.refuse(now)
        if refused is not None:
            self._feedback.append(Feedback(aid, refused[0], now, refused[1]))
            return False
        if behaviour.uses_base:
            for other_id, other in list(self._running.items()):
                if other.uses_base:
                    self._finish(
                        other_id,
                        (
                            FeedbackStatus.FAILED,
                            f"pre-empted by activity {aid} ({message.behaviour})",
                        ),
                        now,
                    )
        outcome = behaviour.begin(now)
        if outcome is not None:
            behaviour.end(now)
            self._feedback.append(Feedback(aid, outcome[0], now, outcome[1]))
            return False
        self._running[aid] = behaviour
        timeout = message.timeout_ms
        self._deadlines[aid] = (message.time + timeout, timeout) if timeout > 0 else None
        return True

    def step(self, now: int) -> None:
        """Advance every running behaviour after a physics step; finish those that are done."""
        for aid in list(self._running):
            behaviour = self._running[aid]
            outcome = behaviour.step(now)
            deadline = self._deadlines[aid]
            # honour the dispatch timeout here too, so the world alone never runs forever
            if outcome is None and deadline is not None and now >= deadline[0]:
                outcome = (FeedbackStatus.FAILED, f"timed out after {deadline[1]} ms")
            if outcome is not None:
                self._finish(aid, outcome, now)

    def cancel(self, activity_id: int, now: int) -> bool:
        """Stop a behaviour silently; return whether it was running.

        No feedback about it is given afterwards, also none produced before.
        """
        behaviour = self._running.pop(activity_id, None)
        self._deadlines.pop(activity_id, None)
        if behaviour is not None:
            behaviour.end(now)
        return behaviour is not None

    def forget(self, activity_id: int) -> None:
        """Drop the feedback of an activity not yet taken (the executive gave up on it)."""
        self._feedback = [f for f in self._feedback if f.activity_id != activity_id]

    def running(self) -> tuple[int, ...]:
        """Return the ids of the behaviours running now."""
        return tuple(self._running)

    def take_feedback(self) -> list[Feedback]:
        """Return and forget the feedback produced so far."""
        out, self._feedback = self._feedback, []
        return out

    def _finish(self, activity_id: int, outcome: Outcome, now: int) -> None:
        behaviour = self._running.pop(activity_id)
        self._deadlines.pop(activity_id, None)
        behaviour.end(now)
        self._feedback.append(Feedback(activity_id, outcome[0], now, outcome[1]))
