"""Obligation norms: what their constraint arguments name, how their Scope limits them, and how
a kept, a broken soft and an impossible hard obligation are reported.

The domain is small and inline: a robot that must greet while someone is in the hall and the
light is on.  The hall and the light are facts with fixed times, so every bound is known:
the context Place::Hall holds over [0, 10000], the scope Light::On over [3000, 5000] unless a
test says otherwise.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from smtplan.core.norms import NormMode
from smtplan.ddl import load_domain
from smtplan.planning.violations import Violation, ViolationKind
from tests.planning.helpers import DOMAINS, TRIALS, constraint, ids, plan_file, plan_text

DOMAIN = """(Domain Duty)
(Sensor Place (Values Hall Room))
(Sensor Light (Values On Off))
(Actuator Robot (Values Greet Wave))
(Operator (Head Robot::Greet) (Constraint Duration[100, 200](Head)))
(SocialNorm GreetInLight
  (Context Place::Hall)
  {scope}
  (Obliged Robot::Greet)
  {constraint}
  {weight})
"""

FACT = '[[fact]]\nactivity = "{ref}"\nconstraints = ["Release[{s},{s}]", "Deadline[{e},{e}]"]\n'


def _scenario(
    tmp_path: Path,
    *,
    constraint: str = "(Constraint During(Obliged, Scope))",
    scope: str | None = "Light::On",
    weight: int | None = None,
    light: tuple[int, int] | None = (3000, 5000),
    unavailable: bool = False,
) -> str:
    """Write the domain; return the scenario text (facts: the hall, then the light)."""
    (tmp_path / "duty.ddl").write_text(
        DOMAIN.format(
            scope=f"(Scope {scope})" if scope else "",
            constraint=constraint,
            weight=f"(Weight {weight})" if weight is not None else "",
        ),
        encoding="utf-8",
    )
    text = 'domain = "duty.ddl"\nhorizon = 100000\n'
    if unavailable:
        text += '[planner]\nunavailable = ["Robot::Greet"]\n'
    text += FACT.format(ref="Place::Hall", s=0, e=10000)
    if light is not None:
        text += FACT.format(ref="Light::On", s=light[0], e=light[1])
    return text


def _norm_line(tmp_path: Path) -> int:
    norm = load_domain(tmp_path / "duty.ddl").norm("GreetInLight")
    assert norm is not None and norm.pos is not None
    return norm.pos.line


HALL, LIGHT = 0, 1  # the facts' activity ids


@pytest.mark.parametrize(
    ("written", "start", "end"),
    [
        # the scope is [3000, 5000]: strictly inside it
        ("During(Obliged, Scope)", (3001, 4899), (3101, 4999)),
        ("Contains(Scope, Obliged)", (3001, 4899), (3101, 4999)),
        # before the scope starts: placed by the constraint, outside the period itself
        ("Before(Obliged, Scope)", (0, 2899), (100, 2999)),
        # the context is [0, 10000]
        ("During(Obliged, Context)", (1, 9899), (101, 9999)),
        ("After(Obliged, Context)", (10001, 99900), (10101, 100000)),
    ],
)
def test_constraint_arguments_name_obliged_context_and_scope(
    tmp_path: Path, written: str, start: tuple[int, int], end: tuple[int, int]
) -> None:
    text = _scenario(tmp_path, constraint=f"(Constraint {written})")
    p = plan_text(tmp_path, text)
    assert p.status == "plan" and p.violations == ()
    (greet,) = ids(p, "Robot::Greet")
    assert (p.activity(greet).start, p.activity(greet).end) == (start, end)
    kind, args = written.split("(")
    first, second = (a.strip(" )") for a in args.split(","))
    node = {"Obliged": greet, "Context": HALL, "Scope": LIGHT}
    assert constraint(p, kind, node[first], node[second])


@pytest.mark.parametrize("norms", ["hard", "soft"])
@pytest.mark.parametrize(
    ("light", "due"),
    [
        ((3000, 5000), True),
        ((8000, 20000), True),  # the hall and the light overlap over [8000, 10000)
        ((20000, 30000), False),  # the light comes on after the hall is empty
        (None, False),  # the light is never on
    ],
)
def test_an_obligation_applies_only_while_its_context_and_scope_both_hold(
    tmp_path: Path, norms: str, light: tuple[int, int] | None, due: bool
) -> None:
    text = _scenario(
        tmp_path, constraint="(Constraint During(Obliged, Context))", weight=7, light=light
    )
    p = plan_text(tmp_path, text, norms=norms)
    assert p.status == "plan" and p.violations == () and p.cost_violations == 0
    assert len(ids(p, "Robot::Greet")) == (1 if due else 0)


def test_an_obligation_whose_period_is_over_by_now_is_not_due(tmp_path: Path) -> None:
    # at 6000 the light went off at 5000: nothing is due any more, not even a violation
    text = _scenario(tmp_path, weight=7, unavailable=True)
    p = plan_text(tmp_path, text, 6000, norms="soft")
    assert p.status == "plan" and p.violations == () and p.cost_violations == 0
    p = plan_text(tmp_path, text, 6000, norms="hard")
    assert p.status == "plan" and p.unplanned == ()


def test_an_obligation_without_a_scope_applies_while_its_context_holds(tmp_path: Path) -> None:
    text = _scenario(tmp_path, constraint="(Constraint During(Obliged, Context))", scope=None)
    p = plan_text(tmp_path, text)
    (greet,) = ids(p, "Robot::Greet")
    assert constraint(p, "During", greet, HALL)


@pytest.mark.parametrize("norms", ["hard", "soft"])
def test_a_satisfied_obligation_costs_nothing(tmp_path: Path, norms: str) -> None:
    p = plan_text(tmp_path, _scenario(tmp_path, weight=7), norms=norms)
    assert p.status == "plan" and p.optimal
    (greet,) = ids(p, "Robot::Greet")
    assert p.activity(greet).goal == f"GreetInLight@x{HALL}&x{LIGHT}"
    assert p.violations == () and p.cost_violations == 0 and p.unplanned == ()
    assert p.to_json()["violations"] == []


def _broken(start: int, end: int) -> Violation:
    """The violation of GreetInLight over ``[start, end)``: the hall and the light."""
    return Violation(
        "GreetInLight",
        NormMode.SOFT,
        7,
        start,
        end,
        (HALL, LIGHT),
        ("Place::Hall", "Light::On"),
        ViolationKind.OBLIGATION,
    )


@pytest.mark.parametrize(("at", "duration"), [(0, 2000), (4000, 1000)])
def test_a_broken_soft_obligation_is_reported_with_its_weight_and_duration(
    tmp_path: Path, at: int, duration: int
) -> None:
    # Greet cannot be planned: the soft norm is broken for the part of [3000, 5000) from now on
    text = _scenario(tmp_path, weight=7, unavailable=True)
    p = plan_text(tmp_path, text, at, norms="soft")
    assert p.status == "plan" and p.unplanned == ()
    assert ids(p, "Robot::Greet") == []
    assert p.violations == (_broken(5000 - duration, 5000),)
    assert p.cost_violations == 7
    assert p.to_json()["violations"] == [
        {
            "norm": "GreetInLight",
            "kind": "obligation",
            "mode": "soft",
            "weight": 7,
            "start": 5000 - duration,
            "end": 5000,
            "duration_ms": duration,
            "activities": [HALL, LIGHT],
            "labels": ["Place::Hall", "Light::On"],
        }
    ]
    assert "GreetInLight (weight 7) activities #0, #1" in p.to_text()


def test_a_soft_obligation_that_the_constraints_make_impossible_is_a_violation(
    tmp_path: Path,
) -> None:
    # the light is on for 50 ms, a greeting lasts at least 100 ms
    text = _scenario(tmp_path, weight=7, light=(3000, 3050))
    p = plan_text(tmp_path, text, norms="soft")
    assert p.status == "plan" and ids(p, "Robot::Greet") == []
    assert p.violations == (_broken(3000, 3050),)


@pytest.mark.parametrize("weight", [None, 7])  # --norms hard ignores weights
def test_a_hard_impossible_obligation_names_the_norm_and_its_line(
    tmp_path: Path, weight: int | None
) -> None:
    text = _scenario(tmp_path, weight=weight, unavailable=True)
    p = plan_text(tmp_path, text, norms="hard")
    # the plan breaks the norm and says so (a run will count it), at no cost under hard norms
    assert p.status == "partial" and p.cost_violations == 0
    assert p.violations == (replace(_broken(3000, 5000), mode=NormMode.HARD, weight=weight),)
    (u,) = p.unplanned
    assert u.goal == "Robot::Greet"
    assert u.key == f"GreetInLight@x{HALL}&x{LIGHT}"
    line = _norm_line(tmp_path)
    assert u.reason.startswith(
        "norm GreetInLight obliges Robot::Greet while Place::Hall and Light::On hold "
        f"(duty.ddl:{line})"
    )
    assert "Robot::Greet unavailable in this scenario" in u.reason
    assert p.to_json()["unplanned"] == [{"goal": "Robot::Greet", "reason": u.reason}]


def test_a_hard_obligation_its_constraint_makes_impossible_names_the_constraint(
    tmp_path: Path,
) -> None:
    text = _scenario(tmp_path, light=(3000, 3050))
    p = plan_text(tmp_path, text, norms="hard")
    assert p.status == "partial"
    (u,) = p.unplanned
    line = _norm_line(tmp_path)
    assert "norm GreetInLight obliges Robot::Greet" in u.reason
    assert f"(duty.ddl:{line})" in u.reason
    # the constraint is written four lines below the norm's head
    assert f"During(Obliged,Scope) of norm GreetInLight (duty.ddl:{line + 4})" in u.reason
    assert "Duration[100,200](Head) in operator Robot::Greet (duty.ddl:5)" in u.reason


def test_no_obligation_under_norms_off_but_the_plan_is_measured(tmp_path: Path) -> None:
    # nothing is planned for the norm, but the plan says what the norm would say (as a run
    # measures it): it was reported as keeping every norm
    text = _scenario(tmp_path, weight=7, unavailable=True)
    p = plan_text(tmp_path, text, norms="off")
    assert p.status == "plan" and p.unplanned == () and p.cost_violations == 0
    assert p.violations == (replace(_broken(3000, 5000), mode=NormMode.OFF),)
    text = _scenario(tmp_path, weight=7)
    p = plan_text(tmp_path, text, norms="off")
    assert ids(p, "Robot::Greet") == [] and len(p.violations) == 1


def test_an_inferred_context_names_its_obligation_by_its_plan_id() -> None:
    # WelcomeAtSchool (hospital-norms.ddl) is triggered by the InTheSchool hypothesis
    p = plan_file(TRIALS / "trial1.toml", 50000, domain=DOMAINS / "hospital-norms.ddl")
    (school,) = ids(p, "ChildState::InTheSchool")
    (welcome,) = ids(p, "RobotInteraction::Welcome")
    assert f"WelcomeAtSchool@x{school}" in p.activity(welcome).goals
    assert constraint(p, "During", welcome, school)


def test_the_quicker_of_two_obliged_values_is_chosen_for_the_earliest_end(tmp_path: Path) -> None:
    # the only choice is between the obligation's alternatives: Greet lasts 5 s, Wave 0.1 s;
    # both cost nothing, so the earliest makespan decides (it was skipped: no other choice)
    (tmp_path / "duty.ddl").write_text(
        "(Domain Duty)\n(Sensor Place (Values Hall Room))\n"
        "(Actuator Robot (Values Greet Wave))\n"
        "(Operator (Head Robot::Greet) (Constraint Duration[5000, 5000](Head)))\n"
        "(Operator (Head Robot::Wave) (Constraint Duration[100, 100](Head)))\n"
        "(SocialNorm Acknowledge (Context Place::Hall) (Obliged Robot::Greet Robot::Wave))\n",
        encoding="utf-8",
    )
    text = 'domain = "duty.ddl"\nhorizon = 100000\n' + FACT.format(ref="Place::Hall", s=0, e=10000)
    p = plan_text(tmp_path, text, at=0)
    robot = [a.ref for a in p.activities if a.ref.variable == "Robot"]
    assert [str(r) for r in robot] == ["Robot::Wave"]
    assert p.optimal
