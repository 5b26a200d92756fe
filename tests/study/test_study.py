"""Studies end to end on the office domain: the choice in every cell, the files, the same bytes
from every pool, a failed run as a row, and the statistics against known values.  (The tests
of whole 30-run studies are slow; the statistics and a small study are not.)"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

import smtplan
from smtplan.app.study import pools, read_study, run_study
from smtplan.app.study import stats as S
from smtplan.app.study.execute import Job
from smtplan.cli import main
from smtplan.core import memory
from tests.study import office

DETERMINISTIC = ("runs.csv", "summary.csv", "tests.csv", "table.md")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("office")
    study = read_study(office.write(folder))
    result = run_study(study, folder / "serial", pool="serial", figures=False)
    assert (result.ran, result.cached, result.failed) == (30, 0, 0)
    return folder


@pytest.mark.slow
def test_every_cell_makes_the_expected_choice(serial: Path) -> None:
    rows = _rows(serial / "serial" / "runs.csv")
    assert len(rows) == 30
    assert list(rows[0])[:4] == ["run", "norms", "weights.QuietDuringCalls", "seed"]
    for r in rows:
        chosen = office.CHOICE[(r["norms"], r["weights.QuietDuringCalls"])]
        assert r["dispatched"] == chosen, r
        assert r["success"] == "true" and r["error"] == ""
        announced = chosen == "Robot::Announce"
        assert r["violations"] == ("1" if announced else "0")
        # the violation is priced under soft norms, measured (at the norm's weight) when off
        weight = r["weights.QuietDuringCalls"] if announced else "0"
        assert r["violation_weight"] == weight
    summary = {
        (r["norms"], r["weights.QuietDuringCalls"]): r
        for r in _rows(serial / "serial" / "summary.csv")
    }
    assert list(summary) == list(office.CHOICE)
    for cell, r in summary.items():
        assert (r["runs"], r["failed"], r["success_rate"]) == ("5", "0", "1")
        assert r["violations_mean"] == ("1" if office.CHOICE[cell] == "Robot::Announce" else "0")
        lo, hi = S.wilson(5, 5)
        assert (float(r["success_low"]), float(r["success_high"])) == pytest.approx(
            (lo, hi), abs=1e-6
        )


@pytest.mark.slow
def test_the_paired_tests_compare_the_modes_on_the_same_seeds(serial: Path) -> None:
    tests = _rows(serial / "serial" / "tests.csv")
    # 2 weights x 3 pairs of modes x (2 McNemar + 2 Wilcoxon)
    assert len(tests) == 24
    row = next(
        t
        for t in tests
        if (t["weights.QuietDuringCalls"], t["a"], t["b"], t["outcome"])
        == ("1", "hard", "soft", "violation_ms")
    )
    # every one of the 5 seeds violates for 2 s under soft and never under hard
    assert (row["test"], row["pairs"], row["a_value"], row["b_value"], row["difference"]) == (
        "wilcoxon",
        "5",
        "0",
        "2000",
        "2000",
    )
    assert float(row["p_value"]) == pytest.approx(0.0625)  # exact: 2 / 2**5
    ps = [float(t["p_value"]) for t in tests]
    assert [float(t["p_holm"]) for t in tests] == pytest.approx(S.holm(ps))


@pytest.mark.slow
def test_the_files_are_the_same_from_a_process_pool(serial: Path) -> None:
    smtplan.study(serial / "study.toml", out=serial / "processes", pool="processes", workers=2)
    for name in DETERMINISTIC:
        assert (serial / "processes" / name).read_bytes() == (serial / "serial" / name).read_bytes()
    # the timings are kept apart, one row per run
    assert len(_rows(serial / "processes" / "timings.csv")) == 30


@pytest.mark.slow
def test_a_second_run_takes_every_result_from_the_cache(serial: Path) -> None:
    study = read_study(serial / "study.toml")
    again = run_study(study, serial / "serial", pool="serial", figures=False)
    assert (again.ran, again.cached) == (0, 30)
    assert again.line() == f"office: 30 runs, all from the cache (0 failed); results in {again.out}"


@pytest.mark.slow
def test_fresh_runs_every_run_again(serial: Path) -> None:
    fresh = smtplan.study(serial / "study.toml", out=serial / "fresh", pool="serial")
    assert (fresh.ran, fresh.cached) == (30, 0)
    again = smtplan.study(serial / "study.toml", out=serial / "fresh", pool="serial", fresh=True)
    assert (again.ran, again.cached) == (30, 0)


@pytest.mark.slow
def test_the_command_prints_the_table_and_a_line(
    serial: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = serial / "serial"
    assert main(["study", str(serial / "study.toml"), "--out", str(out), "--pool", "serial"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[:2] == (out / "table.md").read_text().splitlines()[:2]
    assert lines[0] == (
        "| norms | weights.QuietDuringCalls | runs | success | time to success (median) | "
        "violations / run | violated s / run | someone woken | replans / run |"
    )
    assert lines[2] == (
        "| hard | 1 | 5 | 100.0 % [56.6, 100.0] | 3.0 s [3.0, 3.0] | 0.00 | 0.00 | "
        "0.0 % [0.0, 43.4] | 0.00 |"
    )
    assert lines[-1] == f"office: 30 runs, all from the cache (0 failed); results in {out}"
    for name in ("study.png", "study.pdf", "study.svg", "study_paired.png"):
        assert (out / name).stat().st_size > 1000


def test_a_run_that_raises_is_a_failed_row_and_the_rest_go_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from smtplan.app.study import execute as E

    real = E.run_scenario

    def flaky(sc, *args, **kwargs):  # type: ignore[no-untyped-def]
        if kwargs.get("seed") == 3:
            raise RuntimeError("the robot fell over\nbadly")
        return real(sc, *args, **kwargs)

    monkeypatch.setattr(E, "run_scenario", flaky)
    text = office.STUDY.replace("seed = [1, 2, 3, 4, 5]", "seed = [2, 3]").replace(
        '"weights.QuietDuringCalls" = [1, 10]', '"weights.QuietDuringCalls" = [1]'
    )
    result = run_study(
        read_study(office.write(tmp_path, text)),
        tmp_path / "out",
        pool="serial",
        progress=io.StringIO(),
        figures=False,
    )
    rows = _rows(tmp_path / "out" / "runs.csv")
    assert [r["seed"] for r in rows] == ["2", "3"] * 3
    failed = [r for r in rows if r["error"]]
    assert [r["error"] for r in failed] == ["RuntimeError: the robot fell over badly"] * 3
    assert all(r["success"] == "" and r["dispatched"] == "" for r in failed)
    assert result.failed == 3
    summary = _rows(tmp_path / "out" / "summary.csv")
    assert [(r["runs"], r["failed"]) for r in summary] == [("2", "1")] * 3


def test_a_job_travels_to_a_worker(tmp_path: Path) -> None:
    import pickle

    study = read_study(office.write(tmp_path))
    job = Job(study.scenario, study.sim, study.success, study.fixed)
    assert pickle.loads(pickle.dumps(job)) == job


def test_a_worker_loosens_fixed_malloc_thresholds_once(monkeypatch: pytest.MonkeyPatch) -> None:
    import platform

    for name in (*memory.FIXING_VARIABLES, "GLIBC_TUNABLES"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(memory, "_kept", False)
    assert pools.loosen_malloc() is False  # nothing fixed them: a worker leaves them alone
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")
    assert pools.loosen_malloc() is (platform.libc_ver()[0] == "glibc")
    assert pools.loosen_malloc() is False  # once per process


# -- the statistics, against known values ------------------------------------------------------


def test_wilson_intervals() -> None:
    assert S.wilson(5, 10) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    assert S.wilson(0, 10) == pytest.approx((0.0, 0.277533), abs=1e-6)
    assert S.wilson(10, 10) == pytest.approx((0.722467, 1.0), abs=1e-6)
    assert S.wilson(0, 0) == (0.0, 1.0)
    lo, hi = S.wilson(0, 5)
    assert lo == 0.0 <= hi  # never on the wrong side of the proportion


def test_mcnemar_is_the_exact_binomial_test_on_the_discordant_pairs() -> None:
    a = [True] * 6 + [False] * 4
    b = [False] * 6 + [True] + [False] * 3
    assert S.mcnemar(a, b) == (6, 1, pytest.approx(0.125))  # 2 * (1 + 7) / 2**7
    assert S.mcnemar(a, a) == (0, 0, 1.0)


def test_holm_steps_down() -> None:
    assert S.holm([0.01, 0.04, 0.03, 0.2]) == pytest.approx([0.04, 0.09, 0.09, 0.2])
    assert S.holm([]) == []


def test_the_bootstrap_is_seeded_and_wilcoxon_handles_no_difference() -> None:
    data = [1.0, 2.0, 3.0, 4.0, 100.0]
    assert S.bootstrap_median(data, seed=3) == S.bootstrap_median(data, seed=3)
    assert S.bootstrap_median([7.0]) == (7.0, 7.0)
    assert S.wilcoxon([1, 2, 3], [1, 2, 3]) == (0.0, 1.0)
    assert S.wilcoxon([1, 2, 3, 4, 5, 6], [2, 4, 5, 8, 9, 12]) == (0.0, pytest.approx(0.03125))


def test_runs_are_also_parquet_with_typed_columns_where_pyarrow_is(tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow is not installed")
    from smtplan.app.study.runner import _parquet

    header = ["run", "norms", "success", "time_to_success_ms", "ratio"]
    lines = [["0", "hard", "true", "3000", "0.5"], ["1", "off", "false", "", "2"]]
    data = pq.read_table(_parquet(tmp_path / "runs.parquet", header, lines)).to_pydict()
    assert data == {
        "run": [0, 1],
        "norms": ["hard", "off"],
        "success": [True, False],
        "time_to_success_ms": [3000, None],
        "ratio": [0.5, 2.0],
    }


@pytest.mark.parametrize(
    ("n", "workers"), [(0, 2), (1, 2), (7, 2), (64, 2), (400, 2), (400, 7), (30, 1)]
)
def test_dask_batches_keep_every_task_in_order_and_end_in_single_runs(n: int, workers: int) -> None:
    from smtplan.app.study.execute import Task

    tasks = [Task(index=i, situation=None, values=(), key=f"k{i}") for i in range(n)]
    got = pools.batches(tasks, workers)
    assert [t for b in got for t in b] == tasks
    sizes = [len(b) for b in got]
    assert all(1 <= s <= pools.MAX_BATCH for s in sizes)
    assert sizes == sorted(sizes, reverse=True)  # they shrink towards the end
    if n >= 4 * workers:
        assert sizes[-4 * workers :] == [1] * (4 * workers)  # the tail is single runs
    if n >= 8 * 4 * workers:
        assert sizes[0] == pools.MAX_BATCH and len(got) < n / 2
