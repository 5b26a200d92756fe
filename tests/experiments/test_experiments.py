"""The experiments command on a reduced configuration: every result file and figure, and the
figures' data and the results table checked against the runs."""

from __future__ import annotations

import csv
import json
import struct
from pathlib import Path

import pytest

from smtplan.experiments.figures import timeline_from_json
from smtplan.experiments.runner import ExperimentConfig, run_experiments

ROOT = Path(__file__).resolve().parents[2]

FIGURES = [
    "fig1_network.png",
    "fig2_world.png",
    "fig3_trial1_timeline.png",
    "fig4_trial2_timeline.png",
    "timeline_screen-broken-hard.png",
    "timeline_screen-broken-soft.png",
    "timeline_norms-off.png",
    "weight_sweep.png",
    "study.png",
    "trial1.gif",
    "trial2.gif",
]


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", data[16:24])


def _gif_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:6] in (b"GIF87a", b"GIF89a"), path
    return struct.unpack("<HH", data[6:10])


@pytest.fixture(scope="module")
def experiment(tmp_path_factory: pytest.TempPathFactory) -> ExperimentConfig:
    out = tmp_path_factory.mktemp("exp")
    cfg = ExperimentConfig(
        ROOT,
        norms="hard",
        study_n=1,
        results=out / "results",
        figures=out / "figures",
        sweep=(2, 10),
        gif_step_ms=10000,
    )
    run_experiments(cfg, progress=None)
    return cfg


def test_every_result_file_and_figure_is_written(experiment: ExperimentConfig) -> None:
    res = experiment.results
    for name in ("runs.csv", "results.md", "study.csv", "study.json", "index.json"):
        assert (res / name).stat().st_size > 0, name
    runs = sorted(p.name for p in (res / "runs").glob("*.json"))
    assert "trial1-hospital-hard.json" in runs and "study-000-off.json" in runs
    sizes = {}
    for name in FIGURES:
        path = experiment.figures / name
        assert path.stat().st_size > 1000, name
        sizes[name] = _gif_size(path) if name.endswith(".gif") else _png_size(path)
    assert sizes["fig3_trial1_timeline.png"] == (1650, 840)  # 11 x 5.6 in at 150 dpi
    assert sizes["trial1.gif"] == (720, 640)  # 9 x 8 in at 80 dpi
    w, h = sizes["fig2_world.png"]
    assert w > 1000 and h > 300


def _record(cfg: ExperimentConfig, name: str) -> dict:
    return json.loads((cfg.results / "runs" / f"{name}.json").read_text())


def test_timeline_figures_are_drawn_from_the_right_networks(experiment: ExperimentConfig) -> None:
    t1 = timeline_from_json(_record(experiment, "trial1-hospital-hard")["timeline"])
    t2 = timeline_from_json(_record(experiment, "trial2-hospital-hard")["timeline"])
    assert "FollowMe" in t1.values("RobotInteraction")
    assert "DisplayFollowMe" not in t1.values("RobotInteraction")
    assert "DisplayFollowMe" in t2.values("RobotInteraction")
    assert "FollowMe" not in t2.values("RobotInteraction")
    assert t2.values("SocialContext") == ("Silent",) and t1.values("SocialContext") == (
        "NoContext",
    )


def test_the_results_table_agrees_with_the_runs(experiment: ExperimentConfig) -> None:
    md = (experiment.results / "results.md").read_text()
    paper_rows = [
        line for line in md.splitlines() if line.startswith("| 1 |") or line.startswith("| 2 |")
    ]
    assert len(paper_rows) == 4
    for line in paper_rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        trial, domain, norms = cells[0], cells[1], cells[2]
        rec = _record(experiment, f"trial{trial}-{domain.removesuffix('.ddl')}-{norms}")
        got = rec["interaction"].split("::")[1]
        assert cells[3].startswith(got)
        assert cells[3].endswith("(yes)") == (cells[4] == got)
        assert (cells[6] == "yes") == rec["success"]
        assert int(cells[8]) == rec["violations"]
    with (experiment.results / "runs.csv").open() as f:
        rows = {r["name"]: r for r in csv.DictReader(f)}
    for p in (experiment.results / "runs").glob("*.json"):
        rec = json.loads(p.read_text())
        row = rows[rec["trial"]["name"]]
        assert row["interaction"] == (rec["interaction"] or "")
        assert int(row["violations"]) == rec["violations"]
        assert row["dispatched"] == " ".join(rec["dispatched"])


def test_the_paper_outcomes_and_the_norms(experiment: ExperimentConfig) -> None:
    for n, behaviour in (
        (1, "RobotInteraction::FollowMe"),
        (2, "RobotInteraction::DisplayFollowMe"),
    ):
        for dom in ("hospital", "hospital-norms"):
            rec = _record(experiment, f"trial{n}-{dom}-hard")
            assert rec["dispatched"] == [
                "RobotMoveTo::Bedroom",
                behaviour,
                "EscortTo::School",
                "RobotInteraction::Welcome",
            ]
            assert rec["success"] and not rec["john_woken"] and rec["violations"] == 0
    off = _record(experiment, "norms-off")
    assert off["interaction"] == "RobotInteraction::FollowMe" and off["violations"] >= 1
    light, heavy = _record(experiment, "sweep-w2"), _record(experiment, "sweep-w10")
    assert light["interaction"] == "RobotInteraction::FollowMe"
    assert heavy["interaction"] == "RobotInteraction::DisplayFollowMe"
    assert heavy["violations"] == 0
