"""Progress of a long job (the experiments, a study) on a stream, fit for a terminal or a log.

On a terminal the bar is rewritten in place (``\\r``) as each unit of work ends; anywhere else
(a file, a pipe, a CI log) a ``\\r`` would pile up on one line, so a plain line is written at
most every ``every_s`` seconds, and one at the end.  Both say how many of how many are done and
how long it took so far.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import IO

__all__ = ["Progress"]

_WIDTH = 30


class Progress:
    """Report ``done / total`` units of work on ``stream`` (None: report nothing).

    Parameters
    ----------
    total:
        How many units the job has.
    stream:
        Where to write (a terminal gets a bar rewritten in place, anything else lines).
    label:
        What the units are, after the count (``runs``).
    every_s:
        Off a terminal, the least time between two lines.
    clock:
        The time source, in seconds (tests give their own).
    """

    def __init__(
        self,
        total: int,
        stream: IO[str] | None,
        *,
        label: str = "runs",
        every_s: float = 5.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total = total
        self.stream = stream
        self.label = label
        self.every_s = every_s
        self.clock = clock
        self.done = 0
        self.started = clock()
        self._last_line = self.started
        isatty = getattr(stream, "isatty", None)
        self.terminal = bool(isatty()) if callable(isatty) else False

    def advance(self, n: int = 1, note: str = "") -> None:
        """Count ``n`` more units done (``note``: a word about them, e.g. ``1 failed``)."""
        self.done += n
        if self.stream is None:
            return
        now = self.clock()
        if self.terminal:
            self.stream.write("\r" + self._bar(now, note))
            self.stream.flush()
        elif now - self._last_line >= self.every_s and self.done < self.total:
            self._last_line = now
            self.stream.write(self._line(now, note) + "\n")
            self.stream.flush()

    def finish(self, note: str = "") -> None:
        """End the report: a newline after the bar, or the last line."""
        if self.stream is None:
            return
        now = self.clock()
        if self.terminal:
            self.stream.write("\r" + self._bar(now, note) + "\n")
        else:
            self.stream.write(self._line(now, note) + "\n")
        self.stream.flush()

    def _count(self, now: float, note: str) -> str:
        extra = f", {note}" if note else ""
        return f"{self.done}/{self.total} {self.label}{extra}  {now - self.started:.0f} s"

    def _bar(self, now: float, note: str) -> str:
        filled = int(_WIDTH * self.done / max(1, self.total))
        return f"[{'#' * filled}{'.' * (_WIDTH - filled)}] {self._count(now, note)}"

    def _line(self, now: float, note: str) -> str:
        return self._count(now, note)
