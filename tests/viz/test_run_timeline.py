"""The timelines of whole runs: ``smtplan run``'s own ``timeline.png`` is the experiments'
drawing (planned windows included), every segment and violation of trial 2 and of the office
floor is labelled readably, and the live view and the animations show a step planned but not
started where it can still start, after the move that is running."""

from __future__ import annotations

import io
import struct
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import pytest

import smtplan.viz.timeline as timeline_module
from smtplan.app.experiments.figures import timeline_from_json
from smtplan.app.experiments.trials import TrialSpec, run_trial
from smtplan.app.run import run_scenario
from smtplan.core.norms import NormMode
from smtplan.execution.records import RecordStatus
from smtplan.scenario.loader import load_scenario
from smtplan.viz.live import LiveView
from smtplan.viz.timeline import TimelineData, plot_timeline, timeline_from_run
from tests.viz.readable import assert_readable, labels, planned_windows

ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "experiments" / "trials"

pytestmark = pytest.mark.slow


def _run_drawn(tmp_path: Path, scenario: str, **kwargs: Any) -> tuple[TimelineData, Any, Any]:
    """Run a scenario with ``--out`` and keep what its timeline figure was drawn from."""
    drawn: list[tuple[TimelineData, Any]] = []
    real = timeline_module.plot_timeline

    def spy(data: TimelineData, ax: Any = None, path: Any = None, **kw: Any) -> Any:
        out = real(data, ax, path, **kw)
        drawn.append((data, out))
        return out

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(timeline_module, "plot_timeline", spy)
        result = run_scenario(
            load_scenario(TRIALS / scenario),
            tmp_path,
            sim=True,
            status_stream=io.StringIO(),
            **kwargs,
        )
    ((data, ax),) = drawn
    return data, ax, result


@pytest.mark.parametrize(
    ("scenario", "kwargs", "violations"),
    [
        ("trial2.toml", {}, 0),
        # trial 2 with the norms off, John sleeping through: the robot speaks next to him
        ("norms_off.toml", {"norms": NormMode.OFF, "sim_overrides": {"wake_probability": 0.0}}, 1),
        # the second world: the office floor, where the robot walks in on Anna's meeting
        ("office.toml", {"norms": NormMode.OFF}, 1),
    ],
)
def test_the_run_timeline_is_readable(
    tmp_path: Path, scenario: str, kwargs: dict[str, Any], violations: int
) -> None:
    data, ax, result = _run_drawn(tmp_path, scenario, **kwargs)
    # the same drawing as the experiments': the run's record, with its planned windows
    title = load_scenario(TRIALS / scenario).name
    assert data == timeline_from_run(result.executive.run_record(), title=title)
    planned_windows(data, ax)
    assert len(data.violations) == violations
    assert_readable(data, ax)
    if violations:
        assert any(d.row == "Violations" for d in labels(ax))
    for ext in ("png", "pdf", "svg"):
        assert (tmp_path / f"timeline.{ext}").stat().st_size > 1000, ext


def _pending_display(data: TimelineData) -> Any:
    (display,) = [b for b in data.bars if b.value == "DisplayFollowMe"]
    return display


def test_the_live_view_draws_a_step_not_started_after_the_running_move() -> None:
    views: list[LiveView] = []

    def make(world: Any, title: str) -> LiveView:
        views.append(LiveView(world, title, every=1, interactive=False))
        return views[-1]

    run_scenario(
        load_scenario(TRIALS / "trial2.toml"),
        None,
        sim=True,
        timeline=False,
        end=12_000,
        view=make,
        status_stream=io.StringIO(),
    )
    (view,) = views
    ax = view.ax_time
    # the move runs until now (12 s); the display, planned, is hatched from now on
    hatched = [p for p in ax.patches if p.get_hatch() == "//"]
    assert [round(p.get_x(), 3) for p in hatched] == [12.0]
    assert any(d.label == "DisplayFollowMe" for d in labels(ax))
    view.close()


def test_an_animation_frame_shows_the_interaction_planned_at_that_moment(tmp_path: Path) -> None:
    from smtplan.app.experiments.figures import animate_trial

    spec = TrialSpec(
        "trial2", "experiments/trials/trial2.toml", keep_trajectory=True, frame_ms=2000
    )
    record = run_trial(spec, ROOT)
    frames = {f["now"]: f for f in record["frames"]}
    assert set(range(0, 30_001, 2000)) <= set(frames)
    at12 = timeline_from_json(frames[12_000])
    display = _pending_display(at12)
    assert display.status is RecordStatus.PLANNED and display.start >= 12_000
    assert display.planned_at is not None and display.planned_at <= 2000
    ax = plot_timeline(at12)
    assert [p.get_x() for p in ax.patches if p.get_hatch() == "//"] == [display.start / 1000]
    assert_readable(at12, ax)
    # the final frame is the run's timeline
    assert record["frames"][-1] | {"title": ""} == record["timeline"] | {"title": ""}
    gif = animate_trial(record, tmp_path / "trial2.gif", step_ms=6000)
    assert gif.read_bytes()[:6] == b"GIF89a"
    for ext in ("png", "pdf", "svg"):
        assert (tmp_path / f"trial2.{ext}").stat().st_size > 1000
    # the still is as wide as every figure: 7 in at 150 dpi
    assert struct.unpack(">I", (tmp_path / "trial2.png").read_bytes()[16:20]) == (1050,)
