"""The README's Performance section written from the benchmarks' JSON, and the driver run
end to end on a real benchmark."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.app.bench import driver, report

ROOT = Path(__file__).resolve().parents[2]


def _write(d: Path, name: str, data: dict) -> None:
    (d / f"{name}.json").write_text(json.dumps(data))


def test_the_report_shows_every_measured_number_and_names_what_is_missing(
    tmp_path: Path,
) -> None:
    _write(
        tmp_path,
        "inference",
        {
            "repeats": 7,
            "steps": [
                {
                    "domain": "hospital",
                    "trial": 1,
                    "norms": "hard",
                    "extra": e,
                    "median_ms": m,
                    "p95_ms": m + 1,
                }
                for e, m in ((0, 4.25), (8, 5.5), (32, 6.0), (128, 12.0))
            ],
            "lucia": {
                "ticks": 31,
                "solves": 15,
                "solve_median_ms": 3.5,
                "solve_p95_ms": 9.0,
                "tick_median_ms": 0.04,
            },
        },
    )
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
    assert "over 7 steps" in text
    assert (
        "| hospital | 1 | hard | 4.2 / 5.2 ms | 5.5 / 6.5 ms | 6.0 / 7.0 ms | 12.0 / 13.0 ms |"
        in text
    )
    assert "15 solves, median 3.5 ms, p95 9.0 ms" in text
    assert "| 32 | 4 | 150.2 ms | 180.0 ms | 135 | 10/12 | 234 | 97 MB |" in text
    assert "B=4: 0.79" in text
    assert "K=32 B=4 median <= 200 ms: 150.2 PASS" in text
    for missing in ("planner", "peers", "temporal", "chain", "closed_loop", "sim"):
        assert f"Not measured: no `{missing}.json`" in text
    assert "Command: `smtplan bench scaling`" in text
    # the targets summary: the inference row misses (median 12 ms with 128 extra), scaling meets
    assert "### Targets: 2 of 3 met" in text
    assert "| inference | hospital: a step's median <= 5 ms and p95 <= 20 ms | 1/4 cases" in text
    assert "| 1/4 met |" in text
    assert "| scaling | K=32 B=4 median <= 200 ms | 150 | met |" in text
    assert (
        "| inference | Lucia run: a solve's median <= 5 ms, p95 <= 20 ms | 3.5 / 9.0 ms | met |"
        in text
    )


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
