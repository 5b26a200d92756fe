"""Benchmark the readers on large inputs: sensor traces and scenarios with many readings.

A trace (``.st``) of ``n`` readings, one form a line as the meta-CSP traces are written, is
read with and without a domain to check its values against; a scenario with the same readings
inline (``readings = [[ms, "Value"], ...]``) is read with its domain.  Each size is read a few
times and the median CPU time is printed (so that the machine's load does not count), with
the target: 100,000 readings of a trace in under 1 s.

Run ``python -m smtplan.app.bench.readers`` (sizes 10,000, 50,000 and 100,000), ``--quick``
for 10,000 only, ``--sizes 20000 40000`` for others, ``--json PATH`` to write the results.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

from smtplan.app.bench.common import run_main, write_json
from smtplan.ddl import load_trace, parse_domain
from smtplan.scenario.loader import load_scenario

__all__ = ["main"]

#: a domain whose sensor declares its values, so that every reading is checked
DOMAIN = "(Domain Rooms)\n(Sensor Location (Values Kitchen Bedroom Hall))\n"
_VALUES = ("Kitchen", "Bedroom", "Hall")
#: the target: readings of a trace read per second
TARGET = 100_000


def _median_s(read: Callable[[], object], repeat: int) -> float:
    """The median CPU time of ``read`` (what the reader costs, whatever else the machine runs)."""
    times = []
    for _ in range(repeat):
        start = time.process_time()
        read()
        times.append(time.process_time() - start)
    return statistics.median(times)


def measure(sizes: Sequence[int], repeat: int = 3) -> list[dict[str, float]]:
    """Time the readers at each size; return one row per size (seconds)."""
    rows = []
    domain = parse_domain(DOMAIN, "rooms.ddl")
    with tempfile.TemporaryDirectory(prefix="smtplan-bench-") as tmp:
        folder = Path(tmp)
        (folder / "rooms.ddl").write_text(DOMAIN)
        for n in sizes:
            trace = folder / f"loc{n}.st"
            lines = [f"(SensorValue {_VALUES[i % 3]} {i * 10})" for i in range(n)]
            trace.write_text("(Sensor Location)\n" + "\n".join(lines) + "\n")
            scenario = folder / f"s{n}.toml"
            inline = ", ".join(f'[{i * 10}, "{_VALUES[i % 3]}"]' for i in range(n))
            scenario.write_text(
                f'domain = "rooms.ddl"\nhorizon = {n * 10 + 1}\n'
                f'[[sensor]]\nname = "Location"\nreadings = [{inline}]\n'
            )
            rows.append(
                {
                    "readings": n,
                    "trace_s": _median_s(partial(load_trace, trace), repeat),
                    "trace_with_domain_s": _median_s(partial(load_trace, trace, domain), repeat),
                    "scenario_s": _median_s(partial(load_scenario, scenario), repeat),
                }
            )
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m smtplan.app.bench.readers")
    parser.add_argument("--quick", action="store_true", help="10,000 readings only")
    parser.add_argument("--sizes", type=int, nargs="+", help="numbers of readings")
    parser.add_argument("--json", type=Path, help="write the results here")
    args = parser.parse_args(argv)
    sizes = args.sizes or ([10_000] if args.quick else [10_000, 50_000, 100_000])
    rows = measure(sizes)
    print(f"{'readings':>9}  {'trace':>8}  {'+domain':>8}  {'scenario':>8}  (median CPU s)")
    for row in rows:
        print(
            f"{row['readings']:>9,}  {row['trace_s']:>8.3f}  {row['trace_with_domain_s']:>8.3f}"
            f"  {row['scenario_s']:>8.3f}"
        )
    for row in rows:
        if row["readings"] >= TARGET:
            seconds = row["trace_with_domain_s"] * TARGET / row["readings"]
            verdict = "PASS" if seconds < 1.0 else "MISS"
            print(
                f"{verdict}: {TARGET:,} readings of a trace in {seconds:.2f} s of CPU "
                "(target < 1 s)"
            )
    if args.json is not None:
        write_json(args.json, {"target_readings_per_s": TARGET, "rows": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(run_main(main))
