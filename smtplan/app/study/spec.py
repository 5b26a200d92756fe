"""A study file (``STUDY.toml``): a base scenario, the axes to vary, and how to sample them.

The format (``docs/study.md`` describes every key)::

    scenario = "office.toml"            # the base scenario, relative to this file
    name = "office"                     # optional (default: the file's name)
    sim = true                          # run in the simulated world (default: false)
    success = "Tom::InSchool"           # a run succeeds when this is observed (default:
                                        # when every goal is met)
    sample = 20                         # a seeded random sample of the product (default: all)
    sample_seed = 1

    [axes]                              # the full product unless `sample = N` is given
    norms = ["hard", "soft", "off"]
    seed = [1, 2, 3]
    "weights.AvoidBusyCorridor" = [1, 10]
    "costs.Robot::Display" = [0, 3]
    "sim.wake_probability" = [0.3, 0.9]
    "readings.Door" = { open = [[0, "Open"]], shut = [[0, "Closed"]] }   # named values

    [set]                               # values every run takes (the same keys as [axes])
    "sim.predict_wake" = false

    [random]                            # N seeded random situations; each runs every cell
    n = 100
    random_seed = 2026                  # the seed of the draws
    "sim.john_wakes_at" = { p = 0.6, integers = [30000, 300000], otherwise = 0 }
    seed = { integers = [1, 2147483646] }

    [stats]
    confidence = 0.95                   # of every interval
    bootstrap = 2000                    # resamples for the intervals of medians
    seed = 1
    replicates = ["seed"]               # axes whose runs are replicates of one cell

The keys of ``[axes]``, ``[set]`` and ``[random]`` are *settings*: ``norms``, ``seed`` (the
world's seed), ``end`` (ms), ``weights.NORM``, ``costs.VAR::VALUE``, ``sim.KEY`` (a key of the
scenario's ``[sim]`` table), ``readings.SENSOR`` (that sensor's readings, as a scenario writes
them) and ``planner.KEY`` (``timeout_ms``, ``max_depth``).  Every value is checked when the
study is read, by applying it to the base scenario, so a mistake is one line at its key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smtplan.core.errors import ScenarioError, SmtPlanError, SourcePos
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.toml import TomlReader, TomlTable, load_toml
from smtplan.core.words import echo, suggest
from smtplan.scenario.loader import load_scenario
from smtplan.scenario.model import Scenario
from smtplan.scenario.simtable import SIM_KEYS

__all__ = ["Axis", "Draw", "Study", "StudyError", "StudyStats", "label", "read_study"]

_TOP = (
    "scenario",
    "name",
    "sim",
    "success",
    "sample",
    "sample_seed",
    "axes",
    "set",
    "random",
    "stats",
)
_STATS = ("confidence", "bootstrap", "seed", "replicates")
_PLANNER = ("timeout_ms", "max_depth")
_DRAW_KINDS = ("integers", "uniform", "choice", "value")
#: settings whose key is the whole key; the others are ``prefix.name``
_PLAIN = ("norms", "seed", "end")
_PREFIXES = ("weights", "costs", "sim", "readings", "planner")


class StudyError(SmtPlanError):
    """A study file is wrong."""


@dataclass(frozen=True)
class Axis:
    """One axis of ``[axes]``: a setting and its values (``labels``: as the CSV writes them)."""

    key: str
    values: tuple[Any, ...]
    labels: tuple[str, ...]
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Draw:
    """One setting of ``[random]``: drawn for each situation, in file order.

    With ``p`` the value is drawn with that probability (else ``otherwise``); the draw itself
    (``integers``, ``uniform`` or ``choice``) is made every time, so a probability that changes
    does not shift the draws after it.
    """

    key: str
    kind: str
    args: tuple[Any, ...]
    p: float | None = None
    otherwise: Any = None
    pos: SourcePos | None = field(default=None, compare=False)


@dataclass(frozen=True)
class StudyStats:
    """``[stats]``: the confidence of intervals, bootstrap resamples and their seed, and the
    axes whose values are replicates of one cell (not cells of their own)."""

    confidence: float = 0.95
    bootstrap: int = 2000
    seed: int = 1
    replicates: tuple[str, ...] = ("seed",)


@dataclass(frozen=True)
class Study:
    """A checked study file (see the module docstring)."""

    path: str
    name: str
    scenario: Scenario
    sim: bool = False
    success: ActivityRef | None = None
    axes: tuple[Axis, ...] = ()
    fixed: tuple[tuple[str, Any], ...] = ()
    sample: int | None = None
    sample_seed: int = 0
    situations: int = 0
    situation_seed: int = 0
    draws: tuple[Draw, ...] = ()
    stats: StudyStats = field(default_factory=StudyStats)

    @property
    def product_size(self) -> int:
        """How many cells the full product of the axes has."""
        n = 1
        for a in self.axes:
            n *= len(a.values)
        return n

    @property
    def size(self) -> int:
        """How many runs the study has."""
        cells = self.sample if self.sample is not None else self.product_size
        return cells * max(1, self.situations)

    @property
    def cell_axes(self) -> tuple[str, ...]:
        """The axes that make a cell (the others are replicates)."""
        return tuple(a.key for a in self.axes if a.key not in self.stats.replicates)


def _setting_key(key: str) -> str | None:
    """Why ``key`` is not a setting (None: it is one)."""
    if key in _PLAIN:
        return None
    prefix, dot, name = key.partition(".")
    if dot and prefix in _PREFIXES and name:
        return None
    known = ", ".join([*_PLAIN, *(f"{p}.NAME" for p in _PREFIXES)])
    return f"unknown setting {echo(key)}{suggest(key, _PLAIN)} (settings: {known})"


class _Reader:
    """Reads one study file; every value is checked by applying it to the base scenario."""

    def __init__(self, reader: TomlReader) -> None:
        self.r = reader
        self.base = Path(reader.src.path).parent

    def pos(self, *path: str | int) -> SourcePos | None:
        """The position of a key, else of the nearest table header written above it."""
        for n in range(len(path), 0, -1):
            pos = self.r.pos(path[:n])
            if pos is not None and (pos.line, pos.col) != (1, 1):
                return pos
        return self.r.pos(path[:1])

    def fail(self, message: str, *path: str | int) -> StudyError:
        return StudyError(message, self.pos(*path))

    def read(self) -> Study:
        root = self.r.root
        root.keys(_TOP)
        rel = root.string("scenario", nonempty=True)
        path = self.base / rel
        try:
            found = path.is_file()
        except (OSError, ValueError):
            found = False
        if not found:
            raise self.fail(f"no such scenario file: {echo(rel)} (looked for {path})", "scenario")
        base = load_scenario(path)
        sim = root.boolean("sim", False)
        success = None
        if "success" in root:
            success = self.ref(root.string("success"), base, "success")
        axes = self.axes(root, base)
        fixed = self.fixed(root, base)
        sample = root.integer("sample", minimum=1) if "sample" in root else None
        axes_table = root.get("axes", {})
        if isinstance(axes_table, dict) and isinstance(axes_table.get("sample"), int):
            sample = self.r.integer(axes_table["sample"], ("axes", "sample"), minimum=1)
        study_sample_seed = root.integer("sample_seed", 0)
        n, seed, draws = self.random(root, base)
        where: dict[str, str] = {}
        for table, keys in (
            ("axes", [a.key for a in axes]),
            ("set", [k for k, _ in fixed]),
            ("random", [d.key for d in draws]),
        ):
            for key in keys:
                if key in where:
                    raise self.fail(
                        f"{echo(key)} is given in [{where[key]}] and in [{table}]: give it once",
                        table,
                        key,
                    )
                where[key] = table
        stats = self.stats(root.table("stats"), axes)
        study = Study(
            path=self.r.src.path,
            name=root.string("name", Path(self.r.src.path).stem),
            scenario=base,
            sim=sim,
            success=success,
            axes=axes,
            fixed=fixed,
            sample=sample,
            sample_seed=study_sample_seed,
            situations=n,
            situation_seed=seed,
            draws=draws,
            stats=stats,
        )
        if sample is not None and sample > study.product_size:
            raise self.fail(
                f"sample = {sample} is more than the {study.product_size} cells of [axes]",
                "sample" if "sample" in root else "axes",
            )
        return study

    def ref(self, text: str, sc: Scenario, *path: str) -> ActivityRef:
        try:
            ref = ActivityRef.parse(text)
        except ValueError:
            raise self.fail(
                f'{"/".join(path)} must be written "Variable::Value", got {echo(text)}', *path
            ) from None
        if ref.variable not in sc.domain.variable_names:
            raise self.fail(
                f"{ref.variable} is not a variable of domain {sc.domain.name}"
                f"{suggest(ref.variable, sc.domain.variable_names)}",
                *path,
            )
        return ref

    def _flat(self, table: TomlTable, what: str) -> list[tuple[str, Any, tuple[str, ...]]]:
        """The settings of a table, nested tables of prefixes flattened to dotted keys."""
        out: list[tuple[str, Any, tuple[str, ...]]] = []
        for key, value in table.items():
            if key in _PREFIXES and isinstance(value, dict):
                for name, v in value.items():
                    out.append((f"{key}.{name}", v, (what, key, name)))
            else:
                out.append((key, value, (what, key)))
        return out

    def axes(self, root: TomlTable, base: Scenario) -> tuple[Axis, ...]:
        if "axes" not in root:
            return ()
        table = root.table("axes")
        out = []
        for key, value, path in self._flat(table, "axes"):
            if key == "sample" and isinstance(value, int) and not isinstance(value, bool):
                continue
            why = _setting_key(key)
            if why is not None:
                raise self.fail(why, *path)
            if isinstance(value, dict):
                labels = tuple(str(k) for k in value)
                values = tuple(value.values())
            elif isinstance(value, list):
                labels = tuple(label(v) for v in value)
                values = tuple(value)
            else:
                raise self.fail(
                    f"axis {echo(key)} must be a list of values or a table of named values, "
                    f"got {echo(value)}",
                    *path,
                )
            if not values:
                raise self.fail(f"axis {echo(key)} has no values", *path)
            if len(set(labels)) != len(labels):
                raise self.fail(f"axis {echo(key)} gives a value twice", *path)
            values = tuple(self.setting(key, v, base, path) for v in values)
            out.append(Axis(key, values, labels, self.pos(*path)))
        return tuple(out)

    def fixed(self, root: TomlTable, base: Scenario) -> tuple[tuple[str, Any], ...]:
        if "set" not in root:
            return ()
        out = []
        for key, value, path in self._flat(root.table("set"), "set"):
            why = _setting_key(key)
            if why is not None:
                raise self.fail(why, *path)
            out.append((key, self.setting(key, value, base, path)))
        return tuple(out)

    def random(self, root: TomlTable, base: Scenario) -> tuple[int, int, tuple[Draw, ...]]:
        if "random" not in root:
            return 0, 0, ()
        table = root.table("random")
        n = table.integer("n", minimum=1)
        seed = table.integer("random_seed", 0)
        draws = []
        for key, value, path in self._flat(table, "random"):
            if key in ("n", "random_seed"):
                continue
            why = _setting_key(key)
            if why is not None:
                raise self.fail(why, *path)
            draws.append(self.draw(key, value, base, path))
        if not draws:
            raise self.fail("[random] draws nothing: give at least one setting", "random")
        return n, seed, tuple(draws)

    def draw(self, key: str, value: Any, base: Scenario, path: tuple[str, ...]) -> Draw:
        if not isinstance(value, dict):
            raise self.fail(
                f"{echo(key)} in [random] must be a table such as {{ integers = [1, 10] }}, "
                f"got {echo(value)}",
                *path,
            )
        allowed = (*_DRAW_KINDS, "p", "otherwise")
        for k in value:
            if k not in allowed:
                raise self.fail(
                    f"unknown key {echo(k)} in {echo(key)}{suggest(k, allowed)} "
                    f"(known: {', '.join(allowed)})",
                    *path,
                )
        kinds = [k for k in _DRAW_KINDS if k in value]
        if len(kinds) != 1:
            raise self.fail(
                f"{echo(key)} in [random] needs exactly one of {', '.join(_DRAW_KINDS)}", *path
            )
        kind = kinds[0]
        arg = value[kind]
        where = (*path, kind)
        if kind in ("integers", "uniform"):
            ok = (
                isinstance(arg, list)
                and len(arg) == 2
                and all(isinstance(x, int | float) and not isinstance(x, bool) for x in arg)
                and (kind == "uniform" or all(isinstance(x, int) for x in arg))
                and arg[0] <= arg[1]
            )
            if not ok:
                raise self.fail(
                    f"{kind} must be [low, high] with low <= high, got {echo(arg)}", *where
                )
            args: tuple[Any, ...] = tuple(arg)
            probes = list(arg)
        elif kind == "choice":
            if not isinstance(arg, list) or not arg:
                raise self.fail(f"choice must be a non-empty list, got {echo(arg)}", *where)
            args, probes = tuple(arg), list(arg)
        else:
            args, probes = (arg,), [arg]
        p = None
        otherwise = None
        if "p" in value:
            p = self.r.number(value["p"], (*path, "p"), unit_interval=True)
            if "otherwise" not in value:
                raise self.fail(
                    f"{echo(key)} has p but no otherwise (the value when not drawn)", *path
                )
            otherwise = value["otherwise"]
            probes.append(otherwise)
        elif "otherwise" in value:
            raise self.fail(f"{echo(key)} has otherwise but no p", *path)
        for probe in probes:
            self.setting(key, probe, base, path)
        return Draw(key, kind, args, p, otherwise, self.pos(*path))

    def stats(self, table: TomlTable, axes: tuple[Axis, ...]) -> StudyStats:
        table.keys(_STATS)
        confidence = table.number("confidence", 0.95)
        if not 0 < confidence < 1:
            raise table.error(
                f"'stats.confidence' must be between 0 and 1, got {confidence}", "confidence"
            )
        replicates = table.strings("replicates", ("seed",))
        names = [a.key for a in axes]
        for r in replicates:
            if r not in names and r != "seed":
                raise table.error(
                    f"replicates names {echo(r)}, which is not an axis{suggest(r, names)}",
                    "replicates",
                )
        return StudyStats(
            confidence=confidence,
            bootstrap=table.integer("bootstrap", 2000, minimum=1),
            seed=table.integer("seed", 1),
            replicates=tuple(replicates),
        )

    def setting(self, key: str, value: Any, base: Scenario, path: tuple[str, ...]) -> Any:
        """Check one value of a setting by applying it to the base scenario; return it."""
        from smtplan.app.study.apply import apply_settings

        if key == "norms":
            modes = [m.value for m in NormMode]
            if value not in modes:
                raise self.fail(
                    f"norms must be one of {', '.join(modes)}, got {echo(value)}", *path
                )
        elif key == "seed":
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise self.fail(f"seed must be a non-negative integer, got {echo(value)}", *path)
        elif key.startswith("sim."):
            name = key.partition(".")[2]
            if name not in SIM_KEYS or name == "seed":
                known = [k for k in SIM_KEYS if k != "seed"]
                raise self.fail(
                    f"unknown [sim] key {echo(name)}{suggest(name, known)} "
                    f"(known: {', '.join(known)})",
                    *path,
                )
        elif key.startswith("planner."):
            name = key.partition(".")[2]
            if name not in _PLANNER:
                raise self.fail(
                    f"unknown planner setting {echo(name)}{suggest(name, _PLANNER)} "
                    f"(known: {', '.join(_PLANNER)})",
                    *path,
                )
        elif key.startswith("weights."):
            name = key.partition(".")[2]
            norms = [n.name for n in base.domain.norms]
            if name not in norms:
                raise self.fail(
                    f"no norm {echo(name)} in domain {base.domain.name}{suggest(name, norms)}",
                    *path,
                )
        elif key.startswith("costs."):
            self.ref(key.partition(".")[2], base, *path)
        elif key.startswith("readings."):
            name = key.partition(".")[2]
            if base.domain.role(name) is not Role.SENSOR:
                sensors = [v.name for v in base.domain.variables if v.role is Role.SENSOR]
                raise self.fail(
                    f"{echo(name)} is not a sensor of domain {base.domain.name}"
                    f"{suggest(name, sensors)}",
                    *path,
                )
        try:
            apply_settings(base, {key: value})
        except (ScenarioError, StudyError) as exc:
            raise self.fail(f"{key} = {echo(value)}: {exc.message}", *path) from None
        return value


def label(value: Any) -> str:
    """How the CSV writes a value (of an axis or a drawn setting)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str | int | float):
        return str(value)
    import json

    return json.dumps(value, separators=(",", ":"))


def read_study(path: str | Path) -> Study:
    """Read and check a study file, and the base scenario it names.

    Raises
    ------
    StudyError
        ``file:line:col: message`` at the offending key (errors of the base scenario keep
        their own positions).
    """
    src = load_toml(path, StudyError)
    return _Reader(TomlReader(src, StudyError, top="the study")).read()
