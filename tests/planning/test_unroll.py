"""Unrolling and pruning a small problem: the candidates, their resolvers, what is blocked and
why, what pruning drops or sets aside."""

from __future__ import annotations

from dataclasses import replace

import pytest

from smtplan.core.errors import PlanningError
from smtplan.core.refs import ActivityRef
from smtplan.core.settings import Settings
from smtplan.planning.prune import prune
from smtplan.planning.unroll import Graph, NodeKind, ResolverKind, unroll
from tests.planning.tiny import DDL, goal, problem


def _table(g: Graph) -> list[tuple[str, NodeKind, list[tuple[ResolverKind, int | None]]]]:
    return [(str(n.ref), n.kind, [(r.kind, r.target) for r in n.resolvers]) for n in g.nodes]


def test_the_candidates_of_a_small_problem() -> None:
    g = unroll(problem(goal()))
    assert _table(g) == [
        ("Place::Hall", NodeKind.EXISTING, []),
        ("Mood::Busy", NodeKind.HYPOTHESIS, [(ResolverKind.EXPAND, None)]),
        ("Robot::Greet", NodeKind.GOAL, [(ResolverKind.EXPAND, None)]),
        ("Place::Hall", NodeKind.REQUIREMENT, [(ResolverKind.UNIFY, 0)]),
        ("Robot::Walk", NodeKind.REQUIREMENT, [(ResolverKind.EXPAND, None)]),
    ]
    assert g.hypotheses == [1] and g.goals == [2] and g.goal_groups == {"g0": [2]}
    assert g.by_existing == {0: 0}
    # the expansions name their requirements' nodes, which point back at them
    assert g.node(1).resolvers[0].children == {"req1": 3}
    assert g.node(2).resolvers[0].children == {"req1": 4}
    assert (g.node(4).parent, g.node(4).key) == (2, "req1")
    assert all(not n.blocked for n in g.nodes)


def test_a_sensor_value_that_was_never_observed_blocks_its_expansion_with_its_reason() -> None:
    # nothing can meet the sensor value: the expansion that needs it is not made (no
    # candidates under it), and it says why, as the requirement's node would have
    g = unroll(problem(goal(), existing=()))
    assert not [n for n in g.nodes if n.ref == ActivityRef("Place", "Hall")]
    (busy,) = [n for n in g.nodes if n.kind is NodeKind.HYPOTHESIS]
    (res,) = busy.resolvers
    assert (res.kind, res.children, busy.blocked) == (ResolverKind.EXPAND, {}, [])
    assert str(res.missing) == (
        "Place::Hall, required by Mood::Busy, has not been observed (a sensor value can only "
        "be met by a reading) (tiny.ddl:6)"
    )
    assert prune(g).dead == {(busy.nid, 0)}


def test_a_sensor_value_an_operator_achieves_is_still_expanded() -> None:
    # a planned effect could meet the value: the requirement is made, and achieved
    from smtplan.ddl import parse_domain

    walk = "(PlanningOperator (Head Robot::Wave) (AchievedState eff1 Place::Hall))"
    p = problem(goal(), existing=())
    p = replace(p, domain=parse_domain(DDL.format(norm=walk), "tiny.ddl"))
    g = unroll(p)
    (hall,) = [n for n in g.nodes if n.ref == ActivityRef("Place", "Hall")]
    assert [r.kind for r in hall.resolvers] == [ResolverKind.ACHIEVE]
    assert all(r.missing is None for n in g.nodes for r in n.resolvers)


def test_an_unavailable_value_is_blocked_instead_of_expanded() -> None:
    walk = ActivityRef("Robot", "Walk")
    g = unroll(problem(goal(), settings=Settings(unavailable=frozenset({walk}))))
    (node,) = [n for n in g.nodes if n.ref == walk]
    assert node.resolvers == []
    assert [(w.kind, w.text) for w in node.blocked] == [
        ("unavailable", "Robot::Walk is unavailable")
    ]


def test_the_expansion_bound_names_the_chain_of_operators() -> None:
    with pytest.raises(PlanningError) as err:
        unroll(problem(goal(), settings=Settings(max_depth=0, infer=False)))
    # it names the goal that recursed and the operator, with the operator's position
    assert str(err.value) == (
        "tiny.ddl:7:1: expansion depth bound 0 reached: goal Robot::Greet recursed through "
        "operator Robot::Greet (tiny.ddl:7) along Robot::Greet -> Robot::Walk; "
        "raise [planner] max_depth if the domain really needs deeper plans"
    )


def test_pruning_drops_what_rests_on_evidence_never_observed() -> None:
    full = unroll(problem(goal(), existing=()))
    g = prune(full)
    # the hypothesis Mood::Busy needs Place::Hall, which was never observed
    assert g.hypotheses == [] and g.dead == {(0, 0)}
    assert g.alive == {1, 2}  # Robot::Greet and the Robot::Walk it needs
    # the unpruned graph keeps the hypothesis (its expansion says why it cannot be made)
    assert g.full is full and [n.nid for n in full] == [0, 1, 2]


def test_pruning_drops_an_expansion_beyond_a_resources_capacity() -> None:
    g = prune(unroll(problem(goal("Wave"))))
    (wave,) = [n.nid for n in g.nodes if n.ref == ActivityRef("Robot", "Wave")]
    assert (wave, 0) in g.dead and not g.is_alive(wave)


def test_existing_activities_nothing_can_touch_are_passive() -> None:
    g = prune(unroll(problem(settings=Settings(infer=False))))
    assert g.passive == {0} and g.alive == set()
    # with a hypothesis that may unify with the reading, the reading matters
    g = prune(unroll(problem()))
    assert g.passive == set() and 0 in (g.alive or set())


def test_a_context_required_again_is_not_re_inferred_from_a_committed_inference_s_evidence() -> (
    None
):
    # Mood::Busy was inferred from the hall reading; a behaviour that needs Mood::Busy is
    # served by that inference (unification), not by a second one resting on the same reading
    from smtplan.core.why import Why
    from smtplan.ddl import parse_domain
    from smtplan.planning.problem import Origin, Status
    from tests.planning.tiny import hall

    ddl = DDL.replace(
        "(Operator (Head Robot::Wave) (RequiredResource arm(2)))",
        "(Operator (Head Robot::Wave) (RequiredState req1 Mood::Busy))",
    ).format(norm="")
    # inferred over the same span as the reading (tiny's hall), resting on it
    busy = hall(
        id=1,
        ref=ActivityRef("Mood", "Busy"),
        status=Status.INFERRED,
        origin=Origin.INFERRED,
        links=(("req1", 0),),
        why=Why("inference", "Mood::Busy inferred from the hall"),
    )
    p = problem(goal("Wave"), existing=(hall(), busy))
    g = unroll(replace(p, domain=parse_domain(ddl, "tiny.ddl")))
    (need,) = [
        n
        for n in g.nodes
        if n.ref == ActivityRef("Mood", "Busy") and n.kind is NodeKind.REQUIREMENT
    ]
    unify = [r.target for r in need.resolvers if r.kind is ResolverKind.UNIFY]
    (expand,) = [r for r in need.resolvers if r.kind is ResolverKind.EXPAND]
    assert g.by_existing[1] in unify and expand.missing is not None and not expand.children
    assert "Place::Hall, required by Mood::Busy, has not been observed" in str(expand.missing)
