"""Checks of a drawn timeline from its artists (never its pixels): every segment and every
violation has a label (or a number whose label is in the key), every label lies inside the
axes, on its bar's side of the now line, and no two labels overlap."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from matplotlib.colors import to_rgb

from smtplan.core.refs import Role
from smtplan.execution.records import RecordStatus
from smtplan.viz.palette import ROLE_TINTS
from smtplan.viz.timeline import VIOLATIONS_ROW, TimelineData


@dataclass(frozen=True)
class Drawn:
    """A label as drawn: where (inside, beside, above, numbered), its row, its text, the artist."""

    where: str
    row: str
    label: str
    artist: Any

    @property
    def members(self) -> list[str]:
        """The labels it stands for (a number may stand for a group of neighbours)."""
        return self.label.split("|")


def labels(ax: Any) -> list[Drawn]:
    out = []
    for t in ax.texts:
        gid = t.get_gid() or ""
        if gid.startswith("label:"):
            _, where, row, label = gid.split(":", 3)
            out.append(Drawn(where, row, label, t))
    return out


def key_text(ax: Any) -> str:
    texts = [*ax.texts, *ax.figure.texts]
    return "\n".join(t.get_text() for t in texts if t.get_gid() == "label-key")


def expected(data: TimelineData) -> list[tuple[str, str]]:
    """(row, label) of every segment and violation: one per bar, one per run of consecutive
    failed attempts of a value (``Value ×n (failed)``)."""
    out: list[tuple[str, str]] = []
    for row in data.rows:
        run: list[str] = []
        for b in (*data.on(row), None):
            failed = b is not None and b.status is RecordStatus.FAILED
            if run and (not failed or b is None or b.value != run[0]):
                n = f" ×{len(run)}" if len(run) > 1 else ""
                out.append((row, f"{run[0]}{n} (failed)"))
                run = []
            if b is None:
                continue
            if failed:
                run.append(b.value)
            else:
                out.append((row, b.value))
    for v in data.violations:
        out.append((VIOLATIONS_ROW, v.norm))
    return out


def assert_readable(data: TimelineData, ax: Any) -> None:
    ax.figure.canvas.draw()
    renderer = ax.figure.canvas.get_renderer()
    drawn = labels(ax)
    key = key_text(ax)
    unmarked: dict[str, list[str]] = {}
    joined = key.replace(",\n  ", ", ")  # an entry broken over lines
    for row, texts in re.findall(r"\((\S+) at [^)]* s\) (.+?)(?=   |\n|$)", joined):
        unmarked.setdefault(row, []).extend(texts.split(", "))
    for row, label in expected(data):
        mine = [d for d in drawn if d.row == row and any(m.startswith(label) for m in d.members)]
        if not mine:
            # no room at all, not even for a number: named in the key with its row and time
            assert label in unmarked.get(row, []), f"no label for {label} on {row}"
            continue
        for d in mine:
            shown = d.artist.get_text()
            if d.where == "numbered":
                assert shown.isdigit() and f"{shown} {', '.join(d.members)}" in joined, (row, key)
            else:
                assert d.label.startswith(shown) or shown.split(" ")[0] == label.split(" ")[0]
    axes = ax.get_window_extent(renderer)
    page = ax.figure.bbox
    under = [ax.xaxis.label, *ax.get_xticklabels()]
    under_boxes = [t.get_window_extent(renderer) for t in under if t.get_text()]
    under_boxes += [legend.get_window_extent(renderer) for legend in ax.figure.legends]
    for t in [*ax.texts, *ax.figure.texts]:
        if t.get_gid() == "label-key":
            box = t.get_window_extent(renderer)
            assert page.x0 - 1 <= box.x0 and box.x1 <= page.x1 + 1, "the key is wider than the page"
            assert page.y0 - 1 <= box.y0, "the key runs off the page"
            # the key under the legend, clear of it and of the time axis
            assert not any(box.overlaps(other) for other in under_boxes), "the key covers the axis"
    now_x = ax.transData.transform([(data.now / 1000, 0)])[0][0]
    boxes = [(d, d.artist.get_window_extent(renderer)) for d in drawn]
    for d, box in boxes:
        where = f"{d.row}: {d.label}"
        assert axes.x0 - 1 <= box.x0 and box.x1 <= axes.x1 + 1, where
        assert axes.y0 - 1 <= box.y0 and box.y1 <= axes.y1 + 1, where
        x = d.artist.get_position()[0] * 1000
        if d.row != "Time" and x < data.now:
            assert box.x1 <= now_x + 0.5, f"{where} crosses the now line"
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1 :]:
            assert not ba.overlaps(bb), (a.label, b.label)


def planned_windows(data: TimelineData, ax: Any) -> None:
    """Every behaviour with a window has its band drawn, from its earliest start."""
    tint = to_rgb(ROLE_TINTS[Role.ACTUATOR])
    starts = {
        round(p.get_x(), 6)
        for p in ax.patches
        if p.get_zorder() == 1 and tuple(p.get_facecolor()[:3]) == tint
    }
    windowed = [b for b in data.bars if b.planned_at is not None and b.plan_start is not None]
    assert windowed
    assert {round((b.plan_start or 0) / 1000, 6) for b in windowed} <= starts
