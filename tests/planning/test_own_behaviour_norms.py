"""Norms whose Context or Scope is the robot's own behaviour, and obligations of inferred contexts.

A library robot must knock before it enters an office: the trigger of the obligation is an
activity the plan adds, so entering and knocking are decided together (hard: the knock is
planned or the entry is not; soft: the knock is planned unless it costs more than the norm's
weight; off: the plan is measured, the unmet obligation reported).  Then the goals and the
obligations of a context the plan infers: the plan may not take the context as ended unless
its own network says so (the goal, or the obligation, is planned or listed with its reason).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.norms import NormMode
from smtplan.planning.plan import PlanStatus
from smtplan.planning.violations import ViolationKind
from tests.planning.helpers import constraint, ids, plan_text

LIBRARY = """(Domain Library)
(Sensor Door (Values Open Shut))
(Actuator RobotEnter (Values Office Hall))
(Actuator RobotInteraction (Values Knock Greet))
(Operator (Head RobotEnter::Office) (Constraint Duration[2000,2000](Head)))
(Operator (Head RobotInteraction::Knock) (Constraint Duration[500,500](Head)))
(SocialNorm KnockBeforeEntering
  {trigger}
  (Obliged RobotInteraction::Knock)
  (Constraint {constraint})
  {weight})
{cost}
"""

CONTEXT = "(Context RobotEnter::Office)"
SCOPE = "(Context Door::Open)\n  (Scope RobotEnter::Office)"


def library(
    tmp_path: Path,
    *,
    trigger: str = CONTEXT,
    constraint: str = "Before(Obliged, Context)",
    weight: str = "",
    cost: str = "",
    unavailable: bool = False,
) -> str:
    """Write the library domain; return a scenario whose goal is to enter the office."""
    (tmp_path / "lib.ddl").write_text(
        LIBRARY.format(trigger=trigger, constraint=constraint, weight=weight, cost=cost),
        encoding="utf-8",
    )
    text = 'domain = "lib.ddl"\nhorizon = 60000\nend = 20000\n'
    if unavailable:
        text += '[planner]\nunavailable = ["RobotInteraction::Knock"]\n'
    text += '[[sensor]]\nname = "Door"\nreadings = [[0, "Open"]]\n'
    text += '[[goal]]\nactivity = "RobotEnter::Office"\n'
    return text


TRIGGERS = [
    pytest.param(CONTEXT, "Before(Obliged, Context)", id="context"),
    pytest.param(SCOPE, "Before(Obliged, Scope)", id="scope"),
]


@pytest.mark.parametrize(("trigger", "relation"), TRIGGERS)
@pytest.mark.parametrize(("norms", "weight"), [("hard", ""), ("soft", "(Weight 2.5)")])
def test_entering_obliges_the_robot_to_knock_first(
    tmp_path: Path, trigger: str, relation: str, norms: str, weight: str
) -> None:
    # regression: the entry was planned without a knock and the plan reported no violation
    text = library(tmp_path, trigger=trigger, constraint=relation, weight=weight)
    p = plan_text(tmp_path, text, 0, norms=norms)
    assert p.status is PlanStatus.PLAN and p.violations == () and p.cost_violations == 0
    (enter,) = ids(p, "RobotEnter::Office")
    (knock,) = ids(p, "RobotInteraction::Knock")
    assert constraint(p, "Before", knock, enter)
    assert p.activity(knock).end[1] < p.activity(enter).start[1]


def test_a_soft_knock_that_costs_more_than_the_norm_is_skipped_and_reported(
    tmp_path: Path,
) -> None:
    text = library(tmp_path, weight="(Weight 1)", cost="(Cost RobotInteraction::Knock 5)")
    p = plan_text(tmp_path, text, 0, norms="soft")
    assert p.status is PlanStatus.PLAN and ids(p, "RobotInteraction::Knock") == []
    (enter,) = ids(p, "RobotEnter::Office")
    (v,) = p.violations
    assert (v.norm, v.kind, v.mode, v.weight, v.cost) == (
        "KnockBeforeEntering",
        ViolationKind.OBLIGATION,
        NormMode.SOFT,
        1,
        1,
    )
    assert v.activities == (enter,) and v.labels == ("RobotEnter::Office",)
    assert (v.start, v.end) == (0, 2000) and p.cost_violations == 1


def test_a_hard_knock_that_cannot_be_planned_leaves_the_entry_unplanned(tmp_path: Path) -> None:
    text = library(tmp_path, unavailable=True)
    p = plan_text(tmp_path, text, 0, norms="hard")
    assert p.status is PlanStatus.PARTIAL and ids(p, "RobotEnter::Office") == []
    assert p.violations == ()
    (u,) = p.unplanned
    assert u.goal == "RobotEnter::Office"
    assert "norm KnockBeforeEntering obliges RobotInteraction::Knock" in u.reason


@pytest.mark.parametrize(("trigger", "relation"), TRIGGERS)
def test_under_norms_off_the_entry_without_a_knock_is_measured(
    tmp_path: Path, trigger: str, relation: str
) -> None:
    text = library(tmp_path, trigger=trigger, constraint=relation)
    p = plan_text(tmp_path, text, 0, norms="off")
    assert ids(p, "RobotInteraction::Knock") == [] and p.cost_violations == 0
    (enter,) = ids(p, "RobotEnter::Office")
    (v,) = p.violations
    assert (v.kind, v.mode, v.start, v.end) == (ViolationKind.OBLIGATION, NormMode.OFF, 0, 2000)
    assert enter in v.activities


def test_a_quantitative_bound_between_obliged_and_a_planned_context(tmp_path: Path) -> None:
    # knock one to three seconds before entering
    text = library(tmp_path, constraint="Before[1000,3000](Obliged, Context)")
    p = plan_text(tmp_path, text, 0, norms="hard")
    (enter,) = ids(p, "RobotEnter::Office")
    (knock,) = ids(p, "RobotInteraction::Knock")
    assert p.activity(enter).start[0] == 500 + 1000
    assert constraint(p, "Before", knock, enter)


INFERRED = """(Domain Eight)
(Sensor S (Values s t))
(ContextVariable C (Values c))
(Actuator R (Values r))
(Operator (Head C::c) (RequiredState req1 S::s) (Constraint During(Head,req1))
  (RequiredState req2 R::r))
(Operator (Head R::r) (Constraint Duration[800,INF](Head)))
{norm}
"""

MUST_R = """(SocialNorm MustR
  (Context C::c)
  (Obliged R::r)
  (Constraint During(Obliged,Context))
  {weight})"""

INFERRED_SCENARIO = (
    'domain = "d.ddl"\nhorizon = 20000\n[[sensor]]\nname = "S"\nreadings = [[0, "s"]]\n'
)


def test_the_goal_of_an_inferred_context_is_not_taken_as_moot(tmp_path: Path) -> None:
    # regression: the model ended C::c before now (a value the plan never posts), so R::r was
    # neither planned nor listed and the status was 'plan'
    (tmp_path / "d.ddl").write_text(INFERRED.format(norm=""), encoding="utf-8")
    p = plan_text(tmp_path, INFERRED_SCENARIO, 2000)
    assert p.status is PlanStatus.PLAN and p.moot == () and p.unplanned == ()
    assert len(ids(p, "C::c")) == 1
    (r,) = ids(p, "R::r")
    assert p.activity(r).start[0] >= 2000


@pytest.mark.parametrize(("norms", "weight"), [("hard", ""), ("soft", "(Weight 3)")])
def test_an_obligation_of_an_inferred_context_is_planned(
    tmp_path: Path, norms: str, weight: str
) -> None:
    # regression: the obligation was skipped, neither planned nor reported
    (tmp_path / "d.ddl").write_text(
        INFERRED.format(norm=MUST_R.format(weight=weight)), encoding="utf-8"
    )
    p = plan_text(tmp_path, INFERRED_SCENARIO, 2000, norms=norms)
    assert p.status is PlanStatus.PLAN and p.violations == ()
    (ctx,) = ids(p, "C::c")
    (r,) = ids(p, "R::r")
    assert constraint(p, "During", r, ctx)
    # the context lasts past the obliged activity, which starts from now on
    assert p.activity(ctx).end[0] > p.activity(r).end[0] >= 2800


NEVER = """(Domain Eleven)
(Sensor S (Values s t))
(ContextVariable C (Values c))
(Actuator R (Values r))
(Operator (Head C::c) (RequiredState req1 S::s) (Constraint Equals(Head,req1)))
(SocialNorm MustR
  (Context C::c)
  (Obliged R::r)
  (Constraint After(Obliged,Context))
  {weight})
"""


@pytest.mark.parametrize(("norms", "weight"), [("hard", ""), ("soft", "(Weight 2)")])
@pytest.mark.parametrize("at", [0, 5000, None])
def test_an_obligation_of_a_context_that_can_never_be_inferred_is_never_due(
    tmp_path: Path, norms: str, weight: str, at: int | None
) -> None:
    # regression: Z3's "unknown constant e0" (the context was pruned, its obligation kept)
    (tmp_path / "d.ddl").write_text(NEVER.format(weight=weight), encoding="utf-8")
    text = 'domain = "d.ddl"\nhorizon = 20000\n'
    p = plan_text(tmp_path, text, at, norms=norms)
    assert p.status is PlanStatus.PLAN and p.activities == () and p.violations == ()


@pytest.mark.parametrize(("back_on", "knocks"), [(1000, 1), (None, 0)])
def test_an_obligation_switched_back_on_applies_from_that_moment(
    tmp_path: Path, back_on: int | None, knocks: int
) -> None:
    # the norm is off at now (0) and on again from 1 s: an entry that lasts past 1 s is due
    # (it was not: only the enabled window holding now was seen)
    text = library(tmp_path)
    schedule = '[[norms.schedule]]\nat = 0\ndisable = "KnockBeforeEntering"\n'
    if back_on is not None:
        schedule += f'[[norms.schedule]]\nat = {back_on}\nenable = "KnockBeforeEntering"\n'
    text = text.replace("[[sensor]]", schedule + "[[sensor]]")
    p = plan_text(tmp_path, text, 0, norms="hard")
    assert p.status is PlanStatus.PLAN and p.violations == ()
    assert len(ids(p, "RobotInteraction::Knock")) == knocks


def test_an_unmet_obligation_is_due_in_the_plans_own_network(tmp_path: Path) -> None:
    # knocking before a context that started before now is impossible: the obligation is
    # unmet, and the plan's network says why it is due (the context lasts past now); it
    # reported a violation of 0 ms on a context the network let end at 1 ms
    (tmp_path / "d.ddl").write_text(
        INFERRED.format(norm=MUST_R.format(weight="")).replace("During(Obliged", "Before(Obliged"),
        encoding="utf-8",
    )
    p = plan_text(tmp_path, INFERRED_SCENARIO, 2000, norms="hard")
    (ctx,) = ids(p, "C::c")
    assert p.activity(ctx).end[0] == 2001
    (v,) = p.violations
    assert (v.norm, v.kind, v.activities) == ("MustR", ViolationKind.OBLIGATION, (ctx,))
    assert v.start == 2000 and v.end == 2001
    assert "R::r" in {u.goal for u in p.unplanned}
