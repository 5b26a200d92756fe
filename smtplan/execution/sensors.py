"""Sensor sources: scripted readings, meta-CSP traces, the keyboard.

Each implements :class:`~smtplan.execution.interfaces.SensorSource`: ``poll(now)`` returns the
readings due by ``now`` that were not returned before, in time order.  (The simulated world,
:mod:`smtplan.sim`, is a source too.)
"""

from __future__ import annotations

import os
import select
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from smtplan.core.refs import Reading, Role
from smtplan.ddl.model import Domain

__all__ = ["KeyboardSensors", "ScriptedSensors", "keyboard_keys"]


class ScriptedSensors:
    """Readings known in advance (a scenario's ``[[sensor]]`` readings or ``.st`` traces)."""

    def __init__(self, readings: Iterable[Reading]) -> None:
        self._readings = sorted(readings, key=lambda r: (r.time, r.sensor))
        self._next = 0

    def poll(self, now: int) -> list[Reading]:
        out: list[Reading] = []
        while self._next < len(self._readings) and self._readings[self._next].time <= now:
            out.append(self._readings[self._next])
            self._next += 1
        return out

    @property
    def exhausted(self) -> bool:
        return self._next >= len(self._readings)


def keyboard_keys(domain: Domain) -> dict[str, tuple[str, str]]:
    """Assign a key to every declared sensor value: digits for the first sensor's values, the
    first free letter of the value for the others (``q`` is reserved for quit).

    For the hospital: 1 Bedroom, 2 Corridor, 3 School, s Sleeping, n None.
    """
    keys: dict[str, tuple[str, str]] = {}
    used = {"q"}
    sensors = [v for v in domain.variables if v.role is Role.SENSOR]
    for i, var in enumerate(sensors):
        values = domain.values_of(var.name)
        for j, value in enumerate(values):
            key = None
            if i == 0 and j < 9:
                key = str(j + 1)
            else:
                for ch in value.lower():
                    if ch.isalpha() and ch not in used:
                        key = ch
                        break
            if key is None:
                continue
            used.add(key)
            keys[key] = (var.name, value)
    return keys


@dataclass
class _KeyState:
    quit: bool = False


class KeyboardSensors:
    """The experimenter's keyboard, as in the paper: each key press is a reading at ``now``.

    Reads single characters from ``stream`` (a terminal in cbreak mode, or any readable file
    descriptor such as a pseudo-terminal in tests) without blocking; ``q`` asks to stop.
    All readings of one poll are at ``now`` and a sensor has one value at a time, so of several
    keys for one sensor pressed within one tick only the last counts (the legend says so).
    """

    def __init__(self, domain: Domain, stream=None, out=None) -> None:
        self.keys = keyboard_keys(domain)
        self.stream = stream if stream is not None else sys.stdin
        self.out = out if out is not None else sys.stderr
        self.state = _KeyState()
        self.current: dict[str, str] = {}

    @property
    def quit_requested(self) -> bool:
        return self.state.quit

    def legend(self) -> str:
        keys = "  ".join(f"{k} {v}" for k, (_, v) in self.keys.items())
        return f"{keys}  q quit  (one reading per sensor per tick: the last key wins)"

    def _pending_chars(self) -> str:
        try:
            fd = self.stream.fileno()
        except (AttributeError, OSError, ValueError):
            return ""
        chars = []
        while True:
            ready, _, _ = select.select([fd], [], [], 0)
            if not ready:
                break
            data = os.read(fd, 64)
            if not data:
                break
            chars.append(data.decode(errors="ignore"))
        return "".join(chars)

    def poll(self, now: int) -> list[Reading]:
        last: dict[str, str] = {}  # sensor -> its last key in this poll, in press order
        for ch in self._pending_chars():
            if ch == "q":
                self.state.quit = True
                continue
            if ch not in self.keys:
                continue
            sensor, _ = self.keys[ch]
            last.pop(sensor, None)
            last[sensor] = ch
        out: list[Reading] = []
        for sensor, ch in last.items():
            value = self.keys[ch][1]
            self.current[sensor] = value
            out.append(Reading(now, sensor, value, None, f"keyboard '{ch}'"))
        return out


def sensor_names(readings: Sequence[Reading]) -> list[str]:
    seen: dict[str, None] = {}
    for r in readings:
        seen.setdefault(r.sensor, None)
    return list(seen)
