"""The figures as a journal takes them: every label readable (inside the axes, on its side of
now, no two overlapping) on the paper's figures as committed and on busy generated timelines;
the same drawing gives the same bytes in every format; the PDF embeds its fonts; the text is
no smaller than 7 pt at the printed width (at most 7.2 in, a two-column page)."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import pytest
from matplotlib.figure import Figure

from smtplan.app.experiments import figures as F
from smtplan.sim.worldfile import load_world_config
from smtplan.viz.save import FORMATS
from smtplan.viz.timeline import plot_timeline
from smtplan.viz.worldmap import render_world
from tests.viz.busy import busy_timeline
from tests.viz.readable import assert_readable

ROOT = Path(__file__).resolve().parents[2]
#: the widest a figure may be printed (a two-column page) and the smallest text then
MAX_WIDTH_IN, MIN_PT = 7.2, 7.0
#: the runs the paper's figures (and those beyond it) are drawn from
PAPER_RUNS = (
    "trial1-hospital-hard",  # Figures 2 and 3
    "trial2-hospital-hard",  # Figure 4
    "screen-broken-soft",
    "norms-off",
)


@pytest.fixture(scope="module")
def records() -> dict[str, dict[str, Any]]:
    """The runs as ``smtplan experiments`` makes them (its catalogue's specifications)."""
    from smtplan.app.experiments.runner import ExperimentConfig, catalogue
    from smtplan.app.experiments.trials import run_trial

    specs = {s.name: s for s in catalogue(ExperimentConfig(ROOT))}
    return {name: run_trial(replace(specs[name], frame_ms=0), ROOT) for name in PAPER_RUNS}


def _saved(monkeypatch: pytest.MonkeyPatch) -> list[Figure]:
    """Collect the figures as they are saved."""
    figures: list[Figure] = []
    real = Figure.savefig

    def spy(self: Figure, *args: Any, **kwargs: Any) -> Any:
        if self not in figures:
            figures.append(self)
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", spy)
    return figures


def _texts(fig: Figure) -> list[Any]:
    return [
        t
        for t in fig.findobj(matplotlib.text.Text)
        if t.get_visible() and t.get_text().strip() and t.figure is fig
    ]


def assert_no_text_overlaps(fig: Figure) -> None:
    """No two texts drawn in the axes (labels, names, boxed nodes) overlap."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = []
    for ax in fig.axes:
        for t in ax.texts:
            if not t.get_visible() or not t.get_text().strip():
                continue
            patch = t.get_bbox_patch()
            box = (patch or t).get_window_extent(renderer)
            boxes.append((t.get_text().replace("\n", " / "), box))
    assert boxes
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1 :]:
            assert not ba.overlaps(bb), (a, b)


def assert_printable(fig: Figure) -> None:
    assert fig.get_figwidth() <= MAX_WIDTH_IN
    small = [(t.get_text(), t.get_fontsize()) for t in _texts(fig) if t.get_fontsize() < MIN_PT]
    assert not small


@pytest.mark.slow
@pytest.mark.parametrize("run", PAPER_RUNS)
def test_the_paper_timelines_are_readable(run: str, records: dict[str, Any]) -> None:
    data = F.timeline_from_json(records[run]["timeline"], "")
    ax = plot_timeline(data)
    assert_readable(data, ax)
    assert_printable(ax.figure)


@pytest.mark.parametrize("seed", [0])
def test_a_busy_timeline_is_readable(seed: int) -> None:
    data = busy_timeline(seed)
    ax = plot_timeline(data)
    assert_readable(data, ax)
    assert_printable(ax.figure)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(1, 7))
def test_busy_timelines_are_readable(seed: int) -> None:
    data = busy_timeline(seed, rows=6 + seed % 6)
    ax = plot_timeline(data)
    assert_readable(data, ax)


def test_a_label_with_no_room_at_all_is_named_in_the_key() -> None:
    """Readings so short and close that not even one number fits by them: their labels are in
    the key with their row and time (never dropped)."""
    from dataclasses import replace

    base = busy_timeline(0, rows=3)
    bars = [b for b in base.bars if b.variable != base.rows[0]]
    burst = [
        replace(base.bars[0], value=f"V{k}", start=1000 + 40 * k, end=1040 + 40 * k, id=900 + k)
        for k in range(60)
    ]
    filler = replace(base.bars[0], value="Long", start=3400, end=base.now, id=999)
    data = replace(base, bars=(*bars, *burst, filler))
    ax = plot_timeline(data)
    assert_readable(data, ax)


@pytest.mark.slow
def test_the_world_figures_have_no_overlapping_names(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, records: dict[str, Any]
) -> None:
    saved = _saved(monkeypatch)
    F.world_figure(records["trial1-hospital-hard"], tmp_path / "fig2.png", "caption")
    render_world(tmp_path / "office.png", load_world_config(ROOT / "domains/office_world.toml"))
    assert len(saved) == 2
    for fig in saved:
        assert_no_text_overlaps(fig)
        assert_printable(fig)


@pytest.mark.slow
def test_figure_1_has_no_overlapping_labels(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    saved = _saved(monkeypatch)
    F.figure1(ROOT, "experiments/trials/trial1.toml", tmp_path / "fig1.png")
    (fig,) = saved
    assert_no_text_overlaps(fig)
    assert_printable(fig)


def _sweep_run(weight: int, speaks: bool) -> dict[str, Any]:
    """A run of the weight sweep as its record stores it (the fields the figure reads)."""
    return {
        "trial": {"weights": {"QuietNearSleepers": weight}, "scenario": "t.toml", "domain": "d"},
        "interaction": f"RobotInteraction::{'FollowMe' if speaks else 'DisplayFollowMe'}",
        "violation_weight": weight if speaks else 0,
        "behaviour_cost": 0 if speaks else 3,
    }


def test_the_weight_sweep_is_printable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    saved = _saved(monkeypatch)
    records = [_sweep_run(w, w < 3) for w in (0, 1, 2, 3, 4, 5, 6, 8, 10)]
    F.plot_weight_sweep(records, tmp_path / "sweep.png", F.weight_sweep_caption(records))
    (fig,) = saved
    assert_no_text_overlaps(fig)
    assert_printable(fig)


def test_a_timeline_gives_the_same_bytes_twice_and_embeds_its_fonts(tmp_path: Path) -> None:
    for run in ("a", "b"):
        plot_timeline(busy_timeline(3, rows=5), path=tmp_path / run / "fig.png", caption="c")
    for fmt in FORMATS:
        a, b = ((tmp_path / run / f"fig.{fmt}").read_bytes() for run in ("a", "b"))
        assert a == b, fmt
    pdf = (tmp_path / "a" / "fig.pdf").read_bytes()
    # TrueType fonts, embedded (FontFile2), no Type 3 bitmaps, no creation date
    assert b"/FontFile2" in pdf and b"/Type3" not in pdf and b"/CreationDate" not in pdf
    fonts = set(re.findall(rb"/BaseFont /([A-Za-z0-9+-]+)", pdf))
    assert fonts and all(b"DejaVu" in f for f in fonts), fonts
    svg = (tmp_path / "a" / "fig.svg").read_text()
    # the text is drawn as outlines: the figure looks the same without its fonts
    assert "<text" not in svg and "<dc:date>" not in svg
