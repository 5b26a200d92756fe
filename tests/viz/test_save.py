"""Saving figures: three formats under one stem, the same bytes for the same drawing, the
caption beside the image; the README's table of figures made from the caption files."""

from __future__ import annotations

from pathlib import Path

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from smtplan.app.experiments.figures import readme_figures, update_readme_figures
from smtplan.viz.save import FORMATS, read_caption, save_figure


def _figure() -> Figure:
    fig = Figure(figsize=(3, 2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot([0, 1, 2], [2, 0, 1])
    ax.text(0.5, 0.5, "label")
    return fig


def test_every_format_under_one_stem_with_the_caption(tmp_path: Path) -> None:
    out = save_figure(_figure(), tmp_path / "fig9.png", caption="What it shows.\n")
    assert out == tmp_path / "fig9.png" and FORMATS == ("png", "pdf", "svg")
    heads = {"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}
    for fmt, head in heads.items():
        assert (tmp_path / f"fig9.{fmt}").read_bytes().startswith(head), fmt
    assert (tmp_path / "fig9.md").read_text() == "What it shows.\n"
    assert read_caption(out) == "What it shows."
    # a stem without an extension writes the same files
    assert save_figure(_figure(), tmp_path / "other") == tmp_path / "other.png"


def test_the_same_drawing_gives_the_same_bytes(tmp_path: Path) -> None:
    save_figure(_figure(), tmp_path / "a" / "f.png")
    save_figure(_figure(), tmp_path / "b" / "f.png")
    for fmt in FORMATS:
        a, b = (tmp_path / d / f"f.{fmt}" for d in ("a", "b"))
        assert a.read_bytes() == b.read_bytes(), fmt
    pdf = (tmp_path / "a" / "f.pdf").read_bytes()
    assert b"CreationDate" not in pdf and b"/Type3" not in pdf  # TrueType, as publishers ask
    assert b"<dc:date>" not in (tmp_path / "a" / "f.svg").read_bytes()


def test_the_readme_table_is_made_from_the_captions(tmp_path: Path) -> None:
    figures = tmp_path / "figures"
    first = save_figure(_figure(), figures / "fig1.png", caption="One | two.")
    second = save_figure(_figure(), figures / "plain.png")
    assert readme_figures([first, second], tmp_path).splitlines() == [
        "| figure | caption |",
        "|---|---|",
        "| ![](figures/fig1.png) | `figures/fig1.png`: One \\| two. |",
        "| ![](figures/plain.png) | `figures/plain.png`:  |",
    ]
    readme = tmp_path / "README.md"
    readme.write_text("# x\n\n<!-- figures:start -->\nold\n<!-- figures:end -->\n\nrest\n")
    update_readme_figures(readme, [first])
    text = readme.read_text()
    assert "old" not in text and "`figures/fig1.png`: One \\| two." in text
    assert text.endswith("<!-- figures:end -->\n\nrest\n")


@pytest.mark.parametrize("name", ["fig1_network", "fig3_trial1_timeline", "trial2"])
def test_the_committed_figures_exist_in_every_format_with_captions(name: str) -> None:
    figures = Path(__file__).resolve().parents[2] / "figures"
    for fmt in FORMATS:
        assert (figures / f"{name}.{fmt}").stat().st_size > 1000, fmt
    caption = read_caption(figures / f"{name}.png")
    assert caption is not None and len(caption) > 100
    readme = (figures.parent / "README.md").read_text()
    assert " ".join(caption.split()) in readme  # the README's table carries the caption
