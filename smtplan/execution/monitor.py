"""Norm monitoring: the violations that happened, measured by the planner's rule.

What the executive knows of each activity is turned into the rule's view of it
(:class:`~smtplan.planning.violations.Held`: an ongoing reading, a running behaviour or an
inference whose end is not known yet still holds), and the rule of
:mod:`smtplan.planning.violations` says what is broken, with the norm schedule of the
scenario (a norm is neither enforced nor counted while it is disabled):

* when a behaviour finishes, every norm that forbids it is checked against what held while it
  ran: one :class:`~smtplan.planning.violations.Violation` per overlap with an enabled period;
* when the period of an obligation closes (its context or its scope has ended), the
  obligation is judged once: unmet, it is a violation over the enabled part of the period;
  the periods still open when the run ends are judged then (:meth:`NormMonitor.close`), as
  they stand.

Every violation is written to the event log as it is found, and kept for the summary and the
run's record; the norm mode in force is recorded with it (measured under every mode, ``off``
included, so a run shows what the norms would have said).
"""

from __future__ import annotations

from typing import Any

from smtplan.core.norms import norm_windows
from smtplan.core.refs import ActivityRef
from smtplan.ddl.model import SocialNorm
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.events import EventLog
from smtplan.execution.records import ActivityRecord, History, RecordStatus
from smtplan.planning.violations import (
    Held,
    Violation,
    forbidden_violations,
    obligation_violation,
    windows_of,
)

__all__ = ["NormMonitor", "violation_event"]


def violation_event(v: Violation) -> dict[str, Any]:
    """The fields of a ``violation`` event: the first activity's label as ``activity`` (the
    behaviour, or the context of an unmet obligation) and the record
    (:meth:`Violation.to_json`)."""
    return {"activity": v.labels[0] if v.labels else ""} | v.to_json()


class NormMonitor:
    """Measures the violations that happened (see the module docstring)."""

    def __init__(self, cfg: ExecutiveConfig, history: History, log: EventLog) -> None:
        self.cfg = cfg
        self.domain = cfg.domain
        self.history = history
        self.log = log
        self.weights = dict(cfg.settings.norm_weights)
        self.windows = norm_windows([n.name for n in cfg.domain.norms], cfg.norm_events)
        #: every violation so far, in the order measured
        self.violations: list[Violation] = []
        self._judged: set[tuple[str, int, int | None]] = set()
        self._values: dict[str, list[ActivityRef]] = {}

    def held(self, rec: ActivityRecord, now: int) -> Held:
        """What the rule sees of a record at ``now``: its start and, once it has ended, its
        end (an ongoing reading, a running behaviour, an inference whose end is not known to
        have passed, still holds)."""
        start = rec.start[0] if rec.start[0] is not None else 0
        lo, hi = rec.end
        if (
            rec.ongoing
            or rec.status is RecordStatus.RUNNING
            or hi is None
            or hi > now
            or (rec.status is RecordStatus.INFERRED and hi >= self.cfg.horizon)
        ):
            return Held(rec.id, rec.ref, start, None)
        return Held(rec.id, rec.ref, start, lo if lo is not None else hi)

    def _obliged(self, norm: SocialNorm) -> list[ActivityRef]:
        """The values that meet a norm's obligation."""
        found = self._values.get(norm.name)
        if found is None:
            refs = {p.ref for p in norm.obliged if p.ref is not None}
            refs |= {
                d.ref
                for d in self.domain.properties
                if any(self.domain.matches(p, d.ref) for p in norm.obliged)
            }
            found = self._values[norm.name] = sorted(refs)
        return found

    def _of(self, norm_ref: ActivityRef, now: int) -> list[Held]:
        return [self.held(r, now) for r in self.history.of_ref(norm_ref) if r.status.held]

    def _record(self, found: list[Violation], now: int) -> None:
        for v in found:
            self.violations.append(v)
            self.log.emit(now, "violation", **violation_event(v))

    def finished(self, rec: ActivityRecord, now: int) -> list[Violation]:
        """Measure (and log) the violations of the forbidden behaviour ``rec``, which finished
        at ``now``."""
        found: list[Violation] = []
        behaviour = self.held(rec, now)
        for norm in self.domain.norms:
            if not any(self.domain.matches(p, rec.ref) for p in norm.forbidden):
                continue
            scopes = self._of(norm.scope, now) if norm.scope is not None else None
            found += forbidden_violations(
                norm,
                behaviour,
                self._of(norm.context, now),
                scopes,
                windows_of(norm.name, self.windows),
                mode=self.cfg.norms,
                weight=self.weights.get(norm.name, norm.weight),
                now=now,
                horizon=self.cfg.horizon,
            )
        self._record(found, now)
        return found

    def tick(self, now: int) -> list[Violation]:
        """Judge (and log) the obligations whose period closed by ``now``."""
        return self._obligations(now, closing=False)

    def close(self, now: int) -> list[Violation]:
        """Judge (and log) the obligations still open when the run ends at ``now``."""
        return self._obligations(now, closing=True)

    def _obligations(self, now: int, *, closing: bool) -> list[Violation]:
        found: list[Violation] = []
        for norm in self.domain.norms:
            if not norm.obliged:
                continue
            contexts = self._of(norm.context, now)
            if not contexts:
                continue
            scopes: list[Held | None] = (
                list(self._of(norm.scope, now)) if norm.scope is not None else [None]
            )
            for c in contexts:
                for sc in scopes:
                    key = (norm.name, c.id, sc.id if sc is not None else None)
                    if key in self._judged:
                        continue
                    closed = c.end is not None or (sc is not None and sc.end is not None)
                    if not closed and not closing:
                        continue
                    self._judged.add(key)
                    v = self._judge(norm, c, sc, now)
                    if v is not None:
                        found.append(v)
        self._record(found, now)
        return found

    def _judge(self, norm: SocialNorm, c: Held, sc: Held | None, now: int) -> Violation | None:
        candidates = [h for ref in self._obliged(norm) for h in self._of(ref, now)]
        return obligation_violation(
            self.domain,
            norm,
            c,
            sc,
            candidates,
            windows_of(norm.name, self.windows),
            since=0,
            mode=self.cfg.norms,
            weight=self.weights.get(norm.name, norm.weight),
            now=now,
            horizon=self.cfg.horizon,
        )
