"""The timeline figure: its data (planned windows, violations with their times, as the run
recorded them) and its drawing (bands under labels, merged failed attempts, a complete legend,
readable at print size)."""

from __future__ import annotations

import io
import json
import struct
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest
from matplotlib.patches import Rectangle

from smtplan.app.run import run_scenario
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Role
from smtplan.execution.records import PlannedWindow, RecordStatus
from smtplan.execution.runrecord import RecordedActivity, RunRecord
from smtplan.planning.problem import Origin
from smtplan.planning.violations import Violation
from smtplan.scenario.loader import load_scenario
from smtplan.viz.palette import ROLE_TINTS, VIOLATION
from smtplan.viz.timeline import (
    FONT,
    Bar,
    NormSpan,
    TimelineData,
    plot_timeline,
    timeline_from_run,
)

S = RecordStatus
ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "experiments" / "trials"


def _data() -> TimelineData:
    """A screen-broken run in miniature: three failed displays, then the robot speaks."""
    bars = (
        Bar("ChildLocation", "Bedroom", "sensor", 0, 30000, "observed", id=0),
        Bar("OtherChild", "Sleeping", "sensor", 0, 17500, "observed", id=1),
        Bar("OtherChild", "None", "sensor", 17500, 30000, "observed", id=2),
        Bar("SocialContext", "Silent", "context", 1, 17500, "inferred", 1000, id=3),
        Bar("RobotMoveTo", "Bedroom", "actuator", 1000, 13000, "finished", id=4,
            planned_at=1000, plan_start=1000, plan_end=2500, plan_latest_end=597999),
        *(
            Bar("RobotInteraction", "DisplayFollowMe", "actuator", t, t + 1000, "failed",
                id=5 + i, planned_at=t, plan_start=t, plan_end=t + 2000, plan_latest_end=None)
            for i, t in enumerate((14000, 15000, 16000))
        ),
        Bar("RobotInteraction", "FollowMe", "actuator", 17000, 19000, "finished", id=8,
            planned_at=17000, plan_start=17000, plan_end=19000, plan_latest_end=26000),
        Bar("EscortTo", "School", "actuator", 31000, 35000, "planned", 31000, 590000, id=9,
            planned_at=30000, plan_start=31000, plan_end=35000, plan_latest_end=None),
    )  # fmt: skip
    return TimelineData(
        "miniature",
        ("ChildLocation", "OtherChild", "SocialContext", "RobotMoveTo", "RobotInteraction",
         "EscortTo"),
        ("sensor", "sensor", "context", "actuator", "actuator", "actuator"),
        bars,
        30000,
        35000,
        (NormSpan("QuietNearSleepers", "RobotInteraction::FollowMe", 17000, 17500, 10, "soft"),),
        horizon=600000,
    )  # fmt: skip


@pytest.fixture(scope="module")
def drawn() -> Iterator[tuple[TimelineData, Any]]:
    """The miniature, drawn once (the tests only look at the figure)."""
    data = _data()
    ax = plot_timeline(data)
    ax.figure.canvas.draw()
    yield data, ax
    plt.close(ax.figure)


def _labels(ax) -> list:
    return [t for t in ax.texts if t.get_text() != "none"]


def test_printable_size_and_fonts(drawn) -> None:
    _, ax = drawn
    fig = ax.figure
    assert fig.get_figwidth() == pytest.approx(7.0)
    texts = [*ax.texts, *ax.get_yticklabels(), *ax.get_xticklabels(), ax.xaxis.label]
    texts += fig.legends[0].get_texts()
    assert min(t.get_fontsize() for t in texts) >= FONT >= 9


def test_consecutive_failed_attempts_share_one_label(drawn) -> None:
    _, ax = drawn
    display = [t.get_text() for t in ax.texts if "DisplayFollowMe" in t.get_text()]
    assert len(display) == 1 and "×3" in display[0]


def test_labels_never_overlap(drawn) -> None:
    _, ax = drawn
    renderer = ax.figure.canvas.get_renderer()
    boxes = [(t, t.get_window_extent(renderer)) for t in _labels(ax)]
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1 :]:
            assert not ba.overlaps(bb), (a.get_text(), b.get_text())
    # every label inside the axis
    axis = ax.get_window_extent(renderer)
    for t, box in boxes:
        assert axis.x0 - 1 <= box.x0 and box.x1 <= axis.x1 + 1, t.get_text()


def test_uncertainty_bands_lie_under_the_labels(drawn) -> None:
    _, ax = drawn
    dotted = [p for p in ax.patches if p.get_hatch() == ".."]
    assert dotted
    assert max(p.get_zorder() for p in dotted) < min(t.get_zorder() for t in _labels(ax))
    # and the label of the inference starts after its band
    silent = next(t for t in ax.texts if t.get_text() == "Silent")
    assert silent.get_position()[0] > 1.0


def test_legend_explains_every_style(drawn) -> None:
    _, ax = drawn
    labels = " | ".join(t.get_text() for t in ax.figure.legends[0].get_texts())
    for word in (
        "sensor",
        "context",
        "behaviour",
        "start known only within bounds",
        "window when first planned",
        "planned, not started",
        "failed",
        "norm violated",
        "now",
    ):
        assert word in labels, word


def test_violations_are_drawn_at_their_times(drawn) -> None:
    data, ax = drawn
    assert [(v.start, v.end) for v in data.violations] == [(17000, 17500)]
    red = [
        p
        for p in ax.patches
        if isinstance(p, Rectangle)
        and p.get_facecolor()[:3] == pytest.approx(matplotlib.colors.to_rgb(VIOLATION))
    ]
    assert [(p.get_x(), p.get_width()) for p in red] == [(17.0, pytest.approx(0.5))]
    assert any(t.get_text().startswith("QuietNearSleepers (0.5 s, cost 10)") for t in ax.texts)
    # hatched over the behaviour that broke the norm, on its row
    hatched = [p for p in ax.patches if p.get_hatch() == "xxxx"]
    assert [(p.get_x(), p.get_width()) for p in hatched] == [(17.0, pytest.approx(0.5))]
    ticks = [t.get_text() for t in ax.get_yticklabels()]
    assert "Violations" in ticks


def test_planned_windows_are_drawn_behind_the_bars(drawn) -> None:
    data, ax = drawn
    tint = matplotlib.colors.to_rgb(ROLE_TINTS["actuator"])
    bands = [
        p
        for p in ax.patches
        if isinstance(p, Rectangle) and p.get_facecolor()[:3] == pytest.approx(tint)
    ]
    windowed = [b for b in data.bars if b.planned_at is not None]
    assert sorted(p.get_x() for p in bands) == sorted(b.plan_start / 1000 for b in windowed)
    follow = next(p for p in bands if p.get_x() == 17.0)
    assert follow.get_width() == pytest.approx(26.0 - 17.0)  # its latest end is on the axis
    bars = [p for p in ax.patches if p.get_zorder() == 2]
    assert max(p.get_zorder() for p in bands) < min(p.get_zorder() for p in bars)


def test_saved_figure_is_seven_inches_wide(tmp_path: Path) -> None:
    path = tmp_path / "t.png"
    plot_timeline(_data(), path=path)
    width, height = struct.unpack(">II", path.read_bytes()[16:24])
    assert width == 1050 and 600 < height < 900


def test_data_round_trips_through_json() -> None:
    from smtplan.app.experiments.figures import timeline_from_json, timeline_json

    data = _data()
    record = json.loads(json.dumps(timeline_json(data)))
    assert timeline_from_json(record) == data


def _record() -> RunRecord:
    """A run in miniature: a reading, an inference, a finished, a failed and a planned step,
    a retracted inference and one violation."""
    a = RecordedActivity
    ref = ActivityRef.parse
    window = PlannedWindow(1000, 1000, 3000, 9000)
    return RunRecord(
        10_000,
        100_000,
        (
            a(0, ref("S::a"), Role.SENSOR, Origin.OBSERVED, S.OBSERVED, (0, 0), (10_000, None),
              ongoing=True),
            a(1, ref("C::c"), Role.CONTEXT, Origin.INFERRED, S.INFERRED, (500, 2000),
              (4000, 100_000)),
            a(2, ref("C::c"), Role.CONTEXT, Origin.INFERRED, S.RETRACTED, (0, 0), (5000, 5000)),
            a(3, ref("R::Beep"), Role.ACTUATOR, Origin.PLANNED, S.FINISHED, (2000, 2000),
              (4000, 4000), window=window),
            a(4, ref("R::Hum"), Role.ACTUATOR, Origin.PLANNED, S.FAILED, (5000, 5000),
              (6000, 6000)),
            a(5, ref("R::Show"), Role.ACTUATOR, Origin.PLANNED, S.PLANNED, (11_000, 20_000),
              (12_000, 100_000), window=PlannedWindow(8000, 9000, 10_000, None)),
            a(6, ref("X::y"), Role.UNDECLARED, Origin.OBSERVED, S.OBSERVED, (0, 0), (None, None)),
        ),
        (
            Violation("Quiet", NormMode.SOFT, 4, 2000, 4000, (3, 1), ("R::Beep", "C::c")),
        ),
        (("C", Role.CONTEXT), ("S", Role.SENSOR), ("R", Role.ACTUATOR)),
    )  # fmt: skip


def test_a_run_record_is_drawn_as_recorded() -> None:
    data = timeline_from_run(_record(), "mini")
    assert data.rows == ("C", "S", "R", "X") and data.roles == (
        Role.CONTEXT,
        Role.SENSOR,
        Role.ACTUATOR,
        Role.UNDECLARED,
    )
    bars = {b.id: b for b in data.bars}
    assert 2 not in bars  # retracted
    assert (bars[0].start, bars[0].end) == (0, 10_000)  # ongoing: until now
    # an inference only bounded by the horizon: its earliest end; its start within bounds
    assert (bars[1].end, bars[1].flex_start) == (4000, 2000)
    beep = bars[3]
    assert (beep.planned_at, beep.plan_start, beep.plan_end, beep.plan_latest_end) == (
        1000,
        1000,
        3000,
        9000,
    )
    assert bars[4].status is S.FAILED and bars[4].planned_at is None
    show = bars[5]
    assert (show.status, show.start, show.end, show.flex_start, show.flex_end) == (
        S.PLANNED,
        11_000,
        12_000,
        20_000,
        None,  # the latest end is the horizon
    )
    assert show.planned_at == 8000 and show.plan_latest_end is None
    assert bars[6].end == 10_000  # an end not known yet: until now
    assert data.violations == (NormSpan("Quiet", "R::Beep", 2000, 4000, 4, NormMode.SOFT),)
    assert (data.now, data.t_max, data.horizon) == (10_000, 12_000, 100_000)


def _run(name: str, end: int = 60000):
    scenario = load_scenario(TRIALS / f"{name}.toml")
    result = run_scenario(scenario, None, timeline=False, end=end, status_stream=io.StringIO())
    return result.executive


@pytest.mark.slow
def test_the_run_record_keeps_each_behaviour_window_as_first_planned() -> None:
    ex = _run("trial1")
    data = timeline_from_run(ex.run_record(), "t")
    behaviours = [b for b in data.bars if b.role is Role.ACTUATOR]
    assert behaviours and all(b.planned_at is not None for b in behaviours)
    for b in behaviours:
        assert b.planned_at <= b.start and b.plan_start <= b.start
        assert b.plan_end is not None and b.plan_start < b.plan_end
    (follow,) = [b for b in behaviours if b.value == "FollowMe"]
    # planned at the first plan (1 s) to start once the 1.5 s move is done; it started later,
    # when the robot had reached the bedroom
    assert follow.planned_at == 1000 and follow.plan_start == 2501 < follow.start
    assert follow.plan_latest_end == ex.cfg.horizon


@pytest.mark.slow
def test_the_run_record_gives_violations_their_times() -> None:
    ex = _run("norms_off")
    (v,) = ex.violations
    assert v.norm == "QuietNearSleepers" and v.labels[0] == "RobotInteraction::FollowMe"
    assert v.duration_ms == v.end - v.start > 0
    data = timeline_from_run(ex.run_record(), "t")
    (span,) = data.violations
    assert (span.norm, span.activity, span.start, span.end) == (
        v.norm,
        "RobotInteraction::FollowMe",
        v.start,
        v.end,
    )
    (follow,) = [b for b in data.bars if b.value == "FollowMe"]
    (silent,) = [b for b in data.bars if b.value == "Silent"]
    assert follow.start <= span.start < span.end <= follow.end
    assert silent.start <= span.start and span.end <= silent.end


def test_roles_and_statuses_read_back_from_their_names() -> None:
    bar = Bar("R", "Beep", "actuator", 0, 1, "failed")  # type: ignore[arg-type]
    assert bar.role is Role.ACTUATOR and bar.status is RecordStatus.FAILED
    span = NormSpan("N", "R::Beep", 0, 1, 2, "soft")  # type: ignore[arg-type]
    assert span.mode is NormMode.SOFT


# -- placing labels readably --------------------------------------------------------------------


def _end_of_a_run(soft: bool) -> TimelineData:
    """The end of a screen-broken run: short segments just before now, three failed displays
    followed at once (soft norms) or much later (hard norms) by FollowMe, two violations."""
    end = 36_000 if soft else 110_000
    corridor, school = (22_000, 33_000) if soft else (96_320, 107_140)
    follow = 17_000 if soft else 90_000
    bars = (
        Bar("ChildLocation", "Bedroom", "sensor", 0, corridor, "observed", id=0),
        Bar("ChildLocation", "Corridor", "sensor", corridor, school, "observed", id=1),
        Bar("ChildLocation", "School", "sensor", school, end, "observed", id=2),
        Bar("ChildState", "SkippingSchool", "context", 1, corridor, "inferred", 1000, id=3),
        Bar("ChildState", "Engaged", "context", corridor + 1, school, "inferred", corridor + 700,
            id=4),
        Bar("ChildState", "InTheSchool", "context", school + 1, end, "inferred", school + 900,
            id=5),
        *(
            Bar("RobotInteraction", "DisplayFollowMe", "actuator", t, t + 1000, "failed", id=6 + i)
            for i, t in enumerate((14000, 15000, 16000))
        ),
        Bar("RobotInteraction", "FollowMe", "actuator", follow, follow + 2000, "finished", id=9,
            planned_at=follow, plan_start=follow, plan_end=follow + 2000, plan_latest_end=None),
        Bar("RobotInteraction", "Welcome", "actuator", end - 2000, end, "finished", id=10,
            planned_at=end - 3000, plan_start=end - 2000, plan_end=end, plan_latest_end=None),
    )  # fmt: skip
    violations = (
        NormSpan("QuietNearSleepers", "RobotInteraction::FollowMe", follow, follow + 500, 10,
                 "soft"),
        NormSpan("QuietNearSleepers", "RobotInteraction::FollowMe", follow + 700, follow + 900,
                 10, "soft"),
    )  # fmt: skip
    rows = ("ChildLocation", "ChildState", "RobotInteraction")
    return TimelineData(
        "", rows, ("sensor", "context", "actuator"), bars, end, end, violations, horizon=600_000
    )


@pytest.mark.parametrize("soft", [False, True])
def test_every_segment_and_violation_is_labelled_readably(soft: bool) -> None:
    from tests.viz.readable import assert_readable, labels

    data = _end_of_a_run(soft)
    ax = plot_timeline(data)
    try:
        assert_readable(data, ax)
        # both violations labelled, though the second follows the first closely
        assert len([d for d in labels(ax) if d.row == "Violations"]) == 2
    finally:
        plt.close(ax.figure)


def test_failed_attempts_are_labelled_above_them_in_every_run() -> None:
    from tests.viz.readable import labels

    for soft in (False, True):
        ax = plot_timeline(_end_of_a_run(soft))
        try:
            (failed,) = [d for d in labels(ax) if "DisplayFollowMe" in d.label]
            assert failed.where == "above", soft
            x, y = failed.artist.get_position()
            assert y == pytest.approx(2.5)  # the lane above the RobotInteraction row (2)
            assert x < 17.0  # it starts over the attempts
        finally:
            plt.close(ax.figure)


def test_a_label_that_fits_nowhere_is_numbered_and_keyed() -> None:
    from tests.viz.readable import key_text, labels

    ax = plot_timeline(_end_of_a_run(soft=False))
    try:
        numbered = [d for d in labels(ax) if d.where == "numbered"]
        assert numbered  # the short segments just before now in a 120 s axis
        key = key_text(ax)
        for k, d in enumerate(numbered, start=1):
            assert d.artist.get_text() == str(k) and f"{k} {d.label}" in key
    finally:
        plt.close(ax.figure)


def test_the_axis_ends_on_a_round_labelled_tick() -> None:
    for now in (33_000, 36_000, 40_500, 110_000, 7_300):
        data = replace(_data(), now=now, t_max=now)
        ax = plot_timeline(data)
        try:
            ticks = list(ax.get_xticks())
            assert ax.get_xlim()[1] == ticks[-1] >= now / 1000
            step = ticks[1] - ticks[0]
            assert step in (1, 2, 2.5, 5, 10, 20, 25, 50) and ticks[-1] % step == 0
            assert ticks[-1] <= now / 1000 * 1.04 + step
        finally:
            plt.close(ax.figure)


def test_the_legend_lists_only_what_is_drawn() -> None:
    plain = TimelineData(
        "",
        ("S", "R"),
        ("sensor", "actuator"),
        (
            Bar("S", "a", "sensor", 0, 5000, "observed", id=0),
            Bar("R", "Beep", "actuator", 1000, 3000, "finished", id=1),
        ),
        5000,
        5000,
    )
    ax = plot_timeline(plain)
    try:
        entries = [t.get_text() for t in ax.figure.legends[0].get_texts()]
        assert entries == ["sensor reading", "robot behaviour", "now"]
    finally:
        plt.close(ax.figure)


def test_a_step_not_started_is_drawn_no_earlier_than_now() -> None:
    # the record at 12 s of trial 2: the move still runs (planned to end by 2.5 s), the display
    # was planned at 1 s to start at 2.5 s and has not started
    a = RecordedActivity
    ref = ActivityRef.parse
    record = RunRecord(
        12_000,
        600_000,
        (
            a(0, ref("RobotMoveTo::Bedroom"), Role.ACTUATOR, Origin.PLANNED, S.RUNNING,
              (1000, 1000), (2500, 597_999), window=PlannedWindow(1000, 1000, 2500, 597_999)),
            a(1, ref("RobotInteraction::DisplayFollowMe"), Role.ACTUATOR, Origin.PLANNED,
              S.PLANNED, (2501, 598_000), (4501, 600_000),
              window=PlannedWindow(1000, 2501, 4501, 600_000)),
        ),
        timelines=(("RobotMoveTo", Role.ACTUATOR), ("RobotInteraction", Role.ACTUATOR)),
    )  # fmt: skip
    data = timeline_from_run(record)
    move, display = sorted(data.bars, key=lambda b: b.id)
    assert (move.start, move.end) == (1000, 12_000)  # running: until now
    assert (display.start, display.end) == (12_000, 14_000)  # from now, as long as planned
    assert display.status is S.PLANNED and display.plan_start == 2501  # its window as planned
    ax = plot_timeline(data)
    try:
        hatched = [p for p in ax.patches if p.get_hatch() == "//"]
        assert [p.get_x() for p in hatched] == [12.0]
    finally:
        plt.close(ax.figure)
