"""The experiments command on a reduced configuration: every result file and figure, and the
figures' data (what each plot function was given) and the results table checked against the
runs.  One run of the experiments (about 15 s) serves every test here, so all are slow; the
runner's parts have fast tests of their own (``test_runner.py``)."""

from __future__ import annotations

import csv
import json
import struct
from pathlib import Path
from typing import Any

import pytest

import smtplan.app.experiments.figures as figures_module
import smtplan.viz.network as network_module
from smtplan.app.experiments.figures import timeline_from_json
from smtplan.app.experiments.runner import ExperimentConfig, run_experiments
from smtplan.app.paper import EXPECTED, INTERACTION
from smtplan.viz.network import NetworkData
from smtplan.viz.timeline import TimelineData

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow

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
    "study_paired.png",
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


#: what the plot functions were given in the run, by the name of the file they drew
DRAWN: dict[str, tuple[Any, Any]] = {}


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
    real_timeline, real_network = figures_module.plot_timeline, network_module.plot_network

    def spy_timeline(data: TimelineData, ax: Any = None, path: Any = None, **kw: Any) -> Any:
        drawn = real_timeline(data, ax, path, **kw)
        if path is not None:
            DRAWN[Path(path).name] = (data, drawn)
        return drawn

    def spy_network(data: NetworkData, ax: Any = None, path: Any = None, **kw: Any) -> Any:
        drawn = real_network(data, ax, path, **kw)
        DRAWN[Path(path).name] = (data, drawn)
        return drawn

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(figures_module, "plot_timeline", spy_timeline)
        mp.setattr(network_module, "plot_network", spy_network)
        run_experiments(cfg, progress=None)
    return cfg


def test_every_result_file_and_figure_is_written(experiment: ExperimentConfig) -> None:
    res = experiment.results
    for name in ("runs.csv", "results.md", "index.json", "timings.json"):
        assert (res / name).stat().st_size > 0, name
    for name in ("runs.csv", "summary.csv", "tests.csv", "table.md"):
        assert (res / "study" / name).stat().st_size > 0, name
    runs = sorted(p.name for p in (res / "runs").glob("*.json"))
    assert "trial1-hospital-hard.json" in runs and not any(r.startswith("study") for r in runs)
    with (res / "study" / "runs.csv").open() as f:
        assert [r["norms"] for r in csv.DictReader(f)] == ["hard", "soft", "off"]
    sizes = {}
    for name in FIGURES:
        path = experiment.figures / name
        assert path.stat().st_size > 1000, name
        sizes[name] = _gif_size(path) if name.endswith(".gif") else _png_size(path)
        # every figure also as vector graphics, and its caption beside it
        for ext in ("png", "pdf", "svg"):
            assert path.with_suffix(f".{ext}").stat().st_size > 1000, (name, ext)
        assert path.with_suffix(".md").read_text().strip(), name
    w, h = sizes["fig3_trial1_timeline.png"]
    assert w == 1050 and 600 < h < 900  # 7 in wide at 150 dpi: printable at 6.5 in
    assert sizes["fig1_network.png"][0] == 1050
    assert sizes["trial1.gif"] == (700, 720)  # 7 x 7.2 in at 100 dpi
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


def test_fig3_and_fig4_are_drawn_from_trial_1_and_trial_2(experiment: ExperimentConfig) -> None:
    fig3, _ = DRAWN["fig3_trial1_timeline.png"]
    fig4, _ = DRAWN["fig4_trial2_timeline.png"]
    # no title in the images: the captions, beside them, say which figure is which
    assert fig3.title == "" and fig4.title == ""
    fig3_md = (experiment.figures / "fig3_trial1_timeline.md").read_text()
    assert fig3_md.startswith("The paper's Figure 3: the time-lines of trial 1")
    # its sensor times are the simulated world's, and the caption says so
    school = next(b for b in fig3.on("ChildLocation") if b.value == "School")
    seconds = f"{school.start / 1000:.1f}".removesuffix(".0")
    assert f"School from {seconds} s" in fig3_md
    assert "School at 45 s" in fig3_md and "not the times the scenario file scripts" in fig3_md
    assert fig3.values("RobotInteraction") == ("FollowMe", "Welcome")
    assert fig4.values("RobotInteraction") == ("DisplayFollowMe", "Welcome")
    assert fig3.values("OtherChild") == ("None",) and fig4.values("OtherChild") == ("Sleeping",)
    # the very data stored in the runs' records
    for data, name in ((fig3, "trial1-hospital-hard"), (fig4, "trial2-hospital-hard")):
        stored = timeline_from_json(_record(experiment, name)["timeline"], data.title)
        assert data == stored


def test_planned_windows_are_recorded_and_drawn(experiment: ExperimentConfig) -> None:
    for name in ("fig3_trial1_timeline.png", "fig4_trial2_timeline.png"):
        data, ax = DRAWN[name]
        behaviours = [b for b in data.bars if b.role == "actuator"]
        assert behaviours
        for b in behaviours:
            assert b.planned_at is not None and b.planned_at <= b.start
            assert b.plan_start is not None and b.plan_start <= b.start
        # the interaction was planned at once, to start after the move; it started later
        first = data.on("RobotInteraction")[0]
        assert first.plan_start < first.start
        starts = {round(p.get_x(), 6) for p in ax.patches if p.get_zorder() == 1}
        assert {round(b.plan_start / 1000, 6) for b in behaviours} <= starts


def test_violations_have_their_real_times(experiment: ExperimentConfig) -> None:
    rec = _record(experiment, "norms-off")
    (v,) = rec["timeline"]["violations"]
    assert v["norm"] == "QuietNearSleepers" and v["activity"] == "RobotInteraction::FollowMe"
    assert v["end"] - v["start"] == rec["violation_ms"] > 0
    data = timeline_from_json(rec["timeline"])
    (follow,) = [b for b in data.bars if b.value == "FollowMe"]
    (silent,) = [b for b in data.bars if b.value == "Silent"]
    (bedroom,) = [b for b in data.bars if b.label == "ChildLocation::Bedroom"]
    for bar in (follow, silent, bedroom):  # inside the behaviour, the context and the scope
        assert bar.start <= v["start"] < v["end"] <= bar.end
    # drawn: the figure was given it, and shows it on the Violations row
    drawn, ax = DRAWN["timeline_norms-off.png"]
    assert [(s.start, s.end) for s in drawn.violations] == [(v["start"], v["end"])]
    assert any(t.get_text().startswith("QuietNearSleepers") for t in ax.texts)
    # the paper's trials under hard norms break none
    for name in ("trial1-hospital-hard", "trial2-hospital-hard"):
        assert _record(experiment, name)["timeline"]["violations"] == []


def test_failed_attempts_share_one_label(experiment: ExperimentConfig) -> None:
    for mode in ("hard", "soft"):
        data, ax = DRAWN[f"timeline_screen-broken-{mode}.png"]
        failed = [b for b in data.bars if b.status == "failed"]
        assert [b.value for b in failed] == ["DisplayFollowMe"] * 3
        labels = [t.get_text() for t in ax.texts if "DisplayFollowMe" in t.get_text()]
        assert len(labels) == 1 and "×3" in labels[0]


def test_fig1_caption_is_the_drawn_network(experiment: ExperimentConfig) -> None:
    data, ax = DRAWN["fig1_network.png"]
    assert data.title == "" and not ax.figure.texts  # the caption is beside the image
    caption = (experiment.figures / "fig1_network.md").read_text()
    assert "After(RobotInteraction::FollowMe, RobotMoveTo::Bedroom)" in caption
    assert "During(" not in caption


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
    for n in (1, 2):
        for dom in ("hospital", "hospital-norms"):
            rec = _record(experiment, f"trial{n}-{dom}-hard")
            assert rec["dispatched"] == list(EXPECTED[n])
            assert rec["interaction"] == INTERACTION[n]
            assert rec["success"] and not rec["john_woken"] and rec["violations"] == 0
    off = _record(experiment, "norms-off")
    assert off["interaction"] == "RobotInteraction::FollowMe" and off["violations"] >= 1
    light, heavy = _record(experiment, "sweep-w2"), _record(experiment, "sweep-w10")
    assert light["interaction"] == "RobotInteraction::FollowMe"
    assert heavy["interaction"] == "RobotInteraction::DisplayFollowMe"
    assert heavy["violations"] == 0


def test_what_varies_between_runs_is_in_timings_json_alone(
    experiment: ExperimentConfig, tmp_path: Path
) -> None:
    # the run-to-run variation (latencies, wall time) is in one small file...
    timings = json.loads((experiment.results / "timings.json").read_text())
    assert set(timings) == {"runs", "study", "seconds"}
    assert set(timings["runs"]["trial1-hospital-hard"]) == {
        "plan_ms_median",
        "plan_ms_p95",
        "wall_seconds",
    }
    for p in (experiment.results / "runs").glob("*.json"):
        assert not {"plan_ms_median", "plan_ms_p95", "wall_seconds"} & set(
            json.loads(p.read_text())
        )
    header = (experiment.results / "runs.csv").read_text().splitlines()[0]
    assert "plan_ms" not in header and "wall" not in header
    # ... and a second run of the same configuration writes every other file byte for byte
    again = ExperimentConfig(
        ROOT,
        norms="hard",
        study_n=1,
        results=tmp_path / "results",
        figures=tmp_path / "figures",
        sweep=(2, 10),
        gif_step_ms=10000,
        workers=1,
    )
    run_experiments(again, progress=None)
    for folder, other in ((experiment.results, again.results), (experiment.figures, again.figures)):
        mine = sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())
        theirs = sorted(p.relative_to(other) for p in other.rglob("*") if p.is_file())
        assert mine == theirs
        differ = [
            str(p)
            for p in mine
            if str(p) != "timings.json" and (folder / p).read_bytes() != (other / p).read_bytes()
        ]
        assert differ == []
