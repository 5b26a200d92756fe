"""Turn a scenario, seen at one moment, into a planning problem (the ``plan`` command).

Readings up to ``at`` are observations: each lasts until the next reading of its sensor, and
the last one of each sensor is *ongoing* (it has lasted at least until ``at`` and is assumed to
persist).  A reading that repeats the current value is ignored, as in the original.
Facts are observed activities with their constraints; goals posted by ``at`` are the goals.
Context inference starts from nothing: every context value may be hypothesised.
"""

from __future__ import annotations

from dataclasses import replace

from smtplan.core.norms import NormMode
from smtplan.core.refs import Reading
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.planning.problem import Existing, ExistingConstraint, Goal, Origin, Problem, Status
from smtplan.scenario.model import Scenario

__all__ = ["observations", "problem_at", "reading_why"]


def reading_why(r: Reading) -> Why:
    """The label of a reading in explanations."""
    where = f" ({r.source})" if r.source else ""
    return Why("reading", f"reading {r.sensor}::{r.value} at {r.time} ms{where}")


def observations(readings: list[Reading], now: int, first_id: int = 0) -> list[Existing]:
    """The observed activities of time-ordered readings, seen at ``now``."""
    out: list[Existing] = []
    current: dict[str, int] = {}
    nid = first_id
    for r in sorted(readings, key=lambda r: (r.time, r.sensor)):
        if r.time > now:
            continue
        prev = current.get(r.sensor)
        if prev is not None and out[prev].ref.value == r.value:
            continue  # a repeat of the current value is not a change
        if prev is not None:
            out[prev] = replace(
                out[prev],
                end=(r.time, r.time),
                ongoing=False,
                status=Status.OBSERVED,
                expected_end=None,
            )
        from smtplan.core.refs import ActivityRef

        out.append(
            Existing(
                id=nid,
                ref=ActivityRef(r.sensor, r.value),
                status=Status.OBSERVED,
                origin=Origin.OBSERVED,
                start=(r.time, r.time),
                end=(now, None),
                ongoing=True,
                expected_end=r.expected_end,
                why=reading_why(r),
            )
        )
        current[r.sensor] = len(out) - 1
        nid += 1
    return out


def problem_at(
    scenario: Scenario, at: int | None = None, *, norms: NormMode | None = None
) -> Problem:
    """The planning problem of ``scenario`` at time ``at`` (default: its last reading)."""
    now = scenario.last_reading_time() if at is None else at
    existing: list[Existing] = []
    constraints: list[ExistingConstraint] = []
    for i, fact in enumerate(scenario.facts):
        why = Why("fact", f"fact {fact.ref}", fact.pos)
        existing.append(
            Existing(id=i, ref=fact.ref, status=Status.OBSERVED, origin=Origin.OBSERVED, why=why)
        )
        for spec in fact.constraints:
            constraints.append(
                ExistingConstraint(
                    ConstraintSpec(spec.type, spec.bounds, (), spec.pos),
                    i,
                    None,
                    Why("fact", f"{spec} on fact {fact.ref}", spec.pos),
                )
            )
    existing += observations(list(scenario.readings()), now, first_id=len(existing))
    goals = tuple(
        Goal(
            key=f"goal{i}",
            ref=g.ref,
            why=Why("goal", f"goal {g.ref}", g.pos),
            constraints=g.constraints,
        )
        for i, g in enumerate(scenario.goals)
        if g.at <= now
    )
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
