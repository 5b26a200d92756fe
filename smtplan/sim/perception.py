"""What the children hear and see of the robot, and what the world's sensors read.

A sound is *heard* by Tom while he is in the robot's room; the screen is *seen* by Tom when he
is within ``view_distance`` of the robot, inside the ``view_angle`` cone of its front and not
behind a wall.  A sound made in John's room may wake him (:class:`~smtplan.sim.children.John`);
a sound elsewhere never does.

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
        The children.
    emit:
        Records world events.
    """

    def __init__(self, config: WorldConfig, bodies: Bodies, tom: Tom, john: John, emit: Emit):
        self.config = config
        self.bodies = bodies
        self.tom = tom
        self.john = john
        self.emit = emit
        self._sounds: dict[int, str] = {}  # activity id -> message, while it sounds
        self._screen: tuple[int, str] | None = None

    def line_of_sight(self, a: Point, b: Point) -> bool:
        """Tell whether no wall lies between ``a`` and ``b``."""
        return not any(geo.segments_cross(a, b, p, q) for p, q in self.config.wall_segments)

    def nearest_awake_child(self) -> Tom | John:
        """Return the nearest child who is awake (the nearest child if none is)."""
        me = self.bodies.robot.position
        children: list[Tom | John] = [self.tom, self.john]
        # a sleeping child reads no screen: turn to him only if nobody else is there
        awake = [c for c in children if c is self.tom or not self.john.asleep] or children
        return min(awake, key=lambda c: math.dist(me, c.position))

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
        if room == self.bodies.room_of(self.john.name):
            self.emit(self.john.hear(now, loudness, message, activity_id))
        self.perceive(now)  # Tom may hear it at once, not a step later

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
        """Tell Tom the come message if he hears or sees it now."""
        tom = self.tom
        come = tom.params.come_message
        heard = self.bodies.room_of(ROBOT) == self.bodies.room_of(tom.name)
        if heard and come in self._sounds.values():
            self.emit(tom.tell(now, "sound", come))
        if self._screen is not None and self._screen[1] == come and self.screen_visible(tom.name):
            self.emit(tom.tell(now, "display", come))


class WorldSensors:
    """The sensors a world reports: the room of a body, whether John is asleep.

    Parameters
    ----------
    specs:
        The sensors to report (see :func:`~smtplan.sim.binding.check_against_domain`).
    bodies:
        Where everybody is.
    john:
        The child who sleeps.
    """

    def __init__(self, specs: tuple[WorldSensor, ...], bodies: Bodies, john: John) -> None:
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
                value = spec.asleep if self.john.asleep else spec.awake
                wakes_at = self.john.params.wakes_at
                if (
                    self.john.asleep
                    and wakes_at is not None
                    and wakes_at > now
                    and self.john.params.predict_wake
                ):
                    expected_end = wakes_at  # a scenario may predict when he wakes
            if self._values.get(spec.name) != value:
                self._values[spec.name] = value
                self._readings.append(Reading(now, spec.name, value, expected_end, "sim"))

    def take(self) -> list[Reading]:
        """Return and forget the readings kept so far."""
        out, self._readings = self._readings, []
        return out
