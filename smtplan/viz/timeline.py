"""Timelines of every variable over a run, like the paper's Figures 3 and 4.

The original meta-CSP renderer draws one row per variable with a
labelled bar per value at its earliest times, yellow for one value, blue for unified duplicates,
and a ``Time`` row for now.  This one keeps the layout and improves it:

* colours by role (sensor, inferred context, robot behaviour);
* flexible bounds: behind each behaviour a light band from its earliest start to its latest
  end as they were when the step was first planned (a dark tick marks the earliest start, a
  ``>`` at the right edge a latest end beyond the axis); an inference whose start is only
  known within bounds has a dotted band over that part of its bar;
* steps planned but not started hatched, failed behaviours outlined in red (consecutive failed
  attempts of one value share one label, ``DisplayFollowMe ×3 (failed)``);
* norm violations, at the times they happened, on a ``Violations`` row and hatched in red over
  the behaviour that broke the norm;
* a ``now`` line and a ``Time`` row (past grey, future yellow);
* readable at print size: 7 in wide, 9 pt text, labels placed where they fit and never on top
  of each other, a legend for every style.

Data and drawing are apart: :func:`timeline_from_run` (a run's
:class:`~smtplan.execution.runrecord.RunRecord`: the windows and violation times the executive
recorded as they happened) and :func:`timeline_from_plan` (one plan) extract a
:class:`TimelineData` (plain values, testable), :func:`plot_timeline` draws one.  Plotting
never solves and never re-derives a rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from smtplan.core.norms import NormMode, number_json
from smtplan.core.refs import Role
from smtplan.ddl.model import Domain
from smtplan.execution.records import PlannedWindow, RecordStatus
from smtplan.execution.runrecord import RunRecord, shown_timelines
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Origin
from smtplan.planning.violations import Violation

__all__ = [
    "Bar",
    "NormSpan",
    "PlannedWindow",
    "TimelineData",
    "plot_timeline",
    "timeline_from_plan",
    "timeline_from_run",
]

ROLE_COLOURS: dict[Role, str] = {
    Role.SENSOR: "#6fb4ee",  # the original's light blue
    Role.CONTEXT: "#eeea6f",  # the original's yellow
    Role.ACTUATOR: "#7fd18b",
    Role.UNDECLARED: "#cfcfcf",
}
#: darker shades of the role colours, for the ticks and arrows of planned windows
ROLE_EDGES: dict[Role, str] = {
    Role.SENSOR: "#2f6fa8",
    Role.CONTEXT: "#9a9620",
    Role.ACTUATOR: "#2e7d3a",
    Role.UNDECLARED: "#777777",
}
#: light tints of the role colours, opaque so that overlapping planned windows do not darken
ROLE_TINTS: dict[Role, str] = {
    Role.SENSOR: "#dcecfa",
    Role.CONTEXT: "#f8f7d4",
    Role.ACTUATOR: "#d9f1dc",
    Role.UNDECLARED: "#eeeeee",
}
FAILED = "#c0392b"
VIOLATION = "#e74c3c"
NOW = "#2c3e50"
FONT = 9.0
VIOLATIONS_ROW = "Violations"


@dataclass(frozen=True)
class Bar:
    """One activity on one row: its value, times and, for a behaviour, its planned window.

    ``flex_start`` is the latest start when later than ``start`` (an inference's start is only
    known within bounds; a planned step's start is flexible); ``flex_end`` a planned step's
    latest end.  ``planned_at`` is when the step was first planned and ``plan_start``,
    ``plan_end``, ``plan_latest_end`` its earliest start, earliest end and latest end then
    (``plan_latest_end`` None: unbounded).  ``role`` and ``status`` may be given by their
    names (as a run's JSON stores them).
    """

    variable: str
    value: str
    role: Role
    start: int
    end: int
    status: RecordStatus = RecordStatus.FINISHED
    flex_start: int | None = None
    flex_end: int | None = None
    id: int = -1
    planned_at: int | None = None
    plan_start: int | None = None
    plan_end: int | None = None
    plan_latest_end: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "role", Role(self.role))
        object.__setattr__(self, "status", RecordStatus(self.status))

    @property
    def label(self) -> str:
        return f"{self.variable}::{self.value}"


@dataclass(frozen=True)
class NormSpan:
    """A norm violation as it happened: which norm, which behaviour, from when to when (ms),
    the norm's weight and the run's norm mode (the weight is paid under soft norms)."""

    norm: str
    activity: str
    start: int
    end: int
    weight: int | float | None = None
    mode: NormMode | None = None

    def __post_init__(self) -> None:
        if self.mode is not None:
            object.__setattr__(self, "mode", NormMode(self.mode))

    @classmethod
    def of(cls, v: Violation) -> NormSpan:
        """The drawing of a recorded violation (on the row of the behaviour that broke it)."""
        weight = number_json(v.weight)
        return cls(v.norm, v.labels[0] if v.labels else "", v.start, v.end, weight, v.mode)


@dataclass(frozen=True)
class TimelineData:
    """What a timeline figure shows (see the module docstring)."""

    title: str
    rows: tuple[str, ...]
    roles: tuple[Role, ...]
    bars: tuple[Bar, ...]
    now: int
    t_max: int
    violations: tuple[NormSpan, ...] = ()
    notes: tuple[str, ...] = field(default=())
    horizon: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "roles", tuple(Role(r) for r in self.roles))

    def values(self, variable: str) -> tuple[str, ...]:
        """The values drawn on one row, in time order."""
        return tuple(b.value for b in self.on(variable))

    def on(self, variable: str) -> tuple[Bar, ...]:
        """The bars of one row, in time order."""
        return tuple(
            sorted((b for b in self.bars if b.variable == variable), key=lambda b: (b.start, b.id))
        )


# -- extraction -----------------------------------------------------------------------------------

_S = RecordStatus


def _rows(
    timelines: Sequence[tuple[str, Role]], variables: Sequence[str]
) -> tuple[tuple[str, ...], tuple[Role, ...]]:
    """The rows to draw (the variables with bars, in the domain's order of its timelines, then
    the others in order of appearance) and their roles."""
    role = dict(timelines)
    order = [v for v, _ in timelines] + [v for v in variables if v not in role]
    present = set(variables)
    rows = tuple(v for v in order if v in present)
    return rows, tuple(role.get(v, Role.UNDECLARED) for v in rows)


def _windowed(bar: Bar, w: PlannedWindow | None) -> Bar:
    if w is None:
        return bar
    return replace(
        bar,
        planned_at=w.planned_at,
        plan_start=w.start,
        plan_end=w.end,
        plan_latest_end=w.latest_end,
    )


def timeline_from_run(record: RunRecord, title: str = "") -> TimelineData:
    """The timeline of a closed-loop run so far: every recorded activity at its known times,
    behaviours with their windows when first planned, the violations at their times."""
    now, horizon = record.now, record.horizon
    bars: list[Bar] = []
    for rec in record.activities:
        if rec.status is _S.RETRACTED:
            continue
        s = rec.start[0] if rec.start[0] is not None else 0
        if rec.status is _S.PLANNED:
            e = rec.end[0] if rec.end[0] is not None else s
            flex_end = rec.end[1]
            if flex_end is not None and flex_end >= horizon:
                flex_end = None
            bar = Bar(
                rec.ref.variable,
                rec.ref.value,
                rec.role,
                s,
                e,
                _S.PLANNED,
                rec.start[1],
                flex_end,
                rec.id,
            )
            bars.append(_windowed(bar, rec.window))
            continue
        if rec.ongoing or rec.status is _S.RUNNING:
            e = now
        else:
            e = rec.end[0] if rec.end[0] is not None else now
            if rec.status is _S.INFERRED and (rec.end[1] is None or rec.end[1] >= horizon):
                e = now if rec.end[0] is None or rec.end[0] >= horizon else rec.end[0]
        # an inference only knows its start within bounds: keep the latest start to show it
        lst = rec.start[1]
        flex = lst if rec.status is _S.INFERRED and lst is not None and lst > s else None
        bar = Bar(
            rec.ref.variable,
            rec.ref.value,
            rec.role,
            s,
            max(s, e),
            rec.status,
            flex,
            None,
            rec.id,
        )
        bars.append(_windowed(bar, rec.window))
    rows, roles = _rows(record.timelines, list(dict.fromkeys(b.variable for b in bars)))
    # the axis covers what happened and the earliest schedule of what is planned; latest
    # ends (often the horizon) run off its right edge
    t_max = max([now] + [b.end for b in bars])
    viols = tuple(NormSpan.of(v) for v in record.violations)
    return TimelineData(title, rows, roles, tuple(bars), now, t_max, viols, horizon=horizon)


def timeline_from_plan(plan: Plan, domain: Domain, title: str = "") -> TimelineData:
    """The timeline of one plan: activities at their earliest times, planned windows."""
    bars = []
    for a in plan.activities:
        s = a.start[0] if a.start[0] is not None else 0
        e = a.end[0] if a.end[0] is not None else s
        if a.ongoing or (a.end[0] is not None and a.end[0] >= plan.horizon):
            e = max(s, plan.now)
        planned = a.new and a.role is Role.ACTUATOR
        status = (
            _S.PLANNED if planned else (_S.INFERRED if a.origin is Origin.INFERRED else _S.OBSERVED)
        )
        flex_end = a.end[1] if a.end[1] is not None and a.end[1] < plan.horizon else None
        bar = Bar(
            a.ref.variable,
            a.ref.value,
            a.role,
            s,
            e,
            status,
            a.start[1] if planned else None,
            flex_end if planned else None,
            a.id,
        )
        if planned:
            bar = _windowed(bar, PlannedWindow(plan.now, s, a.end[0], a.end[1]))
        bars.append(bar)
    rows, roles = _rows(shown_timelines(domain), list(dict.fromkeys(b.variable for b in bars)))
    t_max = max([plan.now] + [b.end for b in bars])
    return TimelineData(title, rows, roles, tuple(bars), plan.now, t_max, horizon=plan.horizon)


# -- drawing --------------------------------------------------------------------------------------


@dataclass
class _Label:
    text: str
    x0: float  # the extent of what it labels
    x1: float
    inner: float  # where a label inside may start (after an uncertainty band)
    colour: str = "black"
    inside_only: bool = False
    #: shorter texts to try when ``text`` fits nowhere
    shorter: tuple[str, ...] = ()


def _groups(bars: Sequence[Bar], scale: float) -> list[_Label]:
    """One label per bar, but one for each run of consecutive failed attempts of one value."""
    out: list[_Label] = []
    run: list[Bar] = []

    def flush() -> None:
        if not run:
            return
        n, value = len(run), run[0].value
        times = f" ×{n}" if n > 1 else ""
        out.append(
            _Label(
                f"{value}{times} (failed)",
                run[0].start / scale,
                run[-1].end / scale,
                run[0].start / scale,
                FAILED,
                shorter=(f"{value}{times}",),
            )
        )
        run.clear()

    for b in bars:
        if b.status is _S.FAILED:
            if run and run[-1].value != b.value:
                flush()
            run.append(b)
            continue
        flush()
        inner = b.start
        if b.flex_start is not None and b.flex_start > b.start and b.status is not _S.PLANNED:
            inner = b.flex_start
        out.append(_Label(b.value, b.start / scale, b.end / scale, inner / scale))
    flush()
    return out


class _Placer:
    """Puts labels inside their bar, else right of it, else left of it, only where they touch
    no other bar of the row and no other label; a label that fits nowhere is left out."""

    def __init__(self, ax: Any, xmax: float) -> None:
        from matplotlib import patheffects
        from matplotlib.font_manager import FontProperties

        self.ax = ax
        self.xmax = xmax
        self.renderer = _renderer(ax.figure)
        x0, x1 = ax.transData.transform([(0.0, 0.0), (1.0, 0.0)])[:, 0]
        self.px_per_unit = max(x1 - x0, 1e-9)
        self.font = FontProperties(size=FONT)
        self.pad = self.width("n") * 0.6
        self.skipped: list[str] = []
        # a thin white halo keeps a label readable where the now line or a tick crosses it
        self.halo = [patheffects.withStroke(linewidth=2.2, foreground="white")]

    def width(self, text: str) -> float:
        w, _, _ = self.renderer.get_text_width_height_descent(text, self.font, ismath=False)
        return w / self.px_per_unit

    def place(
        self, y: float, labels: Sequence[_Label], obstacles: Sequence[tuple[float, float]]
    ) -> None:
        taken: list[tuple[float, float]] = []
        for lab in labels:
            spot, text = None, lab.text
            for text in (lab.text, *lab.shorter):
                spot = self._spot(lab, self.width(text), obstacles, taken)
                if spot is not None:
                    break
            if spot is None:
                self.skipped.append(lab.text)
                continue
            taken.append(spot)
            inside = lab.x0 <= spot[0] and spot[1] <= lab.x1
            self.ax.text(
                spot[0],
                y,
                text,
                va="center",
                ha="left",
                fontsize=FONT,
                color=lab.colour,
                zorder=6,
                path_effects=None if inside else self.halo,
            )

    def _spot(
        self,
        lab: _Label,
        w: float,
        obstacles: Sequence[tuple[float, float]],
        taken: Sequence[tuple[float, float]],
    ) -> tuple[float, float] | None:
        pad = self.pad

        def free(a: float, b: float) -> bool:
            if a < 0 or b > self.xmax:
                return False
            for o0, o1 in obstacles:
                # the bars it labels may be under it; no other bar
                outside = o1 <= lab.x0 + 1e-9 or o0 >= lab.x1 - 1e-9
                if outside and a < o1 and o0 < b:
                    return False
            return all(not (a < t1 + pad and t0 - pad < b) for t0, t1 in taken)

        spots = []
        if lab.x1 - lab.inner >= w + 2 * pad:
            spots.append((lab.inner + pad, lab.inner + pad + w))
        if not lab.inside_only:
            spots.append((lab.x1 + pad, lab.x1 + pad + w))
            spots.append((lab.x0 - pad - w, lab.x0 - pad))
        return next((sp for sp in spots if free(*sp)), None)


def _renderer(fig: Any) -> Any:
    """A renderer to measure text with before anything is drawn (Agg canvases have one)."""
    get = getattr(fig.canvas, "get_renderer", None)
    return get() if get is not None else fig._get_renderer()


def _violation_labels(violations: Sequence[NormSpan], scale: float) -> list[_Label]:
    out = []
    for v in sorted(violations, key=lambda v: v.start):
        paid = f", cost {v.weight}" if v.weight is not None and v.mode is NormMode.SOFT else ""
        text = f"{v.norm} ({fmt_seconds(v.end - v.start)} s{paid})"
        out.append(_Label(text, v.start / scale, v.end / scale, v.start / scale, "#7b1d12"))
    return out


def _xmax(ax: Any, data: TimelineData, scale: float) -> float:
    """The right end of the axis: a little after the last time, and far enough for the label
    of each row's last bar to fit inside it or right of it (labels beside a bar that ends at
    now are written in the future part of the axis)."""
    from matplotlib.font_manager import FontProperties

    t_end = max(data.t_max, data.now, 1) / scale
    renderer = _renderer(ax.figure)
    axis_px = max(ax.get_window_extent(renderer).width, 1.0)
    font = FontProperties(size=FONT)

    def px(text: str) -> float:
        return renderer.get_text_width_height_descent(text, font, ismath=False)[0]

    pad = 1.2 * px("n")
    lasts = [_groups(data.on(var), scale)[-1:] for var in data.rows]
    lasts.append(_violation_labels(data.violations, scale)[-1:])
    xmax = 1.05 * t_end
    for _ in range(3):
        need = 1.05 * t_end
        for lab in (labs[0] for labs in lasts if labs):
            w = px(lab.text) + pad
            if (lab.x1 - lab.inner) * axis_px / xmax >= w:
                continue  # it fits inside
            need = max(need, lab.x1 / max(1.0 - w / axis_px, 0.5))
        xmax = min(need, 1.5 * t_end)
    return xmax


def fmt_seconds(ms: int | None) -> str:
    """Milliseconds as readable seconds: one decimal under 10 s, whole seconds above."""
    if ms is None:
        return "∞"
    s = ms / 1000
    return f"{s:.1f}".removesuffix(".0") if abs(s) < 10 else f"{s:.0f}"


def plot_timeline(
    data: TimelineData, ax: Any = None, path: str | Path | None = None, *, width: float = 7.0
) -> Any:
    """Draw ``data`` on ``ax`` (or a new figure ``width`` inches wide, saved to ``path``)."""
    import matplotlib

    if ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    rows = [*data.rows, VIOLATIONS_ROW]
    n = len(rows) + 1  # and the Time row
    own = ax is None
    if own:
        # fixed margins in inches, so that labels can be measured before saving
        row_in, left_in, right_in = 0.34, 1.3, 0.2
        top_in = 0.42 if data.title else 0.15
        axis_in, legend_in = 0.45, 0.78
        fig_h = top_in + n * row_in + axis_in + legend_in
        fig = plt.figure(figsize=(width, fig_h), dpi=150)
        ax = fig.add_axes(
            (
                left_in / width,
                (axis_in + legend_in) / fig_h,
                1 - (left_in + right_in) / width,
                n * row_in / fig_h,
            )
        )
    else:
        fig = ax.figure
    scale = 1000.0  # draw in seconds
    xmax = _xmax(ax, data, scale)
    height = 0.62
    ax.set_xlim(0, xmax)
    ax.set_ylim(-0.6, n - 0.4)
    ax.set_yticks(range(n))
    ax.set_yticklabels(["Time", *reversed(rows)], fontsize=FONT)
    ax.tick_params(axis="x", labelsize=FONT)
    ax.set_xlabel("time (s)", fontsize=FONT)
    if data.title:
        ax.set_title(data.title, fontsize=10)
    ax.grid(axis="x", color="#dddddd", linewidth=0.5)
    ax.set_axisbelow(True)
    placer = _Placer(ax, xmax)
    span_of: dict[str, list[Bar]] = {}  # a behaviour's label -> its bars, to hatch violations
    for i, var in enumerate(data.rows):
        y = n - 1 - i
        role = data.roles[i]
        colour = ROLE_COLOURS[role]
        dark = ROLE_EDGES[role]
        bars = data.on(var)
        for b in bars:
            span_of.setdefault(b.label, []).append(b)
            if b.planned_at is not None and b.plan_start is not None:
                _window(ax, b, y, height, xmax, ROLE_TINTS[role], dark, scale)
        for b in bars:
            x0, x1 = b.start / scale, b.end / scale
            w = max(x1 - x0, 0.002 * xmax)
            if b.status is _S.PLANNED:
                ax.add_patch(
                    Rectangle(
                        (x0, y - height / 2),
                        w,
                        height,
                        facecolor=colour,
                        edgecolor="#555555",
                        hatch="//",
                        linewidth=0.8,
                        zorder=2,
                    )
                )
                continue
            failed = b.status is _S.FAILED
            ax.add_patch(
                Rectangle(
                    (x0, y - height / 2),
                    w,
                    height,
                    facecolor=colour,
                    edgecolor=FAILED if failed else "#333333",
                    linewidth=1.6 if failed else 0.7,
                    zorder=2,
                )
            )
            if b.flex_start is not None and b.flex_start > b.start:
                # the start is only known to lie in [start, flex_start]
                ax.add_patch(
                    Rectangle(
                        (x0, y - height / 2),
                        (b.flex_start - b.start) / scale,
                        height,
                        facecolor="white",
                        alpha=0.55,
                        edgecolor="#333333",
                        hatch="..",
                        linewidth=0.0,
                        zorder=3,
                    )
                )
        placer.place(y, _groups(bars, scale), [(b.start / scale, b.end / scale) for b in bars])
    # the violations: their own row, and hatched over the behaviour that broke the norm
    yv = 1
    for v in data.violations:
        x0, x1 = v.start / scale, v.end / scale
        ax.add_patch(
            Rectangle(
                (x0, yv - height / 2),
                max(x1 - x0, 0.002 * xmax),
                height,
                facecolor=VIOLATION,
                edgecolor="#7b1d12",
                linewidth=0.7,
                zorder=2,
            )
        )
        row = next((k for k, r in enumerate(data.rows) if v.activity.startswith(f"{r}::")), None)
        if row is not None and any(b.start <= v.start < b.end for b in span_of.get(v.activity, [])):
            y = n - 1 - row
            ax.add_patch(
                Rectangle(
                    (x0, y - height / 2),
                    x1 - x0,
                    height,
                    facecolor="none",
                    edgecolor=VIOLATION,
                    hatch="xxxx",
                    linewidth=0.0,
                    zorder=4,
                )
            )
    if data.violations:
        placer.place(
            yv,
            _violation_labels(data.violations, scale),
            [(v.start / scale, v.end / scale) for v in data.violations],
        )
    else:
        ax.text(
            placer.pad,
            yv,
            "none",
            va="center",
            ha="left",
            fontsize=FONT,
            color="#777777",
            style="italic",
        )
    # the Time row: the past grey, the future yellow (as the original), and the now line
    t_now = data.now / scale
    ax.add_patch(
        Rectangle(
            (0, -height / 2),
            t_now,
            height,
            facecolor="#eeeeee",
            edgecolor="#999999",
            linewidth=0.6,
            zorder=2,
        )
    )
    ax.add_patch(
        Rectangle(
            (t_now, -height / 2),
            xmax - t_now,
            height,
            facecolor=ROLE_COLOURS[Role.CONTEXT],
            edgecolor="#333333",
            linewidth=0.7,
            zorder=2,
        )
    )
    placer.place(0, [_Label("Future", t_now, xmax, t_now, inside_only=True)], [])
    ax.axvline(t_now, color=NOW, linewidth=1.1, linestyle="--", zorder=5)
    if own:
        _legend(fig)
        if path is not None:
            fig.savefig(path)
            plt.close(fig)
    return ax


def _window(
    ax: Any, b: Bar, y: float, height: float, xmax: float, tint: str, dark: str, scale: float
) -> None:
    """A behaviour's planned window, behind its bar: a light band from the earliest start to
    the latest end when it was first planned, a tick at the earliest start, ``>`` at the
    right edge when the latest end lies beyond the axis."""
    from matplotlib.patches import Rectangle

    lo = (b.plan_start or 0) / scale
    beyond = b.plan_latest_end is None or b.plan_latest_end / scale > xmax
    hi = xmax if beyond else (b.plan_latest_end or 0) / scale
    ax.add_patch(
        Rectangle(
            (lo, y - height / 2),
            max(hi - lo, 0.0),
            height,
            facecolor=tint,
            edgecolor="none",
            zorder=1,
        )
    )
    ax.plot([lo, lo], [y - height / 2, y + height / 2], color=dark, linewidth=1.2, zorder=1.5)
    if beyond:
        ax.plot(
            [xmax],
            [y],
            marker=">",
            color=dark,
            markersize=5,
            linestyle="none",
            clip_on=False,
            zorder=1.5,
        )
    else:
        ax.plot([hi, hi], [y - height / 2, y + height / 2], color=dark, linewidth=1.2, zorder=1.5)


def _legend(fig: Any) -> None:
    """Every style of the figure, in three columns under the axis."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    green = ROLE_COLOURS[Role.ACTUATOR]
    handles = [
        Patch(facecolor=ROLE_COLOURS[Role.SENSOR], edgecolor="#333333"),
        Patch(facecolor=ROLE_COLOURS[Role.CONTEXT], edgecolor="#333333"),
        Patch(facecolor=green, edgecolor="#333333"),
        Patch(facecolor="white", edgecolor="#333333", hatch="..", linewidth=0.7),
        Patch(facecolor=ROLE_TINTS[Role.ACTUATOR], edgecolor="none"),
        Patch(facecolor=green, edgecolor="#555555", hatch="//"),
        Patch(facecolor=green, edgecolor=FAILED, linewidth=1.6),
        Patch(facecolor=VIOLATION, edgecolor="#7b1d12"),
        Line2D([0], [0], color=NOW, linestyle="--", linewidth=1.1),
    ]
    labels = [
        "sensor reading",
        "inferred context",
        "robot behaviour",
        "start known only within bounds",
        "window when first planned: earliest\nstart to latest end (▸ beyond axis)",
        "planned, not started yet",
        "failed",
        "norm violated",
        "now",
    ]
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=3,
        fontsize=FONT,
        frameon=False,
        handlelength=1.8,
        columnspacing=1.4,
    )
