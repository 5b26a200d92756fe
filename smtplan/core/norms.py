"""The norm system's switch and schedule, and its numbers: shared by domains, scenarios, the
planner and the executive.

Weights and costs are exact decimals: an ``int`` when integral, else a
:class:`~fractions.Fraction` (``2.5`` is ``Fraction(5, 2)``), so sums of them stay exact and
the solver's objective can be scaled to integers (:func:`scale`).  They are written as
decimals (:func:`number_text`) and, in JSON, as integers when integral, else as numbers
(:func:`number_json`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from decimal import Decimal
from enum import StrEnum
from fractions import Fraction
from typing import TypeAlias

__all__ = [
    "NormMode",
    "NormWindow",
    "Weight",
    "exact",
    "norm_windows",
    "number_json",
    "number_text",
    "scale",
]

#: a weight or a cost: an int when integral, else a Fraction
Weight: TypeAlias = int | Fraction


def exact(value: int | Fraction | str) -> Weight:
    """The weight ``value`` (a number, or decimal text such as ``"2.5"``), an int when it
    is integral."""
    f = Fraction(value)
    return f.numerator if f.denominator == 1 else f


def number_text(value: Weight) -> str:
    """A weight as decimal text, exactly (``2.5``, ``10``); a weight read from decimal text
    has a terminating expansion, any other is written to 12 significant digits."""
    f = Fraction(value)
    if f.denominator == 1:
        return str(f.numerator)
    d = f.denominator
    while d % 2 == 0:
        d //= 2
    while d % 5 == 0:
        d //= 5
    if d != 1:
        return f"{float(f):.12g}"
    q = Decimal(f.numerator) / Decimal(f.denominator)
    return format(q.normalize(), "f")


def number_json(value: Weight | None) -> int | float | None:
    """A weight in JSON: an integer when integral, else a number."""
    if value is None:
        return None
    f = Fraction(value)
    return f.numerator if f.denominator == 1 else float(f)


def scale(values: Iterable[Weight | None]) -> int:
    """The smallest factor that makes every one of ``values`` an integer (1 for integers)."""
    out = 1
    for v in values:
        if v is not None:
            out = math.lcm(out, Fraction(v).denominator)
    return out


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
