"""State-variable and resource scheduling, no-plan explanations and the time limit."""

from __future__ import annotations

from pathlib import Path

from smtplan.planning.solve import plan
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
    assert p.to_json()["status"] == "no-plan"


def test_the_time_limit_returns_a_plan_marked_not_optimal(tmp_path: Path) -> None:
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
    (tmp_path / "s.toml").write_text(
        f'domain = "many.ddl"\nhorizon = 100000\n[planner]\ntimeout_ms = 1\n{body}'
    )
    from smtplan.scenario.loader import load_scenario
    from smtplan.scenario.snapshot import problem_at

    p = plan(problem_at(load_scenario(tmp_path / "s.toml")))
    assert not p.optimal
    if p.status == "partial":  # no model at all within the limit
        assert all("time limit" in u.reason for u in p.unplanned)
    else:
        assert len(ids(p, "Robot1::MoveTo()")) == 1


def test_plan_json_is_the_design_contract(tmp_path: Path) -> None:
    p = plan_text(tmp_path, _scenario(tmp_path, ["Arm::Up", "Big::Crane"]))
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
    }
    a = data["activities"][0]
    assert set(a) == {"id", "variable", "value", "role", "origin", "start", "end"}
    c = data["constraints"][0]
    assert set(c) == {"type", "from", "to", "bounds"}
    assert set(data["cost"]) == {"violations", "behaviours"}
    assert set(data["unplanned"][0]) == {"goal", "reason"}
