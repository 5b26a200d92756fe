"""The ``smtplan`` command line: a thin layer over the library.

Every subcommand parses its arguments, calls the library and prints; errors the user can act on
(:class:`~smtplan.core.errors.SmtPlanError`) become one line on stderr and exit status 2 (bad input)
or 1 (a failed run), never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from smtplan import __version__
from smtplan.core.errors import SmtPlanError
from smtplan.ros.commands import add_commands as add_ros_commands

__all__ = ["main"]


def _cmd_check(args: argparse.Namespace) -> int:
    from smtplan.ddl import load_domain
    from smtplan.ddl.summary import summary_dict, summary_text

    domain = load_domain(args.domain)
    for diag in domain.diagnostics:
        print(diag, file=sys.stderr)
    if args.json:
        print(json.dumps(summary_dict(domain), indent=2))
    else:
        print(summary_text(domain))
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    from smtplan.app.commands import PlanRequest, plan_scenario
    from smtplan.core.norms import NormMode
    from smtplan.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario, domain=args.domain)
    for diag in scenario.diagnostics:
        print(diag, file=sys.stderr)
    request = PlanRequest(
        at=args.at,
        norms=NormMode(args.norms) if args.norms else None,
        timeout_ms=args.timeout,
        drop=tuple(args.drop_norm or ()),
        harden=tuple(args.harden or ()),
    )
    answer = plan_scenario(scenario, request)
    print(json.dumps(answer.to_json(), indent=2) if args.json else answer.to_text())
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from smtplan.app.commands import RunRequest, run_line, run_request, run_status
    from smtplan.core.norms import NormMode
    from smtplan.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario, domain=args.domain)
    for diag in scenario.diagnostics:
        print(diag, file=sys.stderr)
    request = RunRequest(
        out=args.out,
        sensors=args.sensors,
        sim=args.sim,
        norms=NormMode(args.norms) if args.norms else None,
        seed=args.seed,
        realtime=args.realtime,
        end=args.end,
        view=args.view,
    )
    result = run_request(scenario, request)
    print(run_line(scenario, result))
    return run_status(result)


def _cmd_experiments(args: argparse.Namespace) -> int:
    from smtplan.app.checkout import require_checkout
    from smtplan.app.experiments.runner import ExperimentConfig, run_experiments, summary_line

    cfg = ExperimentConfig.preset(
        require_checkout("smtplan experiments"),
        quick=args.quick,
        norms=args.norms,
        study=args.study,
        out=Path(args.out) if args.out else None,
        workers=args.workers,
    )
    index = run_experiments(cfg, progress=None if args.quiet else sys.stderr)
    print(summary_line(index, cfg))
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from smtplan.app.bench.driver import run_benchmarks

    return run_benchmarks(quick=args.quick, only=args.only, up_python=args.up_python)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="smtplan",
        description="Socially aware, human-aware constraint-based planning on Z3.",
    )
    parser.add_argument("--version", action="version", version=f"smtplan {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    check = sub.add_parser("check", help="validate a domain file and summarise it")
    check.add_argument("domain", metavar="DOMAIN.ddl")
    check.add_argument("--json", action="store_true", help="print the summary as JSON")
    check.set_defaults(func=_cmd_check)

    plan = sub.add_parser("plan", help="infer and plan a scenario at one moment")
    plan.add_argument("scenario", metavar="SCENARIO.toml")
    plan.add_argument(
        "--at", type=int, metavar="MS", help="the moment to plan at (default: the last reading)"
    )
    plan.add_argument(
        "--norms",
        choices=_norm_modes(),
        help="hard: every norm hard; soft: weighted norms soft; off: no norms",
    )
    plan.add_argument("--json", action="store_true", help="print the plan as JSON")
    plan.add_argument("--domain", metavar="DOMAIN.ddl", help="use this domain instead")
    plan.add_argument("--timeout", type=int, metavar="MS", help="solver time limit")
    plan.add_argument(
        "--drop-norm",
        action="append",
        metavar="NAME",
        help="also plan without this norm and print what changes (repeatable)",
    )
    plan.add_argument(
        "--harden",
        action="append",
        metavar="NAME",
        help="also plan with this norm hard and print what changes (repeatable)",
    )
    plan.set_defaults(func=_cmd_plan)

    run = sub.add_parser("run", help="run a scenario in the closed loop")
    run.add_argument("scenario", metavar="SCENARIO.toml")
    run.add_argument("--sim", action="store_true", help="in the simulated hospital (pymunk)")
    run.add_argument(
        "--sensors",
        choices=["scripted", "keyboard"],
        default="scripted",
        help="scripted readings (default) or the keyboard, as the paper's experimenter",
    )
    run.add_argument("--norms", choices=_norm_modes())
    run.add_argument("--seed", type=int, help="seed of the simulated world")
    run.add_argument(
        "--out",
        metavar="DIR",
        help="write events.jsonl, summary.json, timeline.png (and trajectory.csv) here",
    )
    run.add_argument("--realtime", action="store_true", help="pace ticks to the wall clock")
    run.add_argument(
        "--view",
        action="store_true",
        help="a live window of the world and the timeline (with --sim, where a display exists)",
    )
    run.add_argument("--end", type=int, metavar="MS", help="stop at this time")
    run.add_argument("--domain", metavar="DOMAIN.ddl", help="use this domain instead")
    run.set_defaults(func=_cmd_run)

    exp = sub.add_parser(
        "experiments",
        help="run the paper's trials and more, write results and regenerate every figure",
    )
    exp.add_argument(
        "--norms",
        choices=["hard", "soft", "both"],
        default="both",
        help="the norm modes of the paper's trials (default: both)",
    )
    exp.add_argument(
        "--out",
        metavar="DIR",
        help="write results/ and figures/ here instead of experiments/results and figures",
    )
    exp.add_argument(
        "--study",
        type=int,
        metavar="N",
        help="trials in the randomised study (default 100, --quick 3)",
    )
    exp.add_argument("--quick", action="store_true", help="a reduced configuration (for tests)")
    exp.add_argument("--workers", type=int, help="parallel runs (default: 2 or the core count)")
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.set_defaults(func=_cmd_experiments)

    bench = sub.add_parser("bench", help="run every benchmark (smtplan.app.bench)")
    bench.add_argument("--quick", action="store_true", help="small sizes only (CI)")
    bench.add_argument("only", nargs="*", metavar="NAME", help="run only these benchmarks")
    bench.add_argument(
        "--up-python", metavar="PATH", help="an interpreter with unified-planning (for peers)"
    )
    bench.set_defaults(func=_cmd_bench)
    add_ros_commands(sub)
    return parser


def _norm_modes() -> list[str]:
    from smtplan.core.norms import NormMode

    return [m.value for m in NormMode]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except SmtPlanError as exc:
        print(f"smtplan: {exc}" if exc.pos is None else str(exc), file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print("smtplan: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of our output went away (e.g. `smtplan plan ... | head`): not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
