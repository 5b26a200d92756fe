"""A scenario's ``[sim]`` table: the simulated world a run uses and what the scenario changes in it.

The scenario format owns the table's keys and the type of each value, so that a mistake is
reported when the scenario is read, at its key, whatever command reads it::

    [sim]
    world = "office_world.toml"  # the world file, relative to the scenario (default: the hospital)
    seed = 1                     # the world's random seed (``--seed`` replaces it)
    broken = ["display"]         # world actions that fail at once
    wake_probability = 0.9       # John's, per loud behaviour in his room (times its loudness)
    john_wakes_at = 90000        # ms: John wakes by himself then (0: awake from the start)
    predict_wake = false         # whether the sleep sensor announces that time
    tom_reaction_ms = [500, 600] # Tom's reaction delay, [lo, hi] ms
    tom_start = "corridor_wait"  # a place of the world where Tom starts

What a value means for a world (whether ``display`` is one of its actions, whether it has a
place called ``corridor_wait``) is the world's to check: each :class:`SimSetting` keeps its
position, so the world places its own errors in the scenario.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from smtplan.core.errors import ScenarioError, SourcePos
from smtplan.core.toml import TomlReader, TomlSource, TomlTable

__all__ = [
    "SIM_KEYS",
    "WORLD_SETTINGS",
    "SimKind",
    "SimSetting",
    "SimTable",
    "SimValue",
    "read_sim_table",
    "sim_table_from",
]


class SimKind(StrEnum):
    """The type of a ``[sim]`` value that changes the world."""

    NAMES = "names"  # a list of names (world actions)
    MS = "ms"  # a time in ms, at least 0
    BOOL = "bool"
    MS_RANGE = "ms_range"  # [lo, hi] ms with 0 <= lo <= hi
    NAME = "name"  # a non-empty name (a place)
    PROBABILITY = "probability"  # a number between 0 and 1


#: the ``[sim]`` keys that change the world, and the type of each
WORLD_SETTINGS: dict[str, SimKind] = {
    "broken": SimKind.NAMES,
    "john_wakes_at": SimKind.MS,
    "predict_wake": SimKind.BOOL,
    "tom_reaction_ms": SimKind.MS_RANGE,
    "tom_start": SimKind.NAME,
    "wake_probability": SimKind.PROBABILITY,
}

#: every key of ``[sim]``: the world file, its seed and the settings
SIM_KEYS: tuple[str, ...] = ("seed", "world", *WORLD_SETTINGS)

#: a checked value of a world setting
SimValue = tuple[str, ...] | int | bool | tuple[int, int] | str | float


@dataclass(frozen=True)
class SimSetting:
    """One world setting of ``[sim]``: its key, its checked value and where it is written."""

    key: str
    value: SimValue
    pos: SourcePos | None = field(default=None, compare=False)

    @property
    def kind(self) -> SimKind:
        return WORLD_SETTINGS[self.key]


@dataclass(frozen=True)
class SimTable:
    """A checked ``[sim]`` table.

    ``world`` is the world file's path, resolved against the scenario's folder (None: the
    default world); ``settings`` are the keys that change the world, in file order.
    """

    world: str | None = None
    world_pos: SourcePos | None = field(default=None, compare=False)
    seed: int | None = None
    settings: tuple[SimSetting, ...] = ()
    pos: SourcePos | None = field(default=None, compare=False)

    def setting(self, key: str) -> SimSetting | None:
        """Return the setting of ``key``, or None when the table does not set it."""
        return next((s for s in self.settings if s.key == key), None)

    def merged(self, other: SimTable) -> SimTable:
        """Return this table with what ``other`` sets replacing what this one sets."""
        keys = {s.key for s in other.settings}
        return SimTable(
            world=other.world if other.world is not None else self.world,
            world_pos=other.world_pos if other.world is not None else self.world_pos,
            seed=other.seed if other.seed is not None else self.seed,
            settings=tuple(s for s in self.settings if s.key not in keys) + other.settings,
            pos=self.pos,
        )


def read_sim_table(table: TomlTable, base: Path) -> SimTable:
    """Read and check a ``[sim]`` table; ``base`` is the folder world paths are relative to.

    Raises
    ------
    SmtPlanError
        (the reader's error class) for an unknown key or a value of the wrong type.
    """
    table.keys(SIM_KEYS)
    world = table.string("world", nonempty=True) if "world" in table else None
    seed = table.integer("seed") if "seed" in table else None
    settings = []
    for key, value in table.items():
        kind = WORLD_SETTINGS.get(key)
        if kind is not None:
            settings.append(
                SimSetting(key, _value(table.reader, kind, value, table.at(key)), table.pos(key))
            )
    return SimTable(
        world=str(base / world) if world is not None else None,
        world_pos=table.pos("world") if world is not None else None,
        seed=seed,
        settings=tuple(settings),
        pos=table.pos(),
    )


def _value(reader: TomlReader, kind: SimKind, value: object, path: Iterable[str | int]) -> SimValue:
    at = tuple(path)
    if kind is SimKind.NAMES:
        return reader.strings(value, at)
    if kind is SimKind.MS:
        return reader.integer(value, at, unit="ms")
    if kind is SimKind.BOOL:
        return reader.boolean(value, at)
    if kind is SimKind.MS_RANGE:
        return reader.ms_range(value, at)
    if kind is SimKind.NAME:
        return reader.string(value, at, nonempty=True)
    return reader.number(value, at, unit_interval=True)


def sim_table_from(data: Mapping[str, Any], base: Path) -> SimTable:
    """Check a ``[sim]`` table given in code (a run's overrides); its values have no position.

    Raises
    ------
    ScenarioError
        As :func:`read_sim_table`, without a position.
    """
    reader = TomlReader(TomlSource("[sim]", None, {"sim": dict(data)}), ScenarioError)
    return read_sim_table(reader.root.table("sim"), base)
