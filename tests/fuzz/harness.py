"""Run mutated and generated inputs through the readers, the planner and the command line.

The promise checked for every input: reading it either succeeds or raises a
:class:`~smtplan.core.errors.SmtPlanError` whose message is **one line** ``file:line:col:
message`` (no line break or control character anywhere, a position inside the file), every
warning is one line too, nothing hangs, and the command line exits with the documented status
(0 done, 1 a run that could not go on, 2 bad input) without a traceback.  Planning a generated
domain gives a plan (or a no-plan) whose JSON and text can be written, or such a one-line error;
``smtplan run`` leaves a complete ``events.jsonl`` and ``summary.json``.

Each input is classified into an :class:`Outcome`; anything else than ``ok`` and ``error`` is
a failure, kept with its bytes and label so that it can be replayed
(``python -m tests.fuzz --replay FILE``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
import traceback
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from smtplan.core.errors import Diagnostic, SmtPlanError
from tests.fuzz.corpus import ROOT, Seed, seeds
from tests.fuzz.generate import generate
from tests.fuzz.mutate import MUTATIONS, mutate

__all__ = [
    "Failure",
    "Outcome",
    "Tally",
    "check_message",
    "fuzz_cli",
    "fuzz_planner",
    "fuzz_readers",
    "fuzz_types",
]

#: seconds an input may take before it counts as a hang
READ_LIMIT = 20.0
PLAN_LIMIT = 60.0

_SUFFIX = {"domain": ".ddl", "trace": ".st", "scenario": ".toml", "world": ".toml"}
_POSITIONED = re.compile(r"(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<msg>.+)")
# what str.splitlines() splits on, and the other control characters
_BREAKS = re.compile(r"[\x00-\x1f\x7f\x85\u2028\u2029]")


class Outcome(StrEnum):
    """What happened to one input."""

    OK = "ok"  # read (or planned) without an error
    ERROR = "error"  # refused with one positioned line (the promise kept)
    NO_POSITION = "no position"  # refused with a line that names no file:line:col
    MULTILINE = "multi-line"  # a message (or warning) holding a line break or control character
    BAD_POSITION = "bad position"  # a position outside the file
    CRASH = "crash"  # an exception that is not an SmtPlanError (a traceback)
    HANG = "hang"  # over the time limit
    BAD_EXIT = "bad exit"  # the command line's exit status or output is not the documented one
    NO_SUMMARY = "no summary"  # `smtplan run` left no complete events.jsonl / summary.json


#: outcomes that keep the promise
GOOD = frozenset({Outcome.OK, Outcome.ERROR})


@dataclass(frozen=True)
class Failure:
    """A broken promise: the input (bytes) and what went wrong."""

    target: str
    label: str
    outcome: Outcome
    detail: str
    data: bytes = field(repr=False)
    suffix: str = ".txt"


@dataclass
class Tally:
    """Counts of outcomes by target, and the failures (the first few of each kind kept)."""

    counts: Counter[tuple[str, str]] = field(default_factory=Counter)
    failures: list[Failure] = field(default_factory=list)
    seconds: float = 0.0
    keep: int = 20

    def add(self, target: str, outcome: Outcome, failure: Failure | None = None) -> None:
        self.counts[(target, outcome.value)] += 1
        if failure is not None:
            same = sum(1 for f in self.failures if (f.target, f.outcome) == (target, outcome))
            if same < self.keep:
                self.failures.append(failure)

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    @property
    def bad(self) -> int:
        return sum(n for (_, o), n in self.counts.items() if Outcome(o) not in GOOD)

    def merge(self, other: Tally) -> None:
        self.counts.update(other.counts)
        self.failures.extend(other.failures)
        self.seconds += other.seconds

    def report(self) -> str:
        """The figures as text: inputs, outcomes by target, the failures kept."""
        lines = [f"{self.total} inputs in {self.seconds:.1f} s, {self.bad} broke the promise"]
        targets = sorted({t for t, _ in self.counts})
        for target in targets:
            parts = [f"{o} {n}" for (t, o), n in sorted(self.counts.items()) if t == target]
            lines.append(f"  {target}: " + ", ".join(parts))
        for f in self.failures:
            lines.append(f"  FAIL {f.target} {f.outcome.value} [{f.label[:80]}]: {f.detail[:300]}")
        return "\n".join(lines)


class _Timeout(BaseException):
    """Raised by the alarm when an input takes too long (not an Exception: nothing catches it)."""


@contextlib.contextmanager
def _limit(seconds: float) -> Iterator[None]:
    """Raise :class:`_Timeout` after ``seconds`` (main thread only; elsewhere no limit)."""
    try:
        old = signal.signal(signal.SIGALRM, _alarm)
    except ValueError:  # not the main thread
        yield
        return
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _alarm(signum: int, frame: Any) -> None:
    raise _Timeout


def check_message(text: str, files: dict[str, str] | None = None) -> tuple[Outcome, str]:
    """Classify one error line: positioned, on one line, placed inside its file.

    ``files`` maps file names to their texts, to check that a position is inside its file
    (a line past the end is a locator that counts lines wrongly).
    """
    if _BREAKS.search(text):
        return Outcome.MULTILINE, repr(text)
    m = _POSITIONED.fullmatch(text)
    if m is None:
        return Outcome.NO_POSITION, text
    if files is not None and m.group("file") in files:
        body = files[m.group("file")]
        lines = body.split("\n")
        line, col = int(m.group("line")), int(m.group("col"))
        if line < 1 or line > len(lines) or col < 1 or col > len(lines[line - 1]) + 1:
            return Outcome.BAD_POSITION, f"{text} (the file has {len(lines)} lines)"
    return Outcome.ERROR, text


def _diagnostics(diags: tuple[Diagnostic, ...] | list[Diagnostic]) -> tuple[Outcome, str] | None:
    for d in diags:
        text = str(d)
        if _BREAKS.search(text):
            return Outcome.MULTILINE, repr(text)
    return None


# --- the readers ------------------------------------------------------------------------------


def _reader(kind: str) -> Callable[[Path], tuple[Diagnostic, ...]]:
    """The loader of a kind of input; returns the warnings of what it read."""
    if kind == "domain":
        from smtplan.ddl import load_domain

        return lambda p: load_domain(p).diagnostics
    if kind == "trace":
        from smtplan.ddl import load_trace

        return lambda p: load_trace(p).diagnostics
    if kind == "scenario":
        from smtplan.scenario.loader import load_scenario

        return lambda p: load_scenario(p).diagnostics
    from smtplan.sim.worldfile import load_world_config

    def world(p: Path) -> tuple[Diagnostic, ...]:
        load_world_config(p)
        return ()

    return world


def read_one(kind: str, data: bytes, folder: Path) -> tuple[Outcome, str]:
    """Write ``data`` as a file of ``kind`` in ``folder`` and read it; classify the outcome."""
    path = folder / f"input{_SUFFIX[kind]}"
    path.write_bytes(data)
    text = data.decode("utf-8", errors="replace")
    try:
        with _limit(READ_LIMIT):
            diags = _reader(kind)(path)
    except _Timeout:
        return Outcome.HANG, f"over {READ_LIMIT} s"
    except SmtPlanError as exc:
        return check_message(str(exc), {str(path): text})
    except Exception:  # any other exception is the failure we look for
        return Outcome.CRASH, traceback.format_exc(limit=-3).strip().replace("\n", " | ")
    bad = _diagnostics(list(diags))
    return bad if bad is not None else (Outcome.OK, "")


def fuzz_readers(count: int, seed: int, *, kinds: tuple[str, ...] | None = None) -> Tally:
    """Read ``count`` mutants of the seed files (round robin over the seeds), from ``seed``."""
    rng = random.Random(seed)
    pool = [s for s in seeds() if kinds is None or s.kind in kinds]
    tally = Tally()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="smtplan-fuzz-") as tmp:
        folder = Path(tmp)
        for i in range(count):
            s: Seed = pool[i % len(pool)]
            data, label = mutate(rng, s.kind, s.text)
            outcome, detail = read_one(s.kind, data, folder)
            target = f"read {s.kind}"
            failure = None
            if outcome not in GOOD:
                failure = Failure(
                    target, f"{s.name} {label}", outcome, detail, data, _SUFFIX[s.kind]
                )
            tally.add(target, outcome, failure)
    tally.seconds = time.perf_counter() - start
    return tally


#: one value of each TOML type, put in place of every value of a file by :func:`fuzz_types`
TYPE_SWAPS: tuple[Any, ...] = (7, -1, 2.5, True, "x", "a\nb", [], ["x"], [[1]], {}, {"k": 1})


def fuzz_types(seed: int = 0, *, limit: int | None = None) -> Tally:
    """Put a value of every TOML type in place of every value of every TOML seed, in turn.

    The sweep says whether every key of every table is type-checked (a value of the wrong
    type is one positioned line, never an exception).  ``seed`` shuffles the order, ``limit``
    stops after that many inputs.
    """
    from tests.fuzz.corpus import dump_toml
    from tests.fuzz.mutate import _get, _paths

    rng = random.Random(seed)
    cases = []
    for s in seeds():
        if s.kind not in ("scenario", "world"):
            continue
        data = tomllib.loads(s.text)
        for path in _paths(data):
            if path:
                cases.extend((s, path, value) for value in TYPE_SWAPS)
    rng.shuffle(cases)
    tally = Tally()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="smtplan-fuzz-") as tmp:
        for s, path, value in cases[:limit]:
            data = tomllib.loads(s.text)
            _get(data, path[:-1])[path[-1]] = value
            blob = dump_toml(data).encode()
            outcome, detail = read_one(s.kind, blob, Path(tmp))
            failure = None
            if outcome not in GOOD:
                label = f"{s.name} {path} = {value!r}"
                failure = Failure(f"types {s.kind}", label, outcome, detail, blob, ".toml")
            tally.add(f"types {s.kind}", outcome, failure)
    tally.seconds = time.perf_counter() - start
    return tally


# --- the planner ------------------------------------------------------------------------------


def plan_one(
    domain: str,
    scenario: str,
    at: int | None,
    folder: Path,
    drop: tuple[str, ...] = (),
    harden: tuple[str, ...] = (),
) -> tuple[Outcome, str]:
    """Plan a scenario at ``at`` (None: its default moment); its JSON and text must be writable.

    ``domain`` is written next to the scenario, which names it ``{domain}`` (an empty
    ``domain``: the scenario names its own).  ``drop`` and ``harden`` ask the contrastive
    question too (``--drop-norm``, ``--harden``).
    """
    from smtplan.app.commands import PlanRequest, plan_scenario
    from smtplan.scenario.loader import load_scenario

    dpath = folder / "gen.ddl"
    spath = folder / "gen.toml"
    dpath.write_text(domain, encoding="utf-8")
    spath.write_text(scenario.replace("{domain}", dpath.as_posix()), encoding="utf-8")
    try:
        with _limit(PLAN_LIMIT):
            loaded = load_scenario(spath)
            answer = plan_scenario(loaded, PlanRequest(at=at, drop=drop, harden=harden))
            json.dumps(answer.to_json())
            answer.to_text()
    except _Timeout:
        return Outcome.HANG, f"over {PLAN_LIMIT} s"
    except SmtPlanError as exc:
        files = {str(dpath): domain, str(spath): spath.read_text()}
        outcome, detail = check_message(str(exc), files)
        if outcome is Outcome.NO_POSITION and not _BREAKS.search(str(exc)):
            # a failed run (exit 1) may have no place in a file: one line is the promise
            return Outcome.ERROR, f"(unplaced) {exc}"
        return outcome, detail
    except (Exception, KeyboardInterrupt):  # a time-out taken for a Ctrl-C too
        return Outcome.CRASH, traceback.format_exc(limit=-3).strip().replace("\n", " | ")
    return Outcome.OK, answer.plan.status.value


def _mutant_plan(rng: random.Random, trials: list[Seed], folder: Path, tally: Tally) -> None:
    """Plan a value mutant of a project scenario at a random moment.

    Only a mutant that reads reaches the planner; after a few that do not, the scenario itself
    is planned (at a random moment), so that every call plans one input.
    """
    from smtplan.scenario.loader import load_scenario

    s = rng.choice(trials)
    path = folder / "mutant.toml"
    text, label, horizon = s.text, "unchanged", None
    for _ in range(8):
        data, steps = MUTATIONS["values"](rng, s.text)
        path.write_bytes(data)
        try:
            horizon = load_scenario(path).horizon
        except SmtPlanError:
            continue
        text, label = data.decode("utf-8"), steps
        break
    if horizon is None:
        path.write_text(text, encoding="utf-8")
        horizon = load_scenario(path).horizon
    at = rng.choice([None, 0, rng.randrange(horizon + 1)])
    outcome, detail = plan_one("", text, at, folder)
    failure = None
    if outcome not in GOOD:
        blob = _generated_bytes("", text, at, (), ())
        failure = Failure("plan mutant", f"{s.name} {label} at={at}", outcome, detail, blob, ".gen")
    tally.add("plan mutant", outcome, failure)


def _generated_bytes(
    domain: str, scenario: str, at: int | None, drop: tuple[str, ...], harden: tuple[str, ...]
) -> bytes:
    """A generated problem as one file (``--replay`` reads it back)."""
    tail = json.dumps({"at": at, "drop": list(drop), "harden": list(harden)})
    return f"{domain}\n#---scenario---\n{scenario}\n#---request {tail}\n".encode()


def fuzz_planner(count: int, seed: int, *, short_timeouts: bool = False) -> Tally:
    """Plan ``count`` generated domains and scenarios, from ``seed``.

    ``short_timeouts``: some problems get a 20 ms time limit (see
    :func:`~tests.fuzz.generate.generate`).
    """
    rng = random.Random(seed)
    tally = Tally()
    start = time.perf_counter()
    trials = [s for s in seeds() if s.kind == "scenario"]
    with tempfile.TemporaryDirectory(prefix="smtplan-fuzz-") as tmp:
        folder = Path(tmp)
        for n in range(count):
            if n % 4 == 3:
                # a project scenario with values changed (only those that still read count)
                _mutant_plan(rng, trials, folder, tally)
                continue
            g = generate(rng, short_timeouts=short_timeouts)
            outcome, detail = plan_one(g.domain, g.scenario, g.at, folder, g.drop, g.harden)
            failure = None
            if outcome not in GOOD:
                data = _generated_bytes(g.domain, g.scenario, g.at, g.drop, g.harden)
                failure = Failure("plan", f"at={g.at}", outcome, detail, data, ".gen")
            kind = "plan" if outcome is not Outcome.ERROR else "plan (refused)"
            if outcome is Outcome.ERROR and detail.startswith("(unplaced)"):
                kind = "plan (failed run)"
            tally.add(kind, outcome, failure)
    tally.seconds = time.perf_counter() - start
    return tally


# --- the command line -------------------------------------------------------------------------

_EXITS = {"check": {0, 2}, "plan": {0, 1, 2}, "run": {0, 1, 2}}


def _horizon(path: Path) -> int:
    """The scenario's horizon when the file has a readable one, else a large number (then the
    scenario's own error comes first)."""
    try:
        horizon = tomllib.loads(path.read_text(encoding="utf-8")).get("horizon")
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return 10**9
    return horizon if isinstance(horizon, int) and horizon >= 0 else 10**9


def cli_one(
    command: str, path: Path, out: Path | None = None, *, sim: bool = False
) -> tuple[Outcome, str]:
    """Run ``smtplan COMMAND PATH`` in a process; check its exit status and its stderr."""
    args = [sys.executable, "-m", "smtplan", command, str(path)]
    if command == "plan":
        args += ["--timeout", "2000"]
    if command == "run":
        assert out is not None
        end = min(20000, _horizon(path))  # a run stops at 20 s, or at a shorter horizon
        args += ["--out", str(out), "--end", str(end)] + (["--sim"] if sim else [])
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    try:
        done = subprocess.run(
            args, capture_output=True, text=True, timeout=300, env=env, errors="replace"
        )
    except subprocess.TimeoutExpired:
        return Outcome.HANG, "over 300 s"
    if "Traceback" in done.stderr:
        return Outcome.CRASH, done.stderr.strip().splitlines()[-1]
    if done.returncode not in _EXITS[command]:
        return Outcome.BAD_EXIT, f"exit {done.returncode}: {done.stderr.strip()[-300:]}"
    # a run of a scenario that reads leaves its outputs, whatever ends it (a world that
    # refuses the domain included)
    if command == "run" and out is not None and _loads(path):
        problem = run_outputs(out)
        if problem is not None:
            last = done.stderr.rstrip("\n").split("\n")[-1]
            return Outcome.NO_SUMMARY, f"exit {done.returncode}: {problem} ({last})"
    if done.returncode == 2:
        last = done.stderr.rstrip("\n").split("\n")[-1]
        if last.startswith("smtplan: "):
            return Outcome.NO_POSITION, last
        outcome, detail = check_message(last)
        if outcome is not Outcome.ERROR:
            return outcome, detail
        return Outcome.ERROR, last
    return (Outcome.OK if done.returncode == 0 else Outcome.ERROR), f"exit {done.returncode}"


def _loads(path: Path) -> bool:
    """Tell whether a scenario file reads (in this process)."""
    from smtplan.scenario.loader import load_scenario

    try:
        load_scenario(path)
    except SmtPlanError:
        return False
    return True


def _sim_variant(rng: random.Random) -> tuple[bytes, str]:
    """A scenario for ``run --sim`` that reads but that the world may refuse.

    A trial with one ``[sim]`` setting changed (a place or an action the world may not have,
    another seed), or a scenario whose domain has behaviours the hospital world does not know.
    """
    trials = [s for s in seeds() if s.kind == "scenario"]
    s = rng.choice(trials)
    key, value = rng.choice(
        [
            ("tom_start", '"nowhere"'),
            ("tom_start", '"corridor_wait"'),
            ("broken", '["display"]'),
            ("broken", '["teleport"]'),
            ("seed", str(rng.randrange(1000))),
            ("john_wakes_at", str(rng.choice([0, 10000, 60000]))),
            ("wake_probability", str(rng.random())),
            ("tom_reaction_ms", "[0, 5000]"),
        ]
    )
    lines = [line for line in s.text.split("\n") if not line.startswith(f"{key} =")]
    at = next((i for i, line in enumerate(lines) if line.startswith("[sim]")), None)
    if at is None:
        lines.append("[sim]")
        at = len(lines) - 1
    # the setting goes right under the header (a key set twice would not read)
    lines.insert(at + 1, f"{key} = {value}")
    return "\n".join(lines).encode(), f"{s.name} [sim] {key} = {value}"


def run_outputs(out: Path) -> str | None:
    """What is wrong with a run's ``events.jsonl`` and ``summary.json`` (None: both complete)."""
    events, summary = out / "events.jsonl", out / "summary.json"
    if not events.is_file():
        return "no events.jsonl"
    if not summary.is_file():
        return "no summary.json"
    for n, line in enumerate(events.read_text(encoding="utf-8").split("\n"), start=1):
        if line.strip():
            try:
                json.loads(line)
            except ValueError:
                return f"events.jsonl line {n} is not JSON"
    try:
        json.loads(summary.read_text(encoding="utf-8"))
    except ValueError:
        return "summary.json is not JSON"
    return None


def fuzz_cli(count: int, seed: int, *, command: str = "check", sim: bool = False) -> Tally:
    """Run ``count`` mutants (or, for ``run``, generated scenarios) through the command line.

    ``check`` reads mutated domains, ``plan`` mutated scenarios; ``run`` runs generated
    scenarios (and, with ``sim``, mutated trial scenarios in the simulated world), each
    checked for its exit status, its one-line error and (for ``run``) its outputs.
    """
    rng = random.Random(seed)
    tally = Tally()
    start = time.perf_counter()
    kind = {"check": "domain", "plan": "scenario", "run": "scenario"}[command]
    pool = [s for s in seeds() if s.kind == kind]
    with tempfile.TemporaryDirectory(prefix="smtplan-fuzz-") as tmp:
        folder = Path(tmp)
        for i in range(count):
            out = folder / f"out{i}"
            if command == "run" and sim:
                data, label = _sim_variant(rng)
            elif command == "run":
                g = generate(rng)
                dpath = folder / "gen.ddl"
                dpath.write_text(g.domain)
                text = g.scenario.replace("{domain}", dpath.as_posix())
                data, label = text.encode(), "generated"
            else:
                s = pool[i % len(pool)]
                data, label = mutate(rng, s.kind, s.text)
                label = f"{s.name} {label}"
            path = folder / f"input{_SUFFIX[kind]}"
            path.write_bytes(data)
            outcome, detail = cli_one(command, path, out, sim=sim)
            failure = None
            if outcome not in GOOD:
                failure = Failure(f"cli {command}", label, outcome, detail, data, _SUFFIX[kind])
            tally.add(f"cli {command}" + (" --sim" if sim else ""), outcome, failure)
    tally.seconds = time.perf_counter() - start
    return tally


def save_failures(tally: Tally, folder: Path) -> list[Path]:
    """Write each failure's input to ``folder`` (for ``--replay``); return the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for n, f in enumerate(tally.failures):
        path = folder / f"{n:03d}-{f.target.replace(' ', '_')}{f.suffix}"
        path.write_bytes(f.data)
        (folder / f"{path.name}.txt").write_text(f"{f.outcome.value}: {f.label}\n{f.detail}\n")
        paths.append(path)
    return paths


def replay(path: Path) -> tuple[Outcome, str]:
    """Read (or, for a ``.gen`` file, plan) a saved input again."""
    data = path.read_bytes()
    with tempfile.TemporaryDirectory(prefix="smtplan-fuzz-") as tmp:
        if path.suffix == ".gen":
            text = data.decode()
            domain, rest = text.split("\n#---scenario---\n")
            scenario, request = rest.split("\n#---request ")
            r = json.loads(request)
            return plan_one(
                domain, scenario, r["at"], Path(tmp), tuple(r["drop"]), tuple(r["harden"])
            )
        kind = {".ddl": "domain", ".st": "trace"}.get(path.suffix)
        if kind is None:
            kind = "world" if b"[[room]]" in data else "scenario"
        return read_one(kind, data, Path(tmp))


def quiet() -> contextlib.ExitStack:
    """Silence what the planner or the readers print while fuzzing."""
    stack = contextlib.ExitStack()
    stack.enter_context(contextlib.redirect_stdout(io.StringIO()))
    return stack
