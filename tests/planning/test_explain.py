"""Explanations: the reasons of unplanned goals from unsat cores, and of no plan at all."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from smtplan.core.refs import ActivityRef
from smtplan.core.settings import Settings
from smtplan.planning import explain
from smtplan.planning.build import Builder
from smtplan.planning.encoder import encode, presence_var
from smtplan.planning.plan import Unplanned
from smtplan.planning.problem import Problem
from smtplan.planning.prune import prune
from smtplan.planning.search import search
from smtplan.planning.unroll import unroll
from tests.planning.helpers import DOMAINS, plan_text
from tests.planning.tiny import NORM, goal, hall, problem


def _unplanned(p: Problem) -> tuple[Unplanned, ...]:
    graph = prune(unroll(p))
    enc = encode(graph)
    builder = Builder(graph)
    found = search(enc, p.settings.timeout_ms, builder.makespan)
    assert found.model is not None
    return explain.unplanned(graph, found.model, builder.build(found.model))


def test_a_goal_beyond_a_resources_capacity_says_so() -> None:
    (u,) = _unplanned(problem(goal("Wave")))
    assert (u.goal, u.key) == ("Robot::Wave", "g0")
    assert u.reason == "Robot::Wave needs 2 of arm, more than its capacity 1 (tiny.ddl:5)"
    assert [c.kind for c in u.causes] == ["resource"]


def test_a_goal_whose_operator_needs_a_reading_never_made_names_it() -> None:
    # Robot::Wave's only operator needs Place::Room, which no reading or operator provides:
    # the expansion is not unrolled, and the reason is still the missing reading
    from smtplan.ddl import parse_domain
    from tests.planning.tiny import DDL

    ddl = DDL.replace(
        "(Operator (Head Robot::Wave) (RequiredResource arm(2)))",
        "(Operator (Head Robot::Wave) (RequiredState req1 Place::Room))",
    ).format(norm="")
    p = replace(problem(goal("Wave")), domain=parse_domain(ddl, "tiny.ddl"))
    (u,) = _unplanned(p)
    assert u.reason == (
        "Place::Room, required by Robot::Wave, has not been observed (a sensor value can only "
        "be met by a reading) (tiny.ddl:10)"
    )
    assert [c.kind for c in u.causes] == ["evidence"]


def test_a_goal_blocked_by_a_hard_norm_names_the_norm_and_the_reading() -> None:
    # the greeting is forbidden in the hall, which lasts through the horizon
    (u,) = _unplanned(problem(goal(), norm=NORM))
    assert u.reason == (
        "norm NoGreetInHall forbids Robot::Greet while Place::Hall holds (tiny.ddl:11); "
        "Place::Hall is ongoing and assumed to last through the horizon; "
        "reading Place::Hall at 0 ms; "
        "Duration[100,200](Head) in operator Robot::Greet (tiny.ddl:8); "
        "the horizon (10000 ms)"
    )
    assert {"norm", "reading"} <= {c.kind for c in u.causes}


def test_without_explanations_the_goal_is_listed_without_a_solve() -> None:
    p = problem(goal("Wave"), settings=Settings(explain=False))
    assert _unplanned(p) == (
        Unplanned("Robot::Wave", "g0", "not explained (explanations are off)"),
    )


def test_a_forced_goal_is_explained_against_the_other_decisions() -> None:
    p = problem(goal(), norm=NORM)
    graph = prune(unroll(p))
    enc = encode(graph)
    found = search(enc, p.settings.timeout_ms, Builder(graph).makespan)
    assert found.model is not None
    whys = explain.explain_goal(graph, found.model, 2, {presence_var(2): True})
    texts = {str(w) for w in whys}
    assert "norm NoGreetInHall forbids Robot::Greet while Place::Hall holds (tiny.ddl:11)" in texts


def test_an_inconsistent_problem_is_explained_by_its_core() -> None:
    late = hall(start=(3000, 3000), end=(2000, 2000), ongoing=False)
    p = problem(existing=(late,))
    assert {str(w) for w in explain.inconsistency(prune(unroll(p)))} == {
        "reading Place::Hall at 0 ms"
    }
    # a consistent problem has no core
    assert explain.inconsistency(prune(unroll(replace(p, existing=(hall(),))))) == []


def test_missing_goals_are_the_live_goals_without_a_plan() -> None:
    p = problem(goal("Wave"), goal("Greet", key="g1"))
    graph = prune(unroll(p))
    builder = Builder(graph)
    found = search(encode(graph), p.settings.timeout_ms, builder.makespan)
    assert found.model is not None
    missing = explain.missing_goals(graph, found.model, builder.build(found.model))
    assert [(str(graph.node(n).ref), key) for n, key in missing] == [("Robot::Wave", "g0")]
    assert ActivityRef("Robot", "Greet") in {a.ref for a in builder.build(found.model).activities}


def test_an_unplanned_goal_gives_one_line_per_alternative(tmp_path: Path) -> None:
    # John sleeps (FollowMe is forbidden) and the screen is unavailable (DisplayFollowMe):
    # one line per alternative, each naming what blocks it (it was one long line that
    # repeated the goal's name and mixed the causes of both)
    text = (
        f'domain = "{DOMAINS / "hospital-norms.ddl"}"\nhorizon = 600000\n'
        '[planner]\nunavailable = ["RobotInteraction::DisplayFollowMe"]\n'
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"]]\n'
        '[[sensor]]\nname = "OtherChild"\nreadings = [[0, "Sleeping"]]\n'
    )
    p = plan_text(tmp_path, text, 1000)
    (u,) = p.unplanned
    assert [v for v, _ in u.alternatives] == [
        "RobotInteraction::FollowMe",
        "RobotInteraction::DisplayFollowMe",
    ]
    follow, display = (r for _, r in u.alternatives)
    assert follow.startswith("norm QuietNearSleepers forbids RobotInteraction::FollowMe")
    assert "unavailable" not in follow
    assert (
        display
        == "RobotInteraction::DisplayFollowMe unavailable in this scenario (scenario.toml:4)"
    )
    lines = p.to_text().splitlines()
    at = next(i for i, x in enumerate(lines) if x.startswith("unplanned "))
    assert lines[at] == (
        "unplanned RobotInteraction::FollowMe, and each way of planning it is blocked:"
    )
    assert lines[at + 1].startswith("  RobotInteraction::FollowMe: norm QuietNearSleepers")
    assert lines[at + 2] == f"  RobotInteraction::DisplayFollowMe: {display}"
    (entry,) = p.to_json()["unplanned"]
    assert entry["alternatives"][1] == {
        "value": "RobotInteraction::DisplayFollowMe",
        "reason": display,
    }
    assert entry["reason"] == u.reason  # the whole reason, on one line, as before
