"""Norm violations: the one record and the one rule of when a norm is broken.

A :class:`Violation` says which norm was broken, under which norm mode and weight, from when to
when, and by which activities.  The planner reports the violations its plan predicts, the
executive those that happened, and the figures draw what was recorded: all three use this
record, and the overlap rule below is the only place that decides when a forbidden behaviour
breaks a norm.

The rule: a norm applies while its context holds and, when it has a scope, while the scope
holds too.  A forbidden behaviour over ``[s, e)`` breaks it for the part of ``[s, e)`` inside
a period in which it applies.  Periods are half-open: a behaviour that starts when the context
ends does not break the norm.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from smtplan.core.norms import NormMode, Weight, number_json

__all__ = ["Span", "Violation", "ViolationKind", "applies", "forbidden_overlaps"]

#: a half-open period ``[start, end)`` in ms
Span = tuple[int, int]


class ViolationKind(StrEnum):
    """How a norm is broken: a forbidden behaviour happened, or an obliged one did not."""

    FORBIDDEN = "forbidden"
    OBLIGATION = "obligation"


@dataclass(frozen=True)
class Violation:
    """A broken norm.

    ``weight`` is the norm's weight, what breaking it costs under soft norms (``None``: the
    norm has none), recorded under every mode; ``mode`` is the norm mode in force; ``start``
    and ``end`` bound the violated period (ms); ``activities`` are the ids of the
    activities involved (the behaviour, the context, the scope) and ``labels`` their
    ``Var::Value`` names in the same order.
    """

    norm: str
    mode: NormMode
    weight: Weight | None
    start: int
    end: int
    activities: tuple[int, ...] = ()
    labels: tuple[str, ...] = ()
    kind: ViolationKind = ViolationKind.FORBIDDEN

    @property
    def duration_ms(self) -> int:
        return max(0, self.end - self.start)

    def to_json(self) -> dict[str, Any]:
        """The violation as written in ``plan --json``, ``events.jsonl`` and ``summary.json``."""
        return {
            "norm": self.norm,
            "kind": self.kind.value,
            "mode": self.mode.value,
            "weight": number_json(self.weight),
            "start": self.start,
            "end": self.end,
            "duration_ms": self.duration_ms,
            "activities": list(self.activities),
            "labels": list(self.labels),
        }


def applies(contexts: Iterable[Span], scopes: Sequence[Span] | None) -> list[Span]:
    """The periods in which a norm applies: its context's periods, within its scope's."""
    out: list[Span] = []
    for c in contexts:
        for sc in [c] if scopes is None else scopes:
            lo, hi = max(c[0], sc[0]), min(c[1], sc[1])
            if lo < hi:
                out.append((lo, hi))
    return out


def forbidden_overlaps(
    behaviour: Span, contexts: Iterable[Span], scopes: Sequence[Span] | None = None
) -> list[Span]:
    """The parts of a forbidden behaviour's period in which the norm applies (in the order of
    the contexts, then of the scopes)."""
    s, e = behaviour
    out: list[Span] = []
    for lo, hi in applies(contexts, scopes):
        if s < hi and lo < e:
            out.append((max(s, lo), min(e, hi)))
    return out
