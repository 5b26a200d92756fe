"""Bodies in the pymunk space: walls, circles driven by a control body, and the world's bodies.

A moving body (the robot, a child) is a dynamic circle joined to a kinematic *control body*
by a ``PivotJoint`` and a ``GearJoint`` whose ``max_force`` emulates friction, the idiom of
pymunk's ``examples/tank.py``: each step the controller sets the control body's velocity and
angle, and the joints pull the real body after it with a bounded force.  Contacts with walls
then win over the bounded joint force, so a body stops at a wall instead of sinking into it
(setting ``body.velocity`` directly let a body sink 0.27 m into a wall; this does not).

The controller drives like a differential-drive robot: it turns to face its next waypoint
(at most ``turn_rate`` rad/s, the gear joint's ``max_bias``) and moves along its heading,
turning on the spot when the waypoint is more than 30 degrees off.

:class:`Bodies` is the world's physics: the space with the building's walls, the robot and the
people the world has in it, and the room each body is in.  That room is sticky: it changes
once the body is ``room_hysteresis`` metres inside another room, so a child standing on a
threshold does not make a sensor flicker.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import pymunk

from smtplan.sim.geometry import Point
from smtplan.sim.layout import ROBOT, WorldConfig

__all__ = [
    "BODY_CATEGORY",
    "WALL_CATEGORY",
    "Bodies",
    "BodyState",
    "Mover",
    "add_walls",
    "wrap_angle",
]

#: a body now: ``(x, y, angle, room)``, the angle in (-pi, pi]
BodyState = tuple[float, float, float, str]

#: collision categories: walls and moving bodies (queries may look at walls only)
WALL_CATEGORY = 0b01
BODY_CATEGORY = 0b10

#: heading error beyond which a body turns on the spot instead of driving
_TURN_IN_PLACE = math.radians(30)
#: intermediate waypoints count as passed this close (metres)
_PASS_TOLERANCE = 0.12
#: how far ahead on its path segment a body steers (metres)
_LOOKAHEAD = 0.3


def wrap_angle(a: float) -> float:
    """Return ``a`` wrapped to (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def add_walls(
    space: pymunk.Space, segments: Sequence[tuple[Point, Point]], thickness: float
) -> list[pymunk.Segment]:
    """Add static wall segments of ``thickness`` metres to the space and return them."""
    shapes = []
    for a, b in segments:
        shape = pymunk.Segment(space.static_body, a, b, thickness / 2)
        shape.friction = 0.0  # bodies slide along walls rather than catch on them
        shape.elasticity = 0.0
        shape.filter = pymunk.ShapeFilter(categories=WALL_CATEGORY)
        shapes.append(shape)
    space.add(*shapes)
    return shapes


class Mover:
    """A circular body that follows waypoints, driven through joints by a control body.

    Parameters
    ----------
    space:
        The pymunk space to add the bodies and joints to.
    radius, mass:
        The circle (metres, kg).
    position, angle:
        Where it starts (metres, radians).
    max_speed, turn_rate:
        Top speed (m/s) and turning rate (rad/s).
    accel:
        The acceleration (m/s^2) the friction-like joint force allows.
    """

    def __init__(
        self,
        space: pymunk.Space,
        *,
        radius: float,
        mass: float,
        position: Point,
        angle: float,
        max_speed: float,
        turn_rate: float,
        accel: float = 8.0,
    ) -> None:
        self.radius = radius
        self.max_speed = max_speed
        moment = pymunk.moment_for_circle(mass, 0.0, radius)
        self.body = pymunk.Body(mass, moment)
        self.body.position = position
        self.body.angle = angle
        self.shape = pymunk.Circle(self.body, radius)
        self.shape.friction = 0.0
        self.shape.elasticity = 0.0
        self.shape.filter = pymunk.ShapeFilter(categories=BODY_CATEGORY)
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = position
        self.control.angle = angle
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0.0  # no position correction: the joint only matches velocities
        pivot.max_force = mass * accel  # the friction that drives (and brakes) the body
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.error_bias = 0.0  # correct the whole angle error each step ...
        gear.max_bias = turn_rate  # ... but no faster than the turning rate
        gear.max_force = moment * 60.0
        space.add(self.body, self.shape, self.control, pivot, gear)
        self._path: list[Point] = []
        self._origin: Point = position
        self._index = 0
        self._speed = max_speed
        self._tolerance = 0.05
        self._facing: float | None = None
        self._at_rest = False  # the control body already holds still: nothing to update
        self.arrived = False

    # -- state ---------------------------------------------------------------------------

    @property
    def position(self) -> Point:
        p = self.body.position
        return (p.x, p.y)

    @property
    def angle(self) -> float:
        return self.body.angle

    @property
    def moving(self) -> bool:
        """Tell whether the body has waypoints left."""
        return bool(self._path)

    @property
    def goal(self) -> Point | None:
        """Return the last waypoint of the current path, or None when idle."""
        return self._path[-1] if self._path else None

    def remaining(self) -> float:
        """Return the length of the rest of the path (0 when idle)."""
        if not self._path:
            return 0.0
        total, prev = 0.0, self.position
        for p in self._path[self._index :]:
            total += math.dist(prev, p)
            prev = p
        return total

    # -- commands ------------------------------------------------------------------------

    def follow(self, path: Sequence[Point], speed: float, tolerance: float = 0.05) -> None:
        """Drive along ``path`` at up to ``speed`` m/s, arriving within ``tolerance`` m."""
        self._path = list(path)
        self._origin = self.position  # the start of the first segment
        self._index = 0
        self._speed = min(speed, self.max_speed)
        self._tolerance = tolerance
        self._facing = None
        self.arrived = not self._path
        self._at_rest = False

    def stop(self) -> None:
        """Stand still (the joints brake the body)."""
        self._path = []
        self._facing = None
        self._at_rest = False

    def face(self, angle: float) -> None:
        """Stand still and turn to ``angle`` (radians)."""
        self._path = []
        self._facing = angle
        self._at_rest = False

    def teleport(self, position: Point, angle: float | None = None) -> None:
        """Put the body somewhere else at rest (for tests and scenario set-ups)."""
        self.body.position = position
        self.body.velocity = (0.0, 0.0)
        self.body.angular_velocity = 0.0
        if angle is not None:
            self.body.angle = angle
        self.control.position = position
        self.control.angle = self.body.angle
        self.stop()

    def update(self) -> None:
        """Set the control body's velocity and angle for the next physics step."""
        if self._at_rest:
            return
        body = self.body
        angle = body.angle
        speed = 0.0
        target_angle = angle
        if self._path:
            pos = self.position
            last = len(self._path) - 1
            while self._index < last and math.dist(pos, self._path[self._index]) < _PASS_TOLERANCE:
                self._index += 1
            target = self._path[self._index]
            dist = math.dist(pos, target)
            if self._index == last and dist <= self._tolerance:
                self._path = []
                self.arrived = True
            else:
                aim = self._aim(pos, target)
                error = wrap_angle(math.atan2(aim[1] - pos[1], aim[0] - pos[0]) - angle)
                target_angle = angle + error
                if abs(error) < _TURN_IN_PLACE:
                    speed = self._speed * math.cos(error)
                    if self._index == last:
                        # slow down on the final approach so as not to overshoot
                        speed = min(speed, max(0.08, 1.5 * dist))
        elif self._facing is not None:
            target_angle = angle + wrap_angle(self._facing - angle)
        else:
            # idle (John in bed, a child waiting): brake once, then skip the updates
            self._at_rest = True
        control = self.control
        control.angle = target_angle
        control.velocity = (speed * math.cos(angle), speed * math.sin(angle))
        # the pivot ignores position error (max_bias 0): keeping the control body on the body
        # costs nothing and keeps its coordinates those of the body
        control.position = body.position

    def _aim(self, pos: Point, target: Point) -> Point:
        """Return the point to steer at: ``_LOOKAHEAD`` ahead on the current path segment.

        Steering at a point on the segment rather than at its end (pure pursuit) keeps the
        body on the straight line between waypoints instead of curving onto it.
        """
        a = self._path[self._index - 1] if self._index > 0 else self._origin
        dx, dy = target[0] - a[0], target[1] - a[1]
        length2 = dx * dx + dy * dy
        if length2 < 1e-12:
            return target
        t = ((pos[0] - a[0]) * dx + (pos[1] - a[1]) * dy) / length2
        t = max(0.0, t) + _LOOKAHEAD / math.sqrt(length2)
        if t >= 1.0:
            return target
        return (a[0] + dx * t, a[1] + dy * t)


class Bodies:
    """The world's physics: the space and its walls, the robot and the people, and their rooms.

    Parameters
    ----------
    config:
        The world: walls, where each body starts, the bodies' sizes and speeds.
    """

    def __init__(self, config: WorldConfig) -> None:
        self.config = config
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
        #: the bodies by name, in recording order (the robot, Tom, John; those the world has)
        self.movers: dict[str, Mover] = {ROBOT: self.robot}
        if tp is not None:
            self.movers[tp.name] = Mover(
                space,
                radius=tp.radius,
                mass=tp.mass,
                position=config.place(tp.start),
                angle=0.0,
                max_speed=max(tp.walk_speed, tp.play_speed),
                turn_rate=4.0,
            )
        if jp is not None:
            self.movers[jp.name] = Mover(
                space,
                radius=jp.radius,
                mass=jp.mass,
                position=config.place(jp.bed),
                angle=0.0,
                max_speed=0.5,
                turn_rate=2.0,
            )
        self._rooms: dict[str, str] = {
            name: config.nearest_room(m.position).name for name, m in self.movers.items()
        }

    def mover(self, body: str) -> Mover:
        """Return the body called ``body`` (KeyError naming the bodies if there is none)."""
        try:
            return self.movers[body]
        except KeyError:
            raise KeyError(f"no body {body!r} (bodies: {', '.join(self.movers)})") from None

    def step(self, dt: float) -> None:
        """Drive every body for one step of ``dt`` seconds, then update their rooms."""
        for mover in self.movers.values():
            mover.update()
        self.space.step(dt)
        self._track_rooms()

    def room_of(self, body: str) -> str:
        """Return the room a body is in (sticky at thresholds, see the module)."""
        self.mover(body)
        return self._rooms[body]

    def states(self) -> dict[str, BodyState]:
        """Return ``{body: (x, y, angle, room)}`` for every body, now."""
        return {
            name: (*m.position, wrap_angle(m.angle), self._rooms[name])
            for name, m in self.movers.items()
        }

    def teleport(self, body: str, position: Point, angle: float | None = None) -> None:
        """Put a body at rest somewhere in the building.

        Raises
        ------
        ValueError
            If ``position`` is outside every room.
        """
        room = self.config.room_at(position)
        if room is None:
            raise ValueError(f"({position[0]}, {position[1]}) is outside the building")
        self.mover(body).teleport(position, angle)
        self._rooms[body] = room.name

    def _track_rooms(self) -> None:
        margin = self.config.room_hysteresis
        for name, mover in self.movers.items():
            p = mover.position
            if self.config.room(self._rooms[name]).contains(p):
                continue  # the common case: still in the same room, one polygon test
            for room in self.config.rooms:
                if room.name != self._rooms[name] and room.contains(p) and room.depth(p) >= margin:
                    self._rooms[name] = room.name
                    break
