"""The passive part of a step's plan networks, built once and shared: the same plans as whole."""

from __future__ import annotations

from dataclasses import replace

import pytest

from smtplan.app.bench.inference import with_extra
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.planning.build import Builder, Built, PassiveCache, build
from smtplan.planning.encoder import Model, encode
from smtplan.planning.entail import refine
from smtplan.planning.problem import Existing, ExistingConstraint, Origin, Problem, Status
from smtplan.planning.prune import prune
from smtplan.planning.search import search
from smtplan.planning.snapshot import problem_at
from smtplan.planning.unroll import Graph, unroll
from smtplan.scenario.loader import load_scenario
from smtplan.temporal.stn import NegativeCycleError
from tests.planning.helpers import DOMAINS, TRIALS


def _past(problem: Problem, n: int, *, broken: bool = False) -> Problem:
    """``problem`` with a past nothing can touch: ``n`` visits apart from each other, a chain
    of rounds tied by constraints (one stated twice), and a lamp that is still on."""
    rounds = [
        Existing(
            id=20_000 + i,
            ref=ActivityRef("Rounds", "Round"),
            status=Status.OBSERVED,
            origin=Origin.OBSERVED,
            start=(100 * i, None),
            end=(None, 100 * i + 400),
            why=Why("fact", f"round {i}"),
        )
        for i in range(4)
    ]
    lamp = Existing(
        id=20_050,
        ref=ActivityRef("Lamp", "On"),
        status=Status.OBSERVED,
        origin=Origin.OBSERVED,
        start=(0, 0),
        ongoing=True,
        expected_end=9000,
        why=Why("fact", "the lamp is on"),
    )
    tied = [
        ExistingConstraint(
            ConstraintSpec("BeforeOrMeets", ((0, None),), ()),
            20_000 + i,
            20_001 + i,
            Why("fact", f"order {i}"),
        )
        for i in range(3)
    ]
    tied.append(
        ExistingConstraint(
            ConstraintSpec("Release", ((200, 200),), ()), 20_002, None, Why("fact", "stated twice")
        )
    )
    tied.append(
        ExistingConstraint(
            ConstraintSpec("Release", ((200, 200),), ()), 20_002, None, Why("fact", "stated twice")
        )
    )
    if broken:
        spec = ConstraintSpec("Duration", ((900, 1000),), ())
        tied.append(ExistingConstraint(spec, 20_003, None, Why("fact", "too long")))
    return replace(
        problem,
        existing=with_extra(problem, n).existing + tuple(rounds) + (lamp,),
        constraints=problem.constraints + tuple(tied),
    )


def _trial2(at: int, mode: NormMode = NormMode.HARD) -> Problem:
    sc = load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl")
    return problem_at(sc, at, norms=mode)


def _model(problem: Problem, cache: PassiveCache | None = None) -> tuple[Graph, Model, Builder]:
    """The model the planner keeps for ``problem``, with the builder it used (one that takes
    the passive part from ``cache``, or from a cache of its own)."""
    graph = prune(unroll(problem))
    enc = encode(graph)
    builder = Builder(graph, cache if cache is not None else PassiveCache())
    found = search(enc, problem.settings.timeout_ms, builder.makespan, refine(enc, builder.build))
    assert found.model is not None
    return graph, found.model, builder


def _same(a: Built, b: Built) -> None:
    assert a.activities == b.activities
    assert a.constraints == b.constraints
    assert (a.violations, a.behaviour_cost, a.retracted, a.moot) == (
        b.violations,
        b.behaviour_cost,
        b.retracted,
        b.moot,
    )
    assert a.ids == b.ids and a.bounds == b.bounds
    assert list(a.intervals) == list(b.intervals) == sorted(a.intervals)
    for aid in a.intervals:
        ia, ib = a.intervals[aid], b.intervals[aid]
        assert a.network.bounds(ia.start) == b.network.bounds(ib.start)
        assert a.network.bounds(ia.end) == b.network.bounds(ib.end)
        assert a.network.distance(ia.start, ia.end) == b.network.distance(ib.start, ib.end)


@pytest.mark.parametrize("mode", [NormMode.HARD, NormMode.SOFT, NormMode.OFF])
def test_a_plan_with_its_passive_part_shared_is_the_plan_built_whole(mode: NormMode) -> None:
    problem = _past(_trial2(2000, mode), 8)
    graph, m, builder = _model(problem)
    assert {graph.node(n).existing.id for n in graph.passive} >= {10_000, 20_000, 20_050}  # type: ignore[union-attr]
    _same(builder.build(m), build(graph, m))


def test_a_run_shares_the_passive_part_while_it_is_unchanged() -> None:
    cache = PassiveCache()
    parts = []
    for at in (2000, 2050, 2100):
        problem = _past(_trial2(at), 16)
        graph, m, builder = _model(problem, cache)
        _same(builder.build(m), build(graph, m))
        parts.append(cache.part(graph))
    assert parts[0] is not None and parts[1] is not None and parts[2] is not None
    assert parts[0].network is parts[1].network is parts[2].network
    # one more visit in the past: a part of its own, with the same plans
    graph, m, builder = _model(_past(_trial2(2150), 17), cache)
    _same(builder.build(m), build(graph, m))
    part = cache.part(graph)
    assert part is not None and part.network is not parts[0].network
    assert 10_016 in part.aids and 10_016 not in parts[0].aids


def test_an_inconsistent_passive_part_is_explained_as_the_whole_network_explains_it() -> None:
    problem = _past(_trial2(2000), 8, broken=True)
    graph = prune(unroll(problem))
    enc = encode(graph)
    found = search(enc, problem.settings.timeout_ms, lambda m: None)  # builds no network
    assert found.model is not None
    with pytest.raises(NegativeCycleError) as whole:
        build(graph, found.model)
    with pytest.raises(NegativeCycleError) as shared:
        Builder(graph, PassiveCache()).build(found.model)
    assert str(shared.value) == str(whole.value)
    assert shared.value.labels == whole.value.labels
    assert Why("fact", "too long") in whole.value.labels


def test_a_passive_activity_the_model_constrains_is_built_with_the_rest() -> None:
    # the existing activities the model orders are never passive; declared passive here, the
    # model's constraints join them to the plan, and their bounds are the whole network's
    problem = _trial2(2000)
    # readings ended at 3 s that may have started any time: the model's inferences that
    # finish with them tighten their starts to before now
    loose = tuple(
        replace(ex, start=(None, None), end=(3000, 3000), ongoing=False) for ex in problem.existing
    )
    graph, m, _ = _model(replace(problem, existing=loose))
    moved = {n.nid for n in graph if n.existing is not None and not n.existing.retractable}
    graph.passive = graph.passive | moved
    whole = build(graph, m)
    aids = {whole.ids[n] for n in moved}
    new = {a.id for a in whole.activities if a.new}
    assert any({c.frm, c.to} & aids and {c.frm, c.to} & new for c in whole.constraints)  # joined
    _same(Builder(graph, PassiveCache()).build(m), whole)
