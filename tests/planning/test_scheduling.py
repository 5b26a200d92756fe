"""State-variable and resource scheduling, no-plan explanations and the time limit."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.core.relations import RELATIONS
from smtplan.encode.smt import Session
from smtplan.planning.encoder import _partners
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import ids, plan_text

DOMAIN = """
(Domain Sched)
(Actuator Arm (Values Up Down))
(Actuator Tool (Values Drill Saw))
(Resource bench 1)
(Resource power 5)
(SimpleOperator (Head Arm::Up) (Constraint Duration[10,INF](Head)))
(SimpleOperator (Head Arm::Down) (Constraint Duration[10,INF](Head)))
(SimpleOperator (Head Tool::Drill) (RequiredResource bench(1)) (Constraint Duration[5,INF](Head)))
(SimpleOperator (Head Tool::Saw) (RequiredResource bench(1)) (Constraint Duration[5,INF](Head)))
(Actuator Big (Values Crane))
(SimpleOperator (Head Big::Crane) (RequiredResource power(7)))
(Actuator Cam (Values Shoot))
(SimpleOperator (Head Cam::Shoot) (RequiredState req1 Arm::Up) (Constraint After(Head, req1)))
"""


def _scenario(tmp_path: Path, goals: list[str], horizon: int = 1000) -> str:
    (tmp_path / "sched.ddl").write_text(DOMAIN, encoding="utf-8")
    body = "\n".join(f'[[goal]]\nactivity = "{g}"\n' for g in goals)
    return f'domain = "sched.ddl"\nhorizon = {horizon}\n\n{body}'


def _ordered(p, a: int, b: int) -> bool:
    net, iv = p.network, p.intervals
    ab = net.distance(iv[a].end, iv[b].start)[0]
    ba = net.distance(iv[b].end, iv[a].start)[0]
    return (ab is not None and ab >= 0) or (ba is not None and ba >= 0)


def test_two_values_on_one_timeline_are_ordered(tmp_path: Path) -> None:
    p = plan_text(tmp_path, _scenario(tmp_path, ["Arm::Up", "Arm::Down"]))
    assert p.status == "plan"
    (up,), (down,) = ids(p, "Arm::Up"), ids(p, "Arm::Down")
    assert _ordered(p, up, down)
    # ordered in every schedule, and still flexible
    assert p.activity(up).start[1] > p.activity(up).start[0]


def test_capacity_one_serialises_its_users(tmp_path: Path) -> None:
    p = plan_text(tmp_path, _scenario(tmp_path, ["Tool::Drill", "Tool::Saw"]))
    assert p.status == "plan"
    (drill,), (saw,) = ids(p, "Tool::Drill"), ids(p, "Tool::Saw")
    assert _ordered(p, drill, saw)


def test_an_impossible_capacity_is_explained(tmp_path: Path) -> None:
    p = plan_text(tmp_path, _scenario(tmp_path, ["Big::Crane"]))
    assert p.status == "partial"
    (u,) = p.unplanned
    assert u.goal == "Big::Crane"
    assert "needs 7 of power, more than its capacity 5" in u.reason
    assert "sched.ddl:6" in u.reason  # the power resource


def test_a_deadline_that_cannot_be_met_is_explained(tmp_path: Path) -> None:
    text = _scenario(tmp_path, []) + (
        '[[goal]]\nactivity = "Arm::Up"\nconstraints = ["Deadline[0,5]"]\n'
    )
    p = plan_text(tmp_path, text)
    assert p.status == "partial"
    (u,) = p.unplanned
    assert "goal constraint Deadline[0,5]" in u.reason
    assert "Duration[10,INF](Head) in operator Arm::Up (sched.ddl:7)" in u.reason


def test_inconsistent_observations_give_no_plan(tmp_path: Path) -> None:
    text = _scenario(tmp_path, ["Arm::Up"]) + (
        '[[fact]]\nactivity = "Tool::Saw"\nconstraints = ["Release[10,10]", "Deadline[5,5]"]\n'
    )
    p = plan_text(tmp_path, text)
    assert p.status == "no-plan"
    text = " ".join(p.explanation)
    assert "Release[10,10] on fact Tool::Saw" in text and "Deadline[5,5] on fact Tool::Saw" in text
    data = p.to_json()
    assert data["status"] == "no-plan"
    # proven, but no optimal plan: a no-plan reported "optimal": true
    assert data["optimal"] is False and data["outcome"] == "inconsistent"
    assert "optimal: no (no plan exists)" in p.to_text()


def _many_robots(tmp_path: Path, timeout_ms: int) -> Path:
    """Forty robots that share one localisation (a problem with much to optimise)."""
    goals = [f"Robot{i}::MoveTo()" for i in range(1, 41)]
    lines = ["(Domain Many)", "(Resource power 5)", "(Resource serialport 1)"]
    lines += [f"(Actuator Robot{i})" for i in range(1, 41)]
    lines += ["(Actuator LocalizationService)", "(Actuator LaserScanner1)"]
    lines += [
        f"(SimpleOperator (Head Robot{i}::MoveTo()) (RequiredState req1 "
        "LocalizationService::Localization()) (Constraint During(Head,req1)) "
        "(Constraint Duration[5,INF](Head)))"
        for i in range(1, 41)
    ]
    lines += [
        "(SimpleOperator (Head LocalizationService::Localization()) (RequiredState req1 "
        "LaserScanner1::On()) (Constraint During(Head,req1)))",
        "(SimpleOperator (Head LaserScanner1::On()) (RequiredResource serialport(1)) "
        "(RequiredResource power(5)))",
    ]
    (tmp_path / "many.ddl").write_text("\n".join(lines), encoding="utf-8")
    body = "\n".join(f'[[goal]]\nactivity = "{g}"\n' for g in goals)
    path = tmp_path / "s.toml"
    path.write_text(
        f'domain = "many.ddl"\nhorizon = 100000\n[planner]\ntimeout_ms = {timeout_ms}\n{body}'
    )
    return path


def test_a_one_ms_time_limit_is_a_normal_outcome(tmp_path: Path) -> None:
    p = plan(problem_at(load_scenario(_many_robots(tmp_path, 1))))
    assert not p.optimal
    if p.status == "partial":  # no model at all within the limit
        assert all("time limit" in u.reason for u in p.unplanned)
    else:
        assert len(ids(p, "Robot1::MoveTo()")) == 1


def test_the_time_limit_after_a_model_returns_the_best_plan_so_far(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the limit expires as soon as the first model is found (whatever the machine's speed):
    # the optimisation of the later levels is cut off, the plan found so far is returned
    problem = problem_at(load_scenario(_many_robots(tmp_path, 60_000)))
    take = Session._take_model
    models = []

    def take_then_expire(self: Session) -> None:
        take(self)
        models.append(self.checks)
        self.deadline = time.perf_counter() - 1.0

    monkeypatch.setattr(Session, "_take_model", take_then_expire)
    p = plan(problem)
    assert len(models) == 1  # no check after the limit found another model
    assert p.status == "plan" and not p.optimal and p.unplanned == ()
    for i in range(1, 41):
        assert len(ids(p, f"Robot{i}::MoveTo()")) == 1
    assert ids(p, "LaserScanner1::On()")
    assert "optimal: not proven" in p.to_text()
    assert p.to_json()["optimal"] is False
    monkeypatch.undo()
    # without the limit the same problem is solved to proven optimality
    best = plan(problem)
    assert best.status == "plan" and best.optimal


def test_plan_json_is_the_design_contract(tmp_path: Path) -> None:
    p = plan_text(tmp_path, _scenario(tmp_path, ["Cam::Shoot", "Big::Crane"]))
    data = p.to_json()
    assert set(data) == {
        "status",
        "now",
        "norms",
        "activities",
        "constraints",
        "violations",
        "cost",
        "unplanned",
        "explanation",
        "optimal",
        "outcome",
    }
    assert (data["status"], data["now"], data["norms"]) == ("partial", 0, "hard")
    (shoot,), (up,) = ids(p, "Cam::Shoot"), ids(p, "Arm::Up")
    acts = {a["id"]: a for a in data["activities"]}
    assert set(acts) == {shoot, up}
    assert acts[up] == {
        "id": up,
        "variable": "Arm",
        "value": "Up",
        "role": "actuator",
        "origin": "planned",
        "start": [0, 989],
        "end": [10, 999],
    }
    assert acts[shoot] == {
        "id": shoot,
        "variable": "Cam",
        "value": "Shoot",
        "role": "actuator",
        "origin": "goal",
        "start": [11, 1000],
        "end": [11, 1000],
    }
    by = {(c["type"], c["from"], c["to"]): c["bounds"] for c in data["constraints"]}
    # default bounds are written out: After's gap [1, INF] (DESIGN.md's example)
    assert by[("After", shoot, up)] == [[1, None]]
    assert by[("Duration", up, None)] == [[10, None]]
    assert by[("Release", up, None)] == [[0, None]]
    for c in data["constraints"]:
        assert set(c) == {"type", "from", "to", "bounds"}
        assert len(c["bounds"]) == RELATIONS[c["type"]].params
    assert data["violations"] == []
    assert data["cost"] == {"violations": 0, "behaviours": 0}
    assert data["unplanned"] == [{"goal": "Big::Crane", "reason": p.unplanned[0].reason}]
    assert "needs 7 of power, more than its capacity 5" in data["unplanned"][0]["reason"]
    assert data["explanation"] == [] and data["optimal"] is True
    assert data["outcome"] == "optimal"
    json.dumps(data)  # plain JSON


def test_a_fact_that_contradicts_a_reading_is_an_inconsistency(tmp_path: Path) -> None:
    # observed/observed pairs were never kept apart and the fact was passive: the plan had the
    # door open and closed at once
    (tmp_path / "door.ddl").write_text(
        "(Domain Door)\n(Sensor Door (Values Open Closed))\n", encoding="utf-8"
    )
    text = (
        'domain = "door.ddl"\nhorizon = 100000\n'
        '[[sensor]]\nname = "Door"\nreadings = [[0, "Open"]]\n'
        '[[fact]]\nactivity = "Door::Closed"\n'
        'constraints = ["Release[1000,1000]", "Deadline[2000,2000]"]\n'
    )
    p = plan_text(tmp_path, text, 3000)
    assert p.status == "no-plan" and p.activities == ()
    assert set(p.explanation) == {
        "one value at a time on Door",
        "Release[1000,1000] on fact Door::Closed (scenario.toml:8)",
        "reading Door::Open at 0 ms (scenario.toml:5)",
    }
    # before the fact and after it, the door may be open: no contradiction
    text = text.replace('[[0, "Open"]]', '[[0, "Open"], [1000, "Closed"], [2000, "Open"]]')
    assert plan_text(tmp_path, text, 3000).status == "plan"


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from("abc"), st.booleans()), max_size=24))
def test_a_timeline_is_scheduled_over_exactly_the_pairs_with_a_constraint(
    keys: list[tuple[str, bool]],
) -> None:
    # every later node of another value, and of the same value when one of the two runs,
    # in the order of all pairs (the order the assertions are written in)
    n = len(keys)
    expected = [
        [j for j in range(i + 1, n) if keys[i][0] != keys[j][0] or keys[i][1] or keys[j][1]]
        for i in range(n)
    ]
    assert list(_partners(keys)) == expected
