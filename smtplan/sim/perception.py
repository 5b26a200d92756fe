"""What the people hear and see of the robot, and what the world's sensors read.

A sound is *heard* by Tom while he is in the robot's room; the screen is *seen* by Tom when he
is within ``view_distance`` of the robot, inside the ``view_angle`` cone of its front and not
behind a wall.  A sound made in John's room may wake him (:class:`~smtplan.sim.children.John`);
a sound elsewhere never does.  A knock is a sound in the room behind the door the robot knocks
at; the room each knock was for is remembered, so that when the robot then comes into John's
room he can tell whether it was announced.  Either person may be missing from a world.

The world's sensors (:class:`WorldSensors`) report changes only, each stamped with the time it
happened: the executive wants events, not samples.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection
from typing import Any

import smtplan.sim.geometry as geo
from smtplan.core.refs import Reading
from smtplan.sim.binding import WorldSensor
from smtplan.sim.bodies import Bodies, wrap_angle
from smtplan.sim.children import John, Tom
from smtplan.sim.geometry import Point
from smtplan.sim.layout import ROBOT, WorldConfig

__all__ = ["Perception", "WorldSensors"]

Emit = Callable[[Collection[dict[str, Any]]], None]


class Perception:
    """The robot's sounds and screen, and the children who perceive them.

    Parameters
    ----------
    config:
        The world (walls, the robot's screen).
    bodies:
        Where everybody is.
    tom, john:
        The follower and the resident (None: the world has no such person).
    emit:
        Records world events.
    """

    def __init__(
        self,
        config: WorldConfig,
        bodies: Bodies,
        tom: Tom | None,
        john: John | None,
        emit: Emit,
    ):
        self.config = config
        self.bodies = bodies
        self.tom = tom
        self.john = john
        self.emit = emit
        self._sounds: dict[int, str] = {}  # activity id -> message, while it sounds
        self._screen: tuple[int, str] | None = None
        self._knocked: dict[str, int] = {}  # room -> when the robot last knocked at its door
        self._robot_room = bodies.room_of(ROBOT)

    def resync(self) -> None:
        """Take the robot's room as it is now (it was put there, it did not come in)."""
        self._robot_room = self.bodies.room_of(ROBOT)

    def line_of_sight(self, a: Point, b: Point) -> bool:
        """Tell whether no wall lies between ``a`` and ``b``."""
        return not any(geo.segments_cross(a, b, p, q) for p, q in self.config.wall_segments)

    def nearest_awake_child(self) -> Tom | John | None:
        """Return the nearest person who is awake (the nearest one if none is; None if the
        world has nobody)."""
        me = self.bodies.robot.position
        people: list[Tom | John] = [c for c in (self.tom, self.john) if c is not None]
        # a sleeping child reads no screen: turn to him only if nobody else is there
        awake = [c for c in people if isinstance(c, Tom) or not c.asleep] or people
        return min(awake, key=lambda c: math.dist(me, c.position)) if awake else None

    def screen_visible(self, body: str) -> bool:
        """Tell whether the robot's front (its screen) can be read from ``body`` now."""
        robot = self.bodies.robot
        me, p = robot.position, self.bodies.mover(body).position
        rp = self.config.robot
        if math.dist(me, p) > rp.view_distance:
            return False
        off = wrap_angle(math.atan2(p[1] - me[1], p[0] - me[0]) - robot.angle)
        return abs(off) <= math.radians(rp.view_angle) and self.line_of_sight(me, p)

    def start_sound(
        self, activity_id: int, message: str, loudness: float, now: int, until: int
    ) -> None:
        """Make a sound from the robot (the say behaviour)."""
        room = self.bodies.room_of(ROBOT)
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
        if self.john is not None and room == self.bodies.room_of(self.john.name):
            self.emit(self.john.hear(now, loudness, message, activity_id))
        self.perceive(now)  # Tom may hear it at once, not a step later

    def knock(self, activity_id: int, room: str, loudness: float, now: int) -> None:
        """Knock at a door of ``room`` (the knock behaviour): a short sound in that room."""
        self._knocked[room] = now
        self.emit(
            [
                {
                    "t": now,
                    "type": "knock",
                    "room": room,
                    "loudness": loudness,
                    "activity_id": activity_id,
                }
            ]
        )
        if self.john is not None and room == self.bodies.room_of(self.john.name):
            self.emit(self.john.hear(now, loudness, "knock", activity_id))

    def stop_sound(self, activity_id: int) -> None:
        """End a sound (its behaviour ended)."""
        self._sounds.pop(activity_id, None)

    def show(self, activity_id: int, message: str, now: int) -> None:
        """Show a message on the robot's screen (the display behaviour)."""
        self._screen = (activity_id, message)
        self.emit(
            [
                {
                    "t": now,
                    "type": "display",
                    "message": message,
                    "room": self.bodies.room_of(ROBOT),
                    "activity_id": activity_id,
                }
            ]
        )

    def hide(self, activity_id: int) -> None:
        """Clear the screen if it still shows the activity's message."""
        if self._screen is not None and self._screen[0] == activity_id:
            self._screen = None

    def perceive(self, now: int) -> None:
        """Tell Tom the come message if he hears or sees it now, and John that the robot
        came into his room."""
        room = self.bodies.room_of(ROBOT)
        if room != self._robot_room:
            self._robot_room = room
            john = self.john
            if john is not None and room == self.bodies.room_of(john.name):
                self.emit(john.robot_entered(now, self._knocked.get(room)))
        tom = self.tom
        if tom is None:
            return
        come = tom.params.come_message
        heard = self.bodies.room_of(ROBOT) == self.bodies.room_of(tom.name)
        if heard and come in self._sounds.values():
            self.emit(tom.tell(now, "sound", come))
        if self._screen is not None and self._screen[1] == come and self.screen_visible(tom.name):
            self.emit(tom.tell(now, "display", come))


class WorldSensors:
    """The sensors a world reports: the room of a body, whether John rests.

    Parameters
    ----------
    specs:
        The sensors to report (see :func:`~smtplan.sim.binding.check_against_domain`).
    bodies:
        Where everybody is.
    john:
        The resident (None: a world without one has no sensor of his state).
    """

    def __init__(self, specs: tuple[WorldSensor, ...], bodies: Bodies, john: John | None) -> None:
        self.specs = specs
        self.bodies = bodies
        self.john = john
        self._values: dict[str, str] = {}
        self._readings: list[Reading] = []

    @property
    def names(self) -> tuple[str, ...]:
        """Return the names of the sensors reported."""
        return tuple(s.name for s in self.specs)

    def read(self, now: int) -> None:
        """Read every sensor; keep a reading, stamped ``now``, for each that changed."""
        for spec in self.specs:
            expected_end = None
            if spec.kind == "room_of":
                value = self.bodies.room_of(spec.body)
            else:
                john = self.john
                assert john is not None  # the world file's reader checked it
                value = spec.resting if john.asleep else spec.disturbed
                wakes_at = john.params.wakes_at
                if (
                    john.asleep
                    and wakes_at is not None
                    and wakes_at > now
                    and john.params.predict_wake
                ):
                    expected_end = wakes_at  # a scenario may predict when he wakes
            if self._values.get(spec.name) != value:
                self._values[spec.name] = value
                self._readings.append(Reading(now, spec.name, value, expected_end, "sim"))

    def take(self) -> list[Reading]:
        """Return and forget the readings kept so far."""
        out, self._readings = self._readings, []
        return out
