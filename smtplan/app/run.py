"""Run a scenario in the closed loop and write its outputs (the ``run`` command).

``run_scenario`` wires a scenario's sensors and executor to an
:class:`~smtplan.execution.executive.Executive`, ticks it to the scenario's end, and writes
``events.jsonl`` (flushed as it goes), ``summary.json`` and ``timeline.png`` (and, in the
simulated world, ``trajectory.csv``).  The sensors are the scenario's scripted readings and
traces, the keyboard, the simulated world, or any object that implements
:class:`~smtplan.execution.interfaces.SensorSource`; the executor is the built-in one, the
simulated world, or any :class:`~smtplan.execution.interfaces.Executor`.

**Whatever ends a run, both files are complete JSON.**  The output folder gets a provisional
``summary.json`` (``"state": "running"``) before anything else happens, loading the scenario
and building the world included, and the final one in a ``finally`` that covers all of it:
``"state"`` is then ``finished``, ``interrupted`` (Ctrl-C: the summary is marked
``interrupted``) or ``failed`` (with the ``error`` line, also the last event of the log).  The
summary is replaced atomically, so even a killed run leaves one complete JSON object.

In the simulated world both the world's events (``world`` events in ``events.jsonl``) and the
trajectories are streamed: the events are written before each of the executive's (the world
never runs ahead of the tick, so the log is in time order), the trajectory samples at every
tick, so a run that is killed keeps both up to its last tick.  (The one exception: with a tick
that is not a multiple of the world's step ``dt_ms``, the world lags the tick by less than a
step, and what a dispatch makes happen there is stamped that much before the dispatch.)

The scenario's warnings (``scenario.diagnostics``: unknown sensor values, readings out of
order in a trace, ...) open the log as ``warning`` events at time 0.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from smtplan.app.notes import check_moment, norms_note, unused_notes
from smtplan.core.errors import ScenarioError, SmtPlanError
from smtplan.core.files import path_text
from smtplan.core.norms import NormMode
from smtplan.core.refs import Reading
from smtplan.core.words import echo
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.events import EventLog
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor, Fault, FaultKind
from smtplan.execution.feedback import Outcomes
from smtplan.execution.interfaces import Executor, SensorSource
from smtplan.execution.sensors import KeyboardSensors, ScriptedSensors
from smtplan.execution.summary import summarize
from smtplan.planning.solve import Planner
from smtplan.planning.violations import Violation
from smtplan.scenario.loader import load_scenario
from smtplan.scenario.model import Scenario

__all__ = [
    "NullStream",
    "RunResult",
    "RunState",
    "WorldStream",
    "build_world",
    "prepare_out",
    "run_scenario",
    "run_summary",
    "write_outputs",
]


class RunState(StrEnum):
    """How a run ended (``state`` in ``summary.json``)."""

    RUNNING = "running"  # the provisional summary: the run has not ended
    FINISHED = "finished"
    INTERRUPTED = "interrupted"
    FAILED = "failed"


@dataclass
class RunResult:
    """What a run produced: the executive (its history and log), the summary, the scenario."""

    executive: Executive
    summary: dict[str, Any]
    out: Path | None = None
    world: Any = None
    extra: dict[str, Any] = field(default_factory=dict)
    scenario: Scenario | None = None

    @property
    def events(self) -> list[dict[str, Any]]:
        """Every event of the run, as in ``events.jsonl``."""
        return self.executive.log.events

    @property
    def violations(self) -> list[Violation]:
        """The norm violations that happened, in the order measured."""
        return self.executive.violations


class NullStream:
    """A status stream that shows nothing: for callers that report progress their own way (a
    study, the experiments)."""

    def write(self, _: str) -> int:
        return 0

    def flush(self) -> None:
        return None

    def isatty(self) -> bool:
        return False


class _Status:
    """A one-line live status: the time, the last readings, the plan's next behaviour, what the
    robot does, the violations so far.

    On a terminal it is rewritten in place every tick.  Elsewhere it is written only when
    ``always`` (the keyboard mode, whose experimenter must see what the run does), one line
    each time it changes.
    """

    def __init__(self, stream: Any, *, always: bool = False) -> None:
        self.stream = stream
        self.terminal = bool(getattr(stream, "isatty", lambda: False)())
        self.enabled = self.terminal or always
        self._last = ""

    @staticmethod
    def line(ex: Executive) -> str:
        readings = " ".join(
            f"{s}={ex.records[i].ref.value}" for s, i in sorted(ex.current_reading.items())
        )
        pending = sorted(ex.pending.values(), key=lambda r: (r.start[0] or 0, r.id))
        nxt = (
            f"{pending[0].label} from {(pending[0].start[0] or 0) / 1000:.1f} s"
            if pending
            else "nothing"
        )
        running = ", ".join(ex.records[i].label for i in ex.running) or "idle"
        return (
            f"t={ex.now / 1000:.1f} s | {readings or 'no readings'} | next: {nxt} | "
            f"robot: {running} | violations: {len(ex.violations)}"
        )

    def __call__(self, ex: Executive) -> None:
        if not self.enabled:
            return
        line = self.line(ex)
        if self.terminal:
            self.stream.write("\r" + line[:150].ljust(150))
        elif self._changed(line):
            self.stream.write(line + "\n")
        else:
            return
        self.stream.flush()

    def _changed(self, line: str) -> bool:
        # the time moves every tick: a line is new when anything but the time changed
        rest = line.split(" | ", 1)[-1]
        if rest == self._last:
            return False
        self._last = rest
        return True

    def done(self) -> None:
        if self.terminal:
            self.stream.write("\n")
            self.stream.flush()


class WorldStream:
    """Streams the simulated world's events into the event log and its trajectory samples
    into ``trajectory.csv`` (the same bytes as ``SimWorld.write_trajectory_csv``).

    Public so that other loops (the ROS world node) record a world as ``run --sim`` does."""

    def __init__(self, world: Any, log: EventLog, csv_path: Path | None) -> None:
        from smtplan.sim.recording import CSV_HEADER

        self.world = world
        self._events = 0
        self._samples = 0
        self._csv = None
        if csv_path is not None:
            self._csv = csv_path.open("w", encoding="utf-8", newline="\n")
            self._csv.write(",".join(CSV_HEADER) + "\n")
        log.feed(self.events)
        self.log = log

    def events(self) -> list[dict[str, Any]]:
        """The world's events since the last call, as ``world`` events of the log."""
        new = self.world.events_since(self._events)
        self._events += len(new)
        return [
            {
                "t": int(e["t"]),
                "type": "world",
                **{k: v for k, v in e.items() if k not in ("t", "type")},
                "what": e.get("type"),
            }
            for e in new
        ]

    def flush(self) -> None:
        """Write what the world produced since the last flush (events and samples)."""
        from smtplan.sim.recording import format_trajectory_row

        self.log.drain()
        if self._csv is not None:
            new = self.world.trajectory_since(self._samples)
            self._samples += len(new)
            self._csv.write("".join(format_trajectory_row(s) for s in new))
            self._csv.flush()

    def close(self) -> None:
        self.flush()
        if self._csv is not None:
            self._csv.close()
            self._csv = None


def prepare_out(out: str | Path | None) -> Path | None:
    """The output folder, made if needed.

    Raises
    ------
    ScenarioError
        The path exists and is not a folder, or cannot be made.
    """
    if out is None:
        return None
    outdir = Path(out)
    try:
        if outdir.exists() and not outdir.is_dir():
            raise ScenarioError(f"the output folder {path_text(outdir)} is a file")
        outdir.mkdir(parents=True, exist_ok=True)
    except (OSError, ValueError) as exc:
        raise ScenarioError(
            f"cannot make the output folder {path_text(outdir)}: {echo(str(exc))}"
        ) from None
    return outdir


def _write_summary(outdir: Path, summary: dict[str, Any]) -> None:
    """Write ``summary.json`` atomically (a reader never sees half a file)."""
    tmp = outdir / ".summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, outdir / "summary.json")


def _empty_summary() -> dict[str, Any]:
    """The summary of a run that has not ticked (every count zero)."""
    return summarize(
        now=0,
        dispatched=(),
        outcomes=Outcomes(),
        violations=(),
        solves=0,
        goals={},
        records=(),
        tick_seconds=(),
        solve_seconds=(),
    )


def _check_objects(sensors: Any, executor: Any, sim: bool) -> None:
    """Refuse sensor sources and executors that do not implement the protocols."""
    if not isinstance(sensors, str) and not isinstance(sensors, SensorSource):
        raise TypeError(
            f"sensors must be 'scripted', 'keyboard' or a SensorSource (an object with "
            f"poll(now) -> list[Reading]), got {type(sensors).__name__}"
        )
    if isinstance(sensors, str) and sensors not in ("scripted", "keyboard"):
        raise ValueError(f"sensors must be 'scripted' or 'keyboard', got {sensors!r}")
    if executor is not None and not isinstance(executor, Executor):
        raise TypeError(
            "executor must implement the Executor protocol (target, dispatch, cancel, poll), "
            f"got {type(executor).__name__}"
        )
    if executor is not None and sim:
        raise ValueError(
            "with sim=True the simulated world carries out the behaviours: "
            "give an executor of your own without sim"
        )


def run_scenario(
    scenario: Scenario | str | Path,
    out: str | Path | None = None,
    *,
    domain: str | Path | None = None,
    sensors: str | SensorSource = "scripted",
    executor: Executor | None = None,
    sim: bool = False,
    norms: NormMode | None = None,
    seed: int | None = None,
    realtime: bool = False,
    end: int | None = None,
    status_stream: Any = None,
    keyboard_stream: Any = None,
    faults: list[Fault] | None = None,
    sim_overrides: dict[str, Any] | None = None,
    timeline: bool = True,
    stop: Callable[[Executive], bool] | None = None,
    view: Any = None,
    on_warning: Callable[[str], None] | None = None,
) -> RunResult:
    """Run ``scenario`` in the closed loop; write the outputs into ``out`` if given.

    Parameters
    ----------
    scenario:
        A scenario, or the path of a scenario file (read inside the run, so that a file
        that cannot be read still leaves the run's outputs); ``domain`` replaces a file's
        domain.
    sensors:
        ``scripted`` (the scenario's readings), ``keyboard``, or a sensor source of one's
        own; with ``sim`` the world's readings come first.
    executor:
        An executor of one's own (default: the built-in one, or the world with ``sim``).
    stop:
        Called after every tick; the run ends early when it returns True.
    view:
        Makes a live view from the world and the scenario's name (see
        :class:`smtplan.viz.live.LiveView`); it is updated every tick.
    on_warning:
        Called with each of the scenario's warnings, as one line, before the run starts.

    Raises
    ------
    SmtPlanError
        Bad input (the scenario, its domain, the world) or a run that could not go on; the
        outputs are written all the same.
    TypeError, ValueError
        ``sensors`` or ``executor`` that do not implement their protocol.
    """
    _check_objects(sensors, executor, sim)
    outdir = prepare_out(out)
    name = Path(scenario).stem if not isinstance(scenario, Scenario) else scenario.name
    log = EventLog(outdir / "events.jsonl" if outdir is not None else None)
    base: dict[str, Any] = {"state": RunState.RUNNING, "scenario": name, "sim": sim}
    if outdir is not None:
        _write_summary(outdir, {**_empty_summary(), **base, "interrupted": False})
    ex: Executive | None = None
    sc: Scenario | None = None
    cfg: ExecutiveConfig | None = None
    world = None
    stream: WorldStream | None = None
    status = _Status(
        status_stream if status_stream is not None else sys.stderr,
        always=sensors == "keyboard",
    )
    restore = None
    planner: Planner | None = None
    state = RunState.FINISHED
    error: str | None = None
    try:
        sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, domain=domain)
        name = sc.name
        check_moment(sc, end, "end")
        note = norms_note(sc, norms)
        unused = unused_notes(sc, sim=sim, keyboard=sensors == "keyboard")
        for diag in (*sc.diagnostics, *([note] if note is not None else []), *unused):
            log.emit(0, "warning", text=str(diag))
            if on_warning is not None:
                on_warning(str(diag))
        cfg = ExecutiveConfig.from_scenario(sc, norms)
        if sim:
            world = build_world(sc, seed, sim_overrides)
            source: Any = world.sensors
            if isinstance(sensors, SensorSource):
                source = _Chain(source, sensors)
            the_executor: Any = world.executor
            stream = WorldStream(world, log, outdir / "trajectory.csv" if outdir else None)
        else:
            fl = list(faults or []) + [
                Fault(f.behaviour, FaultKind(f.kind), f.times) for f in sc.faults
            ]
            the_executor = executor if executor is not None else BuiltinExecutor(fl)
            source = (
                sensors if isinstance(sensors, SensorSource) else ScriptedSensors(sc.readings())
            )
        keyboard = None
        if sensors == "keyboard":
            keyboard = KeyboardSensors(sc.domain, keyboard_stream, status.stream)
            source = _Chain(source if sim else ScriptedSensors(()), keyboard)
            realtime = True if keyboard_stream is None else realtime
        live = None
        if view is not None:
            if world is None:
                raise SmtPlanError("--view shows the simulated world: use it with --sim")
            live = view(world, sc.name)

        def on_tick(e: Executive) -> None:
            if stream is not None:
                stream.flush()
            status(e)
            if live is not None:
                live.update(e.run_record())

        planner = Planner()  # one per run: it keeps its solver from step to step
        ex = Executive(cfg, source, the_executor, log, planner=planner, on_tick=on_tick)
        if keyboard is not None:
            print(f"keys: {keyboard.legend()}", file=status.stream)
        stop_at = end if end is not None else (sc.end if sc.end is not None else sc.horizon)
        halt = stop
        if keyboard is not None:
            kb = keyboard

            def halt_on_quit(e: Executive) -> bool:
                return kb.quit_requested or (stop is not None and stop(e))

            halt = halt_on_quit
            restore = _cbreak(keyboard.stream)
        ex.run(stop_at, realtime=realtime, stop=halt)
    except KeyboardInterrupt:
        state = RunState.INTERRUPTED
        log.emit(ex.now if ex is not None else 0, "warning", text="interrupted")
    except SmtPlanError as exc:
        state, error = RunState.FAILED, str(exc)
        log.emit(ex.now if ex is not None else 0, "error", text=error)
        raise
    except BaseException as exc:
        state, error = RunState.FAILED, f"{type(exc).__name__}: {exc}"
        log.emit(ex.now if ex is not None else 0, "error", text=error)
        raise
    finally:
        if planner is not None:
            planner.close()
        if restore is not None:
            restore()
        status.done()
        mode = cfg.norms if cfg is not None else norms
        summary = _summary(ex, name, state, error, mode, sim)
        if world is not None:
            summary["world"] = world.summary() if hasattr(world, "summary") else {}
        if stream is not None:
            stream.close()
        log.close()
        if outdir is not None:
            if ex is not None and sc is not None:
                write_outputs(outdir, ex, summary, sc.name, timeline=timeline)
            else:
                _write_summary(outdir, summary)
    if ex is None:  # interrupted before the first tick: nothing to return
        raise KeyboardInterrupt
    return RunResult(ex, summary, outdir, world, scenario=sc)


def build_world(
    scenario: Scenario, seed: int | None = None, sim_overrides: dict[str, Any] | None = None
) -> Any:
    """The simulated world of ``scenario``'s ``[sim]`` table (``seed``: instead of its seed;
    ``sim_overrides``: settings that replace the table's, as ``--sim-set`` gives them)."""
    from smtplan.scenario.simtable import SimTable, sim_table_from
    from smtplan.sim.world import SimWorld

    # the scenario's [sim] table, read and checked with the scenario, with its positions
    table = scenario.sim or SimTable()
    if sim_overrides:
        table = table.merged(sim_table_from(sim_overrides, Path(scenario.path).parent))
    world_seed = seed if seed is not None else table.seed
    return SimWorld.from_table(
        table,
        seed=world_seed if world_seed is not None else scenario.seed,
        domain=scenario.domain,
        scenario=scenario.path,
    )


def _summary(
    ex: Executive | None,
    name: str,
    state: RunState,
    error: str | None,
    norms: NormMode | None,
    sim: bool,
) -> dict[str, Any]:
    """The ``summary.json`` object: the executive's (all zero before it ticked), and how the
    run went and ended."""
    summary = ex.summary() if ex is not None else _empty_summary()
    summary["state"] = state
    summary["interrupted"] = state == RunState.INTERRUPTED
    if error is not None:
        summary["error"] = error
    summary["scenario"] = name
    summary["norms"] = norms.value if norms is not None else None
    summary["sim"] = sim
    return summary


def run_summary(
    ex: Executive, scenario: Scenario, *, interrupted: bool, error: str | None, sim: bool
) -> dict[str, Any]:
    """The ``summary.json`` object of a run that ended, for loops other than
    :func:`run_scenario` (the ROS planner node): as ``run`` writes it."""
    state = (
        RunState.INTERRUPTED
        if interrupted
        else RunState.FAILED
        if error is not None
        else RunState.FINISHED
    )
    return _summary(ex, scenario.name, state, error, ex.cfg.norms, sim)


def write_outputs(
    outdir: Path, ex: Executive, summary: dict[str, Any], title: str, *, timeline: bool = True
) -> None:
    """Write ``summary.json`` (atomically) and, with ``timeline``, ``timeline.png`` (titled
    ``title``) of a run into ``outdir``."""
    _write_summary(outdir, summary)
    if timeline:
        from smtplan.viz.timeline import plot_timeline, timeline_from_run

        plot_timeline(timeline_from_run(ex.run_record(), title=title), path=outdir / "timeline.png")


def _cbreak(stream: Any) -> Any:
    """Put a terminal in cbreak mode (keys arrive without Enter); return the undo."""
    try:
        import termios
        import tty

        fd = stream.fileno()
        if not stream.isatty():
            return None
        old = termios.tcgetattr(fd)
        # TCSANOW: keys pressed while the run started are kept (the default flushes them)
        tty.setcbreak(fd, termios.TCSANOW)
    except (ImportError, AttributeError, OSError, ValueError):
        return None

    def restore() -> None:
        termios.tcsetattr(fd, termios.TCSADRAIN, old)

    return restore


class _Chain:
    """Several sensor sources read as one."""

    def __init__(self, *sources: Any) -> None:
        self.sources = sources

    def poll(self, now: int) -> list[Reading]:
        out: list[Reading] = []
        for s in self.sources:
            out.extend(s.poll(now))
        return out
