"""An obligation of a planned behaviour across replans: what was done for it stays its own.

The office robot must knock before it enters the meeting room, and it knocks from the door:
the knock requires a move to the door before it.  The entry is planned anew at every replan
(with a new id until it is dispatched), so the obligation it triggers is named after the
entry's place under its goal, not after that id: the move to the door done for the first plan
is still the knock's at the next one, and the plan builds on it instead of sending the robot
to the door again (which the executive would dispatch, pre-empting the move it makes).
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.planning.plan import Plan, PlanStatus
from smtplan.planning.problem import Existing, ExistingConstraint, Goal, Origin, Problem, Status
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import TRIALS, constraint, ids

DOOR = "RobotMoveTo::Door"
KNOCK = "RobotInteraction::Knock"
ENTER = "RobotMoveTo::MeetingRoom"
SERVE = "RobotInteraction::ServeCoffee"


def _first(norms: NormMode) -> tuple[Problem, Plan]:
    """The office at 1 s: the meeting is inferred, the coffee, the entry and the knock planned."""
    problem = problem_at(load_scenario(TRIALS / "office.toml"), 1000, norms=norms)
    p = plan(problem)
    assert p.status is PlanStatus.PLAN
    assert {str(a.ref) for a in p.activities if a.new} >= {"Meeting::InProgress", DOOR, KNOCK}
    return problem, p


def _later(problem: Problem, first: Plan, now: int, door: Status) -> Problem:
    """The problem at ``now`` as the executive makes it: the meeting committed, its coffee a
    goal, the first plan's move to the door dispatched at 1 s (running, or finished at
    ``now``), and the rest of that plan dropped (planned anew)."""
    (meeting,) = [a for a in first.activities if a.new and a.ref.variable == "Meeting"]
    (door_id,) = ids(first, DOOR)
    moved = first.activity(door_id)
    assert moved.goal is not None and moved.goal.startswith("KnockBeforeEntering@")
    end = (now, now) if door is Status.FINISHED else (now + 1, None)
    existing = [e for e in problem.existing] + [
        Existing(
            meeting.id,
            meeting.ref,
            Status.INFERRED,
            Origin.INFERRED,
            meeting.start,
            (now, None),
            operator=meeting.operator,
            links=meeting.links,
            retractable=True,
        ),
        Existing(
            door_id,
            moved.ref,
            door,
            Origin.PLANNED,
            (1000, 1000),
            end,
            goal_key=moved.goal,
            goal_keys=frozenset(moved.goals),
        ),
    ]
    links = {i for _, i in meeting.links}
    constraints = tuple(
        ExistingConstraint(c.spec, c.frm, c.to, c.why)
        for c in first.constraints
        if c.frm == meeting.id and c.to in links
    )
    assert constraints  # Finishes(Head, req1): the meeting ends with Anna's stay
    goal = Goal(
        f"{meeting.id}/req2",
        ActivityRef("RobotInteraction", "ServeCoffee"),
        Why("goal", "req2 of Meeting::InProgress"),
        parent=meeting.id,
        operator=meeting.operator,
        req_key="req2",
    )
    return replace(
        problem,
        now=now,
        existing=tuple(existing),
        constraints=problem.constraints + constraints,
        goals=(goal,),
        current_contexts=frozenset({meeting.ref}),
        first_new_id=max(a.id for a in first.activities) + 1,
    )


@pytest.mark.parametrize("norms", [NormMode.HARD, NormMode.SOFT])
@pytest.mark.parametrize("door", [Status.FINISHED, Status.RUNNING])
def test_the_knock_is_planned_on_the_move_to_the_door_already_made(
    norms: NormMode, door: Status
) -> None:
    # regression: the replan planned a new move to the door (the finished one was done for
    # "the obligation of entry #4", and the entry planned now is #8), and so at every tick
    problem, first = _first(norms)
    (door_id,) = ids(first, DOOR)
    later = plan(_later(problem, first, 15000, door))
    assert later.status is PlanStatus.PLAN and later.violations == ()
    assert ids(later, DOOR) == [door_id]  # no new move to the door
    (knock,) = ids(later, KNOCK)
    (enter,) = ids(later, ENTER)
    assert constraint(later, "After", knock, door_id)
    assert constraint(later, "Before", knock, enter)
    assert later.activity(knock).start[0] >= 15000 + (1 if door is Status.RUNNING else 0)
    # the obligation has the same name in both plans: it is the same obligation
    assert later.activity(knock).goal == first.activity(ids(first, KNOCK)[0]).goal
    assert later.activity(knock).goal == f"KnockBeforeEntering@{problem_goal(first)}/req1"


def problem_goal(p: Plan) -> str:
    """The key of the coffee goal in plan ``p``."""
    (serve,) = ids(p, SERVE)
    goal = p.activity(serve).goal
    assert goal is not None
    return goal


def test_a_new_behaviour_of_the_value_running_comes_after_it() -> None:
    # regression: the new move to the door overlapped the running one (the same value may
    # overlap on a timeline), so the executive dispatched it at once, pre-empting the first
    problem = problem_at(load_scenario(TRIALS / "office.toml"), 15000, norms=NormMode.OFF)
    running = Existing(
        20,
        ActivityRef("RobotMoveTo", "Door"),
        Status.RUNNING,
        Origin.PLANNED,
        (1000, 1000),
        (15001, None),
        goal_key="another",
        goal_keys=frozenset({"another"}),
    )
    wanted = Goal("goal0", ActivityRef("RobotMoveTo", "Door"), Why("goal", "goal Door"))
    p = plan(
        replace(
            problem,
            existing=(*problem.existing, running),
            goals=(wanted,),
            settings=replace(problem.settings, infer=False),
        )
    )
    assert p.status is PlanStatus.PLAN
    (new,) = [i for i in ids(p, DOOR) if i != 20]
    assert constraint(p, "BeforeOrMeets", 20, new)
    assert p.activity(new).start[0] >= 15001
    # the same goal builds on its own running behaviour instead
    mine = replace(running, goal_key="goal0", goal_keys=frozenset({"goal0"}))
    p = plan(replace(problem, existing=(*problem.existing, mine), goals=(wanted,)))
    assert ids(p, DOOR) == [20]
