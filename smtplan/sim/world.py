"""The simulated world: a pymunk world that senses and acts for the closed-loop executive.

Its building, bodies and binding to a domain come from a world file (the built-in hospital by
default, :mod:`smtplan.sim.worldfile`).  :class:`SimWorld` is a thin facade over the world's
parts: its bodies and their rooms (:class:`~smtplan.sim.bodies.Bodies`), the people
(:mod:`smtplan.sim.children`), what they
perceive and what the sensors read (:mod:`smtplan.sim.perception`), the robot's running
behaviours (:class:`~smtplan.sim.behaviours.RunningBehaviours`) and the record of events and
trajectories (:class:`~smtplan.sim.recording.Recorder`).  It keeps a simulated clock in
integer milliseconds that advances in fixed steps of ``dt_ms``; it never sleeps and never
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
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import ActivityRef, Reading
from smtplan.ddl.model import Domain
from smtplan.execution.interfaces import DispatchMessage, Feedback
from smtplan.scenario.simtable import SimSetting, SimTable
from smtplan.sim.behaviours import RunningBehaviours
from smtplan.sim.binding import check_against_domain
from smtplan.sim.bodies import Bodies, BodyState, wrap_angle
from smtplan.sim.children import John, Tom
from smtplan.sim.geometry import Point
from smtplan.sim.layout import WorldConfig
from smtplan.sim.navigation import NavMap
from smtplan.sim.perception import Perception, WorldSensors
from smtplan.sim.recording import (
    Recorder,
    TrajectorySample,
    format_trajectory_csv,
    trajectories_by_body,
)
from smtplan.sim.worldfile import load_world_config

__all__ = ["SimExecutor", "SimSensors", "SimWorld"]

#: margin (metres) that paths keep from walls beyond a body's radius, in non-convex rooms
_NAV_MARGIN = 0.05

Event = dict[str, Any]


class SimWorld:
    """A simulated world: bodies, people, perception, behaviours, clock and recording.

    Parameters
    ----------
    config:
        The world (see :func:`~smtplan.sim.worldfile.load_world_config`).
    seed:
        Seeds the world's only random generator, from which the people's are spawned.
    domain:
        When given, the world is checked against it and reports exactly the sensors it
        declares; without it, every sensor of the world file that is not ``optional``.
    builtin:
        Where the scenario asks for this world when it is the built-in one: a misfit with
        ``domain`` is placed there (the user cannot edit the package's world file).

    Raises
    ------
    WorldError
        If the world does not fit ``domain`` or a door's waypoints fall outside its rooms.
    """

    def __init__(
        self,
        config: WorldConfig,
        *,
        seed: int,
        domain: Domain | None = None,
        builtin: SourcePos | None = None,
    ) -> None:
        self.config = config
        self.seed = seed
        self.now = 0
        self.steps = 0
        self._dt = config.dt_ms / 1000.0
        # one generator from the seed; each person gets an independent stream spawned from
        # it, so what John draws never shifts where Tom plays (and a world without Tom draws
        # for John what the hospital's John draws)
        rng = np.random.default_rng(seed)
        tom_rng, john_rng = rng.spawn(2)
        self._bodies = Bodies(config)
        self.robot = self._bodies.robot
        tp, jp = config.tom, config.john
        self._robot_nav = NavMap(config, config.robot.radius + _NAV_MARGIN)
        #: the follower and the resident (None where the world has no such person)
        self.tom: Tom | None = None
        self.john: John | None = None
        if tp is not None:
            self.tom = Tom(
                tp,
                config,
                self._bodies.mover(tp.name),
                NavMap(config, tp.radius + _NAV_MARGIN),
                tom_rng,
            )
        if jp is not None:
            self.john = John(jp, self._bodies.mover(jp.name), john_rng)
        self._recorder = Recorder()
        self._perception = Perception(
            config, self._bodies, self.tom, self.john, self._recorder.emit
        )
        reported = (
            check_against_domain(config.binding, domain, rooms=config.room_names, builtin=builtin)
            if domain is not None
            else tuple(s for s in config.binding.sensors if not s.optional)
        )
        self._sensing = WorldSensors(reported, self._bodies, self.john)
        self._behaviours = RunningBehaviours(self, config.binding, config.broken)
        self._sensing.read(self.now)
        self._record()
        self.executor = SimExecutor(self)
        self.sensors = SimSensors(self)

    @classmethod
    def load(
        cls,
        path: str | Path | None = None,
        *,
        seed: int,
        settings: Iterable[SimSetting] = (),
        domain: Domain | None = None,
        path_pos: SourcePos | None = None,
        scenario_pos: SourcePos | None = None,
    ) -> SimWorld:
        """Read a world file (None: the default hospital) and build the world.

        Parameters
        ----------
        path:
            The world file.
        seed:
            The random seed.
        settings:
            The world settings of a scenario's ``[sim]`` table, placed in the scenario.
        domain:
            The domain the world must speak (see the class).
        path_pos:
            Where ``path`` is written, to place a missing file.
        scenario_pos:
            Where the scenario asks for the default world, to place its misfit with the
            domain (see the class's ``builtin``).

        Raises
        ------
        WorldError
            For any mistake in the world file, the settings or the fit with the domain.
        """
        config = load_world_config(path, settings=settings, path_pos=path_pos)
        return cls(config, seed=seed, domain=domain, builtin=scenario_pos if path is None else None)

    @classmethod
    def from_table(
        cls,
        table: SimTable,
        *,
        seed: int,
        domain: Domain | None = None,
        scenario: str | None = None,
    ) -> SimWorld:
        """Build the world a scenario's ``[sim]`` table describes, with ``seed``.

        ``scenario`` is the scenario file's path: a misfit of the built-in world with the
        domain is placed at its ``[sim]`` table, or at its first line when it has none.
        """
        where = table.pos
        if where is None and scenario is not None:
            where = SourcePos(scenario, 1, 1)
        return cls.load(
            table.world,
            seed=seed,
            settings=table.settings,
            domain=domain,
            path_pos=table.world_pos,
            scenario_pos=where,
        )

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
        self._bodies.step(self._dt)
        self.now += self.config.dt_ms
        self.steps += 1
        now = self.now
        if self.john is not None:
            self.emit(self.john.step(now))
        # behaviours finish before perception, so a sound that ends now is not heard now
        self._behaviours.step(now)
        self._perception.perceive(now)
        if self.tom is not None:
            self.emit(self.tom.step(now))
        self._sensing.read(now)
        # sample on the period's multiples: the same times for every seed and tick length
        if now % self.config.record_period_ms == 0:
            self._record()

    # -- bodies and rooms ----------------------------------------------------------------

    def position(self, body: str) -> Point:
        """Return the position (metres) of a body (``robot``, or a person by name)."""
        return self._bodies.mover(body).position

    def angle(self, body: str) -> float:
        """Return the heading (radians, in (-pi, pi]) of a body."""
        return wrap_angle(self._bodies.mover(body).angle)

    def room_of(self, body: str) -> str:
        """Return the room a body is in (sticky at thresholds, see :mod:`.bodies`)."""
        return self._bodies.room_of(body)

    def bodies(self) -> dict[str, BodyState]:
        """Return ``{body: (x, y, angle, room)}`` for every body, now."""
        return self._bodies.states()

    def teleport(self, body: str, position: Point, angle: float | None = None) -> None:
        """Put a body at rest somewhere in the building (for tests and set-ups).

        Raises
        ------
        ValueError
            If ``position`` is outside every room.
        """
        self._bodies.teleport(body, position, angle)
        self._perception.resync()
        self._sensing.read(self.now)

    # -- what behaviours see and do (WorldOps) -------------------------------------------

    @property
    def child(self) -> Tom:
        """The follower, whom the robot tells to come and escorts.

        Raises
        ------
        WorldError
            In a world without one (the world file's reader refuses an escort there).
        """
        if self.tom is None:
            raise WorldError("this world has no follower ([tom])")
        return self.tom

    def robot_path(self, goal: Point) -> list[Point] | None:
        """Return the robot's waypoints from where it is to ``goal`` (None: no path)."""
        return self._robot_nav.path(self.robot.position, goal)

    def nearest_room(self, p: Point) -> str:
        """Return the name of the room containing ``p`` (the nearest one outside)."""
        return self.config.nearest_room(p).name

    def line_of_sight(self, a: Point, b: Point) -> bool:
        """Tell whether no wall lies between ``a`` and ``b``."""
        return self._perception.line_of_sight(a, b)

    def nearest_awake_child(self) -> Point | None:
        """Return where the nearest person who is awake is (the nearest one if none is; None
        in a world without people)."""
        person = self._perception.nearest_awake_child()
        return person.position if person is not None else None

    def screen_visible(self, body: str) -> bool:
        """Tell whether the robot's front (its screen) can be read from ``body`` now."""
        return self._perception.screen_visible(body)

    def start_sound(
        self, activity_id: int, message: str, loudness: float, now: int, until: int
    ) -> None:
        """Make a sound from the robot (called by the say behaviour)."""
        self._perception.start_sound(activity_id, message, loudness, now, until)

    def stop_sound(self, activity_id: int) -> None:
        """End a sound (its behaviour ended)."""
        self._perception.stop_sound(activity_id)

    def knock(self, activity_id: int, room: str, loudness: float, now: int) -> None:
        """Knock at a door of ``room`` (called by the knock behaviour)."""
        self._perception.knock(activity_id, room, loudness, now)

    def show(self, activity_id: int, message: str, now: int) -> None:
        """Show a message on the robot's screen (called by the display behaviour)."""
        self._perception.show(activity_id, message, now)

    def hide(self, activity_id: int) -> None:
        """Clear the screen if it still shows the activity's message."""
        self._perception.hide(activity_id)

    # -- behaviours ----------------------------------------------------------------------

    def target(self, behaviour: ActivityRef) -> Point | None:
        """Return the navigation goal of a move or escort behaviour, None for the others."""
        return self._behaviours.target(behaviour)

    def dispatch(self, message: DispatchMessage) -> None:
        """Start a behaviour at ``message.time`` (advancing the world to it first).

        Raises
        ------
        ValueError
            If the activity is already running (dispatched twice).
        """
        # the executive may dispatch before polling this tick: catch the world up first
        self.advance_to(message.time)
        if self._behaviours.start(message, self.now):
            # a sound may have woken John right now: stamp the change now, not a step later
            self._sensing.read(self.now)

    def cancel(self, activity_id: int, now: int) -> None:
        """Stop a behaviour at ``now``; no feedback about it is given afterwards."""
        self.advance_to(now)
        if self._behaviours.cancel(activity_id, self.now):
            self.emit([{"t": self.now, "type": "cancelled", "activity_id": activity_id}])
            self._sensing.read(self.now)
        # the executive gave up on it: a late report would only confuse it
        self._behaviours.forget(activity_id)

    def running(self) -> tuple[int, ...]:
        """Return the ids of the behaviours running now."""
        return self._behaviours.running()

    def take_feedback(self) -> list[Feedback]:
        """Return and forget the feedback produced so far."""
        return self._behaviours.take_feedback()

    # -- sensors -------------------------------------------------------------------------

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """Return the names of the sensors this world reports."""
        return self._sensing.names

    def take_readings(self) -> list[Reading]:
        """Return and forget the sensor changes produced so far."""
        return self._sensing.take()

    # -- recording -----------------------------------------------------------------------

    def emit(self, events: Collection[Event]) -> None:
        """Record world events (dicts with at least ``t`` and ``type``)."""
        self._recorder.emit(events)

    def events(self) -> list[Event]:
        """Return a copy of the world events so far, in time order."""
        return self._recorder.events()

    def events_since(self, index: int) -> list[Event]:
        """Return a copy of the world events from the ``index``-th on (to stream them)."""
        return self._recorder.events_since(index)

    def summary(self) -> dict[str, Any]:
        """Return the world's state now, JSON-ready (for a run's ``summary.json``)."""
        return {
            "seed": self.seed,
            "time_ms": self.now,
            "steps": self.steps,
            "bodies": {
                name: {"x": round(x, 4), "y": round(y, 4), "angle": round(a, 4), "room": room}
                for name, (x, y, a, room) in self._bodies.states().items()
            },
            "tom": self.tom.state.value if self.tom is not None else None,
            "john_asleep": self.john.asleep if self.john is not None else None,
            "events": self._recorder.counts(),
        }

    def _record(self) -> None:
        self._recorder.sample(self.now, self._bodies.states())

    def trajectory(self) -> list[TrajectorySample]:
        """Return every recorded sample, in time then body order."""
        return self._recorder.trajectory()

    def trajectory_since(self, index: int) -> list[TrajectorySample]:
        """Return the recorded samples from the ``index``-th on (to stream them)."""
        return self._recorder.trajectory_since(index)

    def trajectories(self) -> dict[str, list[Point]]:
        """Return the recorded ``[(x, y), ...]`` line of each body."""
        return trajectories_by_body(self._recorder.trajectory())

    def write_trajectory_csv(self, path: str | Path) -> Path:
        """Write the recorded samples as ``trajectory.csv`` (see :mod:`.recording`)."""
        out = Path(path)
        with out.open("w", encoding="utf-8", newline="\n") as fh:
            fh.write(format_trajectory_csv(self._recorder.trajectory()))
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
