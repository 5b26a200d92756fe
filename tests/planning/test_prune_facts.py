"""Facts that their bounds keep apart stay out of the encoding; facts that may clash do not."""

from __future__ import annotations

from dataclasses import replace

from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.planning.problem import Existing, Origin, Status
from smtplan.planning.prune import prune
from smtplan.planning.snapshot import problem_at
from smtplan.planning.unroll import unroll
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import DOMAINS, TRIALS


def _facts(spans: list[tuple[str, int, int]]) -> tuple[Existing, ...]:
    return tuple(
        Existing(
            id=10_000 + i,
            ref=ActivityRef("Ward", value),
            status=Status.OBSERVED,
            origin=Origin.OBSERVED,
            start=(s, s),
            end=(e, e),
            why=Why("fact", f"visit {i}"),
        )
        for i, (value, s, e) in enumerate(spans)
    )


def _passive_wards(spans: list[tuple[str, int, int]]) -> set[str]:
    sc = load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl")
    problem = problem_at(sc, 2000)
    problem = replace(problem, existing=problem.existing + _facts(spans))
    graph = prune(unroll(problem))
    return {graph.node(n).ref.value for n in graph.passive if graph.node(n).ref.variable == "Ward"}


def test_a_long_past_of_facts_kept_apart_by_their_bounds_is_not_encoded() -> None:
    spans = [(f"Visit{i}", 10 * i, 10 * i + 5) for i in range(128)]
    assert _passive_wards(spans) == {v for v, _, _ in spans}


def test_facts_that_may_overlap_with_different_values_are_encoded() -> None:
    # Visit0 and Visit1 overlap (a contradiction the encoding must see); Visit2 is apart
    spans = [("Visit0", 0, 10), ("Visit1", 5, 15), ("Visit2", 20, 30)]
    assert _passive_wards(spans) == {"Visit2"}
    # the same value twice is no contradiction
    assert _passive_wards([("Visit0", 0, 10), ("Visit0", 5, 15)]) == {"Visit0"}
