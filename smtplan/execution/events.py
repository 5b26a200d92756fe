"""The run's event log: one JSON object per line, flushed after every event.

Every event has ``t`` (simulated ms) and ``type``; events about one activity also carry
``"activity": "Var::Value"``.  Types: ``reading``, ``inference``, ``retraction``, ``goal``,
``drop``, ``plan``, ``replan``, ``unplanned``, ``explanation``, ``dispatch``, ``feedback``,
``timeout``, ``predicted_violation``, ``violation``, ``norm``, ``warning``, ``world`` (events of
the simulated world).  A ``violation`` (one that happened) and a ``predicted_violation`` (one
the plan predicts, written when the behaviour is dispatched) carry the violation record
(``norm``, ``kind``, ``mode``, ``weight``, ``start``, ``end``, ``duration_ms``,
``activities``, ``labels``).
Because each line is flushed at once, a run that is killed keeps everything up to the kill.

Other sources of events (the simulated world) are *fed* into the log: before each event is
written, every feed is asked for the events it produced since, and those are written first.
The world never runs ahead of the executive's clock, so its events, written this way, land
in time order among the executive's.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

__all__ = ["EventLog"]


class EventLog:
    """Collects events in memory and, when given a path, appends them to a JSONL file."""

    def __init__(self, path: str | Path | None = None) -> None:
        self.events: list[dict[str, Any]] = []
        self._file: IO[str] | None = None
        self._feeds: list[Callable[[], Iterable[dict[str, Any]]]] = []
        if path is not None:
            self._file = Path(path).open("w", encoding="utf-8")  # noqa: SIM115 - closed in close()

    def feed(self, source: Callable[[], Iterable[dict[str, Any]]]) -> None:
        """Write the events ``source()`` returns (each with ``t`` and ``type``) before each
        event emitted from now on, and at :meth:`drain`."""
        self._feeds.append(source)

    def drain(self) -> None:
        """Write what the feeds produced since they were last asked."""
        for source in self._feeds:
            for event in source():
                self._write(event)

    def emit(self, t: int, type_: str, **fields: Any) -> dict[str, Any]:
        self.drain()
        return self._write({"t": t, "type": type_, **fields})

    def _write(self, event: dict[str, Any]) -> dict[str, Any]:
        self.events.append(event)
        if self._file is not None:
            self._file.write(json.dumps(event, sort_keys=False) + "\n")
            self._file.flush()
        return event

    def of_type(self, *types: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["type"] in types]

    def close(self) -> None:
        self.drain()
        if self._file is not None:
            self._file.close()
            self._file = None
