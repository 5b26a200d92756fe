"""Planner settings: read from a scenario's ``[planner]`` table, used by the planner."""

from __future__ import annotations

from dataclasses import dataclass

from smtplan.core.norms import Weight
from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why

__all__ = ["Settings"]


@dataclass(frozen=True)
class Settings:
    """Planner settings (all have defaults; scenarios and the CLI override them).

    ``timeout_ms`` bounds the main solve (expiry is a normal outcome: the best plan so far,
    reported as not proven optimal).  ``max_depth`` bounds the unrolling of expansions.
    ``explain`` computes reasons for unplanned goals (one extra solve each).
    ``norm_weights`` are the scenario's weights of norms by name (ints or exact fractions,
    see :data:`~smtplan.core.norms.Weight`); they take the place of the domain's.
    """

    timeout_ms: int = 10_000
    max_depth: int = 32
    explain: bool = True
    infer: bool = True
    unavailable: frozenset[ActivityRef] = frozenset()
    unavailable_why: Why | None = None
    shared_timelines: frozenset[str] = frozenset()
    norm_weights: tuple[tuple[str, Weight], ...] = ()
