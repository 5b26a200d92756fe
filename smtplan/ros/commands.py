"""The ROS commands of the command line: ``smtplan ros``, ``ros-world`` and ``ros-trial``.

:func:`add_commands` adds the three subcommands to the command line's subparsers; each parses
its arguments, runs its node (importing ROS only then) and prints one line at the end.  Errors
are the library's (one line; exit status 2 for bad input, 1 when ROS, its master or a node
fails); an interrupted run exits with 130.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from smtplan.core.errors import SmtPlanError
from smtplan.core.norms import NormMode

__all__ = ["add_commands"]


def _positive(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = 0.0
    if not x > 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return x


def _remap(text: str) -> str:
    if ":=" not in text:
        raise argparse.ArgumentTypeError(f"must be NAME:=VALUE, got {text!r}")
    return text


def _load(args: argparse.Namespace) -> Any:
    from smtplan.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario, domain=args.domain)
    for diag in scenario.diagnostics:
        print(diag, file=sys.stderr)
    return scenario


def _failed(exc: SmtPlanError) -> SmtPlanError:
    """Bad input keeps its error (exit 2); anything else stopped a run that was fine (1)."""
    from smtplan.app.commands import BAD_INPUT, RunFailed

    return (
        exc
        if isinstance(exc, BAD_INPUT) or exc.exit_status == 1
        else RunFailed(exc.message, exc.pos)
    )


def _cmd_ros(args: argparse.Namespace) -> int:
    from smtplan.app.commands import run_line, run_status
    from smtplan.ros.planner_node import PlannerOptions, run_planner_node

    scenario = _load(args)
    options = PlannerOptions(
        out=Path(args.out) if args.out else None,
        norms=NormMode(args.norms) if args.norms else None,
        end=args.end,
        name=args.name,
        wait_s=args.wait_s,
        ros_args=tuple(args.ros_arg or ()),
    )
    try:
        result = run_planner_node(scenario, options)
    except SmtPlanError as exc:
        raise _failed(exc) from exc
    print(run_line(result))
    return run_status(result)


def _cmd_world(args: argparse.Namespace) -> int:
    from smtplan.ros.world_node import WorldOptions, run_world_node

    scenario = _load(args)
    options = WorldOptions(
        rate=args.rate,
        seed=args.seed,
        end=args.end,
        out=Path(args.out) if args.out else None,
        record=Path(args.record) if args.record else None,
        wait=not args.no_wait,
        name=args.name,
        ros_args=tuple(args.ros_arg or ()),
    )
    try:
        summary = run_world_node(scenario, options)
    except SmtPlanError as exc:
        raise _failed(exc) from exc
    ros = summary["ros"]
    print(
        f"{scenario.name}: the world ran {summary['world']['time_ms'] / 1000:.1f} s at "
        f"{args.rate:g}x real time; {ros['published']} sensor message(s) published, "
        f"{ros['goals']} goal(s) served" + (f"; recorded to {args.record}" if args.record else "")
    )
    return 130 if summary["interrupted"] and args.end is not None else 0


def _cmd_trial(args: argparse.Namespace) -> int:
    from smtplan.ros.config import read_ros_config
    from smtplan.ros.trial import TrialOptions, run_trial

    # a mistake in the scenario is reported before anything starts
    read_ros_config(_load(args))
    options = TrialOptions(
        out=Path(args.out) if args.out else None,
        norms=NormMode(args.norms) if args.norms else None,
        seed=args.seed,
        end=args.end,
        rate=args.rate,
        record=Path(args.record) if args.record else None,
        domain=Path(args.domain) if args.domain else None,
    )
    return run_trial(Path(args.scenario), options)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", metavar="SCENARIO.toml")
    p.add_argument("--domain", metavar="DOMAIN.ddl", help="use this domain instead")


def _node(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--name", default=name, help=f"the node's name (default {name})")
    p.add_argument(
        "--ros-arg",
        action="append",
        type=_remap,
        metavar="NAME:=VALUE",
        help="a ROS remapping or special argument (repeatable; roslaunch passes its own)",
    )


def _rate(p: argparse.ArgumentParser, default: float) -> None:
    p.add_argument(
        "--rate",
        type=_positive,
        default=default,
        metavar="X",
        help=f"how many times faster than real time the world's /clock runs (default {default:g})",
    )


def add_commands(sub: Any) -> None:
    """Add ``ros``, ``ros-world`` and ``ros-trial`` to the command line's subparsers."""
    modes = [m.value for m in NormMode]
    ros = sub.add_parser("ros", help="the planner and executive as a ROS node")
    _common(ros)
    ros.add_argument("--norms", choices=modes)
    ros.add_argument(
        "--out", metavar="DIR", help="write events.jsonl, summary.json, timeline.png here"
    )
    ros.add_argument("--end", type=int, metavar="MS", help="stop at this run time")
    ros.add_argument(
        "--wait-s",
        type=_positive,
        default=30.0,
        metavar="S",
        help="how long to wait for the action servers and /clock (default 30)",
    )
    _node(ros, "smtplan")
    ros.set_defaults(func=_cmd_ros)

    world = sub.add_parser("ros-world", help="the simulated hospital as a ROS node")
    _common(world)
    _rate(world, 1.0)
    world.add_argument("--seed", type=int, help="seed of the simulated world")
    world.add_argument("--end", type=int, metavar="MS", help="stop at this world time")
    world.add_argument(
        "--out", metavar="DIR", help="write events.jsonl, trajectory.csv, summary.json here"
    )
    world.add_argument("--record", metavar="FILE.bag", help="record what the world publishes")
    world.add_argument(
        "--no-wait", action="store_true", help="start the clock without waiting for a planner"
    )
    _node(world, "smtplan_world")
    world.set_defaults(func=_cmd_world)

    trial = sub.add_parser(
        "ros-trial", help="a ROS master, the world node and the planner node, in one command"
    )
    _common(trial)
    trial.add_argument("--norms", choices=modes)
    trial.add_argument("--seed", type=int, help="seed of the simulated world")
    trial.add_argument(
        "--out", metavar="DIR", help="write the planner's outputs here (the world's in DIR/world)"
    )
    trial.add_argument("--end", type=int, metavar="MS", help="stop at this run time")
    _rate(trial, 10.0)
    trial.add_argument("--record", metavar="FILE.bag", help="the world node records to this bag")
    trial.set_defaults(func=_cmd_trial)
