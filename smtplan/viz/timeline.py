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
* readable at print size: 7 in wide, 9 pt text, an axis that ends on a labelled tick, a legend
  of exactly the styles drawn, and every label placed where it can be read (:class:`_Placer`):
  inside its bar, else beside it, else in the free lane above it, else as a number inside or
  above the bar with the label in a key under the axis.  A label never covers another label or
  another bar of its row and never crosses the now line, so what happened is labelled in the
  past and what is planned in the future.

Data and drawing are apart: :func:`timeline_from_run` (a run's
:class:`~smtplan.execution.runrecord.RunRecord`: the windows and violation times the executive
recorded as they happened) and :func:`timeline_from_plan` (one plan) extract a
:class:`TimelineData` (plain values, testable), :func:`plot_timeline` draws one.  Plotting
never solves and never re-derives a rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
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
from smtplan.viz.palette import (
    FAILED,
    NOW,
    ROLE_COLOURS,
    ROLE_EDGES,
    ROLE_TINTS,
    VIOLATION,
    VIOLATION_EDGE,
)

__all__ = [
    "HEIGHT",
    "Bar",
    "NormSpan",
    "Placement",
    "PlannedWindow",
    "TimelineData",
    "plot_timeline",
    "timeline_from_plan",
    "timeline_from_run",
]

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


def _pending_delay(record: RunRecord) -> int:
    """How far the steps not started yet are drawn later than their recorded earliest start.

    Their bounds are those of the last plan: when time has passed since without a new plan
    (a move takes longer than its minimum), the earliest of them may lie before now, where no
    step can start any more.  They are drawn as the rest of that plan, one block shifted to
    start no earlier than now, so their order (after the steps still running) is kept.
    """
    starts = [
        rec.start[0]
        for rec in record.activities
        if rec.status is _S.PLANNED and rec.start[0] is not None
    ]
    return max(0, record.now - min(starts)) if starts else 0


def timeline_from_run(record: RunRecord, title: str = "") -> TimelineData:
    """The timeline of a closed-loop run so far: every recorded activity at its known times,
    behaviours with their windows when first planned, the violations at their times.

    A step not started yet is drawn from its earliest start, or from now when that has
    passed (:func:`_pending_delay`)."""
    now, horizon = record.now, record.horizon
    delay = _pending_delay(record)
    bars: list[Bar] = []
    for rec in record.activities:
        if rec.status is _S.RETRACTED:
            continue
        s = rec.start[0] if rec.start[0] is not None else 0
        if rec.status is _S.PLANNED:
            e = (rec.end[0] if rec.end[0] is not None else s) + delay
            s += delay
            flex_end = rec.end[1]
            if flex_end is not None and flex_end >= horizon:
                flex_end = None
            lst = rec.start[1] if rec.start[1] is not None and rec.start[1] > s else None
            bar = Bar(
                rec.ref.variable,
                rec.ref.value,
                rec.role,
                s,
                e,
                _S.PLANNED,
                lst,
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

#: a bar's height, in rows: the rest of a row is the lane above the bar, where labels that fit
#: neither in nor beside their bar are written
HEIGHT = 0.56
#: a row's height in inches (a 9 pt label fits in a bar and in the lane above it)
ROW_IN = 0.38


class Placement(StrEnum):
    """Where a label was written."""

    INSIDE = "inside"  # in its bar
    BESIDE = "beside"  # right or left of it, in its row
    ABOVE = "above"  # in the lane above its bar
    NUMBERED = "numbered"  # a number at the bar; the label is in the key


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
    #: try the lane above before the sides (failed attempts: see :func:`_groups`)
    above_first: bool = False
    #: the row it is on (set when placed)
    row: str = ""
    #: the labels a group stands for (several neighbours that fit nowhere one by one)
    members: tuple[str, ...] = ()

    @property
    def ident(self) -> str:
        """What its artist's id names: its text, or its members joined by ``|``."""
        return "|".join(self.members) if self.members else self.text


def _groups(bars: Sequence[Bar], scale: float) -> list[_Label]:
    """One label per bar, but one for each run of consecutive failed attempts of one value.

    Failed attempts are short and, in one run, followed at once by what replaced them, in
    another by nothing: their label goes above them first, so that it stands in the same place
    in every figure.
    """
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
                above_first=True,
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


#: a candidate place for a label: its left and right end (data units) and the lane's y
_Spot = tuple[float, float, float]


class _Placer:
    """Places the labels of each row (see the module docstring) and, at :meth:`finish`, numbers
    those that fit nowhere, in reading order, for the key.

    Every label keeps to its bar's side of the now line, covers no other bar of its row in the
    row's lane and no other label; one in the lane above its bar overlaps the bar and, where
    it reaches over other bars of the row, is centred over its own.
    """

    def __init__(self, ax: Any, xmax: float, now: float) -> None:
        from matplotlib import patheffects
        from matplotlib.font_manager import FontProperties

        self.ax = ax
        self.xmax = xmax
        self.now = now
        self.renderer = _renderer(ax.figure)
        x0, x1 = ax.transData.transform([(0.0, 0.0), (1.0, 0.0)])[:, 0]
        self.px_per_unit = max(x1 - x0, 1e-9)
        self.font = FontProperties(size=FONT)
        self.bold = FontProperties(size=FONT, weight="bold")
        self._widths: dict[tuple[str, bool], float] = {}
        self.pad = self.width("n") * 0.6
        #: numbered labels, in reading order: (number, label); filled by :meth:`finish`
        self.keyed: list[tuple[str, str]] = []
        #: labels that fit nowhere, not even as a number (nor as a group's): in the key with
        #: their row and time (:meth:`_unmark`)
        self.unmarked: list[str] = []
        self._numbered: list[tuple[_Label, _Spot]] = []
        # a thin white halo keeps a label readable where the now line or a tick crosses it
        self.halo = [patheffects.withStroke(linewidth=2.2, foreground="white")]

    def width(self, text: str, bold: bool = False) -> float:
        """A text's width in data units, as drawn (numbers are bold)."""
        known = self._widths.get((text, bold))
        if known is None:
            font = self.bold if bold else self.font
            w, _, _ = self.renderer.get_text_width_height_descent(text, font, ismath=False)
            known = self._widths[(text, bold)] = w / self.px_per_unit
        return known

    def place(
        self,
        y: float,
        labels: Sequence[_Label],
        obstacles: Sequence[tuple[float, float]],
        row: str = "",
    ) -> None:
        """Place the labels of the row ``row`` at ``y``; ``obstacles`` are the row's bars.

        Each label's artist gets the id ``label:<placement>:<row>:<label>`` (kept as the
        element's id in SVG files, and how tests find it)."""
        for lab in labels:
            lab.row = row
        taken: dict[float, list[tuple[float, float]]] = {y: [], y + 0.5: []}
        rest: list[_Label] = []
        # labels that fit in their bar first: they cannot get in anybody's way
        for lab in labels:
            spot, text = None, lab.text
            for text in (lab.text, *lab.shorter):
                spot = self._inside(lab, self.width(text), y)
                if spot is not None:
                    break
            if spot is not None:
                taken[y].append(spot[:2])
                self._draw(lab, text, spot, Placement.INSIDE)
            elif not lab.inside_only:
                rest.append(lab)
        # then those with the least room before the end of their side of the now line (a bar
        # that ends at now has only the space before it); what fits nowhere gets a number
        rest.sort(key=lambda lab: self._region(lab)[1] - lab.x1)
        lost: list[_Label] = []
        for lab in rest:
            found = self._outside(lab, y, obstacles, taken)
            if found is not None:
                spot, text, where = found
                taken[spot[2]].append(spot[:2])
                self._draw(lab, text, spot, where)
                continue
            if not self._number(lab, y, obstacles, taken):
                lost.append(lab)
        # neighbours with no room for a number each share one (a burst of short readings)
        for group in self._groups_of(lost):
            if len(group) == 1:
                self._unmark(group)
                continue
            joined = _Label(
                ", ".join(lab.text for lab in group),
                group[0].x0,
                max(lab.x1 for lab in group),
                group[0].x0,
                group[0].colour,
                row=row,
                members=tuple(lab.text for lab in group),
            )
            if not self._number(joined, y, obstacles, taken):
                self._unmark(group)

    def _number(
        self,
        lab: _Label,
        y: float,
        obstacles: Sequence[tuple[float, float]],
        taken: dict[float, list[tuple[float, float]]],
    ) -> bool:
        """Keep a place for a label's number, if there is one (numbers are given at the end,
        in reading order: room is kept for two digits)."""
        w = self.width("00", bold=True)
        inside = self._inside(lab, w, y)
        spots = [
            *([inside] if inside is not None else []),
            *self._above(lab, w, y, obstacles, taken[y + 0.5]),
            *self._beside(lab, w, y),
        ]
        spot = self._first_free(spots, lab, obstacles, taken, y)
        if spot is None:
            return False
        taken[spot[2]].append(spot[:2])
        self._numbered.append((lab, spot))
        return True

    def _groups_of(self, lost: Sequence[_Label]) -> list[list[_Label]]:
        """Labels with no place, in runs of neighbours (closer than a number's width) on one
        side of the now line."""
        gap = self.width("00") + 2 * self.pad
        out: list[list[_Label]] = []
        for lab in sorted(lost, key=lambda lab: lab.x0):
            last = out[-1][-1] if out else None
            if (
                last is not None
                and lab.x0 - last.x1 <= gap
                and self._region(lab) == self._region(last)
            ):
                out[-1].append(lab)
            else:
                out.append([lab])
        return out

    def _unmark(self, group: Sequence[_Label]) -> None:
        """Neighbours with no room at all, not even for one number: they are named in the key
        with their row and time (``(row at 1.2 s) A``, ``(row at 1-3.4 s) A, B, C``)."""
        first, last = group[0], group[-1]
        when = fmt_seconds(round(first.x0 * 1000))
        if len(group) > 1:
            when += f"–{fmt_seconds(round(last.x0 * 1000))}"
        texts = ", ".join(lab.text for lab in group)
        self.unmarked.append(f"({first.row} at {when} s) {texts}")

    def finish(self) -> None:
        """Number the labels that fit nowhere, top row first, in time order."""
        order = sorted(self._numbered, key=lambda ls: (-round(ls[1][2]), ls[0].x0))
        for k, (lab, spot) in enumerate(order, start=1):
            self.keyed.append((str(k), lab.text))
            self._draw(lab, str(k), spot, Placement.NUMBERED)
        self.keyed += [("", text) for text in self.unmarked]
        self._numbered = []

    def _outside(
        self,
        lab: _Label,
        y: float,
        obstacles: Sequence[tuple[float, float]],
        taken: dict[float, list[tuple[float, float]]],
    ) -> tuple[_Spot, str, Placement] | None:
        """The first free place beside the bar or above it (in the label's order), trying
        the full text everywhere before a shorter one."""
        order = (
            (Placement.ABOVE, Placement.BESIDE)
            if lab.above_first
            else (Placement.BESIDE, Placement.ABOVE)
        )
        for text in (lab.text, *lab.shorter):
            w = self.width(text)
            for where in order:
                spots = (
                    self._above(lab, w, y, obstacles, taken[y + 0.5])
                    if where is Placement.ABOVE
                    else self._beside(lab, w, y)
                )
                spot = self._first_free(spots, lab, obstacles, taken, y)
                if spot is not None:
                    return spot, text, where
        return None

    def _region(self, lab: _Label) -> tuple[float, float]:
        """The stretch of the axis a label may cover: its bar's side of the now line."""
        gap = self.pad / 2
        if lab.x0 < self.now - 1e-9:
            return (0.0, self.now - gap)
        return (self.now + gap, self.xmax)

    def _inside(self, lab: _Label, w: float, y: float) -> _Spot | None:
        if lab.x1 - lab.inner >= w + 2 * self.pad:
            return (lab.inner + self.pad, lab.inner + self.pad + w, y)
        return None

    def _beside(self, lab: _Label, w: float, y: float) -> list[_Spot]:
        pad = self.pad
        return [(lab.x1 + pad, lab.x1 + pad + w, y), (lab.x0 - pad - w, lab.x0 - pad, y)]

    def _above(
        self,
        lab: _Label,
        w: float,
        y: float,
        obstacles: Sequence[tuple[float, float]],
        taken: Sequence[tuple[float, float]],
    ) -> list[_Spot]:
        """Places in the lane above the bar: from its start, centred, to its end, against the
        edge of its side of the now line, and next to each label already in the lane."""
        lo, hi = self._region(lab)
        pad = self.pad
        centre = (lab.x0 + lab.x1) / 2
        starts = [lab.x0, centre - w / 2, lab.x1 - w, hi - w, lo]
        for t0, t1 in taken:
            starts += [t1 + pad, t0 - pad - w]
        others = [(o0, o1) for o0, o1 in obstacles if o1 <= lab.x0 + 1e-9 or o0 >= lab.x1 - 1e-9]
        out: list[_Spot] = []
        for a in starts:
            spot = (a, a + w, y + 0.5)
            if a >= lab.x1 or a + w <= lab.x0 or spot in out:
                continue
            over_others = any(a < o1 and o0 < a + w for o0, o1 in others)
            if over_others and not lab.x0 <= a + w / 2 <= lab.x1:
                continue  # it would read as the label of the bar it stands over
            out.append(spot)
        return out

    def _first_free(
        self,
        spots: Sequence[_Spot],
        lab: _Label,
        obstacles: Sequence[tuple[float, float]],
        taken: dict[float, list[tuple[float, float]]],
        y: float,
    ) -> _Spot | None:
        lo, hi = self._region(lab)
        pad = self.pad
        for a, b, lane in spots:
            if a < max(lo, 0.0) - 1e-9 or b > min(hi, self.xmax) + 1e-9:
                continue
            if lane == y and any(
                # the bars it labels may be under it; no other bar
                (o1 <= lab.x0 + 1e-9 or o0 >= lab.x1 - 1e-9) and a < o1 and o0 < b
                for o0, o1 in obstacles
            ):
                continue
            if any(a < t1 + pad and t0 - pad < b for t0, t1 in taken[lane]):
                continue
            return (a, b, lane)
        return None

    def _draw(self, lab: _Label, text: str, spot: _Spot, where: Placement) -> None:
        a, _, lane = spot
        self.ax.text(
            a,
            lane,
            text,
            va="center",
            ha="left",
            fontsize=FONT,
            color=lab.colour,
            fontweight="bold" if where is Placement.NUMBERED else "normal",
            zorder=6,
            path_effects=None if where is Placement.INSIDE else self.halo,
            gid=f"label:{where.value}:{lab.row}:{lab.ident}",
        )


def _renderer(fig: Any) -> Any:
    """A renderer to measure text with before anything is drawn (Agg canvases have one)."""
    get = getattr(fig.canvas, "get_renderer", None)
    return get() if get is not None else fig._get_renderer()


def _violation_labels(violations: Sequence[NormSpan], scale: float) -> list[_Label]:
    out = []
    for v in sorted(violations, key=lambda v: v.start):
        paid = f", cost {v.weight}" if v.weight is not None and v.mode is NormMode.SOFT else ""
        text = f"{v.norm} ({fmt_seconds(v.end - v.start)} s{paid})"
        out.append(
            _Label(
                text,
                v.start / scale,
                v.end / scale,
                v.start / scale,
                VIOLATION_EDGE,
                shorter=(v.norm,),
            )
        )
    return out


def _ticks(data: TimelineData, scale: float) -> list[float]:
    """The time axis' ticks: round values, the last one a little after the last time shown
    (the axis ends on it)."""
    from matplotlib.ticker import MaxNLocator

    t_end = max(data.t_max, data.now, 1) / scale * 1.04
    out: list[float] = []
    for t in MaxNLocator(nbins=10, steps=[1, 2, 2.5, 5, 10]).tick_values(0.0, t_end):
        if t >= 0:
            out.append(float(t))
        if t >= t_end:
            break
    return out


def fmt_seconds(ms: int | None) -> str:
    """Milliseconds as readable seconds: one decimal under 10 s, whole seconds above."""
    if ms is None:
        return "∞"
    s = ms / 1000
    return f"{s:.1f}".removesuffix(".0") if abs(s) < 10 else f"{s:.0f}"


class _Styles:
    """The styles a figure draws, collected as it draws them, for its legend."""

    def __init__(self) -> None:
        self.used: set[str] = set()
        self.beyond = False

    def add(self, name: str) -> None:
        self.used.add(name)


def plot_timeline(
    data: TimelineData,
    ax: Any = None,
    path: str | Path | None = None,
    *,
    width: float = 7.0,
    caption: str | None = None,
) -> Any:
    """Draw ``data`` on ``ax``, or on a new figure ``width`` inches wide.

    A new figure gets the legend of what it draws and, when some labels are numbered, their
    key under the axis; with ``path`` it is saved (PNG, PDF and SVG, see
    :func:`~smtplan.viz.save.save_figure`, with ``caption`` beside it).  On a given ``ax`` the
    key is written above the axis.  ``data.title``, when not empty, is the axis' title.
    """
    from matplotlib.patches import Rectangle

    rows = [*data.rows, VIOLATIONS_ROW]
    n = len(rows) + 1  # and the Time row
    own = ax is None
    # fixed margins in inches: labels are measured before the figure gets its final height
    left_in, right_in, axis_in, margin_in = 1.3, 0.2, 0.45, 0.08
    top_in = 0.4 if data.title else 0.12
    if own:
        fig = _figure(width, top_in + n * ROW_IN + axis_in + 1.5)
        ax = fig.add_axes((0, 0, 1, 1))
        _place_axes(ax, width, left_in, right_in, axis_in + 1.5, n * ROW_IN)
    else:
        fig = ax.figure
    scale = 1000.0  # draw in seconds
    ticks = _ticks(data, scale)
    xmax = ticks[-1]
    height = HEIGHT
    ax.set_xlim(0, xmax)
    ax.set_xticks(ticks)
    ax.set_ylim(-height / 2 - 0.12, n - height / 2)
    ax.set_yticks(range(n))
    ax.set_yticklabels(["Time", *reversed(rows)], fontsize=FONT)
    ax.tick_params(axis="x", labelsize=FONT)
    ax.set_xlabel("time (s)", fontsize=FONT)
    if data.title:
        ax.set_title(data.title, fontsize=10)
    ax.grid(axis="x", color="#dddddd", linewidth=0.5)
    ax.set_axisbelow(True)
    styles = _Styles()
    placer = _Placer(ax, xmax, data.now / scale)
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
                styles.add("window")
                styles.beyond |= _window(ax, b, y, height, xmax, ROLE_TINTS[role], dark, scale)
        for b in bars:
            styles.add(role.value)
            _bar(ax, b, y, height, xmax, colour, scale, styles)
        placer.place(y, _groups(bars, scale), [(b.start / scale, b.end / scale) for b in bars], var)
    # the violations: their own row, and hatched over the behaviour that broke the norm
    yv = 1
    for v in data.violations:
        styles.add("violation")
        x0, x1 = v.start / scale, v.end / scale
        ax.add_patch(
            Rectangle(
                (x0, yv - height / 2),
                max(x1 - x0, 0.002 * xmax),
                height,
                facecolor=VIOLATION,
                edgecolor=VIOLATION_EDGE,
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
            VIOLATIONS_ROW,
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
    if xmax > t_now:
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
        placer.place(0, [_Label("Future", t_now, xmax, t_now, inside_only=True)], [], "Time")
    ax.axvline(t_now, color=NOW, linewidth=1.1, linestyle="--", zorder=5)
    styles.add("now")
    placer.finish()
    if not own:
        if placer.keyed:
            ax.text(
                0.0,
                1.01,
                _key_text(placer.keyed),
                transform=ax.transAxes,
                va="bottom",
                ha="left",
                fontsize=FONT,
                gid="label-key",
            )
        return ax
    # the key and the legend under the axis, measured, then the figure's height fitted to them
    renderer = _renderer(fig)
    key_in = 0.0
    if placer.keyed:
        key = fig.text(
            left_in,
            margin_in,
            _key_lines(placer.keyed, width - left_in - right_in, fig),
            transform=fig.dpi_scale_trans,
            va="bottom",
            ha="left",
            fontsize=FONT,
            gid="label-key",
        )
        key_in = key.get_window_extent(renderer).height / fig.dpi + 0.08
    legend = _legend(fig, styles, width / 2, margin_in + key_in)
    legend_in = legend.get_window_extent(renderer).height / fig.dpi
    bottom_in = margin_in + key_in + legend_in + axis_in
    fig.set_size_inches(width, bottom_in + n * ROW_IN + top_in)
    _place_axes(ax, width, left_in, right_in, bottom_in, n * ROW_IN)
    if path is not None:
        from smtplan.viz.save import save_figure

        save_figure(fig, path, caption=caption)
    return ax


def _figure(width: float, height: float) -> Any:
    """A figure of its own (no pyplot: no global registry, no backend switch)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=150)
    FigureCanvasAgg(fig)
    return fig


def _place_axes(
    ax: Any, width: float, left: float, right: float, bottom: float, height: float
) -> None:
    """Put the axes at margins given in inches."""
    fig_h = ax.figure.get_figheight()
    ax.set_position((left / width, bottom / fig_h, 1 - (left + right) / width, height / fig_h))


def _bar(
    ax: Any, b: Bar, y: float, height: float, xmax: float, colour: str, scale: float, styles: Any
) -> None:
    """One activity's bar: hatched when planned, outlined red when failed, dotted over the part
    of its start that is only known within bounds."""
    from matplotlib.patches import Rectangle

    x0, x1 = b.start / scale, b.end / scale
    w = max(x1 - x0, 0.002 * xmax)
    if b.status is _S.PLANNED:
        styles.add("planned")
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
        return
    failed = b.status is _S.FAILED
    if failed:
        styles.add("failed")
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
        styles.add("flex")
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


def _window(
    ax: Any, b: Bar, y: float, height: float, xmax: float, tint: str, dark: str, scale: float
) -> bool:
    """A behaviour's planned window, behind its bar: a light band from the earliest start to
    the latest end when it was first planned, a tick at the earliest start, ``>`` at the
    right edge when the latest end lies beyond the axis.  Returns whether it does."""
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
    return beyond


def _key_entry(number: str, text: str) -> str:
    return f"{number} {text}" if number else text


def _key_text(keyed: Sequence[tuple[str, str]]) -> str:
    return "   ".join(_key_entry(number, text) for number, text in keyed)


def _key_lines(keyed: Sequence[tuple[str, str]], width_in: float, fig: Any) -> str:
    """The key of the numbered labels, broken into lines that fit ``width_in`` inches."""
    from matplotlib.font_manager import FontProperties

    renderer = _renderer(fig)
    font = FontProperties(size=FONT)

    def inches(text: str) -> float:
        return renderer.get_text_width_height_descent(text, font, ismath=False)[0] / fig.dpi

    lines: list[str] = []
    for number, text in keyed:
        entry = _key_entry(number, text)
        if lines and inches(f"{lines[-1]}   {entry}") <= width_in:
            lines[-1] = f"{lines[-1]}   {entry}"
            continue
        # an entry wider than the key (a long group) goes on over lines, broken after commas
        words = entry.split(", ")
        lines.append(words[0])
        for word in words[1:]:
            if inches(f"{lines[-1]}, {word},") <= width_in:
                lines[-1] = f"{lines[-1]}, {word}"
            else:
                lines[-1] += ","
                lines.append(f"  {word}")
    return "\n".join(lines)


def _legend(fig: Any, styles: _Styles, x_in: float, y_in: float) -> Any:
    """The legend of the styles drawn, in three columns, its bottom ``y_in`` inches up."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    green = ROLE_COLOURS[Role.ACTUATOR]
    window = "window when first planned: earliest\nstart to latest end"
    entries: list[tuple[str, Any, str]] = [
        ("sensor", Patch(facecolor=ROLE_COLOURS[Role.SENSOR], edgecolor="#333333"),
         "sensor reading"),
        ("context", Patch(facecolor=ROLE_COLOURS[Role.CONTEXT], edgecolor="#333333"),
         "inferred context"),
        ("actuator", Patch(facecolor=green, edgecolor="#333333"), "robot behaviour"),
        ("undeclared", Patch(facecolor=ROLE_COLOURS[Role.UNDECLARED], edgecolor="#333333"),
         "undeclared variable"),
        ("flex", Patch(facecolor="white", edgecolor="#333333", hatch="..", linewidth=0.7),
         "start known only within bounds"),
        ("window", Patch(facecolor=ROLE_TINTS[Role.ACTUATOR], edgecolor="none"),
         window + (" (▸ beyond axis)" if styles.beyond else "")),
        ("planned", Patch(facecolor=green, edgecolor="#555555", hatch="//"),
         "planned, not started yet"),
        ("failed", Patch(facecolor=green, edgecolor=FAILED, linewidth=1.6), "failed"),
        ("violation", Patch(facecolor=VIOLATION, edgecolor=VIOLATION_EDGE), "norm violated"),
        ("now", Line2D([0], [0], color=NOW, linestyle="--", linewidth=1.1), "now"),
    ]  # fmt: skip
    drawn = [(handle, label) for name, handle, label in entries if name in styles.used]
    return fig.legend(
        [h for h, _ in drawn],
        [label for _, label in drawn],
        loc="lower center",
        bbox_to_anchor=(x_in, y_in),
        bbox_transform=fig.dpi_scale_trans,
        ncol=3,
        fontsize=FONT,
        frameon=False,
        handlelength=1.8,
        columnspacing=1.4,
        borderaxespad=0.0,
        borderpad=0.0,
    )
