"""The ``smtplan`` command line: a thin layer over the public API (:mod:`smtplan.api`).

Every subcommand parses its arguments, calls the API and prints; errors the user can act on
(:class:`~smtplan.core.errors.SmtPlanError`, and every option value that is wrong) become one
line on stderr and exit status 2 (bad input) or 1 (a failed run), never a traceback.  With
``--json`` an error is also printed on stdout as ``{"error": {...}}``.

Subcommands are added by the functions of :data:`COMMANDS`; another module adds its own with
a function of the same shape::

    def add_commands(sub: Subcommands) -> None:
        p = sub.add_parser("ros", help="...")
        p.add_argument(...)
        p.set_defaults(func=run_ros)        # run_ros(args) -> int, the exit status

and one line here: its import, and its function appended to :data:`COMMANDS`.  Option values
can use the checked types of this module (:func:`nonnegative`, :func:`positive`,
:func:`path_arg`, :func:`address`).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from smtplan import __version__, api
from smtplan.core.errors import SmtPlanError
from smtplan.ros.commands import add_commands as add_ros_commands

__all__ = [
    "COMMANDS",
    "Subcommands",
    "address",
    "build_parser",
    "main",
    "nonnegative",
    "path_arg",
    "positive",
]

#: the object ``add_subparsers`` returns, which a module's ``add_commands`` adds parsers to
Subcommands = Any

#: a seed the simulated world accepts (numpy's generators take 0 to 2**32 - 1 ... and more,
#: but a seed is a small number; anything larger is a mistake)
_MAX_SEED = 2**32 - 1


# -- checked option values ---------------------------------------------------------------------


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None


def nonnegative(text: str) -> int:
    """An integer >= 0 (times in ms, seeds, counts)."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {value}")
    return value


def positive(text: str) -> int:
    """An integer >= 1 (time limits, worker counts)."""
    value = _integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {value}")
    return value


def seed_arg(text: str) -> int:
    """A seed: an integer from 0 to 2**32 - 1."""
    value = _integer(text)
    if not 0 <= value <= _MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be from 0 to {_MAX_SEED}, got {value}")
    return value


def at_arg(text: str) -> int:
    """A moment in ms (its upper bound, the horizon, is checked once the scenario is read)."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(
            f"must be a time in the scenario, 0 ms or later, got {value}"
        )
    return value


def path_arg(text: str) -> str:
    """A path: not empty, without NUL or line breaks (which no file name the OS takes has)."""
    if not text:
        raise argparse.ArgumentTypeError("must not be empty")
    if any(c in text for c in "\0\n\r"):
        raise argparse.ArgumentTypeError(f"is not a usable path: {text!r}")
    if len(text.encode(errors="replace")) > 4096:
        raise argparse.ArgumentTypeError(f"is too long for a path ({len(text)} characters)")
    return text


def address(text: str) -> str:
    """A Dask scheduler's address, ``tcp://HOST:PORT``."""
    scheme, sep, rest = text.partition("://")
    host, colon, port = rest.rpartition(":")
    if not (
        sep
        and scheme in ("tcp", "tls", "ws", "wss", "inproc")
        and host
        and colon
        and port.isdigit()
        and 0 < int(port) < 65536
    ):
        raise argparse.ArgumentTypeError(
            f"must be an address such as tcp://HOST:8786, got {text!r}"
        )
    return text


def _norm_modes() -> list[str]:
    return [m.value for m in api.NormMode]


# -- the commands ------------------------------------------------------------------------------


def _print_notes(lines: Sequence[Any]) -> None:
    for line in lines:
        print(line, file=sys.stderr)


def _cmd_check(args: argparse.Namespace) -> int:
    domain = api.load_domain(args.domain)
    _print_notes(domain.diagnostics)
    text, data = api.check_domain(domain)
    print(json.dumps(data, indent=2) if args.json else text)
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    scenario = api.load_scenario(args.scenario, domain=args.domain)
    _print_notes(scenario.diagnostics)
    answer = api.answer(
        scenario,
        at=args.at,
        norms=args.norms,
        timeout_ms=args.timeout,
        drop=args.drop_norm or (),
        harden=args.harden or (),
    )
    _print_notes(answer.notes)
    print(json.dumps(answer.to_json(), indent=2) if args.json else answer.to_text())
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    result = api.run(
        args.scenario,
        domain=args.domain,
        out=args.out,
        sensors=args.sensors,
        sim=args.sim,
        norms=args.norms,
        seed=args.seed,
        realtime=args.realtime,
        end=args.end,
        view=args.view,
        on_warning=lambda line: print(line, file=sys.stderr),
    )
    print(api.run_line(result))
    return api.run_status(result)


def _cmd_study(args: argparse.Namespace) -> int:
    out = args.out if args.out is not None else f"{Path(args.study).stem}-study"
    result = api.study(
        args.study,
        out=out,
        scheduler=args.scheduler,
        workers=args.workers,
        pool=args.pool,
        progress=None if args.quiet else sys.stderr,
        fresh=args.fresh,
    )
    _print_notes(result.notes)
    print((Path(out) / "table.md").read_text(encoding="utf-8"), end="")
    print(result.line())
    return 0


def _cmd_experiments(args: argparse.Namespace) -> int:
    print(
        api.experiments(
            quick=args.quick,
            norms=args.norms,
            study_n=args.study,
            out=args.out,
            workers=args.workers,
            progress=None if args.quiet else sys.stderr,
        )
    )
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    return api.bench(quick=args.quick, only=args.only, up_python=args.up_python)


def _add_check(sub: Subcommands) -> None:
    check = sub.add_parser("check", help="validate a domain file and summarise it")
    check.add_argument("domain", metavar="DOMAIN.ddl", type=path_arg)
    check.add_argument("--json", action="store_true", help="print the summary as JSON")
    check.set_defaults(func=_cmd_check)


def _add_plan(sub: Subcommands) -> None:
    plan = sub.add_parser("plan", help="infer and plan a scenario at one moment")
    plan.add_argument("scenario", metavar="SCENARIO.toml", type=path_arg)
    plan.add_argument(
        "--at",
        type=at_arg,
        metavar="MS",
        help="the moment to plan, from 0 to the horizon (default: the time of the last "
        "reading; a note says so)",
    )
    plan.add_argument(
        "--norms",
        choices=_norm_modes(),
        help="hard: every norm hard; soft: weighted norms soft; off: no norms",
    )
    plan.add_argument("--json", action="store_true", help="print the plan (or the error) as JSON")
    plan.add_argument(
        "--domain", metavar="DOMAIN.ddl", type=path_arg, help="use this domain instead"
    )
    plan.add_argument("--timeout", type=positive, metavar="MS", help="solver time limit")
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


def _add_run(sub: Subcommands) -> None:
    run = sub.add_parser("run", help="run a scenario in the closed loop")
    run.add_argument("scenario", metavar="SCENARIO.toml", type=path_arg)
    run.add_argument("--sim", action="store_true", help="in the simulated world (pymunk)")
    run.add_argument(
        "--sensors",
        choices=["scripted", "keyboard"],
        default="scripted",
        help="scripted readings (default) or the keyboard, as the paper's experimenter",
    )
    run.add_argument(
        "--norms", choices=_norm_modes(), help="the norm mode, instead of the scenario's"
    )
    run.add_argument(
        "--seed", type=seed_arg, metavar="N", help="seed of the simulated world (0 to 2**32 - 1)"
    )
    run.add_argument(
        "--out",
        metavar="DIR",
        type=path_arg,
        help="write events.jsonl, summary.json, timeline.png (and trajectory.csv) here",
    )
    run.add_argument("--realtime", action="store_true", help="pace ticks to the wall clock")
    run.add_argument(
        "--view",
        action="store_true",
        help="a live window of the world and the timeline (with --sim, where a display exists)",
    )
    run.add_argument(
        "--end", type=nonnegative, metavar="MS", help="stop at this time (at most the horizon)"
    )
    run.add_argument(
        "--domain", metavar="DOMAIN.ddl", type=path_arg, help="use this domain instead"
    )
    run.set_defaults(func=_cmd_run)


def _add_study(sub: Subcommands) -> None:
    study = sub.add_parser(
        "study", help="run a study (a scenario under many settings) and write its tables"
    )
    study.add_argument("study", metavar="STUDY.toml", type=path_arg)
    study.add_argument(
        "--out",
        metavar="DIR",
        type=path_arg,
        help="write runs.csv, summary.csv, tests.csv, ... here (default: STUDY-study)",
    )
    study.add_argument(
        "--scheduler",
        type=address,
        metavar="tcp://HOST:PORT",
        help="run on this Dask scheduler (dask scheduler / dask worker)",
    )
    study.add_argument(
        "--workers", type=positive, metavar="N", help="local workers (default: one per core)"
    )
    study.add_argument(
        "--pool",
        choices=["dask", "processes", "serial"],
        help="where runs execute (default: dask when installed, else processes)",
    )
    study.add_argument(
        "--fresh", action="store_true", help="ignore the results cached by an earlier run"
    )
    study.add_argument("--quiet", action="store_true", help="no progress display")
    study.set_defaults(func=_cmd_study)


def _add_experiments(sub: Subcommands) -> None:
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
        type=path_arg,
        help="write results/ and figures/ here instead of experiments/results and figures",
    )
    exp.add_argument(
        "--study",
        type=nonnegative,
        metavar="N",
        help="situations in the randomised study (default 100, --quick 3)",
    )
    exp.add_argument("--quick", action="store_true", help="a reduced configuration (for tests)")
    exp.add_argument(
        "--workers", type=positive, metavar="N", help="parallel runs (default: 2 or the core count)"
    )
    exp.add_argument("--quiet", action="store_true", help="no progress display")
    exp.set_defaults(func=_cmd_experiments)


def _add_bench(sub: Subcommands) -> None:
    bench = sub.add_parser("bench", help="run every benchmark (smtplan.app.bench)")
    bench.add_argument("--quick", action="store_true", help="small sizes only (CI)")
    bench.add_argument("only", nargs="*", metavar="NAME", help="run only these benchmarks")
    bench.add_argument(
        "--up-python",
        metavar="PATH",
        type=path_arg,
        help="an interpreter with unified-planning (for peers)",
    )
    bench.set_defaults(func=_cmd_bench)


#: the functions that add the subcommands, in the order ``smtplan -h`` lists them
COMMANDS: tuple[Callable[[Subcommands], None], ...] = (
    _add_check,
    _add_plan,
    _add_run,
    _add_study,
    _add_experiments,
    _add_bench,
    add_ros_commands,
)


# -- parsing and errors ------------------------------------------------------------------------


class _UsageError(SmtPlanError):
    """A command line that cannot be parsed (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, raised rather than printed."""

    def error(self, message: str) -> NoReturn:
        raise _UsageError(f"{self.prog}: {' '.join(message.split())}")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand (the functions of :data:`COMMANDS`)."""
    parser = _Parser(
        prog="smtplan",
        description="Socially aware, human-aware constraint-based planning on Z3.",
    )
    parser.add_argument("--version", action="version", version=f"smtplan {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    for add in COMMANDS:
        add(sub)
    return parser


def _error_json(exc: SmtPlanError) -> dict[str, Any]:
    pos = exc.pos
    return {
        "error": {
            "message": exc.message,
            "file": pos.file if pos is not None else None,
            "line": pos.line if pos is not None else None,
            "col": pos.col if pos is not None else None,
            "exit_status": exc.exit_status,
            "text": _error_line(exc),
        }
    }


def _error_line(exc: SmtPlanError) -> str:
    """The one line an error prints: ``file:line:col: message``, else ``smtplan: message``."""
    text = str(exc) if exc.pos is not None or isinstance(exc, _UsageError) else f"smtplan: {exc}"
    return " ".join(text.split()) if "\n" in text or "\r" in text else text


def _terminate(signum: int, frame: Any) -> NoReturn:
    # a run stopped by SIGTERM ends as one stopped by Ctrl-C: its outputs are written
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    as_json = "--json" in argv
    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread (an embedding program): leave signals alone
        previous = None
    try:
        args = build_parser().parse_args(argv)
        as_json = bool(getattr(args, "json", False))
        return int(args.func(args))
    except SmtPlanError as exc:
        if as_json:
            print(json.dumps(_error_json(exc), indent=2))
        print(_error_line(exc), file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print("smtplan: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of our output went away (e.g. `smtplan plan ... | head`): not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
