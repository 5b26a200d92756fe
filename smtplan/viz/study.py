"""The figures of a study: each cell's outcomes with their intervals, and the paired differences.

:func:`plot_study` draws four panels, one bar per cell: the success rate and the rate of runs
that woke someone (with Wilson intervals), the median time to success and the median violated
time (with bootstrap intervals).  :func:`plot_paired` draws, for each pair of norm modes
compared on the same situations, the distribution of the paired differences of the time to
success and of the violated time, with the Holm-corrected p-value of Wilcoxon's test.

Both take the numbers ready-made (:class:`StudyFigureData`: the study computes them) and only
draw.  Each figure is written as every figure is (:func:`smtplan.viz.save.save_figure`): PNG,
PDF and SVG with the same stem, metadata fixed so that the same data give the same files, and
a caption beside it when one is given; it is a page's width (7.2 in), its colours those of
:mod:`smtplan.viz.palette`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.viz.palette import MODE_COLOURS, MODE_OTHER
from smtplan.viz.save import FORMATS, save_figure

__all__ = ["CellBars", "Interval", "PairedDiffs", "StudyFigureData", "plot_paired", "plot_study"]

#: a page's width (in)
_WIDTH = 7.2


@dataclass(frozen=True)
class Interval:
    """An estimate and its interval (``value`` None: nothing to show)."""

    value: float | None
    low: float | None = None
    high: float | None = None


@dataclass(frozen=True)
class CellBars:
    """One cell: its name, its norm mode (for the colour) and its four estimates."""

    name: str
    mode: str | None
    success: Interval
    woken: Interval
    time_s: Interval
    violated_s: Interval


@dataclass(frozen=True)
class PairedDiffs:
    """The paired differences ``b - a`` of one outcome between two norm modes."""

    name: str
    outcome: str
    differences: tuple[float, ...]
    p_holm: float | None = None


@dataclass(frozen=True)
class StudyFigureData:
    """What the study's figures show."""

    title: str
    cells: tuple[CellBars, ...]
    paired: tuple[PairedDiffs, ...] = ()
    confidence: float = 0.95


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "smtplan"
    return plt


def _save(fig: Any, path: Path, caption: str | None) -> list[Path]:
    """Write ``fig`` in every format (and its caption); return the files, PNG first."""
    first = save_figure(fig, path, caption=caption)
    return [first.with_suffix(f".{fmt}") for fmt in FORMATS]


def _bars(ax: Any, cells: Sequence[CellBars], pick: str, scale: float, title: str) -> None:
    xs = list(range(len(cells)))
    values, lows, highs = [], [], []
    for c in cells:
        est: Interval = getattr(c, pick)
        v = est.value
        values.append(0.0 if v is None else v * scale)
        lows.append(0.0 if v is None or est.low is None else (v - est.low) * scale)
        highs.append(0.0 if v is None or est.high is None else (est.high - v) * scale)
    colours = [MODE_COLOURS.get(c.mode or "", MODE_OTHER) for c in cells]
    ax.bar(xs, values, color=colours, yerr=[lows, highs], capsize=3, ecolor="#333333")
    for x, c in zip(xs, cells, strict=True):
        if getattr(c, pick).value is None:
            ax.text(x, 0, "n/a", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(xs)
    ax.set_xticklabels(
        [c.name for c in cells],
        rotation=30 if len(cells) > 4 else 0,
        ha="right" if len(cells) > 4 else "center",
        fontsize=7,
    )
    ax.set_title(title, fontsize=9)
    ax.tick_params(axis="y", labelsize=7)


def plot_study(data: StudyFigureData, path: Path, caption: str | None = None) -> list[Path]:
    """Draw the cells' outcomes with their intervals; return the files written (PNG first)."""
    plt = _pyplot()
    pct = f"{100 * data.confidence:.0f} %"
    fig, grid = plt.subplots(2, 2, figsize=(_WIDTH, 5.6), dpi=150)
    axes = grid.ravel()
    _bars(axes[0], data.cells, "success", 100.0, f"success (%), Wilson {pct} CI")
    axes[0].set_ylim(0, 105)
    _bars(axes[1], data.cells, "time_s", 1.0, f"time to success (s, median),\nbootstrap {pct} CI")
    _bars(axes[2], data.cells, "woken", 100.0, f"someone woken (%), Wilson {pct} CI")
    axes[2].set_ylim(0, 105)
    _bars(axes[3], data.cells, "violated_s", 1.0, f"violated time (s, median),\nbootstrap {pct} CI")
    if data.title:
        fig.suptitle(data.title, fontsize=10)
    fig.tight_layout()
    written = _save(fig, path, caption)
    plt.close(fig)
    return written


def plot_paired(data: StudyFigureData, path: Path, caption: str | None = None) -> list[Path]:
    """Draw the paired differences between norm modes; return the files written (PNG first)."""
    plt = _pyplot()
    outcomes = list(dict.fromkeys(p.outcome for p in data.paired)) or ["(no paired runs)"]
    fig, axes = plt.subplots(1, len(outcomes), figsize=(_WIDTH, 3.6), dpi=150, squeeze=False)
    for ax, outcome in zip(axes[0], outcomes, strict=True):
        mine = [p for p in data.paired if p.outcome == outcome and p.differences]
        if mine:
            ax.boxplot([list(p.differences) for p in mine], showmeans=True)
            ax.set_xticks(range(1, len(mine) + 1))
            ax.set_xticklabels(
                [
                    p.name + ("" if p.p_holm is None else f"\np(Holm) = {p.p_holm:.3g}")
                    for p in mine
                ],
                fontsize=7,
            )
        else:
            ax.text(
                0.5,
                0.5,
                "no paired differences",
                ha="center",
                va="center",
                transform=ax.transAxes,
                fontsize=8,
            )
        ax.axhline(0, color="#999999", linewidth=0.8)
        ax.set_title(f"paired differences (b - a):\n{outcome}", fontsize=8)
        ax.tick_params(axis="y", labelsize=7)
    if data.title:
        fig.suptitle(data.title, fontsize=10)
    fig.tight_layout()
    written = _save(fig, path, caption)
    plt.close(fig)
    return written
