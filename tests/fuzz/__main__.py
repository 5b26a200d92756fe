"""Fuzz on demand: ``python -m tests.fuzz [--readers N] [--plans N] [--cli N] [--seed S]``.

Prints the figures (inputs, outcomes by target, the failures) and exits 1 when any input broke
the promise; ``--save DIR`` writes the failing inputs there, ``--replay FILE`` reads one again.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tests.fuzz.harness import (
    Tally,
    fuzz_cli,
    fuzz_planner,
    fuzz_readers,
    fuzz_types,
    quiet,
    replay,
    save_failures,
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.fuzz", description=__doc__)
    parser.add_argument("--readers", type=int, default=10_000, help="mutated files to read")
    parser.add_argument("--plans", type=int, default=100, help="generated problems to plan")
    parser.add_argument(
        "--types",
        action="store_true",
        help="put a value of every type at every key of every TOML seed",
    )
    parser.add_argument("--check", type=int, default=0, help="`smtplan check` processes")
    parser.add_argument("--plan-cli", type=int, default=0, help="`smtplan plan` processes")
    parser.add_argument("--run", type=int, default=0, help="`smtplan run` processes")
    parser.add_argument("--run-sim", type=int, default=0, help="`smtplan run --sim` processes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--short-timeouts", action="store_true", help="give some plans a 20 ms time limit"
    )
    parser.add_argument("--kinds", help="comma-separated: domain, trace, scenario, world")
    parser.add_argument("--save", type=Path, help="write failing inputs to this folder")
    parser.add_argument("--replay", type=Path, help="read (or plan) one saved input again")
    args = parser.parse_args(argv)
    if args.replay is not None:
        outcome, detail = replay(args.replay)
        print(f"{outcome.value}: {detail}")
        return 0 if outcome.value in ("ok", "error") else 1
    tally = Tally()
    kinds = tuple(args.kinds.split(",")) if args.kinds else None
    with quiet():
        if args.readers:
            tally.merge(fuzz_readers(args.readers, args.seed, kinds=kinds))
        if args.types:
            tally.merge(fuzz_types(args.seed))
        if args.plans:
            tally.merge(fuzz_planner(args.plans, args.seed, short_timeouts=args.short_timeouts))
    for command, count, sim in (
        ("check", args.check, False),
        ("plan", args.plan_cli, False),
        ("run", args.run, False),
        ("run", args.run_sim, True),
    ):
        if count:
            tally.merge(fuzz_cli(count, args.seed, command=command, sim=sim))
    print(tally.report())
    if args.save is not None and tally.failures:
        for path in save_failures(tally, args.save):
            print(f"saved {path}")
    return 1 if tally.bad else 0


if __name__ == "__main__":
    sys.exit(main())
