"""The benchmark driver: running a benchmark, its targets, skips, time limits and the summary.

The benchmarks here are stand-ins (``fake_benchmark``), so that the driver's own rules are
tested in a fraction of a second each.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from smtplan.app.bench import driver
from smtplan.app.bench.driver import Benchmark, BenchStatus, Outcome
from smtplan.cli import main
from smtplan.core.errors import SmtPlanError

ROOT = Path(__file__).resolve().parents[2]
FAKE = "tests.experiments.fake_benchmark"


def _fake(name: str = "fake", needs_checkout: bool = False) -> Benchmark:
    return Benchmark(name, FAKE, "nothing real", needs_checkout)


def test_a_benchmark_runs_in_its_own_process_and_its_targets_are_counted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = driver.run_one(_fake(), True, tmp_path, None, [], ROOT)
    assert (out.status, out.returncode, out.passes) == (BenchStatus.OK, 0, 3)
    assert out.misses == ["second target: 9 ms MISS"]
    assert json.loads((tmp_path / "fake.json").read_text()) == {"benchmark": "fake", "quick": True}
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == f"== fake: -m {FAKE} --json {tmp_path / 'fake.json'} --quick"
    assert printed[1:] == [
        "first target: 1 ms PASS",
        "second   target:   9 ms   MISS",
        "two at once PASS PASS",
    ]


def test_a_failing_or_hanging_benchmark_is_reported_as_such(tmp_path: Path) -> None:
    failed = driver.run_one(_fake(), False, tmp_path, None, ["--end", "fail"], ROOT)
    assert (failed.status, failed.returncode) == (BenchStatus.FAILED, 3)
    hung = driver.run_one(_fake(), False, tmp_path, 0.5, ["--end", "hang"], ROOT)
    assert hung.status is BenchStatus.TIMEOUT and hung.seconds < 30


def test_a_benchmark_that_needs_the_checkout_says_so_in_one_line_elsewhere(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = driver.run_one(_fake("trials", needs_checkout=True), False, tmp_path, None, [], None)
    assert out.status is BenchStatus.SKIPPED and not (tmp_path / "trials.json").exists()
    assert capsys.readouterr().out == (
        "== trials: skipped: needs experiments/trials and domains/ of a smtplan checkout "
        "(run smtplan bench from the root of one to measure nothing real)\n"
    )


def test_the_results_go_to_the_checkout_or_to_the_current_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert driver.default_out(ROOT, False) == ROOT / "experiments" / "results" / "bench"
    assert driver.default_out(ROOT, True) == ROOT / "experiments" / "results" / "bench-quick"
    monkeypatch.chdir(tmp_path)
    assert driver.default_out(None, False) == tmp_path / "smtplan-bench"
    assert driver.default_out(None, True) == tmp_path / "smtplan-bench-quick"


def test_a_partial_run_updates_its_own_entries_of_the_summary(tmp_path: Path) -> None:
    path = tmp_path / "summary.json"
    ok, failed = BenchStatus.OK, BenchStatus.FAILED
    first = [Outcome("sim", "m.sim", ok, 1.0), Outcome("temporal", "m.temporal", ok, 2.0)]
    driver.write_summary(path, first, False, {"commit": "aaa"})
    driver.write_summary(path, [Outcome("sim", "m.sim", failed, 3.0)], True, {"commit": "bbb"})
    data = json.loads(path.read_text())
    # in the order the benchmarks run, whatever the order they were written in
    assert [(b["name"], b["status"], b["quick"]) for b in data["benchmarks"]] == [
        ("temporal", "ok", False),
        ("sim", "failed", True),
    ]
    assert data["machine"] == {"commit": "bbb"}


def _registry(monkeypatch: pytest.MonkeyPatch, *benchmarks: Benchmark) -> None:
    monkeypatch.setattr(driver, "BENCHMARKS", benchmarks)
    monkeypatch.setattr(driver, "NAMES", tuple(b.name for b in benchmarks))


def test_the_driver_runs_the_chosen_benchmarks_and_writes_summary_and_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _registry(monkeypatch, _fake("one"), _fake("two"), _fake("three"))
    out = tmp_path / "results"
    code = driver.run_benchmarks(quick=True, skip=["two"], out=out, root=ROOT)
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [b["name"] for b in summary["benchmarks"]] == ["one", "three"]
    assert {"cpus", "cpu", "ram", "platform", "python", "z3", "commit"} <= set(summary["machine"])
    assert (out / "performance.md").read_text().startswith("# Performance\n\nMeasured on ")
    printed = capsys.readouterr().out
    assert "== summary (--quick)" in printed
    assert "    MISS: second target: 9 ms MISS" in printed


def test_a_failed_benchmark_makes_the_driver_fail(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _registry(monkeypatch, _fake("one"))
    monkeypatch.setattr(driver, "_extra", lambda bench, up: ["--end", "fail"])
    assert driver.run_benchmarks(out=tmp_path, root=ROOT) == 1


def test_an_unknown_benchmark_is_one_line_naming_the_known_ones() -> None:
    with pytest.raises(SmtPlanError) as err:
        driver.run_benchmarks(only=["simm"])
    assert str(err.value) == (
        "no benchmark 'simm'; the benchmarks: temporal, chain, planner, inference, closed_loop, "
        "sim, scaling, peers, ros, study"
    )


def test_smtplan_bench_passes_its_options_to_the_driver(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[dict[str, Any]] = []

    def fake_run(**kwargs: Any) -> int:
        seen.append(kwargs)
        return 0

    monkeypatch.setattr(driver, "run_benchmarks", fake_run)
    assert main(["bench", "--quick", "sim", "peers", "--up-python", "/x/python"]) == 0
    assert seen[0] == {"quick": True, "only": ["sim", "peers"], "up_python": "/x/python"}
    assert main(["bench"]) == 0
    assert seen[1] == {"quick": False, "only": [], "up_python": None}
