"""``smtplan ros-trial``: a ROS master and both nodes, started by one command and stopped in order.

It starts ``roscore`` on a free loopback port, sets ``/use_sim_time``, starts the world node
(``smtplan ros-world``, ``--rate`` times real time) and then the planner node (``smtplan ros``)
as separate processes of this interpreter, each in its own session, and waits for the planner
to finish its run.  Then (and on Ctrl-C or SIGTERM, after asking the planner to write its
outputs) it stops the planner, the world and the master, in that order, each with SIGINT, then
SIGTERM, then SIGKILL, so that nothing is left running; a child also gets SIGTERM if this
process dies.  ``--out DIR`` gets the planner's ``events.jsonl``, ``summary.json`` and
``timeline.png``, the world's outputs in ``DIR/world/``, and what the world node and the
master print in ``DIR/world.log`` and ``DIR/roscore.log``.  The exit status is the
planner's (130 when interrupted).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.core.norms import NormMode
from smtplan.ros.master import Roscore, set_param, spawn, stop

__all__ = ["TrialOptions", "node_commands", "run_trial"]


@dataclass(frozen=True)
class TrialOptions:
    """The options of ``smtplan ros-trial``: those of ``smtplan run`` and the world's rate.

    Attributes
    ----------
    out:
        Where the outputs go (None: nowhere).
    norms:
        The norm mode; None: the scenario's.
    seed:
        The world's seed; None: the scenario's.
    end:
        Stop at this run time (ms); None: the scenario's end, else its horizon.
    rate:
        How many times faster than real time the world runs.
    record:
        A bag file the world node records to (None: none).
    domain:
        A domain to use instead of the scenario's.
    """

    out: Path | None = None
    norms: NormMode | None = None
    seed: int | None = None
    end: int | None = None
    rate: float = 10.0
    record: Path | None = None
    domain: Path | None = None


def node_commands(scenario: Path, options: TrialOptions) -> tuple[list[str], list[str]]:
    """The command lines of the world node and of the planner node."""
    base = [sys.executable, "-m", "smtplan"]
    common = [str(scenario)]
    if options.domain is not None:
        common += ["--domain", str(options.domain)]
    world = [*base, "ros-world", *common, "--rate", f"{options.rate:g}"]
    if options.seed is not None:
        world += ["--seed", str(options.seed)]
    if options.out is not None:
        world += ["--out", str(options.out / "world")]
    if options.record is not None:
        world += ["--record", str(options.record)]
    planner = [*base, "ros", *common]
    if options.out is not None:
        planner += ["--out", str(options.out)]
    if options.norms is not None:
        planner += ["--norms", options.norms.value]
    if options.end is not None:
        planner += ["--end", str(options.end)]
    return world, planner


def run_trial(scenario: Path, options: TrialOptions = TrialOptions()) -> int:
    """Run the trial (see the module docstring); the planner's exit status.

    Raises
    ------
    MasterUnreachable
        ``roscore`` is not installed or does not start.
    """
    logs = options.out if options.out is not None else Path(tempfile.mkdtemp(prefix="smtplan-"))
    logs.mkdir(parents=True, exist_ok=True)
    core = Roscore(log=logs / "roscore.log")
    procs: list[subprocess.Popen[bytes]] = []
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        core.start()
        set_param("/use_sim_time", True, core.uri)
        env = core.env()
        world_cmd, planner_cmd = node_commands(scenario, options)
        # the world's closing line would only repeat the planner's: its output goes to a log
        with (logs / "world.log").open("ab") as world_log:
            procs.append(spawn(world_cmd, env, stdout=world_log))
        planner = spawn(planner_cmd, env)
        procs.append(planner)
        try:
            return planner.wait()
        except KeyboardInterrupt:
            # the planner writes its outputs, marked interrupted, before anything else stops
            stop(planner, timeout_s=30.0)
            return 130
    finally:
        for proc in reversed(procs):
            stop(proc)
        core.stop()
        signal.signal(signal.SIGTERM, previous)
        if options.out is None:
            _remove(logs)


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def _remove(path: Path) -> None:
    import shutil

    shutil.rmtree(path, ignore_errors=True)
