"""The people: Tom, who plays until he is told to come, and John, who rests until disturbed.

In the hospital they are two children; in another world the same two parts (the *follower*
and the *resident*) are played by whoever its file names (``[tom]``, ``[john]``).

Both are seeded and stochastic through an injected ``numpy.random.Generator``; neither keeps
global state.

Tom's life is a small state machine (:class:`TomState`).  He *plays*: he walks to a random
point of his play area, stays there a random while, and picks another.  When he hears or
sees the come message (the world decides that, see :mod:`smtplan.sim.world`) he is *told*,
keeps playing for a random reaction delay, then *goes* to his waiting place in the corridor
and *waits* there.  During an escort **Tom follows the robot**: he walks after it and stops
``follow_distance`` metres behind it whenever he can see it (the paper's trial did the
reverse, the robot ran the Turtlebot "Follower" demo; a child walking after a robot that
leads is what a hospital robot would do).  When the escort ends with him in the room of his
seat he walks to the seat and stays; if it ends elsewhere he waits where he is.  If he is
never told he keeps playing.

John sleeps in his bed (or, as a resident elsewhere, works at his desk).  A sound made in
his room wakes him with probability ``wake_probability x loudness`` (one draw per sound); at
``wakes_at`` he wakes by himself.  With ``entry_disturbs`` the robot coming into his room
disturbs him, unless it knocked at a door of the room at most ``knock_ms`` before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import StrEnum
from typing import Any

import numpy as np

import smtplan.sim.geometry as geo
from smtplan.sim.bodies import Mover
from smtplan.sim.geometry import Point
from smtplan.sim.layout import JohnParams, Room, TomParams, WorldConfig
from smtplan.sim.navigation import NavMap

__all__ = ["John", "Tom", "TomState"]

#: how often (ms) a following child re-plans his path to the robot
_REPLAN_MS = 500
#: how close (metres) a sampled play point keeps to walls, beyond the child's radius
_PLAY_MARGIN = 0.05

Event = dict[str, Any]


class TomState(StrEnum):
    """What Tom is doing."""

    PLAYING = "playing"
    TOLD = "told"  # still playing: he reacts after his reaction delay
    GOING = "going"  # walking to his waiting place
    WAITING = "waiting"
    FOLLOWING = "following"
    SEATING = "seating"  # walking to his seat
    SEATED = "seated"


class Tom:
    """The child who should be at school.

    Parameters
    ----------
    params:
        His parameters from the world file.
    config:
        The world (places, areas, rooms).
    mover:
        His body.
    nav:
        The navigation map for his clearance.
    rng:
        His random generator (play points, pauses, reaction delay).
    """

    def __init__(
        self,
        params: TomParams,
        config: WorldConfig,
        mover: Mover,
        nav: NavMap,
        rng: np.random.Generator,
    ) -> None:
        self.params = params
        self.name = params.name
        self.mover = mover
        self.nav = nav
        self.rng = rng
        self.state = TomState.PLAYING
        self.wait_place = config.place(params.wait_place)
        self.seat = config.place(params.seat)
        self.seat_room = nav.room_at(self.seat).name
        start = config.place(params.start)
        area = config.area(params.play_area)
        area_room = nav.room_at(geo.centroid(area))
        start_room = nav.room_at(start)
        # he plays in his play area if he starts in its room, else around where he starts
        self._area: tuple[Point, ...] | None = area if area_room is start_room else None
        self._play_room: Room = start_room
        self._home = start
        self._pause_until = self._draw(params.pause_ms)
        self._react_at: int | None = None
        self._leader: Mover | None = None
        self._next_plan = 0
        self._walls: Sequence[tuple[Point, Point]] = config.wall_segments

    # -- what the world tells him --------------------------------------------------------

    def tell(self, now: int, via: str, message: str) -> list[Event]:
        """Hear or see the come message at ``now``; only the first time counts."""
        if self.state is not TomState.PLAYING:
            return []
        self.state = TomState.TOLD
        self._react_at = now + self._draw(self.params.reaction_ms)
        return [{"t": now, "type": "tom_told", "via": via, "message": message}]

    @property
    def position(self) -> Point:
        return self.mover.position

    @property
    def radius(self) -> float:
        return self.params.radius

    @property
    def destination(self) -> Point:
        """Return where he is heading: his waiting place while going there, else where he is."""
        return self.wait_place if self.state is TomState.GOING else self.mover.position

    @property
    def waiting_for_robot(self) -> bool:
        """Tell whether he has reacted to the come message (he goes, waits or follows)."""
        return self.state in (TomState.GOING, TomState.WAITING, TomState.FOLLOWING)

    def follow(self, leader: Mover, now: int) -> list[Event]:
        """Start walking after ``leader`` (the robot, during an escort)."""
        self.state = TomState.FOLLOWING
        self._leader = leader
        self._next_plan = now
        self.mover.stop()
        return [{"t": now, "type": "tom_following"}]

    def release(self, now: int, room: str | None) -> list[Event]:
        """End the escort; he is in ``room``: he sits if it holds his seat, else waits."""
        if self.state is not TomState.FOLLOWING:
            return []
        self._leader = None
        if room == self.seat_room:
            self.state = TomState.SEATING
            self._walk_to(self.seat, self.params.walk_speed)
            return [{"t": now, "type": "tom_seating", "room": room}]
        self.state = TomState.WAITING
        self.mover.stop()
        return [{"t": now, "type": "tom_waiting", "room": room}]

    # -- his own behaviour ---------------------------------------------------------------

    def step(self, now: int) -> list[Event]:
        """Decide what to do at ``now`` (after the physics step); return his events."""
        state = self.state
        if state in (TomState.PLAYING, TomState.TOLD):
            if state is TomState.TOLD and self._react_at is not None and now >= self._react_at:
                self.state = TomState.GOING
                if not self._walk_to(self.wait_place, self.params.walk_speed):
                    self.state = TomState.WAITING
                return [{"t": now, "type": "tom_reacted"}]
            self._play(now)
        elif state is TomState.GOING and not self.mover.moving:
            self.state = TomState.WAITING
            return [
                {
                    "t": now,
                    "type": "tom_waiting",
                    "room": self.nav.room_at(self.mover.position).name,
                }
            ]
        elif state is TomState.FOLLOWING:
            self._follow(now)
        elif state is TomState.SEATING and not self.mover.moving:
            self.state = TomState.SEATED
            return [{"t": now, "type": "tom_seated"}]
        return []

    def _play(self, now: int) -> None:
        if self.mover.moving:
            return
        if self.mover.arrived:
            # he reached a play point: stay there a while
            self.mover.arrived = False
            self._pause_until = now + self._draw(self.params.pause_ms)
        if now >= self._pause_until:
            self._walk_to(self._play_point(), self.params.play_speed)

    def _follow(self, now: int) -> None:
        leader = self._leader
        if leader is None:
            return
        me, him = self.mover.position, leader.position
        close = math.dist(me, him) <= self.params.follow_distance
        if close and self._sees(him):
            self.mover.stop()
            self._next_plan = now  # re-plan as soon as the robot moves off
            return
        if now >= self._next_plan or not self.mover.moving:
            self._next_plan = now + _REPLAN_MS
            path = self.nav.path(me, him)
            if path is not None:
                self.mover.follow(path, self.params.walk_speed, tolerance=0.1)

    def _sees(self, p: Point) -> bool:
        me = self.mover.position
        return not any(geo.segments_cross(me, p, a, b) for a, b in self._walls)

    def _walk_to(self, goal: Point, speed: float) -> bool:
        path = self.nav.path(self.mover.position, goal)
        if path is None:
            self.mover.stop()
            return False
        self.mover.follow(path, speed)
        return True

    def _play_point(self) -> Point:
        """Draw a random point to walk to: in his play area, or near his start."""
        clearance = self.params.radius + _PLAY_MARGIN
        room = self._play_room
        if self._area is not None:
            poly = self._area
            xs, ys = [p[0] for p in poly], [p[1] for p in poly]
            lo, hi = (min(xs), min(ys)), (max(xs), max(ys))
        else:
            r = self.params.wander_radius
            lo = (self._home[0] - r, self._home[1] - r)
            hi = (self._home[0] + r, self._home[1] + r)
        for _ in range(100):
            x, y = self.rng.uniform(lo, hi)
            p = (float(x), float(y))
            inside = (
                geo.point_in_polygon(p, self._area)
                if self._area is not None
                else math.dist(p, self._home) <= self.params.wander_radius
            )
            if inside and room.contains(p) and room.depth(p) >= clearance:
                return p
        return self._home  # a play area too small to sample: stay near the start

    def _draw(self, bounds: tuple[int, int]) -> int:
        lo, hi = bounds
        return int(self.rng.integers(lo, hi + 1))


class John:
    """The roommate who sleeps in his bed.

    Parameters
    ----------
    params:
        His parameters (bed, wake probability, the time he wakes by himself).
    mover:
        His body (he stays in bed).
    rng:
        His random generator (whether a sound wakes him).
    """

    def __init__(self, params: JohnParams, mover: Mover, rng: np.random.Generator) -> None:
        self.params = params
        self.name = params.name
        self.mover = mover
        self.rng = rng
        # wakes_at = 0 describes a roommate who is awake from the start (no "woke" event)
        self.asleep = not (params.wakes_at is not None and params.wakes_at <= 0)
        #: a sound that woke him: he is awake from this time on (he takes a moment to wake)
        self._woken_at: int | None = None

    @property
    def position(self) -> Point:
        return self.mover.position

    def hear(self, now: int, loudness: float, message: str, activity_id: int) -> list[Event]:
        """Hear a sound made in his room at ``now``: it may wake him."""
        if not self.asleep:
            return []
        p = self.params.wake_probability * loudness
        # draw even when p is 0, so that a probability change does not shift later draws
        if float(self.rng.random()) < p and self._woken_at is None:
            # the sound wakes him, not at its very first instant: he is awake a moment later,
            # so the reading that says so comes after the sound started
            self._woken_at = now + self.params.wake_delay_ms
            return [
                {
                    "t": now,
                    "type": "john_woke",
                    "cause": "sound",
                    "message": message,
                    "activity_id": activity_id,
                }
            ]
        return []

    def robot_entered(self, now: int, last_knock: int | None) -> list[Event]:
        """The robot came into his room at ``now``; ``last_knock`` is when it last knocked at
        a door of the room (None: never).  Unannounced, it may disturb him."""
        if not (self.asleep and self.params.entry_disturbs):
            return []
        announced = last_knock is not None and now - last_knock <= self.params.knock_ms
        if announced:
            return [{"t": now, "type": "entered_announced", "body": self.name}]
        self.asleep = False
        return [{"t": now, "type": "disturbed", "body": self.name, "cause": "entry"}]

    def step(self, now: int) -> list[Event]:
        """Wake by himself when his time comes (or when a sound's wake-up takes effect)."""
        if self.asleep and self._woken_at is not None and now >= self._woken_at:
            self.asleep = False
            return []
        wakes_at = self.params.wakes_at
        if self.asleep and wakes_at is not None and now >= wakes_at:
            self.asleep = False
            return [{"t": now, "type": "john_woke", "cause": "by himself"}]
        return []
