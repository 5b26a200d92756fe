"""The README's Performance section written from the benchmarks' JSON, and the driver run
end to end on a real benchmark."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.app.bench import driver, inference, report, targets

ROOT = Path(__file__).resolve().parents[2]


def _write(d: Path, name: str, data: dict) -> None:
    (d / f"{name}.json").write_text(json.dumps(data))


def _case(extra: int, median: float, fresh: float) -> dict:
    return {
        "domain": "hospital",
        "trial": 1,
        "norms": "hard",
        "extra": extra,
        "median_ms": median,
        "p95_ms": median + 1,
        "first_ms": median + 2,
        "fresh_median_ms": fresh,
        "fresh_p95_ms": fresh + 1,
        # the timed pass: 3 ms in Z3's checks, 1 ms encoding, of 5 ms
        "phase_seconds": {"z3_check": 0.003, "encode": 0.001},
        "phase_total_s": 0.005,
    }


def test_the_report_shows_every_measured_number_and_names_what_is_missing(
    tmp_path: Path,
) -> None:
    data = {
        "repeats": 7,
        "moments": {"first_ms": 2000, "every_ms": 50},
        "steps": [
            _case(e, m, f)
            for e, m, f in ((0, 1.5, 4.25), (8, 5.5, 6.0), (32, 6.0, 7.0), (128, 12.0, 13.0))
        ],
        "lucia": {
            "ticks": 31,
            "solves": 15,
            "solve_median_ms": 3.5,
            "solve_p95_ms": 9.0,
            "tick_median_ms": 0.04,
            "phase_seconds": {"z3_check": 0.01},
            "phase_total_s": 0.04,
        },
    }
    data["targets"] = inference.judge(data)
    _write(tmp_path, "inference", data)
    _write(
        tmp_path,
        "scaling",
        {
            "seed": 1,
            "samples": 12,
            "machine": {"cpus": 2, "platform": "Linux-test", "python": "3.11.7"},
            "rows": [
                {
                    "children": 32,
                    "robots": 4,
                    "median_ms": 150.25,
                    "p95_ms": 180.0,
                    "activities": 135.0,
                    "episodes": 12,
                    "not_optimal_steps": 2,
                    "plans_validated": 234,
                    "validation_failures": 0,
                    "peak_rss_mb": 97.0,
                }
            ],
            "exponents": {"4": 0.79},
            "targets": [{"target": "K=32 B=4 median <= 200 ms", "value": 150.2, "pass": True}],
        },
    )
    text = report.report(tmp_path)
    assert "Measured on 2 cores of " in text and ", Linux-test, Python 3.11.7, Z3 " in text
    assert "at 2000, 2050, 2100, ... ms" in text and "over 7 steps" in text
    assert (
        "| hospital | 1 | hard | 1.5 / 2.5 ms (4.2) | 5.5 / 6.5 ms (6.0) | 6.0 / 7.0 ms (7.0) | "
        "12.0 / 13.0 ms (13.0) |" in text
    )
    assert "15 solves, median 3.5 ms, p95 9.0 ms" in text
    assert "| 32 | 4 | 150.2 ms | 180.0 ms | 135 | 10/12 | 234 | 97 MB |" in text
    assert "B=4: 0.79" in text
    assert "K=32 B=4 median <= 200 ms: 150.2 PASS" in text
    for missing in ("planner", "peers", "temporal", "chain", "closed_loop", "sim"):
        assert f"Not measured: no `{missing}.json`" in text
    assert "Command: `smtplan bench scaling`" in text
    # the step targets, in their order: the step meets, +128 misses and says where the time goes
    n = len(targets.HEADLINE)
    assert f"### The cost of a planning step: 1 of {n} targets met" in text
    assert (
        f"| inference | {targets.STEP.label} | median 1.5 ms, p95 up to 2.5 ms (1 case; fresh "
        "plan: median 4.2 ms) | met | - |" in text
    )
    assert (
        f"| inference | {targets.STEP_EXTRA.label} | median 12.0 ms (1 case; fresh plan: median "
        "13.0 ms) | **missed** | of a 12.0 ms step: Z3 checks 60%, encoding 20%, the rest (Python "
        "around them) 20% |" in text
    )
    assert f"| inference | {targets.LUCIA_SOLVE.label} | 3.5 / 9.0 ms | **missed** |" in text
    assert (
        f"| planner | {targets.PLANNER_K[16].label} | not measured (run `smtplan bench planner`)"
        in text
    )
    lines = [line for line in text.splitlines() if line.startswith("| ") and "|---" not in line]
    assert [t.label for t in targets.HEADLINE] == [
        line.split(" | ")[1] for line in lines[1 : n + 1]
    ]
    # the generated hospitals are judged again from their rows, by today's targets
    assert "### Other targets: 2 of 2 met" in text
    assert "| scaling | K=32 B=4 median <= 200 ms | 150 | met |" in text
    exponent = "B=4: exponent of latency in activities, K=8..64, <= 1"
    assert f"| scaling | {exponent} | 0.79 | met |" in text


def test_the_readme_block_is_replaced_and_nothing_else(tmp_path: Path) -> None:
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\nbefore\n\n{report.START}\nold numbers\n{report.END}\n\nafter\n")
    assert report.update_readme("new numbers\n", readme)
    assert readme.read_text() == (
        f"# title\n\nbefore\n\n{report.START}\nnew numbers\n{report.END}\n\nafter\n"
    )
    other = tmp_path / "OTHER.md"
    other.write_text("no block\n")
    assert not report.update_readme("x\n", other)
    assert other.read_text() == "no block\n"


def test_the_readme_has_a_performance_block() -> None:
    text = (ROOT / "README.md").read_text()
    assert text.count(report.START) == 1 and text.count(report.END) == 1


@pytest.mark.slow
def test_bench_runs_the_named_benchmarks_quickly_into_the_quick_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert driver.default_out(ROOT, True) != driver.default_out(ROOT, False)
    out = tmp_path / "quick"
    assert driver.main(["--quick", "--only", "sim", "--out", str(out)]) == 0
    assert json.loads((out / "sim.json").read_text())["benchmark"] == "sim"
    summary = json.loads((out / "summary.json").read_text())
    assert [b["name"] for b in summary["benchmarks"]] == ["sim"]
    assert summary["benchmarks"][0]["quick"] is True
    assert "### The simulated world" in (out / "performance.md").read_text()


def test_peers_rows_say_why_an_engine_has_no_plan(tmp_path: Path) -> None:
    solved = {
        "status": "plan",
        "solve_ms": 5.0,
        "whole_s": 0.3,
        "valid": True,
        "norm_ok": True,
        "behaviour": "DisplayFollowMe",
        "distinct_plans": 1,
    }
    _write(
        tmp_path,
        "peers",
        {
            "limit_s": 30.0,
            "rows": [
                {
                    "name": "K=8 B=1",
                    "smtplan": solved,
                    "aries": {"solved": False, "status": "TIMEOUT", "solve_ms": 30010.0},
                    "tamer": {
                        "solved": True,
                        "solve_ms": 20.0,
                        "whole_s": 2.0,
                        "valid": True,
                        "norm_ok": False,
                        "behaviours": ["move", "say_follow_me"],
                        "distinct_plans": 3,
                    },
                },
                {
                    "name": "K=16 B=1",
                    "smtplan": solved,
                    "aries": {"skipped": "failed on a smaller size"},
                    "tamer": {"error": "no answer within 210 s"},
                },
            ],
            "targets": [],
        },
    )
    text = report.report(tmp_path)
    assert (
        "| K=8 B=1 | 5.0 ms | time-out (30 s) | 20.0 ms | 0.30 s | - | 2.00 s | yes/yes, -, "
        "yes/no | DisplayFollowMe; -; say_follow_me | yes, -, no (3) |" in text
    )
    assert "not run (failed on a smaller size) | no answer within 210 s |" in text
    # a run that recorded no warm-up time had one untimed solve on each side
    assert "(median of ?, after an untimed solve on each side)" in text


def test_the_report_says_how_long_the_timed_solves_were_warmed_up_for(tmp_path: Path) -> None:
    # the peers run records it once, the planner's rows each (a run of some sizes keeps the
    # other rows, however they were timed)
    _write(tmp_path, "peers", {"repeats": 5, "warm_s": 0.3, "rows": [], "targets": []})
    row = {"k": 16, "median_ms": 25.0, "activities": 18, "optimal": True, "warm_s": 0.3}
    warmed = ", after untimed ones that warmed the process for 0.3 s of solving"
    for rows, says in (
        ([row], warmed),
        ([row, {**row, "k": 64, "warm_s": None}], " (in the rows that record it)"),
        ([{**row, "warm_s": None}], "median of 5 fresh solves, next to"),
    ):
        _write(tmp_path, "planner", {"rows": rows, "targets": []})
        text = report.report(tmp_path)
        planner = text[text.index("testSimplePlanner.ddl generated") :]
        assert says in planner.split("\n")[0]
    peers = text[text.index("The same plan-level problems") :].split("\n")[0]
    assert "(median of 5, after untimed ones that warmed the process for 0.3 s" in peers


def test_a_quick_run_without_fitted_exponents_still_reports(tmp_path: Path) -> None:
    # --quick measures too few sizes to fit an exponent (None): the report must still be written
    _write(tmp_path, "scaling", {"rows": [], "exponents": {"1": None, "2": 0.5}, "targets": []})
    assert "B=1: -, B=2: 0.50" in report.report(tmp_path)


def test_the_machine_named_is_the_one_the_run_recorded(tmp_path: Path) -> None:
    machine = {
        "cpus": 8,
        "cpu": "Test CPU",
        "ram": "64 GB RAM",
        "platform": "Linux-recorded",
        "python": "3.11.0",
        "z3": "4.0.0",
        "commit": "abc1234",
    }
    _write(tmp_path, "summary", {"benchmarks": [], "machine": machine})
    assert report.report(tmp_path).startswith(
        "Measured on 8 cores of Test CPU, 64 GB RAM, Linux-recorded, Python 3.11.0, Z3 4.0.0, "
        "commit abc1234.  `smtplan bench`"
    )


def test_every_section_is_titled_by_what_it_measures(tmp_path: Path) -> None:
    text = report.report(tmp_path)
    headings = [line for line in text.splitlines() if line.startswith("### ")]
    assert headings == [f"### {title}" for _, title, _ in report.SECTIONS]
    assert [name for name, _, _ in report.SECTIONS] == [
        "inference",
        "planner",
        "scaling",
        "peers",
        "temporal",
        "chain",
        "closed_loop",
        "sim",
        "ros",
        "study",
    ]
    assert not any("issue" in h for h in headings)


def test_write_puts_the_report_next_to_the_json_and_into_the_readme(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{report.START}\nold\n{report.END}\n")
    body = report.write(tmp_path, readme)
    assert (tmp_path / "performance.md").read_text() == "# Performance\n\n" + body
    assert readme.read_text() == f"intro\n{report.START}\n{body}{report.END}\n"
    assert capsys.readouterr().out.splitlines() == [
        f"wrote {tmp_path / 'performance.md'}",
        f"updated the Performance section of {readme}",
    ]
