"""The settings of the closed loop, and how a scenario gives them."""

from __future__ import annotations

from dataclasses import dataclass, field

from smtplan.core.norms import NormMode
from smtplan.core.settings import Settings
from smtplan.ddl.model import Domain
from smtplan.planning.problem import Goal
from smtplan.planning.snapshot import Fact, scenario_facts, scenario_goals
from smtplan.scenario.model import Scenario

__all__ = ["ExecutiveConfig"]


@dataclass(frozen=True)
class ExecutiveConfig:
    """Settings of the loop: the domain and horizon, the tick (ms), the norm mode and its
    schedule (``(at, norm, enabled)``), solver settings, the default timeout of a behaviour,
    the memory window of the live network, the goals (``(at, goal)``) and facts to start
    from, and how long a sensor may stay silent before a warning."""

    domain: Domain
    horizon: int
    tick: int = 1000
    norms: NormMode = NormMode.HARD
    norm_events: tuple[tuple[int, str, bool], ...] = ()
    settings: Settings = field(default_factory=Settings)
    default_timeout_ms: int = 60_000
    memory_ms: int = 60_000
    goals: tuple[tuple[int, Goal], ...] = ()
    facts: tuple[Fact, ...] = ()
    silence_ms: int = 30_000

    @classmethod
    def from_scenario(cls, scenario: Scenario, norms: NormMode | None = None) -> ExecutiveConfig:
        """A scenario's settings (facts, goals, norms, timeouts); ``norms`` overrides its
        norm mode."""
        return cls(
            domain=scenario.domain,
            horizon=scenario.horizon,
            tick=scenario.tick,
            norms=norms if norms is not None else scenario.norms,
            norm_events=tuple((e.at, e.norm, e.enabled) for e in scenario.norm_events),
            settings=scenario.settings,
            default_timeout_ms=scenario.default_timeout_ms,
            memory_ms=scenario.memory_ms,
            goals=scenario_goals(scenario),
            facts=scenario_facts(scenario),
        )
