"""The targets of the cost of a planning step: each benchmark's verdicts, where the time goes,
results merged with an earlier run's, and the domain with three choices per goal."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.app.bench import closed_loop, common, inference, peers, planner, scaling, targets
from smtplan.core.norms import NormMode
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_every_step_target_has_its_own_key_and_a_benchmark_that_runs() -> None:
    from smtplan.app.bench.driver import NAMES

    keys = [t.key for t in targets.HEADLINE]
    assert len(set(keys)) == len(keys) == 17
    assert {t.benchmark for t in targets.HEADLINE} <= set(NAMES)
    record = targets.verdict(targets.CHAIN, "0.56 s", True, "of 0.56 s: ...")
    assert record == {
        "key": "chain",
        "target": targets.CHAIN.label,
        "value": "0.56 s",
        "pass": True,
        "where": "of 0.56 s: ...",
    }
    assert "where" not in targets.verdict(targets.CHAIN, "9 s", False)


def test_rows_measured_again_replace_the_earlier_ones_and_the_rest_stay(tmp_path: Path) -> None:
    old = [{"k": 2, "ms": 1}, {"k": 16, "ms": 2}]
    new = [{"k": 16, "ms": 3}, {"k": 4, "ms": 4}]
    assert common.merge_rows(old, new, lambda r: r["k"]) == [
        {"k": 2, "ms": 1},
        {"k": 4, "ms": 4},
        {"k": 16, "ms": 3},
    ]
    path = tmp_path / "x.json"
    assert common.read_json(path) == {} and common.read_json(None) == {}
    path.write_text("[1, 2]")
    assert common.read_json(path) == {}
    path.write_text("{not json")
    assert common.read_json(path) == {}
    path.write_text('{"a": 1}')
    assert common.read_json(path) == {"a": 1}


def test_the_shares_of_a_step_add_up_and_name_the_largest_first() -> None:
    share = common.shares({"z3_check": 0.006, "encode": 0.002, "other": 9.0}, 0.010)
    assert share == {"z3_check": 0.6, "encode": 0.2, "other": 0.2}
    assert common.shares({"z3_check": 1.0}, 0.0) == {}
    assert common.where_text(share, "a 10 ms step", top=2) == (
        "of a 10 ms step: Z3 checks 60%, encoding 20%"
    )
    assert common.where_text({}, "nothing") == ""


def test_the_phase_timer_counts_a_phase_inside_another_once_and_restores_the_planner() -> None:
    import z3

    from smtplan.planning import solve

    original = (solve.encode, z3.Z3_solver_check_assumptions)
    problem = planner.problem(2)
    timer = common.PhaseTimer()
    with timer.installed(), timer.measure() as phases:
        t0 = __import__("time").perf_counter()
        plan(problem)
        total = __import__("time").perf_counter() - t0
    assert (solve.encode, z3.Z3_solver_check_assumptions) == original
    assert {"unroll", "encode", "z3_check", "build"} <= set(phases)
    assert set(phases) <= set(common.PHASES)
    # exclusive times: together no more than the step
    assert 0 < sum(phases.values()) <= total


def _step(extra: int, median: float, p95: float) -> dict:
    return {
        "domain": "hospital",
        "trial": 2,
        "norms": "soft",
        "extra": extra,
        "median_ms": median,
        "p95_ms": p95,
        "fresh_median_ms": median + 1,
        "phase_seconds": {"z3_parse": 0.002, "build": 0.001},
        "phase_total_s": 0.004,
    }


def test_the_step_targets_need_every_case_and_say_where_a_missed_one_goes() -> None:
    data = {
        "steps": [_step(0, 1.8, 4.0), _step(0, 1.9, 6.0), _step(128, 3.5, 9.0)],
        "run": {
            "runs": 3,
            "solve_ms_medians": [2.5, 3.5, 2.9],
            "solves": [14, 14, 14],
            "phase_seconds": {"z3_check": 0.03},
            "phase_total_s": 0.04,
        },
        "choices": {
            "cases": [
                {**_step(0, 9.0, 9.5), "norms": "hard"},
                {**_step(0, 11.0, 12.0), "norms": "soft"},
            ]
        },
        "process": {"whole_s": 0.3, "interpreter_s": 0.02, "import_cli_s": 0.2, "runs": 3},
    }
    got = {t["key"]: t for t in inference.judge(data)}
    assert list(got) == ["step", "step+128", "run", "choices", "whole-plan"]
    # one p95 over 5 ms misses the step, whatever the medians
    assert not got["step"]["pass"]
    assert got["step"]["value"] == (
        "median 1.8-1.9 ms, p95 up to 6.0 ms (2 cases; fresh plan: median 2.8-2.9 ms)"
    )
    assert got["step"]["where"] == (
        "of a 1.9 ms step: Z3 parsing it 50%, the plan's network and bounds 25%, the rest "
        "(Python around them) 25%"
    )
    assert got["step+128"]["pass"]  # the median only
    assert got["run"]["pass"] and got["run"]["value"] == ("2.9 ms (median of 3 runs: 2.5-3.5 ms)")
    assert got["run"]["where"] == (
        "of a run's solves: Z3 checks 75%, the rest (Python around them) 25%"
    )
    assert not got["choices"]["pass"]
    assert got["choices"]["value"] == "hard 9.0 ms (fresh 10.0), soft 11.0 ms (fresh 12.0)"
    assert not got["whole-plan"]["pass"]
    assert got["whole-plan"]["where"] == (
        "of 0.30 s: the interpreter 0.02 s, importing smtplan's command line 0.20 s, reading "
        "the scenario, planning and printing 0.08 s"
    )
    assert inference.judge({}) == []


def test_the_planner_targets_are_those_of_the_sizes_measured() -> None:
    rows = [
        {"k": 8, "median_ms": 9.0},
        {"k": 16, "median_ms": 19.0, "phase_shares": {"z3_check": 0.5, "other": 0.5}},
        {"k": 64, "median_ms": 51.0},
    ]
    got = planner.judge(rows)
    assert [(t["key"], t["value"], t["pass"]) for t in got] == [
        ("planner-k16", "19 ms", True),
        ("planner-k64", "51 ms", False),
    ]
    assert got[0]["where"] == "of a 19 ms solve: Z3 checks 50%, the rest (Python around them) 50%"
    assert "where" not in got[1]


def test_the_largest_hospital_misses_when_a_plan_is_invalid_however_fast() -> None:
    row = {
        "children": 128,
        "robots": 16,
        "median_ms": 900.0,
        "plans_validated": 300,
        "validation_failures": 2,
        "phases_median_ms": {"z3_check": 450.0},
    }
    (got,) = scaling.judge([row], {})
    assert (got["key"], got["pass"]) == ("scaling-128-16", False)
    assert got["value"] == "900 ms, 300 plans validated (2 problems)"
    assert got["where"] == "of a 900 ms step: Z3 checks 50%, the rest (Python around them) 50%"
    (ok,) = scaling.judge([{**row, "validation_failures": 0}], {})
    assert ok["pass"] and ok["value"] == "900 ms, 300 plans validated"


def test_the_peers_speed_up_counts_the_slowest_run() -> None:
    row = {
        "name": "trial 2",
        "smtplan": {"solve_ms": 5.0, "distinct_plans": 1, "phase_shares": {"z3_check": 1.0}},
        "tamer": {"solve_ms": 20.0, "solved": True},
        "aries": {"solve_ms": 60.0, "solved": True},
        "rounds": [
            {"smtplan": 5.0, "tamer": 20.0, "aries": 60.0},
            {"smtplan": 8.0, "tamer": 16.0, "aries": None},
        ],
    }
    got = {t["key"]: t for t in peers._targets([row])}
    assert got["peers-tamer"]["value"] == "2.00x (the smallest of 2 runs: 2.00-4.00x)"
    assert not got["peers-tamer"]["pass"]
    assert got["peers-tamer"]["where"] == (
        "of smtplan's 5.0 ms solve: Z3 checks 100%; tamer takes 18.0 ms"
    )
    # aries had no plan in the second run: the run it solved counts
    assert got["peers-aries"]["value"] == "12.00x" and got["peers-aries"]["pass"]
    assert got["peers-same"]["pass"]


def test_the_long_run_targets_say_where_its_time_and_memory_go() -> None:
    row = {
        "hours": 24,
        "first_hour_median_ms": 0.01,
        "last_hour_median_ms": 0.013,
        "first_hour_s": 2.0,
        "last_hour_s": 2.6,
        "solves": 2016,
        "solve_median_ms": 9.5,
        "solve_s": 20.0,
        "live_activities_at_end": 5,
        "history_activities": 1700,
        "rss_before_mb": 40.0,
        "peak_rss_mb": 160.0,
        "sim_s_per_wall_s": 3000.0,
    }
    ratio, memory, rate = closed_loop.judge(row)
    assert (ratio["value"], ratio["pass"]) == ("1.30x over 24 h", False)
    assert ratio["where"] == (
        "of the ticks: the first hour 2.0 s, the last 2.6 s; 2016 solves over the run took "
        "20.0 s (median 9.5 ms), 5 live activities at the end"
    )
    assert (memory["value"], memory["pass"]) == ("160 MB", False)
    assert memory["where"].startswith("of 160 MB: 40 MB before the run")
    assert rate["pass"] and rate["key"] == "loop-rate"


def _behaviours(at: int, norms: NormMode) -> list[str]:
    sc = load_scenario(ROOT / inference.ROUNDS)
    return [b.split("::")[1] for b in inference.behaviours(plan(problem_at(sc, at, norms=norms)))]


@pytest.mark.parametrize(
    ("at", "norms", "expected"),
    [
        # the corridor busy, the door closed, the roommate asleep: every choice goes the
        # costly way
        (2000, NormMode.HARD, ["Knock", "Garden", "Door", "Room", "ShowReminder"]),
        # the roommate awake and the door open: the cheap way
        (61000, NormMode.HARD, ["MainCorridor", "Door", "Room", "Remind"]),
        (2000, NormMode.OFF, ["MainCorridor", "Door", "Room", "Remind"]),
    ],
)
def test_the_rounds_domain_decides_its_three_choices_by_its_norms(
    at: int, norms: NormMode, expected: list[str]
) -> None:
    assert _behaviours(at, norms) == expected


@pytest.mark.slow
def test_a_run_of_some_parts_keeps_the_other_parts_of_the_json(tmp_path: Path) -> None:
    out = tmp_path / "inference.json"
    process = {"whole_s": 0.2, "interpreter_s": 0.02, "import_cli_s": 0.1, "runs": 10}
    earlier = {"steps": [_step(0, 1.0, 2.0)], "repeats": 200, "process": process}
    out.write_text(json.dumps(earlier))
    assert inference.main(["--quick", "--parts", "run", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["steps"] == earlier["steps"] and data["repeats"] == 200
    assert data["process"] == process
    assert data["run"]["runs"] == 1 and data["run"]["solves"][0] > 0
    # the targets are those of the merged parts
    assert [t["key"] for t in data["targets"]] == ["step", "run", "whole-plan"]
