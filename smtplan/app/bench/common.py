"""What the benchmarks share: percentiles, peak memory, the checkout, JSON (merged with an
earlier run's), timed fresh solves, where a step's time goes, and the exit path."""

from __future__ import annotations

import json
import resource
import sys
import threading
import time
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from smtplan.app.bench.timing import solve_times
from smtplan.app.checkout import require_checkout
from smtplan.core.errors import SmtPlanError
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Problem
from smtplan.planning.solve import plan

__all__ = [
    "LUCIA",
    "PHASES",
    "PhaseTimer",
    "checkout",
    "figures_dir",
    "merge_rows",
    "peak_rss_mb",
    "percentile",
    "read_json",
    "rss_mb",
    "run_main",
    "shares",
    "timed_plans",
    "where_text",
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


def rss_mb() -> float:
    """The resident memory of this process now (MB; 0 where ``/proc`` is not there)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return 0.0
    return pages * resource.getpagesize() / 2**20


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


def read_json(path: Path | None) -> dict[str, Any]:
    """An earlier run's JSON at ``path`` (empty when there is none, or it is not an object):
    a run of some parts or sizes merges into it."""
    if path is None or not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    return data if isinstance(data, dict) else {}


def merge_rows(
    old: Iterable[dict[str, Any]],
    new: Iterable[dict[str, Any]],
    key: Callable[[dict[str, Any]], Any],
) -> list[dict[str, Any]]:
    """The rows of an earlier run with those measured again replaced (by ``key``), sorted by
    ``key``."""
    rows = {key(r): r for r in old}
    rows.update((key(r), r) for r in new)
    return [rows[k] for k in sorted(rows)]


#: the phases of a planning step :class:`PhaseTimer` measures, with their words in the report
PHASES: dict[str, str] = {
    "unroll": "unrolling",
    "prune": "pruning",
    "encode": "encoding",
    "smt_text": "printing the SMT-LIB text",
    "z3_parse": "Z3 parsing it",
    "z3_check": "Z3 checks",
    "z3_model": "reading models",
    "build": "the plan's network and bounds",
    "search": "the search around Z3 (entailment, makespan)",
    "explain": "explaining",
    "record": "the plan's record",
    "other": "the rest (Python around them)",
}


class PhaseTimer:
    """Time the planner's phases by wrapping its functions (what exists is wrapped).

    The phases are :data:`PHASES`: smtplan's ``unroll``/``prune`` (candidate activities),
    ``encode`` (the SMT problem), its text, Z3's parse, checks and models, the plan's ``build``
    (the chosen network and its bounds), the search's own work around Z3, ``explain`` and the
    plan's record.  A phase called inside another counts
    for itself only (reading a model while building the network is reading models), so the
    phases add up to at most the step.  Only the thread that installed the timer is timed (the
    planner prepares its next Z3 context on another).  Whatever the planner no longer has is
    skipped.
    """

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self._undo: list[Callable[[], None]] = []
        self._stack: list[list[float]] = []  # [start, time of the phases inside]

    def _wrap(self, owner: Any, name: str, phase: str) -> None:
        original = getattr(owner, name, None)
        if original is None:
            return
        totals, stack = self.totals, self._stack
        mine = threading.get_ident()

        def timed(*args: Any, **kwargs: Any) -> Any:
            if threading.get_ident() != mine:  # Z3's next context, made in the background
                return original(*args, **kwargs)
            frame = [time.perf_counter(), 0.0]
            stack.append(frame)
            try:
                return original(*args, **kwargs)
            finally:
                stack.pop()
                spent = time.perf_counter() - frame[0]
                totals[phase] = totals.get(phase, 0.0) + spent - frame[1]
                if stack:
                    stack[-1][1] += spent

        setattr(owner, name, timed)
        self._undo.append(lambda: setattr(owner, name, original))

    def install(self) -> None:
        """Wrap the phases."""
        import z3

        from smtplan.encode import smt
        from smtplan.planning import build, explain, solve

        self._wrap(solve, "unroll", "unroll")
        self._wrap(solve, "prune", "prune")
        self._wrap(solve, "encode", "encode")
        self._wrap(smt.SmtProblem, "text", "smt_text")
        self._wrap(build, "build", "build")
        self._wrap(solve, "search", "search")
        self._wrap(explain, "unplanned", "explain")
        self._wrap(solve, "_plan", "record")
        self._wrap(z3.Solver, "from_string", "z3_parse")
        # the planner checks and reads models through Z3's C API (smtplan.encode.smt calls
        # these module functions), the Python methods are left for other callers
        self._wrap(z3, "Z3_solver_check_assumptions", "z3_check")
        self._wrap(z3.Solver, "check", "z3_check")
        self._wrap(z3, "Z3_solver_get_model", "z3_model")
        self._wrap(z3, "Z3_model_to_string", "z3_model")
        self._wrap(z3, "Z3_model_eval", "z3_model")
        self._wrap(z3.Solver, "model", "z3_model")

    def uninstall(self) -> None:
        """Restore the wrapped functions."""
        while self._undo:
            self._undo.pop()()

    @contextmanager
    def measure(self) -> Iterator[dict[str, float]]:
        """Collect the phase times (seconds) of the code inside the block into the yielded
        dict."""
        self.totals.clear()
        out: dict[str, float] = {}
        try:
            yield out
        finally:
            out.update(self.totals)

    @contextmanager
    def installed(self) -> Iterator[PhaseTimer]:
        """The timer installed for the block, uninstalled after it."""
        self.install()
        try:
            yield self
        finally:
            self.uninstall()


def shares(phases: Mapping[str, float], total: float) -> dict[str, float]:
    """Each phase's share of ``total`` (the same unit), with ``other`` for the rest."""
    if total <= 0:
        return {}
    out = {k: round(v / total, 4) for k, v in phases.items() if k != "other" and v > 0}
    out["other"] = round(max(0.0, 1.0 - sum(out.values())), 4)
    return out


def where_text(share: Mapping[str, float], of: str, top: int = 4) -> str:
    """Where the time goes, in words: the ``top`` largest shares of ``of`` (what was timed,
    e.g. "a 7.1 ms step"), e.g. "of a 7.1 ms step: Z3 checks 41%, encoding 18%, ..."."""
    if not share:
        return ""
    ranked: list[tuple[Hashable, float]] = sorted(share.items(), key=lambda kv: -kv[1])
    words = [f"{PHASES.get(str(k), str(k))} {100 * v:.0f}%" for k, v in ranked[:top] if v > 0]
    return f"of {of}: " + ", ".join(words)


def run_main(main: Callable[[], int]) -> int:
    """Run a benchmark's ``main`` as a command: an :class:`SmtPlanError` is one line on stderr."""
    try:
        return main()
    except SmtPlanError as exc:
        print(f"smtplan: {exc}" if exc.pos is None else str(exc), file=sys.stderr)
        return exc.exit_status


def timed_plans(problem: Problem, repeats: int, limit_s: float) -> tuple[list[float], list[Plan]]:
    """``repeats`` fresh :func:`~smtplan.planning.solve.plan` solves of ``problem`` timed after
    the warm-up (:func:`~smtplan.app.bench.timing.solve_times`, with its limit): their seconds,
    and every plan made, the warm-up's first."""
    plans: list[Plan] = []

    def solve() -> tuple[float, bool]:
        t0 = time.perf_counter()
        plans.append(plan(problem))
        return time.perf_counter() - t0, True

    times, _ = solve_times(solve, repeats, limit_s)
    return times, plans
