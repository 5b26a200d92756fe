"""The run's clock: ROS time in ms since the start, never backwards, going on when a simulated
clock stops (no ROS needed: the times are given)."""

from __future__ import annotations

import pytest

from smtplan.ros.clock import RunClock


class Times:
    """A ROS clock and a wall clock the test moves by hand."""

    def __init__(self) -> None:
        self.ros = 100.0
        self.wall = 5.0

    def clock(self, stall_s: float | None) -> RunClock:
        return RunClock(lambda: self.ros, stall_s=stall_s, wall=lambda: self.wall)


def test_milliseconds_since_the_start() -> None:
    t = Times()
    c = t.clock(None)
    c.start()
    assert c.now_ms() == 0
    t.ros += 1.2345
    assert c.now_ms() == 1234
    assert c.ms_of(99.0) == 0 and c.ms_of(100.5) == 500


def test_never_backwards() -> None:
    t = Times()
    c = t.clock(None)
    c.start()
    t.ros += 2
    assert c.now_ms() == 2000
    t.ros -= 1  # a /clock publisher restarted
    assert c.now_ms() == 2000


def test_a_stalled_clock_goes_on_at_its_last_rate() -> None:
    t = Times()
    c = t.clock(2.0)
    c.start()
    for _ in range(10):  # 10x real time for a wall second
        t.ros += 1.0
        t.wall += 0.1
        assert c.stalled is None
        c.now_ms()
    assert c.now_ms() == 10_000 and c.rate == pytest.approx(10.0)
    t.wall += 2.0  # silent for the stall time: still where it stopped
    assert c.now_ms() == 10_000 and c.stalled is None
    t.wall += 0.5
    assert c.now_ms() == 15_000 and c.stalled == 10_000
    t.ros += 1.0  # it moves again, but behind the run's time: the run's time holds
    assert c.now_ms() == 15_000
    t.ros += 10.0
    assert c.now_ms() == 21_000 and c.stalled is None


def test_the_wall_clock_never_stalls_the_run() -> None:
    t = Times()
    c = t.clock(None)
    c.start()
    t.wall += 100.0
    assert c.now_ms() == 0 and c.stalled is None


def test_the_rate_is_known_early() -> None:
    t = Times()
    c = t.clock(1.0)
    c.start()
    t.ros += 2.0
    t.wall += 0.1  # 20x, measured over a tenth of a second
    c.now_ms()
    assert c.rate == pytest.approx(20.0)
    t.wall += 1.5
    assert c.now_ms() == 2000 + 10_000


def test_a_clock_that_stops_before_its_rate_is_measured_goes_on_at_its_rate_so_far() -> None:
    t = Times()
    c = t.clock(2.0)
    c.start()
    for _ in range(4):  # 1 s of ROS time in 0.04 s of wall time: too short to measure a rate
        t.ros += 0.25
        t.wall += 0.01
        c.now_ms()
    assert c.now_ms() == 1000 and c.rate == 1.0
    t.wall += 3.0  # silent for a second past the stall time: it ran at 25x so far
    assert abs(c.now_ms() - 26_000) <= 1 and c.stalled == 1000
    assert c.rate == pytest.approx(25.0)
