"""What a world records: its events, and its bodies' trajectories (the ``trajectory.csv`` format).

A :class:`Recorder` keeps the world's events (dicts with at least ``t`` and ``type``) and a
sample of every body at a fixed period of simulated time.

The world samples every body at a fixed period of simulated time.  The CSV has the header
``t_ms,body,x,y,angle,room`` and one row per body and sample, in time order and, within a
time, in the world's body order (the robot, then the people: Tom, John).  Coordinates are
metres and the angle is radians in (-pi, pi], written with four decimals, so the same seed
gives byte-identical files.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.sim.geometry import Point

__all__ = [
    "CSV_HEADER",
    "Recorder",
    "TrajectorySample",
    "format_trajectory_csv",
    "format_trajectory_row",
    "read_trajectory_csv",
    "trajectories_by_body",
]

CSV_HEADER = ("t_ms", "body", "x", "y", "angle", "room")


@dataclass(frozen=True)
class TrajectorySample:
    """Where a body was at ``t_ms``: position (metres), heading (radians) and room."""

    t_ms: int
    body: str
    x: float
    y: float
    angle: float
    room: str


def format_trajectory_row(s: TrajectorySample) -> str:
    """Return one CSV line of a sample (``\\n`` included); the header is ``CSV_HEADER``."""
    # written by hand, not with csv.writer, to fix the number format and the line ends
    return f"{s.t_ms},{s.body},{s.x:.4f},{s.y:.4f},{s.angle:.4f},{s.room}\n"


def format_trajectory_csv(samples: Iterable[TrajectorySample]) -> str:
    """Return the CSV text of ``samples`` (header included, ``\\n`` line ends)."""
    out = io.StringIO()
    out.write(",".join(CSV_HEADER) + "\n")
    for s in samples:
        out.write(format_trajectory_row(s))
    return out.getvalue()


def read_trajectory_csv(path: str | Path) -> list[TrajectorySample]:
    """Read a ``trajectory.csv`` written by :meth:`SimWorld.write_trajectory_csv`.

    Raises
    ------
    ValueError
        If the header is not the expected one or a row is malformed.
    """
    with Path(path).open(newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None or tuple(header) != CSV_HEADER:
            raise ValueError(f"{path}: expected the header {','.join(CSV_HEADER)}")
        samples = []
        for n, row in enumerate(reader, start=2):
            if len(row) != len(CSV_HEADER):
                raise ValueError(f"{path}:{n}: expected {len(CSV_HEADER)} fields")
            t, body, x, y, angle, room = row
            samples.append(TrajectorySample(int(t), body, float(x), float(y), float(angle), room))
    return samples


def trajectories_by_body(
    samples: Iterable[TrajectorySample] | Mapping[str, Sequence[Point]],
) -> dict[str, list[Point]]:
    """Group samples into one ``[(x, y), ...]`` line per body (a mapping passes through)."""
    # a mapping is already one line per body (what the world's trajectories() returns)
    if isinstance(samples, Mapping):
        return {name: [(float(x), float(y)) for x, y in pts] for name, pts in samples.items()}
    out: dict[str, list[Point]] = {}
    for s in samples:
        out.setdefault(s.body, []).append((s.x, s.y))
    return out


class Recorder:
    """A world's record: its events and its bodies' samples, in time order."""

    def __init__(self) -> None:
        self._events: list[dict[str, Any]] = []
        self._samples: list[TrajectorySample] = []

    def emit(self, events: Collection[dict[str, Any]]) -> None:
        """Record world events (dicts with at least ``t`` and ``type``)."""
        self._events.extend(events)

    def events(self) -> list[dict[str, Any]]:
        """Return a copy of the events so far."""
        return [dict(e) for e in self._events]

    def events_since(self, index: int) -> list[dict[str, Any]]:
        """Return a copy of the events from the ``index``-th on (to stream them)."""
        return [dict(e) for e in self._events[index:]]

    def counts(self) -> dict[str, int]:
        """Return how many events of each type were recorded, in order of first occurrence."""
        counts: dict[str, int] = {}
        for e in self._events:
            counts[e["type"]] = counts.get(e["type"], 0) + 1
        return counts

    def sample(self, t_ms: int, bodies: Mapping[str, tuple[float, float, float, str]]) -> None:
        """Record every body of ``{body: (x, y, angle, room)}`` at ``t_ms``."""
        for name, (x, y, angle, room) in bodies.items():
            self._samples.append(TrajectorySample(t_ms, name, x, y, angle, room))

    def trajectory(self) -> list[TrajectorySample]:
        """Return every sample, in time then body order."""
        return list(self._samples)

    def trajectory_since(self, index: int) -> list[TrajectorySample]:
        """Return the samples from the ``index``-th on (to stream them)."""
        return self._samples[index:]
