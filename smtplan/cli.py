"""The ``smtplan`` command line: a thin layer over the library.

Every subcommand parses its arguments, calls the library and prints; errors the user can act on
(:class:`~smtplan.errors.SmtPlanError`) become one line on stderr and exit status 2 (bad input)
or 1 (a failed run), never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from smtplan import __version__
from smtplan.errors import SmtPlanError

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
    return parser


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
