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
    [sim]                            # the simulated world (see smtplan.sim)

Every error is one line, ``file:line:col: message`` (the position of the offending key).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smtplan.core.errors import Diagnostic, ScenarioError, SmtPlanError, SourcePos
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Reading, Role
from smtplan.core.relations import RELATIONS
from smtplan.core.settings import Settings
from smtplan.core.toml import TomlSource, load_toml
from smtplan.core.why import Why
from smtplan.ddl import load_domain, load_trace, validate_reading
from smtplan.ddl.model import ConstraintSpec, Domain
from smtplan.scenario.model import (
    ExecutorFault,
    FactSpec,
    GoalSpec,
    NormEvent,
    Scenario,
    SensorSpec,
)

__all__ = ["load_scenario", "parse_unary_constraint"]

_TOP = {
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
    "seed",
}
_PLANNER = {"timeout_ms", "max_depth", "unavailable", "shared_timelines", "explain", "infer"}
_EXECUTOR = {"default_timeout_ms", "memory_ms", "fault"}
_NORMS = {"mode", "weights", "schedule"}
_CONSTRAINT = re.compile(r"^\s*([A-Za-z]+)\s*((?:\[[^\]]*\]\s*)*)(?:\(\s*([^)]*)\))?\s*$")
_GROUP = re.compile(r"\[([^\]]*)\]")


def _err(msg: str, pos: SourcePos | None) -> SmtPlanError:
    return ScenarioError(msg, pos)


class _Reader:
    def __init__(self, src: TomlSource, domain_override: Path | None = None) -> None:
        self.src = src
        self.base = Path(src.path).parent
        self.diags: list[Diagnostic] = []
        self.domain_override = domain_override

    def fail(self, msg: str, path: Sequence[str | int]) -> ScenarioError:
        return ScenarioError(msg, self.src.locate(path))

    def keys(
        self, table: dict[str, Any], known: set[str], path: Sequence[str | int], where: str
    ) -> None:
        for key in table:
            if key not in known:
                raise self.fail(
                    f"unknown key {key!r} in {where} (known: {', '.join(sorted(known))})",
                    [*path, key],
                )

    def int_(
        self,
        table: dict[str, Any],
        key: str,
        path: Sequence[str | int],
        *,
        default: int | None = None,
        minimum: int = 0,
    ) -> int:
        if key not in table:
            if default is None:
                raise self.fail(f"missing {key!r}", path)
            return default
        v = table[key]
        if not isinstance(v, int) or isinstance(v, bool):
            raise self.fail(f"{key} must be an integer (ms), not {v!r}", [*path, key])
        if v < minimum:
            raise self.fail(f"{key} must be at least {minimum}, not {v}", [*path, key])
        return v

    def str_(self, table: dict[str, Any], key: str, path: Sequence[str | int]) -> str:
        if key not in table:
            raise self.fail(f"missing {key!r}", path)
        v = table[key]
        if not isinstance(v, str):
            raise self.fail(f"{key} must be a string, not {v!r}", [*path, key])
        return v

    def ref(self, text: Any, domain: Domain, path: Sequence[str | int]) -> ActivityRef:
        if not isinstance(text, str):
            raise self.fail(f'expected "Variable::Value", not {text!r}', path)
        try:
            ref = ActivityRef.parse(text)
        except ValueError:
            raise self.fail(f'expected "Variable::Value", not {text!r}', path) from None
        if ref.variable not in domain.variable_names:
            raise self.fail(
                f"{ref.variable} is not a variable of domain {domain.name} "
                f"(variables: {', '.join(domain.variable_names)})",
                path,
            )
        return ref

    def refs(
        self, table: dict[str, Any], key: str, domain: Domain, path: Sequence[str | int]
    ) -> tuple[ActivityRef, ...]:
        v = table.get(key, [])
        if not isinstance(v, list):
            raise self.fail(f'{key} must be a list of "Variable::Value"', [*path, key])
        return tuple(self.ref(x, domain, [*path, key]) for x in v)

    def constraints(
        self, table: dict[str, Any], path: Sequence[str | int]
    ) -> tuple[ConstraintSpec, ...]:
        v = table.get("constraints", [])
        if not isinstance(v, list):
            raise self.fail(
                'constraints must be a list of strings like "Deadline[0,60000]"',
                [*path, "constraints"],
            )
        pos = self.src.locate([*path, "constraints"])
        out = []
        for text in v:
            if not isinstance(text, str):
                raise self.fail(
                    f"a constraint must be a string, not {text!r}", [*path, "constraints"]
                )
            try:
                out.append(parse_unary_constraint(text, pos))
            except ScenarioError as exc:
                raise ScenarioError(exc.message, pos) from None
        return tuple(out)

    # -- sections ---------------------------------------------------------------------------

    def read(self) -> Scenario:
        data = self.src.data
        self.keys(data, _TOP, [], "the scenario")
        domain_rel = self.str_(data, "domain", [])
        domain_path = self.base / domain_rel
        if self.domain_override is not None:
            domain_path = self.domain_override
            if not domain_path.is_file():
                raise ScenarioError(f"no such domain file: {domain_path}")
        elif not domain_path.is_file():
            raise self.fail(
                f"no such domain file: {domain_rel} (looked for {domain_path})", ["domain"]
            )
        domain = load_domain(domain_path)
        horizon = self.int_(data, "horizon", [], minimum=1)
        tick = self.int_(data, "tick", [], default=1000, minimum=1)
        end = self.int_(data, "end", [], default=horizon, minimum=0) if "end" in data else None
        if end is not None and end > horizon:
            raise self.fail(f"end ({end}) is after the horizon ({horizon})", ["end"])
        mode, weights, events = self.norms(data.get("norms", "hard"), domain)
        sensors = self.sensors(data.get("sensor", []), domain, horizon)
        facts = tuple(self.fact(f, i, domain) for i, f in enumerate(self._list(data, "fact")))
        goals = tuple(self.goal(g, i, domain) for i, g in enumerate(self._list(data, "goal")))
        settings = self.planner(data.get("planner", {}), domain, weights)
        default_timeout, memory, faults = self.executor(data.get("executor", {}), domain)
        sim = data.get("sim")
        if sim is not None and not isinstance(sim, dict):
            raise self.fail("[sim] must be a table", ["sim"])
        seed = self.int_(data, "seed", [], default=0)
        name = data.get("name", Path(self.src.path).stem)
        return Scenario(
            path=self.src.path,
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
            seed=seed,
            name=str(name),
            description=str(data.get("description", "")),
            end=end,
            diagnostics=tuple(self.diags) + domain.diagnostics,
        )

    def _list(self, data: dict[str, Any], key: str) -> list[dict[str, Any]]:
        v = data.get(key, [])
        if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
            raise self.fail(f"{key} must be an array of tables ([[{key}]])", [key])
        return v

    def norms(self, v: Any, domain: Domain):
        path: list[str | int] = ["norms"]
        if isinstance(v, str):
            table: dict[str, Any] = {"mode": v}
        elif isinstance(v, dict):
            table = v
            self.keys(table, _NORMS, path, "[norms]")
        else:
            raise self.fail('norms must be "hard", "soft", "off" or a table', path)
        mode_text = table.get("mode", "hard")
        try:
            mode = NormMode(mode_text)
        except ValueError:
            where = path if isinstance(v, str) else [*path, "mode"]
            raise self.fail(
                f"norm mode must be hard, soft or off, not {mode_text!r}", where
            ) from None
        weights_t = table.get("weights", {})
        if not isinstance(weights_t, dict):
            raise self.fail("[norms] weights must be a table {Norm = weight}", [*path, "weights"])
        weights = []
        for name, w in weights_t.items():
            if domain.norm(name) is None:
                raise self.fail(
                    f"no norm {name!r} in domain {domain.name}", [*path, "weights", name]
                )
            if not isinstance(w, int) or isinstance(w, bool) or w < 0:
                raise self.fail(
                    f"the weight of {name} must be a non-negative integer", [*path, "weights", name]
                )
            weights.append((name, w))
        events = []
        sched = table.get("schedule", [])
        if not isinstance(sched, list):
            raise self.fail("[[norms.schedule]] must be an array of tables", [*path, "schedule"])
        for i, ev in enumerate(sched):
            epath: list[str | int] = ["norms", "schedule", i]
            if not isinstance(ev, dict):
                raise self.fail("a schedule entry must be a table", epath)
            self.keys(ev, {"at", "enable", "disable"}, epath, "[[norms.schedule]]")
            at = self.int_(ev, "at", epath)
            if ("enable" in ev) == ("disable" in ev):
                raise self.fail("a schedule entry needs exactly one of enable / disable", epath)
            key = "enable" if "enable" in ev else "disable"
            name = self.str_(ev, key, epath)
            if domain.norm(name) is None:
                raise self.fail(f"no norm {name!r} in domain {domain.name}", [*epath, key])
            events.append(NormEvent(at, name, key == "enable", self.src.locate([*epath, key])))
        return mode, tuple(weights), tuple(events)

    def sensors(self, v: Any, domain: Domain, horizon: int) -> tuple[SensorSpec, ...]:
        if not isinstance(v, list):
            raise self.fail("sensor must be an array of tables ([[sensor]])", ["sensor"])
        out: list[SensorSpec] = []
        names: set[str] = set()
        for i, t in enumerate(v):
            path: list[str | int] = ["sensor", i]
            if not isinstance(t, dict):
                raise self.fail("[[sensor]] entries must be tables", path)
            self.keys(t, {"name", "readings", "trace"}, path, "[[sensor]]")
            if "trace" in t and "readings" in t:
                raise self.fail("give either readings or trace, not both", [*path, "trace"])
            readings: list[Reading] = []
            trace = None
            if "trace" in t:
                trace = self.str_(t, "trace", path)
                tpath = self.base / trace
                if not tpath.is_file():
                    raise self.fail(f"no such trace file: {trace}", [*path, "trace"])
                tr = load_trace(tpath, domain)
                self.diags.extend(tr.diagnostics)
                name = t.get("name", tr.sensor)
                if name != tr.sensor:
                    raise self.fail(
                        f"trace {trace} is for sensor {tr.sensor}, not {name}", [*path, "trace"]
                    )
                readings = list(tr.readings)
            else:
                name = self.str_(t, "name", path)
                raw = t.get("readings", [])
                if not isinstance(raw, list):
                    raise self.fail('readings must be a list of [ms, "Value"]', [*path, "readings"])
                pos = self.src.locate([*path, "readings"])
                for item in raw:
                    readings.append(self.reading(item, name, pos, [*path, "readings"]))
            if not isinstance(name, str):
                raise self.fail("a sensor name must be a string", [*path, "name"])
            if domain.role(name) is not Role.SENSOR:
                raise self.fail(
                    f"{name} is not a sensor of domain {domain.name} (sensors: "
                    + ", ".join(v.name for v in domain.variables if v.role is Role.SENSOR)
                    + ")",
                    [*path, "name"],
                )
            if name in names:
                raise self.fail(f"sensor {name} is given twice", [*path, "name"])
            names.add(name)
            readings.sort(key=lambda r: r.time)
            for a, b in itertools.pairwise(readings):
                if a.time == b.time:
                    raise ScenarioError(
                        f"two readings of {name} at {a.time} ms", self.src.locate([*path])
                    )
            for r in readings:
                if r.time > horizon:
                    raise self.fail(
                        f"reading of {name} at {r.time} ms is after the horizon ({horizon})",
                        [*path],
                    )
                if trace is None:
                    d = validate_reading(
                        domain, name, r.value, self.src.locate([*path, "readings"])
                    )
                    if d is not None:
                        self.diags.append(d)
            out.append(SensorSpec(name, tuple(readings), trace, self.src.locate(path)))
        return tuple(out)

    def reading(self, item: Any, name: str, pos: SourcePos, path: Sequence[str | int]) -> Reading:
        where = f"{pos.short}"
        if isinstance(item, dict):
            unknown = set(item) - {"at", "value", "expected_end"}
            if unknown:
                raise self.fail(f"unknown key {sorted(unknown)[0]!r} in a reading", path)
            at, value, exp = item.get("at"), item.get("value"), item.get("expected_end")
        elif isinstance(item, list) and len(item) in (2, 3):
            at, value = item[0], item[1]
            exp = item[2] if len(item) == 3 else None
        else:
            raise self.fail(
                f'a reading is [ms, "Value"] or [ms, "Value", expected_end], not {item!r}', path
            )
        if not isinstance(at, int) or isinstance(at, bool) or at < 0:
            raise self.fail(
                f"a reading's time must be a non-negative integer (ms), not {at!r}", path
            )
        if not isinstance(value, str) or not value.strip():
            raise self.fail(f"a reading's value must be a string, not {value!r}", path)
        if exp is not None and (not isinstance(exp, int) or isinstance(exp, bool) or exp <= at):
            raise self.fail(
                f"an expected end must be an integer after the reading ({at}), not {exp!r}", path
            )
        return Reading(at, name, "".join(value.split()), exp, where)

    def fact(self, t: dict[str, Any], i: int, domain: Domain) -> FactSpec:
        path: list[str | int] = ["fact", i]
        self.keys(t, {"activity", "constraints", "start", "end"}, path, "[[fact]]")
        ref = self.ref(t.get("activity"), domain, [*path, "activity"])
        cons = list(self.constraints(t, path))
        pos = self.src.locate([*path, "activity"])
        if "start" in t:
            s = self.int_(t, "start", path)
            cons.append(ConstraintSpec("Release", ((s, s),), (), pos))
        if "end" in t:
            e = self.int_(t, "end", path)
            cons.append(ConstraintSpec("Deadline", ((e, e),), (), pos))
        return FactSpec(ref, tuple(cons), pos)

    def goal(self, t: dict[str, Any], i: int, domain: Domain) -> GoalSpec:
        path: list[str | int] = ["goal", i]
        self.keys(t, {"activity", "constraints", "at"}, path, "[[goal]]")
        ref = self.ref(t.get("activity"), domain, [*path, "activity"])
        at = self.int_(t, "at", path, default=0)
        return GoalSpec(ref, self.constraints(t, path), at, self.src.locate([*path, "activity"]))

    def planner(self, t: Any, domain: Domain, weights) -> Settings:
        path: list[str | int] = ["planner"]
        if not isinstance(t, dict):
            raise self.fail("[planner] must be a table", path)
        self.keys(t, _PLANNER, path, "[planner]")
        unavailable = self.refs(t, "unavailable", domain, path)
        shared = t.get("shared_timelines", [])
        if not isinstance(shared, list) or not all(isinstance(x, str) for x in shared):
            raise self.fail(
                "shared_timelines must be a list of variable names", [*path, "shared_timelines"]
            )
        for var in shared:
            if var not in domain.variable_names:
                raise self.fail(
                    f"{var} is not a variable of domain {domain.name}", [*path, "shared_timelines"]
                )
        for key in ("explain", "infer"):
            if key in t and not isinstance(t[key], bool):
                raise self.fail(f"{key} must be true or false", [*path, key])
        upos = self.src.locate([*path, "unavailable"]) if unavailable else None
        return Settings(
            timeout_ms=self.int_(t, "timeout_ms", path, default=10_000, minimum=1),
            max_depth=self.int_(t, "max_depth", path, default=32, minimum=1),
            explain=bool(t.get("explain", True)),
            infer=bool(t.get("infer", True)),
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

    def executor(self, t: Any, domain: Domain):
        path: list[str | int] = ["executor"]
        if not isinstance(t, dict):
            raise self.fail("[executor] must be a table", path)
        self.keys(t, _EXECUTOR, path, "[executor]")
        default = self.int_(t, "default_timeout_ms", path, default=60_000, minimum=1)
        # how long ended activities stay in the planner's network (see the Executive)
        memory = self.int_(t, "memory_ms", path, default=60_000, minimum=0)
        faults = []
        for i, f in enumerate(t.get("fault", [])):
            fpath: list[str | int] = ["executor", "fault", i]
            if not isinstance(f, dict):
                raise self.fail("[[executor.fault]] entries must be tables", fpath)
            self.keys(f, {"behaviour", "kind", "times"}, fpath, "[[executor.fault]]")
            ref = self.ref(f.get("behaviour"), domain, [*fpath, "behaviour"])
            kind = f.get("kind", "fail")
            if kind not in ("fail", "timeout"):
                raise self.fail(
                    f"a fault's kind is fail or timeout, not {kind!r}", [*fpath, "kind"]
                )
            times = self.int_(f, "times", fpath, minimum=1) if "times" in f else None
            faults.append(ExecutorFault(ref, kind, times, self.src.locate([*fpath, "behaviour"])))
        return default, memory, tuple(faults)


def parse_unary_constraint(text: str, pos: SourcePos | None = None) -> ConstraintSpec:
    """Read a unary constraint written as in the DDL: ``Deadline[0,60000]``, ``Duration[5,INF]``.

    Raises
    ------
    ScenarioError
        For an unknown or binary relation, a wrong number of bound groups, a bad bound.
    """
    m = _CONSTRAINT.match(text)
    if not m:
        raise ScenarioError(
            f"cannot read constraint {text!r} (write it like Deadline[0,60000])", pos
        )
    name, groups_text = m.group(1), m.group(2)
    rel = RELATIONS.get(name)
    if rel is None:
        import difflib

        close = difflib.get_close_matches(name, list(RELATIONS), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise ScenarioError(f"unknown relation type {name!r}{hint}", pos)
    if not rel.unary:
        raise ScenarioError(
            f"{name} relates two activities; a goal or fact takes unary "
            "constraints (Duration, Release, Deadline, At, Forever)",
            pos,
        )
    groups = []
    for g in _GROUP.findall(groups_text):
        parts = [x.strip() for x in g.split(",")]
        if len(parts) != 2:
            raise ScenarioError(f"a bound group is [lb,ub], not [{g}]", pos)
        b = []
        for x in parts:
            if x in ("INF", "-INF"):
                b.append(None)
                continue
            try:
                b.append(int(x))
            except ValueError:
                raise ScenarioError(f"bound {x!r} of {name} is not a number", pos) from None
        lo, hi = b
        if lo is not None and hi is not None and lo > hi:
            raise ScenarioError(f"lower bound {lo} above upper bound {hi} in {name}", pos)
        groups.append((lo, hi))
    if groups and len(groups) != rel.params:
        raise ScenarioError(f"{name} takes {rel.params} bound group(s), got {len(groups)}", pos)
    return ConstraintSpec(name, tuple(groups), (), pos)


def load_scenario(path: str | Path, *, domain: str | Path | None = None) -> Scenario:
    """Read and check a scenario file (and the domain and traces it names).

    ``domain`` replaces the scenario's domain (to run one scenario on several domains).

    Raises
    ------
    ScenarioError
        With ``file:line:col`` of the offending key; errors of the domain or a trace keep
        their own positions.
    """
    src = load_toml(path, _err)
    return _Reader(src, Path(domain) if domain is not None else None).read()
