"""Turn a scenario into planning objects: its facts and goals, and the problem at one moment.

:func:`scenario_facts` and :func:`scenario_goals` are the one translation of a scenario's
``[[fact]]`` and ``[[goal]]`` tables into the planner's :class:`Existing` activities (with
their constraints) and :class:`Goal` s; the executive starts from them too.

:func:`problem_at` is the ``plan`` command's problem: the facts, the readings up to ``at`` as
observations (by the rule of :mod:`smtplan.planning.observations`: each lasts until the next
reading of its sensor, the last one of each sensor is ongoing, a repeat is no change), and the
goals posted by ``at``.  Context inference starts from nothing: every context value may be
hypothesised.
"""

from __future__ import annotations

from smtplan.core.norms import NormMode
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.planning.observations import observations
from smtplan.planning.problem import Existing, ExistingConstraint, Goal, Origin, Problem, Status
from smtplan.scenario.model import Scenario

__all__ = ["Fact", "problem_at", "scenario_facts", "scenario_goals"]

#: a given fact: the observed activity and its unary constraints
Fact = tuple[Existing, tuple[ExistingConstraint, ...]]


def scenario_facts(scenario: Scenario) -> tuple[Fact, ...]:
    """The scenario's facts as observed activities (ids from 0, in file order) with their
    constraints."""
    out: list[Fact] = []
    for i, fact in enumerate(scenario.facts):
        why = Why("fact", f"fact {fact.ref}", fact.pos)
        ex = Existing(id=i, ref=fact.ref, status=Status.OBSERVED, origin=Origin.OBSERVED, why=why)
        cons = tuple(
            ExistingConstraint(
                ConstraintSpec(spec.type, spec.bounds, (), spec.pos),
                i,
                None,
                Why("fact", f"{spec} on fact {fact.ref}", spec.pos),
            )
            for spec in fact.constraints
        )
        out.append((ex, cons))
    return tuple(out)


def scenario_goals(scenario: Scenario) -> tuple[tuple[int, Goal], ...]:
    """The scenario's goals, each with the time (ms) it is posted at."""
    return tuple(
        (
            g.at,
            Goal(
                key=f"goal{i}",
                ref=g.ref,
                why=Why("goal", f"goal {g.ref}", g.pos),
                constraints=g.constraints,
            ),
        )
        for i, g in enumerate(scenario.goals)
    )


def problem_at(
    scenario: Scenario, at: int | None = None, *, norms: NormMode | None = None
) -> Problem:
    """The planning problem of ``scenario`` at time ``at`` (default: its last reading)."""
    now = scenario.last_reading_time() if at is None else at
    facts = scenario_facts(scenario)
    existing = [ex for ex, _ in facts]
    constraints = [c for _, cons in facts for c in cons]
    existing += observations(scenario.readings(), now, first_id=len(existing))
    goals = tuple(goal for t, goal in scenario_goals(scenario) if t <= now)
    mode = norms if norms is not None else scenario.norms
    return Problem(
        domain=scenario.domain,
        now=now,
        horizon=scenario.horizon,
        existing=tuple(existing),
        constraints=tuple(constraints),
        goals=goals,
        norms=mode,
        norm_windows=scenario.norm_windows(),
        settings=scenario.settings,
    )
