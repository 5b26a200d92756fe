"""Run a scenario in the closed loop and write its outputs (the ``run`` command).

``run_scenario`` wires a scenario's sensors (scripted readings and traces, the keyboard, or the
simulated world) and executor (the built-in one or the simulated world) to an
:class:`~smtplan.execution.executive.Executive`, ticks it to the scenario's end, and writes
``events.jsonl`` (flushed as it goes), ``summary.json`` and ``timeline.png`` (and, in the
simulated world, ``trajectory.csv``).  Ctrl-C stops the run cleanly: the event log is complete
and the summary is written, marked ``interrupted``.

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
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smtplan.core.errors import SmtPlanError
from smtplan.core.norms import NormMode
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.events import EventLog
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor, Fault, FaultKind
from smtplan.execution.sensors import KeyboardSensors, ScriptedSensors
from smtplan.planning.solve import plan as solve_plan
from smtplan.scenario.model import Scenario

__all__ = [
    "RunResult",
    "WorldStream",
    "build_world",
    "run_scenario",
    "run_summary",
    "write_outputs",
]


@dataclass
class RunResult:
    """What a run produced: the executive (its history and log) and the summary."""

    executive: Executive
    summary: dict[str, Any]
    out: Path | None = None
    world: Any = None
    extra: dict[str, Any] = field(default_factory=dict)


class _Status:
    """A one-line live status on a terminal (rewritten in place each tick)."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.enabled = hasattr(stream, "isatty") and stream.isatty()

    def __call__(self, ex: Executive) -> None:
        if not self.enabled:
            return
        running = ", ".join(ex.records[i].label for i in ex.running) or "idle"
        readings = " ".join(
            f"{s}={ex.records[i].ref.value}" for s, i in sorted(ex.current_reading.items())
        )
        line = f"t={ex.now / 1000:7.1f}s  {readings}  robot: {running}  plans: {ex.solves}"
        self.stream.write("\r" + line[:150].ljust(150))
        self.stream.flush()

    def done(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


class WorldStream:
    """Streams the simulated world's events into the event log and its trajectory samples
    into ``trajectory.csv`` (the same bytes as ``SimWorld.write_trajectory_csv``)."""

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


def run_scenario(
    scenario: Scenario,
    out: str | Path | None = None,
    *,
    sensors: str = "scripted",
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
) -> RunResult:
    """Run ``scenario`` in the closed loop; write the outputs into ``out`` if given.

    ``stop`` is called after every tick and ends the run early when it returns True.
    ``view`` makes a live view from the world and the scenario's name (see
    :class:`smtplan.viz.live.LiveView`); it is updated every tick.
    """
    outdir = Path(out) if out is not None else None
    if outdir is not None:
        outdir.mkdir(parents=True, exist_ok=True)
    log = EventLog(outdir / "events.jsonl" if outdir is not None else None)
    for diag in scenario.diagnostics:
        log.emit(0, "warning", text=str(diag))
    cfg = ExecutiveConfig.from_scenario(scenario, norms)
    world = None
    stream: WorldStream | None = None
    executor: Any
    source: Any
    if sim:
        world = build_world(scenario, seed, sim_overrides)
        executor = world.executor
        source = world.sensors
        stream = WorldStream(world, log, outdir / "trajectory.csv" if outdir else None)
    else:
        fl = list(faults or []) + [
            Fault(f.behaviour, FaultKind(f.kind), f.times) for f in scenario.faults
        ]
        executor = BuiltinExecutor(fl)
        source = ScriptedSensors(scenario.readings())
    keyboard = None
    if sensors == "keyboard":
        keyboard = KeyboardSensors(scenario.domain, keyboard_stream, status_stream or sys.stderr)
        source = _Chain(source if sim else ScriptedSensors(()), keyboard)
        realtime = True if keyboard_stream is None else realtime
    status = _Status(status_stream if status_stream is not None else sys.stderr)
    live = None
    if view is not None:
        if world is None:
            raise SmtPlanError("--view shows the simulated world: use it with --sim")
        live = view(world, scenario.name)

    def on_tick(e: Executive) -> None:
        if stream is not None:
            stream.flush()
        status(e)
        if live is not None:
            live.update(e.run_record())

    ex = Executive(cfg, source, executor, log, planner=solve_plan, on_tick=on_tick)
    if keyboard is not None:
        print(f"keys: {keyboard.legend()}", file=status.stream)
    stop_at = (
        end if end is not None else (scenario.end if scenario.end is not None else scenario.horizon)
    )
    interrupted = False
    error: str | None = None
    restore = _cbreak(keyboard.stream) if keyboard is not None else None
    halt = stop
    if keyboard is not None:
        kb = keyboard

        def halt_on_quit(e: Executive) -> bool:
            return kb.quit_requested or (stop is not None and stop(e))

        halt = halt_on_quit
    try:
        ex.run(stop_at, realtime=realtime, stop=halt)
    except KeyboardInterrupt:
        interrupted = True
        log.emit(ex.now, "warning", text="interrupted")
    except SmtPlanError as exc:
        error = str(exc)
        log.emit(ex.now, "error", text=error)
        raise
    finally:
        if restore is not None:
            restore()
        status.done()
        summary = run_summary(ex, scenario, interrupted=interrupted, error=error, sim=sim)
        if world is not None:
            summary["world"] = world.summary() if hasattr(world, "summary") else {}
        if stream is not None:
            stream.close()
        if outdir is not None:
            write_outputs(outdir, ex, summary, scenario.name, timeline=timeline)
        log.close()
    return RunResult(ex, summary, outdir, world)


def build_world(
    scenario: Scenario, seed: int | None = None, sim_overrides: dict[str, Any] | None = None
) -> Any:
    """The simulated world of ``scenario``'s ``[sim]`` table (``seed``: instead of its seed)."""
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


def run_summary(
    ex: Executive, scenario: Scenario, *, interrupted: bool, error: str | None, sim: bool
) -> dict[str, Any]:
    """The ``summary.json`` object of a run that ended: the executive's, and how it ran."""
    summary = ex.summary()
    summary["interrupted"] = interrupted
    if error is not None:
        summary["error"] = error
    summary["scenario"] = scenario.name
    summary["norms"] = ex.cfg.norms.value
    summary["sim"] = sim
    return summary


def write_outputs(
    outdir: Path, ex: Executive, summary: dict[str, Any], title: str, *, timeline: bool = True
) -> None:
    """Write ``summary.json`` and (``timeline``) ``timeline.png`` of a run into ``outdir``."""
    (outdir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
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
        tty.setcbreak(fd)
    except (ImportError, AttributeError, OSError, ValueError):
        return None

    def restore() -> None:
        termios.tcsetattr(fd, termios.TCSADRAIN, old)

    return restore


class _Chain:
    """Several sensor sources read as one."""

    def __init__(self, *sources: Any) -> None:
        self.sources = sources

    def poll(self, now: int) -> list:
        out = []
        for s in self.sources:
            out.extend(s.poll(now))
        return out
