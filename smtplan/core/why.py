"""Tracking labels: where a constraint or a fact comes from, in plain words."""

from __future__ import annotations

from dataclasses import dataclass, field

from smtplan.core.errors import SourcePos

__all__ = ["Why"]


@dataclass(frozen=True)
class Why:
    """Where a constraint or a fact comes from, in plain words (a tracking label).

    ``kind`` groups labels in explanations (``domain``, ``norm``, ``reading``, ``goal``,
    ``now``, ``horizon``, ``scheduler``, ``resource``, ``unavailable``, ``excluded``,
    ``structure``, ``commitment``); ``text`` says it; ``pos`` points at the file line.
    """

    kind: str
    text: str
    pos: SourcePos | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return f"{self.text} ({self.pos.short})" if self.pos is not None else self.text
