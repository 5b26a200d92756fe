"""The norm system's switch and schedule: shared by scenarios, the planner and the executive."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

__all__ = ["NormMode", "NormWindow", "norm_windows"]


class NormMode(StrEnum):
    """The one switch of the norm system."""

    HARD = "hard"  # every norm is hard, weights ignored
    SOFT = "soft"  # weighted norms are soft, the others hard
    OFF = "off"  # no norm applies


@dataclass(frozen=True)
class NormWindow:
    """When a norm is enabled: ``[start, end)`` in ms (``end`` None: until the horizon)."""

    norm: str
    start: int
    end: int | None


def norm_windows(
    norms: Sequence[str], events: Sequence[tuple[int, str, bool]]
) -> tuple[NormWindow, ...] | None:
    """The enabled periods of each norm from ``(time, norm, enabled)`` switches.

    A norm is enabled from the start unless its first switch enables it; ``None`` (no
    switches at all) means every norm is always enabled.
    """
    if not events:
        return None
    windows: list[NormWindow] = []
    for name in norms:
        evs = sorted((e for e in events if e[1] == name), key=lambda e: e[0])
        on: int | None = None if evs and evs[0][2] else 0
        for at, _, enabled in evs:
            if enabled and on is None:
                on = at
            elif not enabled and on is not None:
                if at > on:
                    windows.append(NormWindow(name, on, at))
                on = None
        if on is not None:
            windows.append(NormWindow(name, on, None))
    return tuple(windows)
