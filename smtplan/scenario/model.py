"""The scenario model: what a ``.toml`` scenario file says, checked and immutable."""

from __future__ import annotations

from dataclasses import dataclass, field

from smtplan.core.errors import Diagnostic, SourcePos
from smtplan.core.norms import NormMode, NormWindow, norm_windows
from smtplan.core.refs import ActivityRef, Reading
from smtplan.core.settings import Settings
from smtplan.core.toml import TomlTable
from smtplan.ddl.model import ConstraintSpec, Domain
from smtplan.scenario.simtable import SimTable

__all__ = ["ExecutorFault", "FactSpec", "GoalSpec", "NormEvent", "Scenario", "SensorSpec"]


@dataclass(frozen=True)
class SensorSpec:
    """``[[sensor]]``: a sensor's scripted readings (inline or from a ``.st`` trace)."""

    name: str
    readings: tuple[Reading, ...]
    trace: str | None = None
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class FactSpec:
    """``[[fact]]``: an activity known to hold (an initial state), with unary constraints."""

    ref: ActivityRef
    constraints: tuple[ConstraintSpec, ...] = ()
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class GoalSpec:
    """``[[goal]]``: an explicit goal, posted at ``at`` ms (0: from the start)."""

    ref: ActivityRef
    constraints: tuple[ConstraintSpec, ...] = ()
    at: int = 0
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class NormEvent:
    """``[[norms.schedule]]``: a norm enabled or disabled from a time on (dynamic norms)."""

    at: int
    norm: str
    enabled: bool
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class ExecutorFault:
    """``[[executor.fault]]``: make the built-in executor fail or time out a behaviour.

    ``times`` is how many dispatches of it are affected (None: every one).
    """

    behaviour: ActivityRef
    kind: str  # "fail" or "timeout"
    times: int | None = None
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Scenario:
    """A checked scenario (every key is described in ``docs/scenario.md``)."""

    path: str
    domain: Domain
    horizon: int
    tick: int = 1000
    norms: NormMode = NormMode.HARD
    norm_weights: tuple[tuple[str, int], ...] = ()
    norm_events: tuple[NormEvent, ...] = ()
    sensors: tuple[SensorSpec, ...] = ()
    facts: tuple[FactSpec, ...] = ()
    goals: tuple[GoalSpec, ...] = ()
    settings: Settings = field(default_factory=Settings)
    default_timeout_ms: int = 60_000
    #: how long the executive keeps ended activities live (``[executor] memory_ms``)
    memory_ms: int = 60_000
    faults: tuple[ExecutorFault, ...] = ()
    #: ``[sim]``: the simulated world (None: the scenario has no such table)
    sim: SimTable | None = field(default=None, compare=False)
    #: ``[ros]``: topics and actions of the ROS nodes, read with its positions by the ROS
    #: commands (:mod:`smtplan.ros.config`); None: the scenario has no such table
    ros: TomlTable | None = field(default=None, compare=False)
    seed: int = 0
    name: str = ""
    description: str = ""
    end: int | None = None
    diagnostics: tuple[Diagnostic, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        # the planner reads the weights from the settings: two values would be one ignored
        if self.norm_weights != self.settings.norm_weights:
            raise ValueError(
                "a scenario's norm_weights and settings.norm_weights differ (the planner reads "
                "the settings'): change both, or use smtplan.replace(scenario, weights=...)"
            )

    def readings(self) -> tuple[Reading, ...]:
        """Every scripted reading, in time order (ties by sensor name)."""
        out = [r for s in self.sensors for r in s.readings]
        return tuple(sorted(out, key=lambda r: (r.time, r.sensor)))

    def last_reading_time(self) -> int:
        rs = self.readings()
        return rs[-1].time if rs else 0

    def norm_windows(self) -> tuple[NormWindow, ...] | None:
        """The enabled periods of every norm, from the schedule (None: always enabled)."""
        return norm_windows(
            [n.name for n in self.domain.norms],
            [(e.at, e.norm, e.enabled) for e in self.norm_events],
        )
