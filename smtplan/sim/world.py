"""The simulated hospital: a pymunk world that senses and acts for the closed-loop executive.

:class:`SimWorld` owns the physics space, the robot, Tom and John, and a simulated clock in
integer milliseconds that advances in fixed steps of ``dt_ms``.  It never sleeps and never
opens a window; with the same seed it does the same thing.  The executive talks to it through
two facades that share the world's clock:

- :attr:`SimWorld.sensors` (a :class:`SimSensors`, an ``execution.SensorSource``): ``poll(now)``
  advances the world to ``now`` and returns a :class:`Reading` for each sensor whose value
  changed since the last poll, stamped with the time it changed (the first poll also gives
  the initial values, at time 0);
- :attr:`SimWorld.executor` (a :class:`SimExecutor`, an ``execution.Executor``):
  ``dispatch`` starts a behaviour, ``poll(now)`` advances the world to ``now`` and returns the
  feedback produced since the last call, ``cancel`` stops a behaviour silently.

Both ``poll`` methods call :meth:`SimWorld.advance_to`, which is idempotent, so the executive
may call them in either order within a tick.

What the children perceive is decided here.  A sound is *heard* by Tom while he is in the
robot's room; the screen is *seen* by Tom when he is within ``view_distance`` of the robot,
inside the ``view_angle`` cone of its front and not behind a wall.  A sound made in John's room
may wake him (:class:`~smtplan.sim.children.John`); a sound elsewhere never does.  Which room a
body is in is sticky: it changes once the body is ``room_hysteresis`` metres inside another
room, so a child standing on a threshold does not make a sensor flicker.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pymunk

import smtplan.sim.geometry as geo
from smtplan.core.refs import ActivityRef, Reading
from smtplan.ddl.model import Domain
from smtplan.execution.interfaces import DispatchMessage, Feedback, FeedbackStatus
from smtplan.sim.behaviours import Behaviour, make_behaviour
from smtplan.sim.bodies import Mover, add_walls, wrap_angle
from smtplan.sim.children import John, Tom
from smtplan.sim.config import (
    ROBOT,
    Locate,
    SensorSpec,
    WorldConfig,
    check_against_domain,
    load_world_config,
)
from smtplan.sim.geometry import Point
from smtplan.sim.navigation import NavMap
from smtplan.sim.recording import (
    TrajectorySample,
    format_trajectory_csv,
    trajectories_by_body,
)

__all__ = ["SimExecutor", "SimSensors", "SimWorld"]

#: margin (metres) that paths keep from walls beyond a body's radius, in non-convex rooms
_NAV_MARGIN = 0.05
#: what a broken action's immediate failure says
_BROKEN = {
    "display": "screen broken",
    "say": "speaker broken",
    "move_to": "base broken",
    "escort": "base broken",
}

Event = dict[str, Any]


class SimWorld:
    """The hospital world: physics, bodies, behaviours, sensors, clock and recording.

    Parameters
    ----------
    config:
        The world (see :func:`~smtplan.sim.config.load_world_config`).
    seed:
        Seeds the world's only random generator, from which the children's are spawned.
    domain:
        When given, the world is checked against it and reports exactly the sensors it
        declares; without it, every sensor of the world file that is not ``optional``.

    Raises
    ------
    WorldError
        If the world does not fit ``domain`` or a door's waypoints fall outside its rooms.
    """

    def __init__(self, config: WorldConfig, *, seed: int, domain: Domain | None = None) -> None:
        self.config = config
        self.seed = seed
        self.now = 0
        self.steps = 0
        self._dt = config.dt_ms / 1000.0
        # one generator from the seed; each child gets an independent stream spawned from it,
        # so what John draws never shifts where Tom plays
        rng = np.random.default_rng(seed)
        tom_rng, john_rng = rng.spawn(2)
        space = pymunk.Space()
        space.iterations = 10
        space.collision_slop = 0.002  # the default 0.1 is pixels, far too much in metres
        add_walls(space, config.wall_segments, config.wall_thickness)
        self.space = space
        rp, tp, jp = config.robot, config.tom, config.john
        self.robot = Mover(
            space,
            radius=rp.radius,
            mass=rp.mass,
            position=config.place(rp.start),
            angle=math.radians(rp.heading),
            max_speed=rp.max_speed,
            turn_rate=rp.turn_rate,
        )
        tom_mover = Mover(
            space,
            radius=tp.radius,
            mass=tp.mass,
            position=config.place(tp.start),
            angle=0.0,
            max_speed=max(tp.walk_speed, tp.play_speed),
            turn_rate=4.0,
        )
        john_mover = Mover(
            space,
            radius=jp.radius,
            mass=jp.mass,
            position=config.place(jp.bed),
            angle=0.0,
            max_speed=0.5,
            turn_rate=2.0,
        )
        self.robot_nav = NavMap(config, rp.radius + _NAV_MARGIN)
        self.tom = Tom(tp, config, tom_mover, NavMap(config, tp.radius + _NAV_MARGIN), tom_rng)
        self.john = John(jp, john_mover, john_rng)
        self._movers: dict[str, Mover] = {
            ROBOT: self.robot,
            tp.name: tom_mover,
            jp.name: john_mover,
        }
        self._rooms: dict[str, str] = {
            name: self.robot_nav.room_at(m.position).name for name, m in self._movers.items()
        }
        self._behaviours: dict[int, Behaviour] = {}
        self._deadlines: dict[int, tuple[int, int] | None] = {}  # (at, timeout)
        self._feedback: list[Feedback] = []
        self._sounds: dict[int, str] = {}  # activity id -> message, while it sounds
        self._screen: tuple[int, str] | None = None
        self._events: list[Event] = []
        self._samples: list[TrajectorySample] = []
        self._sensor_specs: tuple[SensorSpec, ...] = (
            check_against_domain(config, domain)
            if domain is not None
            else tuple(s for s in config.sensors if not s.optional)
        )
        self._values: dict[str, str] = {}
        self._readings: list[Reading] = []
        self._read_sensors()
        self._record()
        self.executor = SimExecutor(self)
        self.sensors = SimSensors(self)

    @classmethod
    def load(
        cls,
        path: str | Path | None = None,
        *,
        seed: int,
        overrides: Mapping[str, Any] | None = None,
        locate: Locate | None = None,
        domain: Domain | None = None,
    ) -> SimWorld:
        """Read a world file (None: the default hospital) and build the world.

        Parameters
        ----------
        path:
            The world file.
        seed:
            The random seed.
        overrides:
            A scenario's ``[sim]`` table (keys in :data:`~smtplan.sim.config.OVERRIDE_KEYS`).
        locate:
            Places a key of ``overrides`` in the scenario file, e.g.
            ``lambda parts: source.locate(["sim", *parts])``.
        domain:
            The domain the world must speak (see the class).

        Raises
        ------
        WorldError
            For any mistake in the world file, the overrides or the fit with the domain.
        """
        config = load_world_config(path, overrides=overrides, locate=locate)
        return cls(config, seed=seed, domain=domain)

    # -- the clock -----------------------------------------------------------------------

    def advance_to(self, now_ms: int) -> None:
        """Step the physics until the next step would pass ``now_ms`` (idempotent)."""
        dt = self.config.dt_ms
        while self.now + dt <= now_ms:
            self._step()

    def run_until(self, condition: Callable[[SimWorld], bool], deadline_ms: int) -> bool:
        """Step until ``condition(world)`` holds or the clock reaches ``deadline_ms``.

        Returns
        -------
        bool
            Whether the condition held (checked before each step and at the end).
        """
        dt = self.config.dt_ms
        while not condition(self):
            if self.now + dt > deadline_ms:
                return False
            self._step()
        return True

    def _step(self) -> None:
        for mover in self._movers.values():
            mover.update()
        self.space.step(self._dt)
        self.now += self.config.dt_ms
        self.steps += 1
        now = self.now
        self._track_rooms()
        self.emit(self.john.step(now))
        # behaviours finish before perception, so a sound that ends now is not heard now
        for aid in list(self._behaviours):
            behaviour = self._behaviours[aid]
            outcome = behaviour.step(now)
            deadline = self._deadlines[aid]
            # honour the dispatch timeout here too, so the world alone never runs forever
            if outcome is None and deadline is not None and now >= deadline[0]:
                outcome = (FeedbackStatus.FAILED, f"timed out after {deadline[1]} ms")
            if outcome is not None:
                self._finish(aid, outcome)
        self._perceive(now)
        self.emit(self.tom.step(now))
        self._read_sensors()
        # sample on the period's multiples: the same times for every seed and tick length
        if now % self.config.record_period_ms == 0:
            self._record()

    # -- bodies and rooms ----------------------------------------------------------------

    def position(self, body: str) -> Point:
        """Return the position (metres) of ``robot``, Tom or John."""
        return self._mover(body).position

    def angle(self, body: str) -> float:
        """Return the heading (radians, in (-pi, pi]) of a body."""
        return wrap_angle(self._mover(body).angle)

    def room_of(self, body: str) -> str:
        """Return the room a body is in (sticky at thresholds, see the module)."""
        self._mover(body)
        return self._rooms[body]

    def bodies(self) -> dict[str, tuple[float, float, float, str]]:
        """Return ``{body: (x, y, angle, room)}`` for every body, now."""
        return {
            name: (*m.position, wrap_angle(m.angle), self._rooms[name])
            for name, m in self._movers.items()
        }

    def teleport(self, body: str, position: Point, angle: float | None = None) -> None:
        """Put a body at rest somewhere in the building (for tests and set-ups).

        Raises
        ------
        ValueError
            If ``position`` is outside every room.
        """
        room = self.config.room_at(position)
        if room is None:
            raise ValueError(f"({position[0]}, {position[1]}) is outside the building")
        self._mover(body).teleport(position, angle)
        self._rooms[body] = room.name
        self._read_sensors()

    def _mover(self, body: str) -> Mover:
        try:
            return self._movers[body]
        except KeyError:
            raise KeyError(f"no body {body!r} (bodies: {', '.join(self._movers)})") from None

    def _track_rooms(self) -> None:
        margin = self.config.room_hysteresis
        for name, mover in self._movers.items():
            p = mover.position
            if self.config.room(self._rooms[name]).contains(p):
                continue  # the common case: still in the same room, one polygon test
            for room in self.config.rooms:
                if room.name != self._rooms[name] and room.contains(p) and room.depth(p) >= margin:
                    self._rooms[name] = room.name
                    break

    def line_of_sight(self, a: Point, b: Point) -> bool:
        """Tell whether no wall lies between ``a`` and ``b``."""
        return not any(geo.segments_cross(a, b, p, q) for p, q in self.config.wall_segments)

    def nearest_awake_child(self) -> Tom | John:
        """Return the nearest child who is awake (the nearest child if none is)."""
        me = self.robot.position
        children: list[Tom | John] = [self.tom, self.john]
        # a sleeping child reads no screen: turn to him only if nobody else is there
        awake = [c for c in children if c is self.tom or not self.john.asleep] or children
        return min(awake, key=lambda c: math.dist(me, c.position))

    def screen_visible(self, body: str) -> bool:
        """Tell whether the robot's front (its screen) can be read from ``body`` now."""
        me, p = self.robot.position, self.position(body)
        rp = self.config.robot
        if math.dist(me, p) > rp.view_distance:
            return False
        off = wrap_angle(math.atan2(p[1] - me[1], p[0] - me[0]) - self.robot.angle)
        return abs(off) <= math.radians(rp.view_angle) and self.line_of_sight(me, p)

    # -- perception ----------------------------------------------------------------------

    def start_sound(
        self, activity_id: int, message: str, loudness: float, now: int, until: int
    ) -> None:
        """Make a sound from the robot (called by the say behaviour)."""
        room = self._rooms[ROBOT]
        self._sounds[activity_id] = message
        self.emit(
            [
                {
                    "t": now,
                    "type": "sound",
                    "message": message,
                    "loudness": loudness,
                    "room": room,
                    "until": until,
                    "activity_id": activity_id,
                }
            ]
        )
        # one wake draw per sound, where it starts: a sound elsewhere never reaches John
        if room == self._rooms[self.john.name]:
            self.emit(self.john.hear(now, loudness, message, activity_id))
        self._perceive(now)  # Tom may hear it at once, not a step later

    def stop_sound(self, activity_id: int) -> None:
        """End a sound (its behaviour ended)."""
        self._sounds.pop(activity_id, None)

    def show(self, activity_id: int, message: str, now: int) -> None:
        """Show a message on the robot's screen (called by the display behaviour)."""
        self._screen = (activity_id, message)
        self.emit(
            [
                {
                    "t": now,
                    "type": "display",
                    "message": message,
                    "room": self._rooms[ROBOT],
                    "activity_id": activity_id,
                }
            ]
        )

    def hide(self, activity_id: int) -> None:
        """Clear the screen if it still shows the activity's message."""
        if self._screen is not None and self._screen[0] == activity_id:
            self._screen = None

    def _perceive(self, now: int) -> None:
        tom = self.tom
        come = tom.params.come_message
        heard = self._rooms[ROBOT] == self._rooms[tom.name]
        if heard and come in self._sounds.values():
            self.emit(tom.tell(now, "sound", come))
        if self._screen is not None and self._screen[1] == come and self.screen_visible(tom.name):
            self.emit(tom.tell(now, "display", come))

    # -- behaviours ----------------------------------------------------------------------

    def target(self, behaviour: ActivityRef) -> Point | None:
        """Return the navigation goal of a move or escort behaviour, None for the others."""
        spec = self.config.action(behaviour)
        if spec is None or spec.action not in ("move_to", "escort"):
            return None
        assert spec.room is not None
        return self.config.place(self.config.room(spec.room).robot_spot)

    def dispatch(self, message: DispatchMessage) -> None:
        """Start a behaviour at ``message.time`` (advancing the world to it first).

        Raises
        ------
        ValueError
            If the activity is already running (dispatched twice).
        """
        # the executive may dispatch before polling this tick: catch the world up first
        self.advance_to(message.time)
        aid = message.activity_id
        if aid in self._behaviours:
            raise ValueError(f"activity {aid} is already running")
        now = self.now
        spec = self.config.action(message.behaviour)
        if spec is None:
            self._feedback.append(
                Feedback(
                    aid, FeedbackStatus.FAILED, now, f"no world action for {message.behaviour}"
                )
            )
            return
        # a broken part fails at once, like a robot whose screen is dead
        if spec.action in self.config.broken:
            self._feedback.append(Feedback(aid, FeedbackStatus.FAILED, now, _BROKEN[spec.action]))
            return
        target = message.target if message.target is not None else self.target(message.behaviour)
        # durations count from the dispatch time, not from the (earlier) step it landed on
        min_end = message.time + max(0, message.min_duration_ms)
        behaviour = make_behaviour(self, aid, spec, min_end, target)
        refused = behaviour.refuse(now)
        if refused is not None:
            self._feedback.append(Feedback(aid, refused[0], now, refused[1]))
            return
        if behaviour.uses_base:
            for other_id, other in list(self._behaviours.items()):
                if other.uses_base:
                    self._finish(
                        other_id,
                        (
                            FeedbackStatus.FAILED,
                            f"pre-empted by activity {aid} ({message.behaviour})",
                        ),
                    )
        outcome = behaviour.begin(now)
        if outcome is not None:
            behaviour.end(now)
            self._feedback.append(Feedback(aid, outcome[0], now, outcome[1]))
            return
        self._behaviours[aid] = behaviour
        timeout = message.timeout_ms
        self._deadlines[aid] = (message.time + timeout, timeout) if timeout > 0 else None
        # a sound may have woken John right now: stamp the change now, not a step later
        self._read_sensors()

    def cancel(self, activity_id: int, now: int) -> None:
        """Stop a behaviour at ``now``; no feedback about it is given afterwards."""
        self.advance_to(now)
        behaviour = self._behaviours.pop(activity_id, None)
        self._deadlines.pop(activity_id, None)
        if behaviour is not None:
            behaviour.end(self.now)
            self.emit([{"t": self.now, "type": "cancelled", "activity_id": activity_id}])
            self._read_sensors()
        # the executive gave up on it: a late report would only confuse it
        self._feedback = [f for f in self._feedback if f.activity_id != activity_id]

    def running(self) -> tuple[int, ...]:
        """Return the ids of the behaviours running now."""
        return tuple(self._behaviours)

    def _finish(self, activity_id: int, outcome: tuple[FeedbackStatus, str]) -> None:
        behaviour = self._behaviours.pop(activity_id)
        self._deadlines.pop(activity_id, None)
        behaviour.end(self.now)
        self._feedback.append(Feedback(activity_id, outcome[0], self.now, outcome[1]))

    def take_feedback(self) -> list[Feedback]:
        """Return and forget the feedback produced so far."""
        out, self._feedback = self._feedback, []
        return out

    # -- sensors -------------------------------------------------------------------------

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """Return the names of the sensors this world reports."""
        return tuple(s.name for s in self._sensor_specs)

    def _read_sensors(self) -> None:
        for spec in self._sensor_specs:
            expected_end = None
            if spec.kind == "room_of":
                value = self._rooms[spec.body]
            else:
                value = spec.asleep if self.john.asleep else spec.awake
                wakes_at = self.john.params.wakes_at
                if (
                    self.john.asleep
                    and wakes_at is not None
                    and wakes_at > self.now
                    and self.john.params.predict_wake
                ):
                    expected_end = wakes_at  # a scenario may predict when he wakes
            # report changes only, stamped now: the executive wants events, not samples
            if self._values.get(spec.name) != value:
                self._values[spec.name] = value
                self._readings.append(Reading(self.now, spec.name, value, expected_end, "sim"))

    def take_readings(self) -> list[Reading]:
        """Return and forget the sensor changes produced so far."""
        out, self._readings = self._readings, []
        return out

    # -- recording -----------------------------------------------------------------------

    def emit(self, events: Collection[Event]) -> None:
        """Record world events (dicts with at least ``t`` and ``type``)."""
        self._events.extend(events)

    def events(self) -> list[Event]:
        """Return a copy of the world events so far, in time order."""
        return [dict(e) for e in self._events]

    def events_since(self, index: int) -> list[Event]:
        """Return a copy of the world events from the ``index``-th on (to stream them)."""
        return [dict(e) for e in self._events[index:]]

    def summary(self) -> dict[str, Any]:
        """Return the world's state now, JSON-ready (for a run's ``summary.json``)."""
        counts: dict[str, int] = {}
        for e in self._events:
            counts[e["type"]] = counts.get(e["type"], 0) + 1
        return {
            "seed": self.seed,
            "time_ms": self.now,
            "steps": self.steps,
            "bodies": {
                name: {"x": round(x, 4), "y": round(y, 4), "angle": round(a, 4), "room": room}
                for name, (x, y, a, room) in self.bodies().items()
            },
            "tom": self.tom.state.value,
            "john_asleep": self.john.asleep,
            "events": counts,
        }

    def _record(self) -> None:
        for name, mover in self._movers.items():
            x, y = mover.position
            self._samples.append(
                TrajectorySample(self.now, name, x, y, wrap_angle(mover.angle), self._rooms[name])
            )

    def trajectory(self) -> list[TrajectorySample]:
        """Return every recorded sample, in time then body order."""
        return list(self._samples)

    def trajectory_since(self, index: int) -> list[TrajectorySample]:
        """Return the recorded samples from the ``index``-th on (to stream them)."""
        return self._samples[index:]

    def trajectories(self) -> dict[str, list[Point]]:
        """Return the recorded ``[(x, y), ...]`` line of each body."""
        return trajectories_by_body(self._samples)

    def write_trajectory_csv(self, path: str | Path) -> Path:
        """Write the recorded samples as ``trajectory.csv`` (see :mod:`.recording`)."""
        out = Path(path)
        with out.open("w", encoding="utf-8", newline="\n") as fh:
            fh.write(format_trajectory_csv(self._samples))
        return out


class SimSensors:
    """The world as a sensor source (``execution.SensorSource``)."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def poll(self, now: int) -> list[Reading]:
        """Advance the world to ``now``; return the sensor changes since the last poll."""
        self.world.advance_to(now)
        return self.world.take_readings()


class SimExecutor:
    """The world as the robot's executor (``execution.Executor``)."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def target(self, behaviour: ActivityRef) -> Point | None:
        """Return the navigation goal of a move or escort behaviour, None for the others."""
        return self.world.target(behaviour)

    def dispatch(self, message: DispatchMessage) -> None:
        """Start a behaviour (see :meth:`SimWorld.dispatch`)."""
        self.world.dispatch(message)

    def cancel(self, activity_id: int, now: int) -> None:
        """Stop a behaviour; it gives no feedback afterwards."""
        self.world.cancel(activity_id, now)

    def poll(self, now: int) -> list[Feedback]:
        """Advance the world to ``now``; return the feedback produced since the last call."""
        self.world.advance_to(now)
        return self.world.take_feedback()
