"""A tiny domain and record builders for the tests of the executive's parts (no solver)."""

from __future__ import annotations

from typing import Any

from smtplan.core.refs import ActivityRef, Role
from smtplan.ddl import parse_domain
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.records import ActivityRecord, RecordStatus
from smtplan.planning.problem import Origin

TINY = """(Domain Tiny)
(Sensor S (Values a b))
(Sensor Room (Values Bedroom Hall))
(Sensor Free)
(ContextVariable C (Values c))
(Actuator R (Values Beep Hum Show))
(Operator
  (Head C::c)
  (RequiredState r1 S::b)
  (RequiredState r2 R::Beep)
  (Constraint During(Head, r1))
)
(Operator
  (Head C::c)
  (RequiredState r1 S::b)
  (RequiredState r2 R::Hum)
  (Constraint During(Head, r1))
)
(Operator (Head R::Beep) (Constraint Duration[1000, 5000](Head)))
(Operator (Head R::Hum) (Constraint Duration[1000, 5000](Head)))
(SocialNorm Quiet
  (Context C::c)
  (Forbidden R::Beep)
  (Weight 4)
)
(SocialNorm QuietInBedroom
  (Context S::a)
  (Scope Room::Bedroom)
  (Forbidden R::Hum)
)
"""

DOMAIN = parse_domain(TINY, "tiny.ddl")


def config(**kw: Any) -> ExecutiveConfig:
    return ExecutiveConfig(domain=DOMAIN, horizon=kw.pop("horizon", 100_000), **kw)


def record(
    rid: int,
    ref: str,
    status: RecordStatus,
    start: tuple[int | None, int | None],
    end: tuple[int | None, int | None] = (None, None),
    **kw: Any,
) -> ActivityRecord:
    """A record of ``ref`` (``Var::Value``) with its role from the tiny domain."""
    r = ActivityRef.parse(ref)
    role = DOMAIN.role(r.variable)
    origin = {
        Role.SENSOR: Origin.OBSERVED,
        Role.CONTEXT: Origin.INFERRED,
    }.get(role, Origin.PLANNED)
    return ActivityRecord(rid, r, role, kw.pop("origin", origin), status, start, end, **kw)
