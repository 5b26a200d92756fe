"""smtplan's side of the peers benchmark: the plan it times is valid, obeys the norm, is the same
in-process and in a whole ``smtplan plan``, and a slow problem keeps its one (warm-up) solve;
and the timing loop both sides share (its warm-up, its limit).

The other side, unified-planning's planners, is tested in ``test_peers_up``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from smtplan.app.bench.peers import problems, smtplan_side
from smtplan.app.bench.timing import solve_times

ROOT = Path(__file__).resolve().parent.parent.parent


@pytest.fixture(scope="module")
def cases(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, object]]:
    tmp = tmp_path_factory.mktemp("peers")
    return {str(pr["name"]): pr for pr in problems(ROOT, True, tmp, 10_000)}


@pytest.mark.parametrize("name", ["trial 2", "K=2 B=1"])
def test_smtplan_s_side_plans_validly_and_alike_in_process_and_as_a_process(
    cases: dict[str, dict[str, object]], name: str
) -> None:
    pr = cases[name]
    skipping = pr["skipping"]
    assert skipping is None or isinstance(skipping, int)
    row = smtplan_side(
        Path(str(pr["scenario"])),
        int(str(pr["at"])),
        skipping,
        bool(pr["sleeping"]),
        repeats=2,
        runs=1,
        limit_s=30.0,
    )
    assert row["valid"], row["validation_problems"]
    assert row["norm_ok"]
    assert row["status"] in ("plan", "partial")
    # the sleeping roommate: the message is shown on the screen, not spoken
    assert row["behaviour"] == ("DisplayFollowMe" if pr["sleeping"] else "FollowMe")
    assert row["distinct_plans"] == 1 == row["distinct_in_process"] == row["distinct_whole"]
    assert 0 < row["solve_ms"] < 30_000
    assert row["whole_s"] is not None and len(row["whole_all_s"]) == 1


def test_a_problem_slower_than_the_limit_keeps_its_one_solve(
    cases: dict[str, dict[str, object]],
) -> None:
    pr = cases["trial 2"]
    row = smtplan_side(
        Path(str(pr["scenario"])),
        int(str(pr["at"])),
        None,
        True,
        repeats=5,
        runs=3,
        limit_s=0.0,
    )
    # the warm-up solve is all there is, and one whole process at most
    assert row["solve_ms"] > 0
    assert len(row["whole_all_s"]) == 1
    assert row["valid"]


def _solves(
    times: list[float], fail_at: int | None = None
) -> tuple[list[int], Callable[[], tuple[float, bool]]]:
    """A solve that takes ``times`` in turn (the last one over again) and fails at call
    ``fail_at``; the list records the calls."""
    calls: list[int] = []

    def solve() -> tuple[float, bool]:
        i = len(calls)
        calls.append(i)
        return times[min(i, len(times) - 1)], i != fail_at

    return calls, solve


# times of the solves, repeats, limit, warm-up seconds -> timed solves, warm-up solves, calls
TIMING_CASES = [
    # warm-up until 0.3 s of solving: three of 0.1, then five timed
    ([0.1], 5, 30.0, 0.3, [0.1] * 5, 3, 8),
    # a slow first solve is its whole warm-up
    ([0.5, 0.01], 3, 30.0, 0.3, [0.01] * 3, 1, 4),
    # no warm-up at all (a whole process)
    ([0.2, 0.1], 2, 30.0, None, [0.2, 0.1], 0, 2),
    # warm-up 0: one warm-up solve all the same
    ([0.2, 0.1], 2, 30.0, 0.0, [0.1, 0.1], 1, 3),
    # a problem slower than the limit: its one (warm-up) solve is all there is
    ([40.0], 5, 30.0, 0.3, [40.0], 1, 1),
    # the limit reached among the timed solves: those so far
    ([0.5, 10.0, 10.0, 10.0, 10.0], 5, 30.0, 0.3, [10.0, 10.0, 10.0], 1, 4),
    # a limit below the warm-up: warmed for the limit, and the warm-up beyond its first solve
    # is not counted against the timed ones
    ([0.005], 5, 0.2, 0.3, [0.005] * 5, 40, 45),
    # without a warm-up, every solve counts against the limit
    ([0.1], 5, 0.25, None, [0.1] * 3, 0, 3),
]


@pytest.mark.parametrize(
    ("times", "repeats", "limit", "warm", "timed", "warmed", "n"), TIMING_CASES
)
def test_solve_times_warms_for_a_time_then_times_and_stops_at_the_limit(
    times: list[float],
    repeats: int,
    limit: float,
    warm: float | None,
    timed: list[float],
    warmed: int,
    n: int,
) -> None:
    calls, solve = _solves(times)
    assert solve_times(solve, repeats, limit, warm) == (timed, warmed)
    assert len(calls) == n


def test_solve_times_stops_at_a_failed_solve() -> None:
    # failing in the warm-up: the failed solve is what there is
    calls, solve = _solves([0.1], fail_at=1)
    assert solve_times(solve, 5, 30.0, 0.3) == ([0.1], 2)
    assert len(calls) == 2
    # failing among the timed ones: the solves so far, the failed one included
    calls, solve = _solves([0.4, 0.2], fail_at=2)
    assert solve_times(solve, 5, 30.0, 0.3) == ([0.2, 0.2], 1)
    assert len(calls) == 3
