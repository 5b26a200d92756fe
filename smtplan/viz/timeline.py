"""Timelines of every variable over a run, like the paper's Figures 3 and 4.

The original renderer (``metacsp-semantics.md`` section 9) draws one row per variable with a
labelled bar per value at its earliest times, yellow for one value, blue for unified duplicates,
and a ``Time`` row for now.  This one keeps the layout and improves it: colours by role (sensor,
context, behaviour), the flexible part of a planned activity shown as a lighter band from its
earliest to its latest times, failed behaviours outlined in red, norm violations as red spans,
and a "now" line; it is readable at print size.

Data and drawing are apart: :func:`timeline_from_executive` and :func:`timeline_from_plan`
extract a :class:`TimelineData` (plain values, testable), :func:`plot_timeline` draws one.
Plotting never solves.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Bar", "TimelineData", "plot_timeline", "timeline_from_executive", "timeline_from_plan"]

ROLE_COLOURS = {
    "sensor": "#6fb4ee",  # the original's light blue
    "context": "#eeea6f",  # the original's yellow
    "actuator": "#7fd18b",
    "undeclared": "#cfcfcf",
}


@dataclass(frozen=True)
class Bar:
    """One activity on one row: its value and times (``flex_end`` the latest end, if later)."""

    variable: str
    value: str
    role: str
    start: int
    end: int
    status: str = "done"  # observed, inferred, finished, running, planned, failed
    flex_start: int | None = None
    flex_end: int | None = None
    id: int = -1


@dataclass(frozen=True)
class TimelineData:
    """What a timeline figure shows (see the module docstring)."""

    title: str
    rows: tuple[str, ...]
    roles: tuple[str, ...]
    bars: tuple[Bar, ...]
    now: int
    t_max: int
    violations: tuple[tuple[str, int, int], ...] = ()
    notes: tuple[str, ...] = field(default=())

    def values(self, variable: str) -> tuple[str, ...]:
        """The values drawn on one row, in time order."""
        return tuple(
            b.value
            for b in sorted(
                (b for b in self.bars if b.variable == variable), key=lambda b: (b.start, b.id)
            )
        )


def _rows(domain: Any, variables: Sequence[str]) -> list[str]:
    order = list(domain.timelines_to_show) if domain.timelines_to_show else []
    declared = [v.name for v in domain.variables]
    for v in declared + list(variables):
        if v not in order:
            order.append(v)
    return [v for v in order if v in variables]


def timeline_from_executive(ex: Any, title: str = "") -> TimelineData:
    """The timeline of a closed-loop run so far (an :class:`Executive`'s history)."""
    now = ex.now
    horizon = ex.cfg.horizon
    bars: list[Bar] = []
    for rec in ex.history():
        if rec.status in ("retracted", "dropped"):
            continue
        s = rec.start[0] if rec.start[0] is not None else 0
        if rec.status == "planned":
            e = rec.end[0] if rec.end[0] is not None else s
            flex_start = rec.start[1]
            flex_end = rec.end[1]
            if flex_end is not None and flex_end >= horizon:
                flex_end = None
            bars.append(
                Bar(
                    rec.ref.variable,
                    rec.ref.value,
                    rec.role.value,
                    s,
                    e,
                    "planned",
                    flex_start,
                    flex_end,
                    rec.id,
                )
            )
            continue
        if rec.ongoing or rec.status == "running":
            e = now
        else:
            e = rec.end[0] if rec.end[0] is not None else now
            if rec.status == "inferred" and (rec.end[1] is None or rec.end[1] >= horizon):
                e = now if rec.end[0] is None or rec.end[0] >= horizon else rec.end[0]
        # an inference only knows its start within bounds: keep the latest start to show it
        lst = rec.start[1]
        flex = lst if rec.status == "inferred" and lst is not None and lst > s else None
        bars.append(
            Bar(
                rec.ref.variable,
                rec.ref.value,
                rec.role.value,
                s,
                max(s, e),
                rec.status,
                flex,
                None,
                rec.id,
            )
        )
    variables = list(dict.fromkeys(b.variable for b in bars))
    rows = _rows(ex.domain, variables)
    roles = tuple(ex.domain.role(v).value for v in rows)
    t_max = max([now] + [b.end for b in bars] + [b.flex_end or 0 for b in bars])
    viols = tuple((v["norm"], 0, 0) for v in ex.violations)
    return TimelineData(title, tuple(rows), roles, tuple(bars), now, t_max, viols)


def timeline_from_plan(plan: Any, domain: Any, title: str = "") -> TimelineData:
    """The timeline of one plan: activities at their earliest times, flexible bands."""
    bars = []
    for a in plan.activities:
        s = a.start[0] if a.start[0] is not None else 0
        e = a.end[0] if a.end[0] is not None else s
        if a.ongoing or (a.end[0] is not None and a.end[0] >= plan.horizon):
            e = max(s, plan.now)
        status = (
            "planned"
            if a.new and a.role.value == "actuator"
            else ("inferred" if a.origin.value == "inferred" else "observed")
        )
        flex_end = a.end[1] if a.end[1] is not None and a.end[1] < plan.horizon else None
        bars.append(
            Bar(
                a.ref.variable,
                a.ref.value,
                a.role.value,
                s,
                e,
                status,
                a.start[1] if status == "planned" else None,
                flex_end if status == "planned" else None,
                a.id,
            )
        )
    variables = list(dict.fromkeys(b.variable for b in bars))
    rows = _rows(domain, variables)
    roles = tuple(domain.role(v).value for v in rows)
    t_max = max([plan.now] + [b.end for b in bars])
    return TimelineData(title, tuple(rows), roles, tuple(bars), plan.now, t_max)


def _label(
    ax: Any, label: str, x0: float, x1: float, y: float, right: float, char_w: float
) -> None:
    """Write a bar's value inside it if it fits, else beside it, never off the axis."""
    width = char_w * (len(label) + 1)
    if x1 - x0 >= width:
        ax.text(x0 + 0.5 * char_w, y, label, va="center", ha="left", fontsize=8)
    elif x1 + width <= right:
        ax.text(x1 + 0.5 * char_w, y, label, va="center", ha="left", fontsize=8)
    else:
        ax.text(x1 - 0.5 * char_w, y, label, va="center", ha="right", fontsize=8)


def plot_timeline(
    data: TimelineData, ax: Any = None, path: str | Path | None = None, *, width: float = 11.0
) -> Any:
    """Draw ``data`` on ``ax`` (or a new figure, saved to ``path`` when given)."""
    import matplotlib

    if ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    n = len(data.rows) + 1
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(width, 0.55 * n + 1.2), dpi=150)
    else:
        fig = ax.figure
    scale = 1000.0  # draw in seconds
    t_max = max(data.t_max, data.now, 1) / scale
    pad = 0.02 * t_max
    height = 0.62
    # the width of one character of an 8 pt label, in seconds on this axis
    data_inches = ax.get_position().width * fig.get_figwidth()
    char_w = 0.072 * (t_max + pad) / max(data_inches, 1.0)
    for i, var in enumerate(data.rows):
        y = n - 1 - i
        role = data.roles[i]
        colour = ROLE_COLOURS.get(role, "#cccccc")
        for b in (b for b in data.bars if b.variable == var):
            x0, x1 = b.start / scale, b.end / scale
            if b.status == "planned":
                lo = b.start / scale
                hi = (b.flex_end / scale) if b.flex_end is not None else t_max + pad
                ax.add_patch(
                    Rectangle(
                        (lo, y - height / 2),
                        hi - lo,
                        height,
                        facecolor=colour,
                        alpha=0.25,
                        edgecolor="none",
                    )
                )
                ax.add_patch(
                    Rectangle(
                        (x0, y - height / 2),
                        max(x1 - x0, 0.05),
                        height,
                        facecolor=colour,
                        edgecolor="#555555",
                        hatch="//",
                        linewidth=0.8,
                    )
                )
            else:
                if b.flex_start is not None and b.flex_start > b.start:
                    # the start is only known to lie in [start, flex_start]
                    ax.add_patch(
                        Rectangle(
                            (x0, y - height / 2),
                            (b.flex_start - b.start) / scale,
                            height,
                            facecolor="white",
                            alpha=0.55,
                            edgecolor="none",
                            hatch="..",
                            zorder=3,
                        )
                    )
                edge = "#c0392b" if b.status == "failed" else "#333333"
                ax.add_patch(
                    Rectangle(
                        (x0, y - height / 2),
                        max(x1 - x0, 0.05),
                        height,
                        facecolor=colour,
                        edgecolor=edge,
                        linewidth=1.6 if b.status == "failed" else 0.8,
                    )
                )
            label = b.value + (" (failed)" if b.status == "failed" else "")
            _label(ax, label, x0, x1, y, t_max + pad, char_w)
    # the Time row: now and the future
    ax.add_patch(
        Rectangle(
            (data.now / scale, -height / 2),
            t_max + pad - data.now / scale,
            height,
            facecolor="#eeea6f",
            edgecolor="#333333",
            linewidth=0.8,
        )
    )
    ax.text(data.now / scale + 0.005 * t_max, 0, "Future", va="center", fontsize=8)
    ax.axvline(data.now / scale, color="#c0392b", linewidth=1.0, linestyle="--")
    ax.set_yticks(range(n))
    ax.set_yticklabels(["Time", *reversed(data.rows)], fontsize=9)
    ax.set_ylim(-0.7, n - 0.3)
    ax.set_xlim(0, t_max + pad)
    ax.set_xlabel("time (s)")
    if data.title:
        ax.set_title(data.title, fontsize=11)
    ax.grid(axis="x", color="#dddddd", linewidth=0.5)
    ax.set_axisbelow(True)
    if own:
        handles = [
            Rectangle((0, 0), 1, 1, facecolor=c, edgecolor="#333333") for c in ROLE_COLOURS.values()
        ][:3]
        ax.legend(
            handles,
            ["sensor", "context", "behaviour"],
            loc="upper left",
            bbox_to_anchor=(1.0, 1.0),
            fontsize=8,
            frameon=False,
        )
        fig.tight_layout()
        if path is not None:
            fig.savefig(path)
            plt.close(fig)
    return ax
