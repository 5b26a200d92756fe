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
from typing import Any

from smtplan import __version__
from smtplan.core.errors import (
    DDLSemanticError,
    DDLSyntaxError,
    ScenarioError,
    SmtPlanError,
    TraceError,
    WorldError,
)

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
    from smtplan.core.norms import NormMode
    from smtplan.planning.snapshot import problem_at
    from smtplan.planning.solve import plan
    from smtplan.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario, domain=args.domain)
    for diag in scenario.diagnostics:
        print(diag, file=sys.stderr)
    norms = NormMode(args.norms) if args.norms else None
    problem = problem_at(scenario, args.at, norms=norms)
    if args.timeout is not None:
        from dataclasses import replace

        problem = replace(problem, settings=replace(problem.settings, timeout_ms=args.timeout))
    result = plan(problem)
    if args.drop_norm or args.harden:
        from smtplan.planning.contrast import contrast

        c = contrast(problem, drop=args.drop_norm or (), harden=args.harden or (), base=result)
        if args.json:
            print(json.dumps(c.to_json(), indent=2))
        else:
            print(result.to_text())
            print()
            print(c.to_text())
        return 0
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print(result.to_text())
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from smtplan.app.run import run_scenario
    from smtplan.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario, domain=args.domain)
    for diag in scenario.diagnostics:
        print(diag, file=sys.stderr)
    view = None
    if args.view:
        from smtplan.viz.live import LiveView, display_available

        if not display_available():
            raise SmtPlanError(
                "--view needs a display (DISPLAY is not set); the run's "
                "timeline.png and trajectory.csv show it afterwards"
            )
        view = LiveView
    try:
        result = _run(run_scenario, scenario, args, view)
    except (DDLSyntaxError, DDLSemanticError, ScenarioError, TraceError, WorldError):
        raise  # bad input: exit status 2
    except SmtPlanError as exc:
        # the input was fine but the run could not go on: exit status 1
        print(str(exc) if exc.pos is not None else f"smtplan: {exc}", file=sys.stderr)
        return 1
    s = result.summary
    print(
        f"{scenario.name}: dispatched {', '.join(s['dispatched']) or 'nothing'}; "
        f"{len(s['succeeded'])} succeeded, {len(s['failed'])} failed, "
        f"{s['violations']} violation(s), {s['replans']} replan(s), "
        f"simulated {s['sim_time_ms'] / 1000:.1f} s"
        + (f"; outputs in {result.out}" if result.out is not None else "")
    )
    return 130 if s.get("interrupted") else 0


def _run(run_scenario: Any, scenario: Any, args: argparse.Namespace, view: Any) -> Any:
    from smtplan.core.norms import NormMode

    return run_scenario(
        scenario,
        args.out,
        view=view,
        sensors=args.sensors,
        sim=args.sim,
        norms=NormMode(args.norms) if args.norms else None,
        seed=args.seed,
        realtime=args.realtime,
        end=args.end,
    )


def _project_root() -> Path:
    """The checkout holding ``experiments/trials`` (the current directory, else the package's)."""
    for candidate in (Path.cwd(), Path(__file__).resolve().parent.parent):
        if (candidate / "experiments" / "trials").is_dir():
            return candidate
    raise SmtPlanError(
        "run smtplan experiments from the root of the smtplan checkout (no experiments/trials here)"
    )


def _cmd_experiments(args: argparse.Namespace) -> int:
    from smtplan.app.experiments.runner import ExperimentConfig, run_experiments

    root = _project_root()
    out = Path(args.out) if args.out else None
    cfg = ExperimentConfig(
        root,
        norms=args.norms,
        study_n=args.study if args.study is not None else (3 if args.quick else 100),
        results=(out / "results") if out else None,
        figures=(out / "figures") if out else None,
        workers=args.workers,
        sweep=(1, 5, 10) if args.quick else (0, 1, 2, 3, 4, 5, 6, 8, 10),
        gif_step_ms=6000 if args.quick else 2000,
    )
    index = run_experiments(cfg, progress=None if args.quiet else sys.stderr)
    print(
        f"{index['runs']} runs in {index['seconds']} s; results in {cfg.results}, "
        f"{len(index['figures'])} figures in {cfg.figures}"
    )
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    import runpy

    root = _project_root()
    script = root / "experiments" / "bench.py"
    if not script.is_file():
        raise SmtPlanError(f"no benchmark driver at {script}")
    argv = [str(script), *(["--quick"] if args.quick else [])]
    if args.only:
        argv += ["--only", *args.only]
    if args.up_python:
        argv += ["--up-python", args.up_python]
    saved = sys.argv
    try:
        sys.argv = argv
        runpy.run_path(str(script), run_name="__main__")
    except SystemExit as exc:
        return int(exc.code or 0)
    finally:
        sys.argv = saved
    return 0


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
        choices=[m.value for m in _norm_modes()],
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
    run.add_argument("--norms", choices=[m.value for m in _norm_modes()])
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

    bench = sub.add_parser("bench", help="run every benchmark (experiments/bench.py)")
    bench.add_argument("--quick", action="store_true", help="small sizes only (CI)")
    bench.add_argument("only", nargs="*", metavar="NAME", help="run only these benchmarks")
    bench.add_argument(
        "--up-python", metavar="PATH", help="an interpreter with unified-planning (for peers)"
    )
    bench.set_defaults(func=_cmd_bench)
    return parser


def _norm_modes():
    from smtplan.core.norms import NormMode

    return list(NormMode)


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
