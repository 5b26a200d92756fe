"""Norms in a run: the robot's own behaviour as a trigger, the norm schedule, and one violation
record that the plan, the events and the summary share.

* Knock before entering (the Context, or the Scope, is the robot's own entry): the run knocks
  first under hard and soft norms, and under ``off`` (or a soft knock that costs more than the
  norm's weight) the unmet obligation is one violation, in the plan, in ``events.jsonl`` and in
  ``summary.json`` alike.
* A norm switched off by ``[[norms.schedule]]`` is neither enforced nor counted while it is off.
* Trial 2 under ``--norms off``: ``plan`` and ``run`` report the same violation.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from smtplan.planning.plan import Plan
from tests.execution.helpers import DOMAINS, TRIALS, events, run_file, run_text
from tests.planning.helpers import plan_file, plan_text
from tests.planning.test_own_behaviour_norms import CONTEXT, SCOPE, library


def _record(v: dict[str, Any]) -> tuple[Any, ...]:
    """A violation without its activity ids (a run numbers its plans' steps too)."""
    return (v["norm"], v["kind"], v["mode"], v["weight"], v["start"], v["end"], v["labels"])


def _planned(p: Plan) -> list[tuple[Any, ...]]:
    return [_record(v.to_json()) for v in p.violations]


def _dispatched(r: Any) -> list[tuple[str, int]]:
    return [(e["activity"], e["t"]) for e in events(r, "dispatch")]


@pytest.mark.parametrize(
    ("trigger", "relation"),
    [(CONTEXT, "Before(Obliged, Context)"), (SCOPE, "Before(Obliged, Scope)")],
    ids=["context", "scope"],
)
@pytest.mark.parametrize(("norms", "weight"), [("hard", ""), ("soft", "(Weight 2)")])
def test_a_run_knocks_before_it_enters(
    tmp_path: Path, trigger: str, relation: str, norms: str, weight: str
) -> None:
    # regression: the robot entered without knocking and the run reported 0 violations
    text = library(tmp_path, trigger=trigger, constraint=relation, weight=weight)
    r = run_text(tmp_path, text, norms=norms)
    (knock, t_knock), (enter, t_enter) = _dispatched(r)
    assert (knock, enter) == ("RobotInteraction::Knock", "RobotEnter::Office")
    assert t_enter >= t_knock + 500  # the knock lasts 500 ms, then the entry
    assert r.summary["violations"] == 0 and r.summary["violation_list"] == []


@pytest.mark.parametrize(
    ("norms", "weight", "cost"),
    [("off", "", ""), ("soft", "(Weight 1)", "(Cost RobotInteraction::Knock 5)")],
)
def test_an_unmet_obligation_is_one_record_in_the_plan_the_events_and_the_summary(
    tmp_path: Path, norms: str, weight: str, cost: str
) -> None:
    text = library(tmp_path, weight=weight, cost=cost)
    planned = _planned(plan_text(tmp_path, text, 0, norms=norms))
    assert planned == [
        (
            "KnockBeforeEntering",
            "obligation",
            norms,
            1 if weight else None,
            0,
            2000,
            ["RobotEnter::Office"],
        )
    ]
    out = tmp_path / "out"
    r = run_text(tmp_path, text, norms=norms, out=out)
    assert _dispatched(r) == [("RobotEnter::Office", 0)]
    measured = [_record(e) for e in events(r, "violation")]
    assert measured == planned
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["violations"] == 1 and summary["violation_ms"] == 2000
    assert [_record(v) for v in summary["violation_list"]] == planned
    logged = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    assert [_record(e) for e in logged if e["type"] == "violation"] == planned


SCHEDULED = f"""name = "trial 2, scheduled"
domain = "{DOMAINS / "hospital-norms.ddl"}"
horizon = 600000
tick = 1000
end = 60000
[norms]
mode = "{{mode}}"
[[norms.schedule]]
at = {{off}}
disable = "QuietNearSleepers"
{{on}}
[[sensor]]
name = "ChildLocation"
readings = [[0, "Bedroom"], [20000, "Corridor"], [45000, "School"]]
[[sensor]]
name = "OtherChild"
readings = [[0, "Sleeping"]]
"""


@pytest.mark.slow
@pytest.mark.parametrize("sim", [False, True])
@pytest.mark.parametrize("mode", ["hard", "soft"])
def test_a_norm_switched_off_is_neither_enforced_nor_counted(
    tmp_path: Path, sim: bool, mode: str
) -> None:
    text = SCHEDULED.format(mode=mode, off=10000, on="")
    r = run_text(tmp_path, text, sim=sim)
    (follow,) = [t for a, t in _dispatched(r) if a == "RobotInteraction::FollowMe"]
    assert follow >= 10000  # not before the norm is off (John sleeps)
    assert r.summary["violations"] == 0 and events(r, "violation") == []
    # the plan at the moment of the switch agrees: FollowMe from 10 s, and no violation
    p = plan_text(tmp_path, text, 10000)
    assert p.violations == ()


@pytest.mark.parametrize(("back_on", "chosen"), [(3000, "DisplayFollowMe"), (None, "FollowMe")])
def test_switching_a_norm_back_on_applies_from_that_moment(
    tmp_path: Path, back_on: int | None, chosen: str
) -> None:
    # off from 1 s: FollowMe (spoken, free) fits only if the norm stays off; switched back on
    # at 3 s it would be spoken next to the sleeping John, so the plan displays (cost 3)
    # (it was planned as if the norm stayed off: only the window holding now was seen)
    on = f'[[norms.schedule]]\nat = {back_on}\nenable = "QuietNearSleepers"' if back_on else ""
    p = plan_text(tmp_path, SCHEDULED.format(mode="hard", off=1000, on=on), 1000)
    talk = [str(a.ref) for a in p.activities if a.ref.variable == "RobotInteraction"]
    assert talk == [f"RobotInteraction::{chosen}"] and p.violations == ()


@pytest.mark.slow
@pytest.mark.parametrize("sim", [False, True])
def test_plan_and_run_under_norms_off_report_the_same_violation(sim: bool) -> None:
    # regression: the plan reported no violation next to the sleeping John, the run one
    path = TRIALS / "norms_off.toml"
    p = plan_file(path, 1000)  # at 0 nothing is inferred yet
    (v,) = p.violations
    assert (v.norm, v.mode.value, v.labels[0]) == (
        "QuietNearSleepers",
        "off",
        "RobotInteraction::FollowMe",
    )
    r = run_file(path, sim=sim, end=30000)
    (m,) = events(r, "violation")
    assert (m["norm"], m["mode"], m["weight"], m["labels"]) == (
        v.norm,
        "off",
        v.weight,
        list(v.labels),
    )
    (pred,) = events(r, "predicted_violation")
    assert _record(pred)[:4] == _record(m)[:4] and pred["labels"] == m["labels"]
    if not sim:  # the built-in executor runs each behaviour for its planned duration
        assert (m["start"], m["end"]) == (pred["start"], pred["end"])
    assert r.summary["violations"] == 1
