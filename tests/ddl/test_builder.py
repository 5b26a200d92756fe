"""What the reader builds from good input: forms, values, constraints, warnings and notes."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.errors import Severity, SmtPlanError, SourcePos
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.relations import RELATIONS
from smtplan.ddl import load_domain, parse_domain
from smtplan.ddl.model import ConstraintSpec, Pattern
from tests.ddl.cases import CORPUS, DOMAINS


def _messages(text: str) -> list[tuple[str, int, int, str]]:
    """Return the diagnostics of a domain text as (severity, line, col, message)."""
    domain = parse_domain(text, "d.ddl")
    return [
        (d.severity.value, d.pos.line if d.pos else 0, d.pos.col if d.pos else 0, d.message)
        for d in domain.diagnostics
    ]


def test_roles_values_and_spellings() -> None:
    domain = parse_domain(
        "(Domain D)\n(Sensor Door (Values Open DoNotDisturb))\n(ContextVariable C)\n"
        "(Actuator A (Values Go() Stop()))\n(Behavior B)\n",
        "d.ddl",
    )
    assert [(v.name, v.role, v.values) for v in domain.variables] == [
        ("Door", Role.SENSOR, ("Open", "DoNotDisturb")),
        ("C", Role.CONTEXT, None),
        ("A", Role.ACTUATOR, ("Go()", "Stop()")),
        ("B", Role.ACTUATOR, None),
    ]
    assert domain.source == "d.ddl"
    assert domain.pos == SourcePos("d.ddl", 1, 1)
    assert domain.variables[1].pos == SourcePos("d.ddl", 3, 1)


def test_values_are_opaque_with_whitespace_removed() -> None:
    domain = parse_domain(
        "(Domain D)\n(SimpleOperator\n (Head Robot::MoveTo(?from, ?to))\n"
        "  (RequiredState req1 Robot::At( ?from ))\n"
        " (RequiredState req2 Place::Kitchen::Table)\n"
        " (RequiredState req3 Flag::true))\n",
        "d.ddl",
    )
    op = domain.operators[0]
    assert op.head == ActivityRef("Robot", "MoveTo(?from,?to)")
    assert [r.ref for r in op.requirements] == [
        ActivityRef("Robot", "At(?from)"),
        ActivityRef("Place", "Kitchen::Table"),  # split at the first "::"
        ActivityRef("Flag", "true"),
    ]


def test_a_group_after_a_blank_is_not_part_of_the_value() -> None:
    with pytest.raises(SmtPlanError) as info:
        parse_domain("(Domain D)\n(SimpleOperator (Head R::Go ()))\n", "d.ddl")
    assert str(info.value) == (
        "d.ddl:2:29: unexpected '(...)': the form is written (Head Variable::Value)"
    )


def test_the_papers_operator_keyword_and_whitespace_inside_constraints() -> None:
    domain = load_domain(DOMAINS / "hospital.ddl")
    follow = domain.operators_with_head(ActivityRef("RobotInteraction", "FollowMe"))[0]
    assert follow.kind == "Operator"
    assert follow.constraints == (
        ConstraintSpec("After", (), ("Head", "req1")),
        ConstraintSpec("Duration", ((1500, None),), ("req1",)),
        ConstraintSpec("Duration", ((2000, 20000),), ("Head",)),
    )
    assert [op.index for op in domain.operators] == list(range(12))
    assert follow.pos is not None and follow.pos.line == 87


@pytest.mark.parametrize("name", sorted(RELATIONS))
def test_every_relation_type_reads_with_defaults_and_with_bounds(name: str) -> None:
    spec = RELATIONS[name]
    groups = "".join("[1,INF]" if strict else "[0,INF]" for strict in spec.strict)
    args = "(Head)" if spec.unary else "(Head,req1)"
    text = (
        "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Head R::a)\n (RequiredState req1 R::b)\n"
        f" (Constraint {name}{args})\n (Constraint {name}{groups}{args}))\n"
    )
    op = parse_domain(text, "d.ddl").operators[0]
    expected_bounds = tuple((1 if s else 0, None) for s in spec.strict)
    assert [(c.type, c.bounds, c.args) for c in op.constraints] == [
        (name, (), ("Head",) if spec.unary else ("Head", "req1")),
        (name, expected_bounds, ("Head",) if spec.unary else ("Head", "req1")),
    ]


@pytest.mark.parametrize("name", ["Duration", "Release", "Deadline", "At", "Forever"])
def test_unary_types_accept_the_originals_x_x_spelling_on_head_too(name: str) -> None:
    groups = "[0,INF]" * RELATIONS[name].params
    text = (
        "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Head R::a)\n (RequiredState req1 R::b)\n"
        f" (Constraint {name}{groups}(Head,Head))\n (Constraint {name}{groups}(req1, req1))\n"
        f" (Constraint {name}{groups}(req1)))\n"
    )
    op = parse_domain(text, "d.ddl").operators[0]
    assert [c.args for c in op.constraints] == [("Head",), ("req1",), ("req1",)]
    assert op.constraints[1] == op.constraints[2]


def test_bounds_inf_minus_inf_and_negative_numbers() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Head R::a)\n (RequiredState req1 R::b)\n"
        " (Constraint StartsOrStartedBy[-INF, 5](Head,req1))\n"
        " (Constraint EndsOrEndedBy[-10,-2](Head,req1))\n"
        " (Constraint At [0, INF] [100, 200] (Head)))\n"
    )
    op = parse_domain(text, "d.ddl").operators[0]
    assert [c.bounds for c in op.constraints] == [
        ((None, 5),),
        ((-10, -2),),
        ((0, None), (100, 200)),
    ]


def test_several_constraints_on_one_pair_are_all_kept_in_file_order() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Head R::a)\n (RequiredState req1 R::b)\n"
        " (Constraint During(Head,req1))\n (Constraint Meets(Head,req1))\n"
        " (Constraint Duration[5,INF](Head))\n (Constraint Duration[7,9](Head)))\n"
    )
    op = parse_domain(text, "d.ddl").operators[0]
    assert [str(c) for c in op.constraints] == [
        "During(Head,req1)",
        "Meets(Head,req1)",
        "Duration[5,INF](Head)",
        "Duration[7,9](Head)",
    ]


def test_constraints_may_name_keys_defined_later() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Constraint During(Head,req1))\n"
        " (Head R::a)\n (RequiredState req1 R::b))\n"
    )
    op = parse_domain(text, "d.ddl").operators[0]
    assert op.constraints[0].args == ("Head", "req1")
    assert op.requirement("req1").ref == ActivityRef("R", "b")


def test_achieved_state_is_an_effect_only_in_a_planning_operator() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n"
        "(PlanningOperator\n (Head R::a)\n (AchievedState e1 R::b))\n"
        "(SimpleOperator\n (Head R::c)\n (AchievedState e1 R::b))\n"
    )
    domain = parse_domain(text, "d.ddl")
    assert [r.effect for op in domain.operators for r in op.requirements] == [True, False]
    assert [(op.index, req.key) for op, req in domain.achievers(ActivityRef("R", "b"))] == [
        (0, "e1")
    ]
    assert [str(d) for d in domain.diagnostics] == [
        "d.ddl:8:2: note: AchievedState in a SimpleOperator is a plain requirement "
        "(only a PlanningOperator has effects, as in the original)"
    ]


def test_resources_and_uses() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n(Resource arm 1)\n(Resource power 6)\n"
        "(SimpleOperator\n (Head R::a)\n (RequiredResource arm(1))\n"
        " (RequiredResource power (7)))\n"
    )
    domain = parse_domain(text, "d.ddl")
    assert [(u.resource, u.amount) for u in domain.operators[0].resources] == [
        ("arm", 1),
        ("power", 7),
    ]
    assert domain.resource("power") is not None and domain.resource("power").capacity == 6
    assert _messages(text) == [
        (
            "warning",
            8,
            2,
            "R::a uses 7 of power, whose capacity is 6: this operator can never be applied",
        )
    ]


def test_warnings_undeclared_variable_head_on_sensor_and_unproduced_values() -> None:
    text = (
        "(Domain D)\n(Sensor S)\n(ContextVariable C)\n(Actuator A)\n"
        "(SimpleOperator\n (Head S::on)\n (RequiredState req1 A::beep))\n"
        "(SimpleOperator\n (Head C::busy)\n (RequiredState req1 C::idle)\n"
        " (RequiredState req2 Other::x)\n (RequiredState req3 S::off))\n"
    )
    assert _messages(text) == [
        (
            "warning",
            6,
            8,
            "operator head on sensor S: sensor values come only from readings, so this "
            "operator never justifies S::on",
        ),
        (
            "warning",
            10,
            22,
            "nothing produces C::idle: no operator has it as head or effect, and C is neither "
            "a Sensor nor an Actuator",
        ),
        (
            "warning",
            11,
            22,
            "variable Other is used but never declared (Sensor, ContextVariable or Actuator): "
            "it is an ordinary state variable",
        ),
        (
            "warning",
            11,
            22,
            "nothing produces Other::x: no operator has it as head or effect, and Other is "
            "neither a Sensor nor an Actuator",
        ),
    ]


def test_an_undeclared_variable_is_reported_once_at_its_first_use() -> None:
    text = (
        "(Domain D)\n(SimpleOperator\n (Head Robot::a)\n (RequiredState req1 Robot::b))\n"
        "(SimpleOperator\n (Head Robot::b))\n"
    )
    assert [m[1:3] for m in _messages(text) if "never declared" in m[3]] == [(3, 8)]


def test_relation_notes_and_the_disjunction_warning() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n(SimpleOperator\n (Head R::a)\n (RequiredState req1 R::b)\n"
        " (Constraint StartStart(Head,req1))\n (Constraint EndsDuring(Head,req1))\n"
        " (Constraint DisjunctionRelation(Head,req1)))\n"
    )
    assert _messages(text) == [
        ("note", 6, 2, "StartStart is a deprecated spelling of StartsOrStartedBy"),
        ("note", 7, 2, "EndsDuring: the original posts nothing; smtplan posts B.S < A.E < B.E"),
        ("warning", 8, 2, "DisjunctionRelation has no effect (a placeholder in the original too)"),
    ]


def test_ignored_keywords_and_timelines() -> None:
    text = (
        "(Domain D)\n(Actuator R)\n(Controllable R)\n(Observable Eye)\n(TimelinesToShow R Ghost)\n"
    )
    domain = parse_domain(text, "d.ddl")
    assert domain.ignored == (
        ("Controllable", SourcePos("d.ddl", 3, 1)),
        ("Observable", SourcePos("d.ddl", 4, 1)),
    )
    assert domain.timelines_to_show == ("R", "Ghost")
    assert _messages(text) == [
        ("note", 3, 1, "(Controllable R) has no effect and is ignored, as in the original"),
        ("note", 4, 1, "(Observable Eye) has no effect and is ignored, as in the original"),
        ("warning", 5, 20, "TimelinesToShow names Ghost, which the domain never uses"),
    ]


def test_comments_anywhere_on_a_line() -> None:
    text = (
        "(Domain D) ; the name\n(Actuator R)\n(SimpleOperator\n"
        " (Head R::a) # (Head R::b) would be read by the original\n"
        " (RequiredState req1 R::c)) ; done\n"
    )
    op = parse_domain(text, "d.ddl").operators[0]
    assert op.head == ActivityRef("R", "a")


def test_norms_properties_and_costs_of_the_hospital_norms_domain() -> None:
    domain = load_domain(DOMAINS / "hospital-norms.ddl")
    quiet, welcome = domain.norms
    assert quiet.name == "QuietNearSleepers"
    assert quiet.context == ActivityRef("SocialContext", "Silent")
    assert quiet.scope == ActivityRef("ChildLocation", "Bedroom")
    assert quiet.forbidden == (Pattern(attribute=("Modality", "Sound")),)
    assert (quiet.weight, quiet.hard) == (10, False)
    assert welcome.obliged == (Pattern(ref=ActivityRef("RobotInteraction", "Welcome")),)
    assert welcome.constraints == (ConstraintSpec("During", (), ("Obliged", "Context")),)
    assert welcome.hard
    follow = ActivityRef("RobotInteraction", "FollowMe")
    assert domain.attributes(follow) == {"Modality": "Sound"}
    assert domain.cost(ActivityRef("RobotInteraction", "DisplayFollowMe")) == 3
    assert domain.matches(quiet.forbidden[0], follow)


def test_norm_with_several_pattern_forms_and_a_weight_of_zero() -> None:
    text = (
        "(Domain D)\n(ContextVariable C)\n(Actuator R)\n"
        "(Property R::a (Loud yes) (Modality Sound))\n"
        "(SocialNorm N\n (Context C::x)\n (Forbidden R::a (Loud yes))\n (Forbidden R::b)\n"
        " (Weight 0))\n(SimpleOperator (Head C::x))\n"
    )
    norm = parse_domain(text, "d.ddl").norms[0]
    assert [str(p) for p in norm.forbidden] == ["R::a", "(Loud yes)", "R::b"]
    assert norm.weight == 0


def test_load_domain_reports_a_missing_file_in_one_line(tmp_path: Path) -> None:
    missing = tmp_path / "nope.ddl"
    with pytest.raises(SmtPlanError) as info:
        load_domain(missing)
    assert str(info.value) == f"no such domain file: {missing}"


def test_load_domain_reports_a_binary_file_in_one_line(tmp_path: Path) -> None:
    path = tmp_path / "bin.ddl"
    path.write_bytes(b"(Domain D)\n\xff\xfe")
    with pytest.raises(SmtPlanError) as info:
        load_domain(path)
    assert str(info.value) == f"{path}:2:1: not UTF-8 text: byte 0xff cannot start a character"


def test_diagnostics_are_sorted_by_position_and_have_severities() -> None:
    path = CORPUS / "domains" / "testPlanningEffects.ddl"
    if not path.is_file():
        pytest.skip("the meta-CSP corpus is not present")
    domain = load_domain(path)
    positions = [(d.pos.line, d.pos.col) for d in domain.diagnostics if d.pos]
    assert positions == sorted(positions)
    assert {d.severity for d in domain.diagnostics} == {Severity.WARNING}
