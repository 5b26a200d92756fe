"""The run's time: integer milliseconds since the run started, following ROS time.

ROS time is the wall clock, or under ``use_sim_time`` the last ``/clock`` message, which a
simulator publishes as fast as it runs.  :class:`RunClock` turns it into the executive's
clock: milliseconds since :meth:`RunClock.start`, never decreasing.  A simulated clock can
stop: its publisher died.  Then the run does not freeze (goals must still time out, so that
the executive replans and the run ends): once ROS time has not moved for ``stall_s`` seconds
of wall time, the clock goes on from where it stopped at the rate it last ran (or, if it stopped
before a rate could be measured, at its rate since the start), and
:attr:`RunClock.stalled` says since when (the node logs it).  If ROS time moves again and
passes the run's time, the clock follows it again.
"""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["RunClock"]


class RunClock:
    """Milliseconds since the run started, from ``ros_now`` (seconds; 0 while unknown).

    Parameters
    ----------
    ros_now:
        ROS time in seconds (``rospy.get_time``).
    stall_s:
        Wall seconds without a change of ROS time after which the clock goes on by itself
        (None: never; with the wall clock as ROS time it cannot stall).
    wall:
        The wall clock (seconds, monotonic).
    """

    #: the stretch of wall time (s) the rate is measured over, and the least it needs
    RATE_WINDOW_S = 0.5
    FIRST_RATE_S = 0.05

    def __init__(
        self,
        ros_now: Callable[[], float],
        *,
        stall_s: float | None = None,
        wall: Callable[[], float] = time.monotonic,
    ) -> None:
        self._ros = ros_now
        self._wall = wall
        self.stall_s = stall_s
        self.origin: float | None = None
        self._last_ros = 0.0
        self._last_wall = 0.0
        self._rate = 1.0
        self._measured = False  # a rate has been measured over FIRST_RATE_S at least
        self._start_wall = 0.0
        self._rate_mark: tuple[float, float] = (0.0, 0.0)
        self._returned = 0
        #: the run's time (ms) at which ROS time stopped moving (None: it moves)
        self.stalled: int | None = None

    def start(self) -> float:
        """Take the current ROS time as the run's 0 (it must be known: not 0)."""
        now = self._ros()
        wall = self._wall()
        self.origin = now
        self._start_wall = wall
        self._last_ros, self._last_wall = now, wall
        self._rate_mark = (now, wall)
        return now

    def ms_of(self, ros_seconds: float) -> int:
        """The run's time of a ROS time (0 before the run started)."""
        assert self.origin is not None, "start the clock first"
        return max(0, int((ros_seconds - self.origin) * 1000))

    def now_ms(self) -> int:
        """The run's time now (ms), never less than before."""
        assert self.origin is not None, "start the clock first"
        ros, wall = self._ros(), self._wall()
        if ros > self._last_ros:
            self._last_ros, self._last_wall = ros, wall
            mark_ros, mark_wall = self._rate_mark
            if wall - mark_wall >= self.FIRST_RATE_S:
                # measured over the last window (until one has passed, over what there is)
                self._rate = (ros - mark_ros) / (wall - mark_wall)
                self._measured = True
            if wall - mark_wall >= self.RATE_WINDOW_S:
                self._rate_mark = (ros, wall)
        t = self.ms_of(self._last_ros)
        silent = wall - self._last_wall
        if self.stall_s is not None and silent > self.stall_s:
            if self.stalled is None:
                self.stalled = t
                if not self._measured and self._last_wall > self._start_wall:
                    # it stopped before a rate could be measured: the rate since the start
                    # (a world killed in its first wall milliseconds ran fast, not at 1x)
                    assert self.origin is not None
                    self._rate = (self._last_ros - self.origin) / (
                        self._last_wall - self._start_wall
                    )
            t += int((silent - self.stall_s) * self._rate * 1000)
        elif t > self._returned:
            self.stalled = None
        self._returned = max(self._returned, t)
        return self._returned

    @property
    def rate(self) -> float:
        """How many seconds of ROS time pass per wall second (last measured)."""
        return self._rate
