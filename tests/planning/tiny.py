"""A tiny domain and problems for the planner's unit tests: a robot greets (after walking),
a context is inferred from a reading, a norm forbids greeting in the hall."""

from __future__ import annotations

from dataclasses import replace

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.core.settings import Settings
from smtplan.core.why import Why
from smtplan.ddl import parse_domain
from smtplan.ddl.model import Domain
from smtplan.planning.problem import Existing, Goal, Origin, Problem, Status

DDL = """(Domain Tiny)
(Sensor Place (Values Hall Room))
(ContextVariable Mood (Values Busy Calm))
(Actuator Robot (Values Greet Walk Wave))
(Resource arm 1)
(Operator (Head Mood::Busy) (RequiredState req1 Place::Hall) (Constraint During(Head,req1)))
(Operator (Head Robot::Greet) (RequiredState req1 Robot::Walk)
  (Constraint Before(req1,Head)) (Constraint Duration[100,200](Head)))
(Operator (Head Robot::Walk) (Constraint Duration[500,INF](Head)))
(Operator (Head Robot::Wave) (RequiredResource arm(2)))
{norm}
"""

NORM = "(SocialNorm NoGreetInHall (Context Place::Hall) (Forbidden Robot::Greet) (Weight 4))"


def domain(norm: str = "") -> Domain:
    return parse_domain(DDL.format(norm=norm), "tiny.ddl")


def hall(**kw: object) -> Existing:
    """The reading Place::Hall from 0, ongoing."""
    ex = Existing(
        0,
        ActivityRef("Place", "Hall"),
        Status.OBSERVED,
        Origin.OBSERVED,
        start=(0, 0),
        end=(1000, None),
        ongoing=True,
        why=Why("reading", "reading Place::Hall at 0 ms"),
    )
    return replace(ex, **kw)  # type: ignore[arg-type]


def goal(value: str = "Greet", key: str = "g0") -> Goal:
    ref = ActivityRef("Robot", value)
    return Goal(key, ref, Why("goal", f"goal {ref}"))


def problem(
    *goals: Goal,
    existing: tuple[Existing, ...] | None = None,
    norm: str = "",
    norms: NormMode = NormMode.HARD,
    settings: Settings | None = None,
    now: int = 1000,
) -> Problem:
    return Problem(
        domain(norm),
        now=now,
        horizon=10000,
        existing=(hall(),) if existing is None else existing,
        goals=goals,
        norms=norms,
        settings=settings or Settings(),
    )
