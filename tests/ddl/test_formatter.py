"""The formatter writes canonical DDL that reads back into an equal model."""

from __future__ import annotations

import pytest

from smtplan.core.refs import ActivityRef, Role
from smtplan.ddl import format_domain, parse_domain
from smtplan.ddl.model import Domain, Operator, Requirement, Variable

SOURCE = """\
; a domain written untidily, with every kind of form
(Domain   Tidy)
(Resource arm 1)
(Sensor Door (Values Open DoNotDisturb))   (Behavior Robot)
(ContextVariable Human)
(Controllable Robot)
(TimelinesToShow Door Robot)
(Cost Robot::Say(hello) 2)
(Property Robot::Say(hello) (Modality Sound) (Loud yes))
(SocialNorm Quiet (Context Door::DoNotDisturb) (Forbidden (Modality Sound)) (Weight 4))
(PlanningOperator (Constraint Duration [ 5 , INF ] ( Head ))
  (Head Robot::Say( hello ))
  (RequiredState req1 Human::Busy) (AchievedState e1 Human::Told)
  (RequiredResource arm ( 1 ))
  (Constraint Release[0,INF](Head,Head)) (Constraint During(Head, req1)))
(Operator (Head Human::Busy) (RequiredState r Door::Open) (Constraint Finishes(Head,r)))
"""

FORMATTED = """\
(Domain Tidy)

(Sensor Door (Values Open DoNotDisturb))
(Actuator Robot)
(ContextVariable Human)

(Resource arm 1)

(TimelinesToShow Door Robot)

(Property Robot::Say(hello) (Modality Sound) (Loud yes))

(Cost Robot::Say(hello) 2)

(SocialNorm Quiet
  (Context Door::DoNotDisturb)
  (Forbidden (Modality Sound))
  (Weight 4)
)

(PlanningOperator
  (Head Robot::Say(hello))
  (RequiredState req1 Human::Busy)
  (AchievedState e1 Human::Told)
  (RequiredResource arm(1))
  (Constraint Duration[5,INF](Head))
  (Constraint Release[0,INF](Head))
  (Constraint During(Head,req1))
)

(Operator
  (Head Human::Busy)
  (RequiredState r Door::Open)
  (Constraint Finishes(Head,r))
)
"""


def test_canonical_text() -> None:
    domain = parse_domain(SOURCE, "tidy.ddl")
    assert format_domain(domain) == FORMATTED
    assert parse_domain(FORMATTED, "again.ddl") == domain


def test_equality_ignores_positions_and_diagnostics_but_not_content() -> None:
    domain = parse_domain(SOURCE, "tidy.ddl")
    again = parse_domain(FORMATTED, "again.ddl")
    assert again.diagnostics != domain.diagnostics  # the Controllable note is gone
    changed = parse_domain(FORMATTED.replace("(Weight 4)", "(Weight 5)"), "x.ddl")
    assert changed != domain


def test_models_that_have_no_ddl_text_are_refused() -> None:
    with pytest.raises(ValueError, match="role undeclared"):
        format_domain(Domain("D", variables=(Variable("X", Role.UNDECLARED),)))
    effect = Requirement("e", ActivityRef("A", "b"), effect=True)
    op = Operator("SimpleOperator", ActivityRef("A", "a"), requirements=(effect,))
    with pytest.raises(ValueError, match="only a PlanningOperator"):
        format_domain(Domain("D", operators=(op,)))
