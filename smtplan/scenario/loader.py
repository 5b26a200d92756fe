"""Read a scenario ``.toml`` file into a checked :class:`~smtplan.scenario.model.Scenario`.

The format (``docs/scenario.md`` describes every key)::

    name = "trial 1"                 # optional
    domain = "../domains/hospital.ddl" # relative to this file
    horizon = 600000                 # ms
    tick = 1000                      # ms, the executive's period
    end = 120000                     # ms, when `run` stops (default: the horizon)
    norms = "hard"                   # or a table: [norms] mode, weights, schedule

    [[sensor]]
    name = "ChildLocation"
    readings = [[0, "Bedroom"], [30000, "Corridor"]]   # [ms, value] or [ms, value, expected_end]
    [[sensor]]
    name = "Stove"
    trace = "stove.st"               # a meta-CSP sensor trace, relative to this file

    [[fact]]                         # an activity known to hold (an initial state)
    activity = "Robot::At(?from)"
    constraints = ["Duration[1300,INF]"]

    [[goal]]
    activity = "Robot1::MoveTo()"
    constraints = ["Duration[7,INF]"]
    at = 0                           # when the goal is posted (run)

    [planner]                        # timeout_ms, max_depth, unavailable, shared_timelines, explain
    [executor]                       # default_timeout_ms, memory_ms (ms ended activities stay
                                     # live), [[executor.fault]] behaviour/kind/times
    [sim]                            # the simulated world: world, seed and the world settings
                                     # (smtplan.scenario.simtable)

Every error is one line, ``file:line:col: message`` (the position of the offending key); the
types of values are checked by the one TOML reader (:class:`~smtplan.core.toml.TomlReader`) and
the constraints of goals and facts are read as the domain language reads them
(:func:`~smtplan.ddl.parse_unary_constraint`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from smtplan.core.errors import (
    DDLSemanticError,
    DDLSyntaxError,
    Diagnostic,
    ScenarioError,
    Severity,
    SourcePos,
)
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Reading, Role
from smtplan.core.settings import Settings
from smtplan.core.toml import TomlPath, TomlReader, TomlSource, TomlTable, load_toml
from smtplan.core.why import Why
from smtplan.core.words import echo, suggest, word
from smtplan.ddl import load_domain, load_trace, parse_unary_constraint, validate_reading
from smtplan.ddl.model import ConstraintSpec, Domain
from smtplan.ddl.names import value_problem
from smtplan.scenario.model import (
    ExecutorFault,
    FactSpec,
    GoalSpec,
    NormEvent,
    Scenario,
    SensorSpec,
)
from smtplan.scenario.simtable import read_sim_table

__all__ = ["load_scenario", "scenario_from_data"]

_TOP = (
    "name",
    "description",
    "domain",
    "horizon",
    "tick",
    "end",
    "norms",
    "sensor",
    "fact",
    "goal",
    "planner",
    "executor",
    "sim",
    "ros",
    "seed",
)
_PLANNER = ("timeout_ms", "max_depth", "unavailable", "shared_timelines", "explain", "infer")
_EXECUTOR = ("default_timeout_ms", "memory_ms", "fault")
_NORMS = ("mode", "weights", "schedule")
_MODES = tuple(m.value for m in NormMode)
_FAULT_KINDS = ("fail", "timeout")


class _Reader:
    """Reads one scenario file into a :class:`Scenario` (the sections in file-format order)."""

    def __init__(
        self,
        reader: TomlReader,
        domain_override: Path | None = None,
        domain_model: Domain | None = None,
    ) -> None:
        self.r = reader
        self.base = Path(reader.src.path).parent
        self.diags: list[Diagnostic] = []
        self.domain_override = domain_override
        self.domain_model = domain_model

    def fail(self, msg: str, path: TomlPath) -> ScenarioError:
        return ScenarioError(msg, self.r.pos(path))

    def ref(self, text: Any, domain: Domain, path: TomlPath) -> ActivityRef:
        """Read ``"Variable::Value"``: a variable of the domain and a value it knows."""
        try:
            ref = ActivityRef.parse(text) if isinstance(text, str) else None
        except ValueError:
            ref = None
        if ref is None:
            raise self.fail(
                f'{self.r.key_name(path)} must be written "Variable::Value", got {echo(text)}',
                path,
            )
        self.variable(ref.variable, domain, path)
        var = domain.variable(ref.variable)
        problem = value_problem(
            ref.variable,
            ref.value,
            var.values if var is not None else None,
            domain.values_of(ref.variable),
        )
        if problem is not None:
            raise self.fail(problem, path)
        return ref

    def variable(self, name: str, domain: Domain, path: TomlPath) -> None:
        """Refuse a name that is not a variable of the domain, with a did-you-mean."""
        if name not in domain.variable_names:
            raise self.fail(
                f"{word(name)} is not a variable of domain {domain.name}"
                f"{suggest(name, domain.variable_names)} "
                f"(variables: {', '.join(domain.variable_names)})",
                path,
            )

    def norm(self, name: str, domain: Domain, path: TomlPath) -> None:
        """Refuse a name that is not a norm of the domain, with a did-you-mean."""
        if domain.norm(name) is None:
            names = [n.name for n in domain.norms]
            known = f" (norms: {', '.join(names)})" if names else " (it has no norms)"
            raise self.fail(
                f"no norm {echo(name)} in domain {domain.name}{suggest(name, names)}{known}", path
            )

    def constraints(self, t: TomlTable) -> tuple[ConstraintSpec, ...]:
        """Read ``constraints = ["Deadline[0,60000]", ...]``, each placed at its string."""
        path = t.at("constraints")
        out = []
        for i, text in enumerate(t.array("constraints", [])):
            entry = (*path, i)
            text = self.r.string(text, entry, name="a constraint")
            pos = self.r.pos(entry)
            try:
                spec = parse_unary_constraint(text)
            except (DDLSyntaxError, DDLSemanticError) as exc:
                raise ScenarioError(exc.message, self.inside(pos, text, exc.pos)) from None
            out.append(replace(spec, pos=pos))
        return tuple(out)

    def inside(self, pos: SourcePos | None, text: str, inner: SourcePos | None) -> SourcePos | None:
        """Place ``inner`` (a column of the string ``text``) in the file, where the string is
        written at ``pos``; at ``pos`` itself when the string is not written as it reads
        (escapes, several lines)."""
        source = self.r.src.text
        if pos is None or inner is None or source is None or inner.line != 1:
            return pos
        line = source.split("\n")[pos.line - 1]
        quote = line[pos.col - 1 : pos.col]
        if quote not in ("'", '"') or not line.startswith(quote + text + quote, pos.col - 1):
            return pos
        return SourcePos(pos.file, pos.line, pos.col + inner.col)

    # -- sections ---------------------------------------------------------------------------

    def read(self) -> Scenario:
        root = self.r.root
        root.keys(_TOP)
        domain_rel = root.string("domain", nonempty=True)
        if self.domain_model is not None:
            domain = self.domain_model
        elif self.domain_override is not None:
            domain = load_domain(self.domain_override)
        else:
            domain = load_domain(
                self.base / domain_rel,
                pos=self.r.pos(["domain"]),
                shown=domain_rel,
                refused=ScenarioError,
            )
        horizon = root.integer("horizon", minimum=1, unit="ms")
        tick = root.integer("tick", 1000, minimum=1, unit="ms")
        end = root.integer("end", unit="ms") if "end" in root else None
        if end is not None and end > horizon:
            raise self.fail(f"end ({end}) is after the horizon ({horizon})", ["end"])
        mode, weights, events = self.norms(root, domain)
        sensors = self.sensors(root, domain, horizon)
        facts = tuple(self.fact(f, domain) for f in root.tables("fact"))
        goals = tuple(self.goal(g, domain) for g in root.tables("goal"))
        settings = self.planner(root.table("planner"), domain, weights)
        default_timeout, memory, faults = self.executor(root.table("executor"), domain)
        sim = read_sim_table(root.table("sim"), self.base) if "sim" in root else None
        seed = root.integer("seed", 0)
        return Scenario(
            path=self.r.src.path,
            domain=domain,
            horizon=horizon,
            tick=tick,
            norms=mode,
            norm_weights=weights,
            norm_events=events,
            sensors=sensors,
            facts=facts,
            goals=goals,
            settings=settings,
            default_timeout_ms=default_timeout,
            memory_ms=memory,
            faults=faults,
            sim=sim,
            ros=root.table("ros") if "ros" in root else None,
            seed=seed,
            name=root.string("name", Path(self.r.src.path).stem),
            description=root.string("description", ""),
            end=end,
            diagnostics=tuple(self.diags) + domain.diagnostics,
        )

    def norms(
        self, root: TomlTable, domain: Domain
    ) -> tuple[NormMode, tuple[tuple[str, int], ...], tuple[NormEvent, ...]]:
        v = root.get("norms", "hard")
        if isinstance(v, str):
            return NormMode(self.r.choice(v, ["norms"], _MODES)), (), ()
        if not isinstance(v, dict):
            raise self.fail(
                f"'norms' must be one of {', '.join(_MODES)} or a table, got {echo(v)}",
                ["norms"],
            )
        table = root.table("norms")
        table.keys(_NORMS)
        mode = NormMode(table.choice("mode", _MODES, "hard"))
        weights_t = table.table("weights")
        weights = []
        for name, w in weights_t.items():
            self.norm(name, domain, weights_t.at(name))
            weights.append((name, self.r.integer(w, weights_t.at(name))))
        events = []
        for ev in table.tables("schedule"):
            ev.keys(("at", "enable", "disable"))
            at = ev.integer("at", unit="ms")
            if ("enable" in ev) == ("disable" in ev):
                raise ev.error("a schedule entry needs exactly one of enable / disable")
            key = "enable" if "enable" in ev else "disable"
            name = ev.string(key)
            self.norm(name, domain, ev.at(key))
            events.append(NormEvent(at, name, key == "enable", ev.pos(key)))
        return mode, tuple(weights), tuple(events)

    def sensors(self, root: TomlTable, domain: Domain, horizon: int) -> tuple[SensorSpec, ...]:
        out: list[SensorSpec] = []
        names: set[str] = set()
        for t in root.tables("sensor"):
            t.keys(("name", "readings", "trace"))
            if "trace" in t and "readings" in t:
                raise t.error("give either readings or trace, not both", "trace")
            entries: list[tuple[Reading, TomlPath]] = []
            trace = None
            if "trace" in t:
                trace = t.string("trace", nonempty=True)
                tr = load_trace(
                    self.base / trace,
                    domain,
                    pos=t.pos("trace"),
                    shown=trace,
                    refused=ScenarioError,
                )
                self.diags.extend(tr.diagnostics)
                name = t.string("name", tr.sensor)
                if name != tr.sensor:
                    raise t.error(
                        f"trace {echo(trace)} is for sensor {tr.sensor}, not {word(name)}", "trace"
                    )
                entries = [(r, t.at("trace")) for r in tr.readings]
            else:
                name = t.string("name")
                where = t.pos("readings")
                source = where.short if where is not None else ""
                for i, item in enumerate(t.array("readings", [])):
                    path = (*t.at("readings"), i)
                    entries.append((self.reading(item, name, path, source), path))
            role = domain.role(name)
            if role is not Role.SENSOR:
                sensors = [v.name for v in domain.variables if v.role is Role.SENSOR]
                # a declared variable of another role is no misspelling: say what it is
                what = (
                    suggest(name, sensors)
                    if role is Role.UNDECLARED
                    else f" (it is a {role.value} variable)"
                )
                raise t.error(
                    f"{word(name)} is not a sensor of domain {domain.name}{what} "
                    f"(sensors: {', '.join(sensors)})",
                    "name",
                )
            if name in names:
                raise t.error(f"sensor {name} is given twice", "name")
            names.add(name)
            if trace is None:
                self.order(name, entries)
            checked: set[str] = set()  # a value's verdict is the same at every reading
            for reading, at in entries:
                if reading.time > horizon:
                    raise self.fail(
                        f"reading of {name} at {reading.time} ms is after the horizon ({horizon})",
                        at,
                    )
                if trace is None and reading.value not in checked:
                    checked.add(reading.value)
                    # a value close to one the domain uses is a misspelling (a trace of the
                    # original's format may carry values no operator uses: there it warns)
                    var = domain.variable(name)
                    if var is not None and var.values is None:
                        problem = value_problem(name, reading.value, None, domain.values_of(name))
                        if problem is not None:
                            raise self.fail(problem, at)
                    d = validate_reading(domain, name, reading.value, self.r.pos(at))
                    if d is not None:
                        self.diags.append(d)
            readings = tuple(sorted((r for r, _ in entries), key=lambda r: r.time))
            out.append(SensorSpec(name, readings, trace, t.pos()))
        return tuple(out)

    def order(self, name: str, entries: list[tuple[Reading, TomlPath]]) -> None:
        """Refuse two readings at one time; warn about readings written out of time order.

        Readings are kept in time order (a sensor's timeline), so a reading written after a
        later one is moved, with a warning at it naming the other.
        """
        first: dict[int, TomlPath] = {}
        latest: tuple[Reading, TomlPath] | None = None
        for reading, path in entries:
            if reading.time in first:
                where = self.r.pos(first[reading.time])
                line = (
                    f" (the first is at line {where.line}, column {where.col})"
                    if where is not None
                    else ""
                )
                raise self.fail(f"two readings of {name} at {reading.time} ms{line}", path)
            first[reading.time] = path
            if latest is not None and reading.time < latest[0].time:
                where = self.r.pos(latest[1])
                line = f" (line {where.line}, column {where.col})" if where is not None else ""
                self.diags.append(
                    Diagnostic(
                        Severity.WARNING,
                        f"the reading of {name} at {reading.time} ms comes after the reading "
                        f"at {latest[0].time} ms{line} in the file; readings are sorted by time",
                        self.r.pos(path),
                    )
                )
            else:
                latest = (reading, path)

    def reading(self, item: Any, name: str, path: TomlPath, source: str) -> Reading:
        """Read one entry of ``readings``; ``source`` is the readings' ``file:line``."""
        if isinstance(item, dict):
            TomlTable(self.r, path, item).keys(("at", "value", "expected_end"), where="a reading")
            at, value, exp = item.get("at"), item.get("value"), item.get("expected_end")
        elif isinstance(item, list) and len(item) in (2, 3):
            at, value = item[0], item[1]
            exp = item[2] if len(item) == 3 else None
        else:
            raise self.fail(
                f'a reading is [ms, "Value"] or [ms, "Value", expected_end], got {echo(item)}',
                path,
            )
        at = self.r.integer(at, path, unit="ms", name="a reading's time")
        value = self.r.string(value, path, nonempty=True, name="a reading's value")
        if not value.strip():
            raise self.fail(
                f"a reading's value must be a non-empty string, got {echo(value)}", path
            )
        if exp is not None and (not isinstance(exp, int) or isinstance(exp, bool) or exp <= at):
            raise self.fail(
                f"an expected end must be an integer after the reading ({at}), got {echo(exp)}",
                path,
            )
        if exp is not None:
            exp = self.r.integer(exp, path, unit="ms", name="an expected end")
        return Reading(at, name, "".join(value.split()), exp, source)

    def fact(self, t: TomlTable, domain: Domain) -> FactSpec:
        t.keys(("activity", "constraints", "start", "end"))
        ref = self.ref(t.require("activity"), domain, t.at("activity"))
        cons = list(self.constraints(t))
        pos = t.pos("activity")
        if "start" in t:
            s = t.integer("start", unit="ms")
            cons.append(ConstraintSpec("Release", ((s, s),), (), pos))
        if "end" in t:
            e = t.integer("end", unit="ms")
            cons.append(ConstraintSpec("Deadline", ((e, e),), (), pos))
        return FactSpec(ref, tuple(cons), pos)

    def goal(self, t: TomlTable, domain: Domain) -> GoalSpec:
        t.keys(("activity", "constraints", "at"))
        ref = self.ref(t.require("activity"), domain, t.at("activity"))
        at = t.integer("at", 0, unit="ms")
        return GoalSpec(ref, self.constraints(t), at, t.pos("activity"))

    def planner(
        self, t: TomlTable, domain: Domain, weights: tuple[tuple[str, int], ...]
    ) -> Settings:
        t.keys(_PLANNER)
        unavailable = tuple(
            self.ref(x, domain, (*t.at("unavailable"), i))
            for i, x in enumerate(t.array("unavailable", []))
        )
        shared = t.strings("shared_timelines")
        for i, var in enumerate(shared):
            self.variable(var, domain, (*t.at("shared_timelines"), i))
        explain = t.boolean("explain", True)
        infer = t.boolean("infer", True)
        upos = t.pos("unavailable") if unavailable else None
        return Settings(
            timeout_ms=t.integer("timeout_ms", 10_000, minimum=1, unit="ms"),
            max_depth=t.integer("max_depth", 32, minimum=1),
            explain=explain,
            infer=infer,
            unavailable=frozenset(unavailable),
            unavailable_why=Why(
                "unavailable",
                ", ".join(map(str, unavailable)) + " unavailable in this scenario",
                upos,
            )
            if unavailable
            else None,
            shared_timelines=frozenset(shared),
            norm_weights=tuple(weights),
        )

    def executor(self, t: TomlTable, domain: Domain) -> tuple[int, int, tuple[ExecutorFault, ...]]:
        t.keys(_EXECUTOR)
        default = t.integer("default_timeout_ms", 60_000, minimum=1, unit="ms")
        # how long ended activities stay in the planner's network (see the Executive)
        memory = t.integer("memory_ms", 60_000, unit="ms")
        faults = []
        for f in t.tables("fault"):
            f.keys(("behaviour", "kind", "times"))
            ref = self.ref(f.require("behaviour"), domain, f.at("behaviour"))
            kind = f.choice("kind", _FAULT_KINDS, "fail")
            times = f.integer("times", minimum=1) if "times" in f else None
            faults.append(ExecutorFault(ref, kind, times, f.pos("behaviour")))
        return default, memory, tuple(faults)


def load_scenario(path: str | Path, *, domain: str | Path | None = None) -> Scenario:
    """Read and check a scenario file (and the domain and traces it names).

    ``domain`` replaces the scenario's domain (to run one scenario on several domains).

    Raises
    ------
    ScenarioError
        With ``file:line:col`` of the offending key; errors of the domain or a trace keep
        their own positions.
    """
    src = load_toml(path, ScenarioError)
    reader = TomlReader(src, ScenarioError, top="the scenario")
    return _Reader(reader, Path(domain) if domain is not None else None).read()


def scenario_from_data(
    data: Mapping[str, Any], domain: Domain, *, base: str | Path = ".", name: str = "<code>"
) -> Scenario:
    """Check a scenario given in code: the keys of a scenario file (without ``domain``), on
    ``domain``; paths in it (traces, the world file) are relative to ``base``.

    The same reader as :func:`load_scenario` checks it, so every key means and is checked as in
    a file; its values have no position, so messages name the key alone.

    Raises
    ------
    ScenarioError
        For a key or value a scenario file could not have.
    """
    tagged = {**data, "domain": domain.source or domain.name}
    src = TomlSource(str(Path(base) / name), None, tagged)
    reader = TomlReader(src, ScenarioError, top="the scenario")
    return _Reader(reader, domain_model=domain).read()
