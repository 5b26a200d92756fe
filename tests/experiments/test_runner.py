"""The experiments runner's parts: its configurations, the catalogue of trials, the study's
situations, and the tables and files written from the runs' records (here made by hand)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import pytest

from smtplan.app.experiments import runner
from smtplan.app.experiments.runner import ExperimentConfig
from smtplan.app.paper import EXPECTED, INTERACTION
from smtplan.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_the_full_and_the_quick_configurations() -> None:
    full = ExperimentConfig.preset(ROOT)
    assert (full.study_n, full.sweep, full.gif_step_ms) == (100, runner.SWEEP_WEIGHTS, 2000)
    assert full.results == ROOT / "experiments" / "results" and full.figures == ROOT / "figures"
    assert full.modes == ["hard", "soft"]
    quick = ExperimentConfig.preset(ROOT, quick=True, norms="soft", out=Path("/x"), workers=3)
    assert (quick.study_n, quick.sweep, quick.gif_step_ms) == (3, runner.QUICK_SWEEP, 6000)
    assert (quick.results, quick.figures) == (Path("/x/results"), Path("/x/figures"))
    assert (quick.modes, quick.workers) == (["soft"], 3)
    assert ExperimentConfig.preset(ROOT, quick=True, study=0).study_n == 0


def test_the_catalogue_names_every_trial_once_and_its_files_exist() -> None:
    cfg = ExperimentConfig(ROOT, norms="both", sweep=(2, 10))
    specs = runner.catalogue(cfg)
    names = [s.name for s in specs]
    assert len(names) == len(set(names)) == 2 * 2 * 2 + 3 + 2
    assert names[:2] == ["trial1-hospital-hard", "trial1-hospital-soft"]
    assert names[-5:] == [
        "screen-broken-hard",
        "screen-broken-soft",
        "norms-off",
        "sweep-w2",
        "sweep-w10",
    ]
    # the trajectory is kept once per trial: on the paper's encoding, in the first norm mode
    assert [s.name for s in specs if s.keep_trajectory] == [
        "trial1-hospital-hard",
        "trial2-hospital-hard",
    ]
    for s in specs:
        assert (ROOT / s.scenario).is_file(), s.scenario
        assert s.domain is None or (ROOT / s.domain).is_file(), s.domain
    assert {s.weights["QuietNearSleepers"] for s in specs if s.group == "sweep"} == {2, 10}


def test_the_study_is_the_randomised_study_file_with_n_situations() -> None:
    from smtplan.app.study import expand

    spec = runner.study(ExperimentConfig(ROOT, study_n=4))
    assert spec.path.endswith("experiments/studies/randomised.toml")
    tasks = expand(spec)
    assert tasks == expand(runner.study(ExperimentConfig(ROOT, study_n=4)))
    assert len(tasks) == 12 and [dict(t.values)["norms"] for t in tasks[:3]] == [
        "hard",
        "soft",
        "off",
    ]
    for i in range(4):
        same = tasks[3 * i : 3 * i + 3]
        assert {t.situation for t in same} == {i}
        # the three norm modes of a situation share everything else: they are paired
        assert len({repr([v for v in t.values if v[0] != "norms"]) for t in same}) == 1
    # the draws of the study as it was written in code before it became a file (seed 2026)
    first = dict(tasks[0].values)
    assert first == {
        "sim.john_wakes_at": 37132,
        "sim.broken": [],
        "seed": 1374203059,
        "norms": "hard",
    }


def _record(name: str, dispatched: list[str], **kw: Any) -> dict[str, Any]:
    interaction = next((d for d in dispatched if d in INTERACTION.values()), None)
    base = {
        "trial": {
            "name": name,
            "group": "paper",
            "domain": "domains/hospital.ddl",
            "seed": 1,
            "label": name,
        },
        "scenario": "trial",
        "domain": "Hospital",
        "norms": "hard",
        "interaction": interaction,
        "dispatched": dispatched,
        "success": True,
        "time_to_school_ms": 60_000,
        "john_woken": False,
        "violations": 0,
        "violation_ms": 0,
        "violation_weight": 0,
        "replans": 1,
        "solves": 4,
        "sim_time_ms": 80_000,
    }
    base.update(kw)
    return base


def test_the_paper_table_compares_each_run_with_the_paper() -> None:
    as_paper = _record("trial1-hospital-hard", list(EXPECTED[1]))
    other = _record(
        "trial2-hospital-hard", list(EXPECTED[1]), john_woken=True, violations=1, success=False
    )
    lines = runner.paper_table([as_paper, other]).splitlines()
    assert lines[2] == (
        "| 1 | hospital.ddl | hard | FollowMe (yes) | FollowMe | same | yes | no | 0 |"
    )
    assert lines[3] == (
        "| 2 | hospital.ddl | hard | FollowMe (**no**) | DisplayFollowMe | differs: Bedroom, "
        "FollowMe, School, Welcome | no | yes | 1 |"
    )


def test_the_beyond_table_and_the_study_summary() -> None:
    late = _record(
        "norms-off",
        ["RobotMoveTo::Bedroom"],
        time_to_school_ms=None,
        violations=2,
        violation_weight=20,
        norms="off",
    )
    assert runner.beyond_table([late]).splitlines()[2] == (
        "| norms-off | off | Bedroom | - | no | 2 (20) | 1 |"
    )
    runs = [
        _record("study-000-hard", [], time_to_school_ms=30_000),
        _record(
            "study-001-hard",
            [],
            time_to_school_ms=None,
            success=False,
            john_woken=True,
            violation_ms=1500,
            violations=1,
        ),
    ]
    (summary,) = runner.study_summary(runs)
    assert summary == {
        "norms": "hard",
        "trials": 2,
        "success_pct": 50.0,
        "time_to_school_s_median": 30.0,
        "violations_per_trial": 0.5,
        "violation_s_per_trial": 0.75,
        "john_woken_pct": 50.0,
        "replans_per_trial": 1.0,
    }
    assert runner.study_table([summary]).splitlines()[2] == (
        "| hard | 2 | 50.0 % | 30.0 s | 0.5 | 0.75 | 50.0 % | 1.0 |"
    )


def test_the_csv_has_one_row_per_run(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    runner.write_csv([_record("trial1-hospital-hard", list(EXPECTED[1]))], path)
    with path.open() as f:
        (row,) = csv.DictReader(f)
    assert row["name"] == "trial1-hospital-hard" and row["interaction"] == INTERACTION[1]
    assert row["dispatched"] == " ".join(EXPECTED[1])


def test_the_readme_block_is_replaced_and_a_readme_without_one_is_left_alone(
    tmp_path: Path,
) -> None:
    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- results:start -->\nold\n<!-- results:end -->\nb\n")
    runner._update_readme(readme, "\n### new\n")
    assert readme.read_text() == "a\n<!-- results:start -->\n### new\n<!-- results:end -->\nb\n"
    readme.write_text("no block\n")
    runner._update_readme(readme, "x")
    assert readme.read_text() == "no block\n"


def test_the_summary_line_says_what_was_written() -> None:
    cfg = ExperimentConfig(ROOT, results=Path("/r"), figures=Path("/f"))
    index = {"runs": 23, "seconds": 51.5, "figures": ["a.png", "b.gif"]}
    assert runner.summary_line(index, cfg) == "23 runs in 51.5 s; results in /r, 2 figures in /f"


def test_the_experiments_outside_a_checkout_are_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("smtplan.app.checkout.MARKER", Path("no-such-folder"))
    assert main(["experiments", "--quick"]) == 2
    assert capsys.readouterr().err == (
        "smtplan: run smtplan experiments from the root of the smtplan checkout "
        "(no experiments/trials here)\n"
    )
