"""Parts the benchmarks share, and what the benchmarks build before they measure."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.app import hospitals as hg
from smtplan.app.bench import common, planner
from smtplan.app.bench.sim import ScriptedTrial
from smtplan.app.paper import EXPECTED, INTERACTION
from smtplan.core.errors import PlanningError
from smtplan.ddl import parse_domain


@pytest.mark.parametrize(
    ("values", "q", "expected"),
    [
        ([5.0], 0.95, 5.0),
        ([3.0, 1.0, 2.0], 0.5, 2.0),
        (list(range(100)), 0.95, 95),
        ([1, 2], 1.0, 2),
    ],
)
def test_the_nearest_rank_percentile(values: list[float], q: float, expected: float) -> None:
    assert common.percentile(values, q) == expected


def test_plots_go_where_asked_else_to_the_checkout_or_next_to_the_json(tmp_path: Path) -> None:
    json_path = tmp_path / "r" / "x.json"
    assert common.figures_dir(Path("/given"), True, json_path, tmp_path) == Path("/given")
    assert common.figures_dir(None, False, json_path, tmp_path) == tmp_path / "figures"
    assert common.figures_dir(None, True, json_path, tmp_path) == tmp_path / "r"
    assert common.figures_dir(None, False, json_path, None) == tmp_path / "r"
    assert common.figures_dir(None, True, None, tmp_path) is None


def test_a_benchmarks_error_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    def fails() -> int:
        raise PlanningError("expansion depth bound 2 reached")

    assert common.run_main(fails) == 2
    assert capsys.readouterr().err == "smtplan: expansion depth bound 2 reached\n"
    assert common.run_main(lambda: 0) == 0


def test_the_scripted_trial_follows_the_papers_procedure_at_the_domains_durations() -> None:
    for trial, tell in INTERACTION.items():
        steps = ScriptedTrial(lambda ref: None, tell)._plan()
        assert tuple(b for b, *_ in steps) == EXPECTED[trial]
        assert [(lo, hi) for _, lo, hi, _ in steps] == [
            hg.MOVE_MS,
            hg.TELL_MS,
            hg.ESCORT_MS,
            hg.WELCOME_MS,
        ]
        assert [w for *_, w in steps] == ["", "", "Corridor", "School"]


def test_the_planner_benchmarks_domain_has_k_robots_with_one_goal_each() -> None:
    dom = parse_domain(planner.domain_text(3), "k3.ddl")
    # as in testSimplePlanner.ddl, localising by RFID is impossible: the laser must serve
    assert [d.message for d in dom.diagnostics] == [
        "RFIDReader1::On() uses 7 of usbport, whose capacity is 6: this operator can never be "
        "applied"
    ]
    problem = planner.problem(3)
    assert [str(g.ref) for g in problem.goals] == [f"Robot{i}::MoveTo()" for i in (1, 2, 3)]
    assert problem.horizon == 630
