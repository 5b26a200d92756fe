"""The one rule of how readings become observations (used by ``plan --at`` and by ``run``)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from smtplan.core.errors import SmtPlanError
from smtplan.core.refs import ActivityRef, Reading
from smtplan.planning.observations import (
    ReadingOutcome,
    SensorTimelines,
    in_time_order,
    observations,
    reading_why,
)
from smtplan.planning.problem import Origin, Status


def _ids(start: int = 0):
    n = iter(range(start, start + 1000))
    return lambda: next(n)


def test_a_reading_ends_the_current_observation_and_starts_an_ongoing_one() -> None:
    tl = SensorTimelines()
    ids = _ids()
    first = tl.apply(Reading(0, "S", "a", 5000, "f:1"), ids)
    assert first.outcome is ReadingOutcome.STARTED and first.previous is None
    assert first.ended is None
    second = tl.apply(Reading(2000, "S", "b"), ids)
    assert second.outcome is ReadingOutcome.STARTED
    assert second.previous == first.started
    # ending it drops the prediction: it ended when the next reading came
    assert second.ended is not None and (second.ended.end, second.ended.expected_end) == (
        2000,
        None,
    )
    assert tl.current("S") == second.started and second.started is not None
    assert second.started.ongoing and tl.current_ids() == {"S": 1}
    assert [(o.ref.value, o.start, o.end) for o in tl.all()] == [("a", 0, 2000), ("b", 2000, None)]


def test_a_repeat_is_no_change_and_an_older_reading_is_ignored() -> None:
    tl = SensorTimelines()
    ids = _ids()
    tl.apply(Reading(1000, "S", "a"), ids)
    assert tl.apply(Reading(3000, "S", "a"), ids).outcome is ReadingOutcome.REPEAT
    older = tl.apply(Reading(500, "S", "b"), ids)
    assert older.outcome is ReadingOutcome.OLDER and older.previous is not None
    assert older.previous.start == 1000 and older.ended is None
    assert [(o.id, o.ref.value, o.end) for o in tl.all()] == [(0, "a", None)]


def test_two_readings_of_one_sensor_at_one_time_are_an_error() -> None:
    tl = SensorTimelines()
    tl.apply(Reading(1000, "S", "a", source="x.st:2"), _ids())
    with pytest.raises(SmtPlanError, match=r"^two readings of S at 1000 ms \(x.st:3\)$"):
        tl.apply(Reading(1000, "S", "b", source="x.st:3"), _ids(5))
    batch = [Reading(0, "T", "a"), Reading(7, "S", "a", source="k"), Reading(7, "S", "a")]
    order = in_time_order(batch)
    assert next(order) == Reading(0, "T", "a")
    assert next(order) == Reading(7, "S", "a", source="k")
    with pytest.raises(SmtPlanError, match=r"^two readings of S at 7 ms \(\)$"):
        next(order)


def test_the_planner_sees_an_ongoing_observation_last_until_now() -> None:
    obs = observations(
        [Reading(4000, "S", "b"), Reading(0, "S", "a", 9000, "f:1"), Reading(9000, "S", "a")],
        now=6000,
        first_id=3,
    )
    a, b = obs
    assert (a.id, a.ref, a.start, a.end, a.ongoing, a.expected_end) == (
        3,
        ActivityRef("S", "a"),
        (0, 0),
        (4000, 4000),
        False,
        None,
    )
    assert (b.id, b.start, b.end, b.ongoing) == (4, (4000, 4000), (6000, None), True)
    assert a.status is Status.OBSERVED and a.origin is Origin.OBSERVED
    assert a.why == reading_why(Reading(0, "S", "a", 9000, "f:1"))
    assert a.why is not None and a.why.text == "reading S::a at 0 ms (f:1)"


def _oracle(readings: list[Reading], now: int) -> list[tuple[str, str, int, int | None]]:
    """Per sensor: the due readings by time, repeats merged, each lasting until the next."""
    out = []
    for sensor in sorted({r.sensor for r in readings}):
        due = sorted(
            (r for r in readings if r.sensor == sensor and r.time <= now), key=lambda r: r.time
        )
        runs: list[list[Reading]] = []
        for r in due:
            if runs and runs[-1][0].value == r.value:
                continue
            runs.append([r])
        for i, (r,) in enumerate(runs):
            end = runs[i + 1][0].time if i + 1 < len(runs) else None
            out.append((sensor, r.value, r.time, end))
    return out


@given(
    st.lists(
        st.tuples(st.sampled_from("ST"), st.integers(0, 20), st.sampled_from("abc")),
        max_size=25,
        unique_by=lambda t: (t[0], t[1]),
    ),
    st.integers(0, 22),
)
def test_observations_match_a_brute_force_oracle(
    items: list[tuple[str, int, str]], now: int
) -> None:
    readings = [Reading(t * 100, s, v) for s, t, v in items]
    obs = observations(readings, now * 100)
    got = sorted(
        (o.ref.variable, o.ref.value, o.start[0], None if o.ongoing else o.end[0]) for o in obs
    )
    assert got == sorted(_oracle(readings, now * 100))
    assert [o.id for o in obs] == list(range(len(obs)))
    assert all(o.end == (now * 100, None) for o in obs if o.ongoing)
