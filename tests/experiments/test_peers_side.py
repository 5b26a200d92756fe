"""smtplan's side of the peers benchmark: the plan it times is valid, obeys the norm, is the same
in-process and in a whole ``smtplan plan``, and a slow problem keeps its one (warm-up) solve.

The other side needs unified-planning, which CI does not install: it is checked by running the
benchmark itself (``smtplan bench peers --up-python PATH``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.app.bench.peers import problems, smtplan_side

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
