"""The run's event log: one JSON object per line, flushed after every event.

Every event has ``t`` (simulated ms) and ``type``; events about one activity also carry
``"activity": "Var::Value"``.  Types: ``reading``, ``inference``, ``retraction``, ``goal``,
``drop``, ``plan``, ``replan``, ``unplanned``, ``explanation``, ``dispatch``, ``feedback``,
``timeout``, ``violation``, ``norm``, ``warning``, ``world`` (events of the simulated world).
Because each line is flushed at once, a run that is killed keeps everything up to the kill.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any

__all__ = ["EventLog"]


class EventLog:
    """Collects events in memory and, when given a path, appends them to a JSONL file."""

    def __init__(self, path: str | Path | None = None) -> None:
        self.events: list[dict[str, Any]] = []
        self._file: IO[str] | None = None
        if path is not None:
            self._file = Path(path).open("w", encoding="utf-8")  # noqa: SIM115 - closed in close()

    def emit(self, t: int, type_: str, **fields: Any) -> dict[str, Any]:
        event = {"t": t, "type": type_, **fields}
        self.events.append(event)
        if self._file is not None:
            self._file.write(json.dumps(event, sort_keys=False) + "\n")
            self._file.flush()
        return event

    def of_type(self, *types: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["type"] in types]

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
