"""Norm monitoring: the violations that happened, measured as behaviours finish.

When a behaviour finishes, every norm that forbids it is checked against what held while it
ran: the records of the norm's context (and scope) that happened, each over the period the
executive knows of it now (an ongoing one, or an inference whose end is only bounded by the
horizon, holds until now).  The overlap is the planner's rule
(:func:`smtplan.planning.violations.forbidden_overlaps`); each overlap is one
:class:`~smtplan.planning.violations.Violation` with its times, the behaviour, the context and
the scope it involves, written to the event log as it is found.
"""

from __future__ import annotations

from typing import Any

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.events import EventLog
from smtplan.execution.records import ActivityRecord, History, RecordStatus
from smtplan.planning.violations import Span, Violation, ViolationKind, forbidden_overlaps

__all__ = ["NormMonitor", "violation_event"]


def violation_event(v: Violation) -> dict[str, Any]:
    """The fields of a ``violation`` event: the behaviour's label as ``activity`` and the
    record (:meth:`Violation.to_json`)."""
    head: dict[str, Any] = {
        "norm": v.norm,
        "activity": v.labels[0] if v.labels else "",
        "duration_ms": v.duration_ms,
        "weight": v.weight,
        "mode": v.mode.value,
    }
    return head | v.to_json()


class NormMonitor:
    """Measures the violations of finished behaviours (see the module docstring)."""

    def __init__(self, cfg: ExecutiveConfig, history: History, log: EventLog) -> None:
        self.cfg = cfg
        self.domain = cfg.domain
        self.history = history
        self.log = log
        self.weights = dict(cfg.settings.norm_weights)
        #: every violation so far, in the order measured
        self.violations: list[Violation] = []

    def finished(self, rec: ActivityRecord, now: int) -> list[Violation]:
        """Measure (and log) the violations of ``rec``, which finished at ``now``."""
        if self.cfg.norms is NormMode.OFF and not self.domain.norms:
            return []
        behaviour: Span = (rec.start[0] or 0, rec.end[0] or 0)
        found: list[Violation] = []
        for norm in self.domain.norms:
            if not norm.forbidden or not any(
                self.domain.matches(p, rec.ref) for p in norm.forbidden
            ):
                continue
            weight = self.weights.get(norm.name, norm.weight)
            for ctx, c in self.held(norm.context, behaviour, now):
                scopes = [(ctx, c)] if norm.scope is None else self.held(norm.scope, behaviour, now)
                for scope, sc in scopes:
                    for lo, hi in forbidden_overlaps(behaviour, [c], [sc]):
                        ids = (rec.id, ctx.id) + (() if norm.scope is None else (scope.id,))
                        found.append(
                            Violation(
                                norm.name,
                                self.cfg.norms,
                                weight,
                                lo,
                                hi,
                                ids,
                                tuple(str(self.history[i].ref) for i in ids),
                                ViolationKind.FORBIDDEN,
                            )
                        )
        for v in found:
            self.violations.append(v)
            self.log.emit(now, "violation", **violation_event(v))
        return found

    def held(self, ref: ActivityRef, during: Span, now: int) -> list[tuple[ActivityRecord, Span]]:
        """The records of ``ref`` that happened and overlap ``during``, with their periods as
        known at ``now``."""
        s, e = during
        out = []
        for r in self.history.of_ref(ref):
            if not r.status.held:
                continue
            a = r.start[0] if r.start[0] is not None else 0
            b = now if (r.ongoing or r.end[0] is None) else r.end[0]
            if (
                r.status is RecordStatus.INFERRED
                and r.end[1] is not None
                and r.end[1] >= self.cfg.horizon
            ):
                b = now
            if a < e and s < b:
                out.append((r, (a, b)))
        return out
