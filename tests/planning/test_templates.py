"""The per-domain templates: compiled once per domain object, the same labels and placements as
computing them afresh, gone with their domain."""

from __future__ import annotations

import gc
from dataclasses import replace

import pytest

from smtplan.core.refs import ActivityRef
from smtplan.core.relations import RELATIONS
from smtplan.core.why import Why
from smtplan.ddl import parse_domain
from smtplan.planning import templates as templates_module
from smtplan.planning.templates import obligation_why, templates
from smtplan.planning.violations import conditions, placements
from tests.planning import tiny

NORMS = """(Domain Norms)
(Sensor Place (Values Hall Room))
(ContextVariable Mood (Values Busy Calm))
(Actuator Robot (Values Greet Walk Knock Wave))
(Property Robot::Knock (Polite yes))
(Property Robot::Wave (Polite yes))
(Operator (Head Mood::Busy) (RequiredState req1 Place::Hall) (Constraint During(Head,req1)))
(Operator (Head Mood::Busy) (RequiredState req1 Place::Room) (Constraint Equals(Head,req1)))
(Operator (Head Mood::Calm) (RequiredState req1 Place::Room))
(PlanningOperator (Head Robot::Walk) (AchievedState eff1 Place::Room)
  (Constraint Meets(Head,eff1)) (Constraint Duration[500,INF](Head)))
(SocialNorm Polite (Context Place::Room) (Obliged Robot::Greet) (Obliged (Polite yes))
  (Constraint During(Obliged,Context)) (Constraint Duration[1,5](Context)))
"""


def test_one_compilation_per_domain_object() -> None:
    dom = tiny.domain(tiny.NORM)
    assert templates(dom) is templates(dom)
    # an equal domain read again is another object: its own templates
    assert templates(tiny.domain(tiny.NORM)) is not templates(dom)


def test_the_templates_go_with_their_domain() -> None:
    dom = tiny.domain()
    templates(dom)
    key = id(dom)
    assert key in templates_module._CACHE
    del dom
    gc.collect()
    assert key not in templates_module._CACHE


def test_operator_templates_are_the_labels_computed_afresh() -> None:
    dom = parse_domain(NORMS, "norms.ddl")
    tpl = templates(dom)
    for i, op in enumerate(dom.operators):
        ot = tpl.operator(op)
        assert ot is tpl.operator(op)
        assert ot.index == i == dom.operators.index(op)
        assert [p.spec for p in ot.constraints] == list(op.constraints)
        for p in ot.constraints:
            assert p.why == Why("domain", f"{p.spec} in operator {op.head}")
            assert p.why.pos == p.spec.pos
            assert p.binary == (len(p.spec.args) > 1 and RELATIONS[p.spec.type].arity == 2)
        assert [r for r, _ in ot.requirements] == list(op.requirements)
        for req, why in ot.requirements:
            assert why == Why("domain", f"{req.key} {req.ref} of operator {op.head}", req.pos)
        assert set(ot.achieving) == {r.key for r in op.effects}
    walk = dom.operators[3]
    assert templates(dom).operator(walk).achieving["eff1"] == Why(
        "domain", "operator Robot::Walk achieving Place::Room", walk.pos
    )


def test_an_operator_of_another_domain_has_no_position_and_is_not_kept() -> None:
    dom = tiny.domain()
    foreign = replace(dom.operators[1], index=99)
    tpl = templates(dom)
    assert tpl.operator(foreign).index == -1
    assert tpl.operator(foreign) is not tpl.operator(foreign)


def test_equal_operators_take_the_first_position_as_index_does() -> None:
    dom = tiny.domain()
    copy = replace(dom.operators[0])  # equal to the first, another object
    again = replace(dom, operators=(*dom.operators, copy))
    assert templates(again).operator(copy).index == again.operators.index(copy) == 0


def test_context_heads_once_each_in_file_order() -> None:
    dom = parse_domain(NORMS, "norms.ddl")
    heads = templates(dom).context_heads
    assert [ref for ref, _ in heads] == [ActivityRef("Mood", "Busy"), ActivityRef("Mood", "Calm")]
    _, why = heads[0]
    assert why == Why("inference", "Mood::Busy may be inferred now")
    assert why.pos == dom.operators[0].pos


def test_norm_templates() -> None:
    dom = parse_domain(NORMS, "norms.ddl")
    norm = dom.norms[0]
    tpl = templates(dom)
    nt = tpl.norm(norm)
    assert [p.spec for p in nt.placements] == list(placements(norm))
    assert [p.spec for p in nt.conditions] == list(conditions(norm))
    assert nt.placements[0].why == Why(
        "norm", f"{nt.placements[0].spec} of norm Polite", nt.placements[0].spec.pos
    )
    ob = tpl.obliged(norm)
    values = [ActivityRef("Robot", v) for v in ("Greet", "Knock", "Wave")]
    assert list(ob.values) == values
    assert list(ob.alternative_whys) == [obligation_why(norm, [v]) for v in values]
    assert ob.why == obligation_why(norm, values)
    assert "obliges Robot::Greet or Robot::Knock or Robot::Wave while Place::Room holds" in (
        ob.why.text
    )


def test_a_norm_of_another_domain() -> None:
    dom = parse_domain(NORMS, "norms.ddl")
    other = parse_domain(NORMS, "norms.ddl").norms[0]
    tpl = templates(dom)
    assert [p.spec for p in tpl.norm(other).placements] == list(placements(other))
    assert tpl.norm(other) is not tpl.norm(other)
    with pytest.raises(KeyError, match="norm Polite is not a norm of this domain"):
        tpl.obliged(other)
