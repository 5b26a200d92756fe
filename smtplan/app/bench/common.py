"""What the benchmarks share: percentiles, peak memory, the checkout, JSON and the exit path."""

from __future__ import annotations

import json
import resource
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from smtplan.app.checkout import require_checkout
from smtplan.core.errors import SmtPlanError

__all__ = [
    "LUCIA",
    "checkout",
    "figures_dir",
    "peak_rss_mb",
    "percentile",
    "run_main",
    "write_json",
]

#: the Lucia scenario (testProactivePlanningLucia.ddl and its traces, from the meta-CSP corpus
#: next to the checkout), relative to the checkout
LUCIA = Path("tests") / "execution" / "scenarios" / "lucia.toml"


def percentile(values: Sequence[float], q: float) -> float:
    """The nearest-rank ``q`` quantile (``q`` in [0, 1]) of a non-empty sequence."""
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def peak_rss_mb() -> float:
    """The peak resident memory of this process so far (MB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def checkout(benchmark: str) -> Path:
    """The checkout whose trials and domains ``benchmark`` runs (one-line error elsewhere)."""
    return require_checkout(f"the {benchmark} benchmark")


def figures_dir(
    given: Path | None, quick: bool, json_path: Path | None, root: Path | None
) -> Path | None:
    """Where a benchmark's plots go: as given; else the checkout's ``figures/``, or next to
    the JSON for a quick run or outside a checkout (CI must not overwrite the committed figures
    with small ones; no JSON: no plots)."""
    if given is not None:
        return given
    if not quick and root is not None:
        return root / "figures"
    return json_path.parent if json_path is not None else None


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON, making the directory first."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, default=str) + "\n")


def run_main(main: Callable[[], int]) -> int:
    """Run a benchmark's ``main`` as a command: an :class:`SmtPlanError` is one line on stderr."""
    try:
        return main()
    except SmtPlanError as exc:
        print(f"smtplan: {exc}" if exc.pos is None else str(exc), file=sys.stderr)
        return exc.exit_status
