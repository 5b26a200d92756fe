"""Norm violations: the one record and the one rule of when a norm is broken.

A :class:`Violation` says which norm was broken, how (a forbidden behaviour happened, or an
obliged one did not), under which norm mode and weight, from when to when, and by which
activities.  The planner reports the violations its plan predicts, the executive those that
happened, and the figures draw what was recorded: all three use this record, and this module
is the only place that says when a norm is broken.  The planner's encoding states the same
rule as constraints (:mod:`smtplan.planning.encoder`); where it reports a violation, or
measures a plan it did not constrain (``--norms off``), its times come from here.

The rule:

* **When a norm applies.**  A norm's constraints that relate only ``Context`` and ``Scope``
  (or constrain one of them alone) are its *conditions*: a pair of a context activity and a
  scope activity that breaks them gives no period.  Each other pair gives a period, their
  intersection, taken half-open ``[start, end)``; a norm without a scope applies while its
  context holds.  Only the parts of a period in the norm's enabled windows count (its
  ``[[norms.schedule]]``; no schedule: always enabled).
* **Forbidden.**  A behaviour matching a forbidden pattern over ``[s, e)`` breaks the norm for
  each part of ``[s, e)`` inside an enabled period: one violation per (behaviour, context,
  scope, window).  A behaviour that starts when the context ends breaks nothing.
* **Obliged.**  A period (its enabled part, from ``since`` on) that is not empty is *due*: one
  activity with an obliged value must satisfy the norm's other constraints (those that name
  ``Obliged``) with its context and scope.  A due period that no activity meets is one
  violation, over the hull of its enabled part.

An activity still going on (:attr:`Held.end` None) holds at least until ``now``: periods end
there, and a constraint on its end holds if some end from ``now`` to the horizon meets it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from smtplan.core.norms import NormMode, NormWindow, Weight, number_json
from smtplan.core.refs import ActivityRef
from smtplan.core.relations import RELATIONS
from smtplan.ddl.model import ConstraintSpec, Domain, SocialNorm
from smtplan.temporal.stn import symbolic_differences

__all__ = [
    "Held",
    "Span",
    "Violation",
    "ViolationKind",
    "applies",
    "conditions",
    "due",
    "enabled",
    "forbidden_overlaps",
    "forbidden_violations",
    "holds",
    "measure",
    "obligation_violation",
    "placements",
    "windows_of",
]

#: a half-open period ``[start, end)`` in ms
Span = tuple[int, int]
#: a norm's enabled windows ``[start, end)`` (``end`` None: open)
Window = tuple[int, int | None]


class ViolationKind(StrEnum):
    """How a norm is broken: a forbidden behaviour happened, or an obliged one did not."""

    FORBIDDEN = "forbidden"
    OBLIGATION = "obligation"


@dataclass(frozen=True)
class Violation:
    """A broken norm.

    ``weight`` is the norm's weight (the scenario's, else the domain's; ``None``: it has
    none), recorded under every mode; ``mode`` is the norm mode in force, and :attr:`cost`
    what the violation costs under it (the weight under soft norms, else 0).  ``start`` and
    ``end`` bound the violated period (ms).  ``activities`` are the ids of the activities
    involved, ``labels`` their ``Var::Value`` names in the same order: the behaviour, the
    context and the scope of a forbidden one; the context and the scope of an unmet
    obligation.
    """

    norm: str
    mode: NormMode
    weight: Weight | None
    start: int
    end: int
    activities: tuple[int, ...] = ()
    labels: tuple[str, ...] = ()
    kind: ViolationKind = ViolationKind.FORBIDDEN

    @property
    def duration_ms(self) -> int:
        return max(0, self.end - self.start)

    @property
    def cost(self) -> Weight:
        """What breaking the norm costs in the objective: its weight under soft norms."""
        return self.weight if self.mode is NormMode.SOFT and self.weight is not None else 0

    def to_json(self) -> dict[str, Any]:
        """The violation as written in ``plan --json``, ``events.jsonl`` and ``summary.json``."""
        return {
            "norm": self.norm,
            "kind": self.kind.value,
            "mode": self.mode.value,
            "weight": number_json(self.weight),
            "start": self.start,
            "end": self.end,
            "duration_ms": self.duration_ms,
            "activities": list(self.activities),
            "labels": list(self.labels),
        }


@dataclass(frozen=True)
class Held:
    """An activity as the rule sees it: its id, its value and its span (ms); ``end`` None: it
    is still going on (it holds at least until now, its end is not known yet)."""

    id: int
    ref: ActivityRef
    start: int
    end: int | None = None

    def until(self, now: int) -> int:
        """Its end, or ``now`` while it goes on."""
        return now if self.end is None else self.end


# -- the parts of a norm ---------------------------------------------------------------------


def conditions(norm: SocialNorm) -> tuple[ConstraintSpec, ...]:
    """The constraints that decide whether a context (and scope) make the norm apply: those
    that do not name ``Obliged``."""
    return tuple(c for c in norm.constraints if "Obliged" not in c.args)


def placements(norm: SocialNorm) -> tuple[ConstraintSpec, ...]:
    """The constraints that place an obliged activity: those that name ``Obliged``."""
    return tuple(c for c in norm.constraints if "Obliged" in c.args)


def windows_of(name: str, windows: Sequence[NormWindow] | None) -> list[Window]:
    """The enabled windows of a norm (``[(0, None)]`` without a schedule)."""
    if windows is None:
        return [(0, None)]
    return [(w.start, w.end) for w in windows if w.norm == name]


def enabled(span: Span, windows: Iterable[Window]) -> list[Span]:
    """The parts of ``span`` inside the windows, in the windows' order."""
    out = []
    for w0, w1 in windows:
        lo, hi = max(span[0], w0), span[1] if w1 is None else min(span[1], w1)
        if lo < hi:
            out.append((lo, hi))
    return out


def applies(contexts: Iterable[Span], scopes: Sequence[Span] | None) -> list[Span]:
    """The periods in which a norm applies: its context's periods, within its scope's."""
    out: list[Span] = []
    for c in contexts:
        for sc in [c] if scopes is None else scopes:
            lo, hi = max(c[0], sc[0]), min(c[1], sc[1])
            if lo < hi:
                out.append((lo, hi))
    return out


def forbidden_overlaps(
    behaviour: Span, contexts: Iterable[Span], scopes: Sequence[Span] | None = None
) -> list[Span]:
    """The parts of a forbidden behaviour's period in which the norm applies (in the order of
    the contexts, then of the scopes)."""
    s, e = behaviour
    out: list[Span] = []
    for lo, hi in applies(contexts, scopes):
        if s < hi and lo < e:
            out.append((max(s, lo), min(e, hi)))
    return out


def holds(
    specs: Iterable[ConstraintSpec], acts: Mapping[str, Held], now: int, horizon: int
) -> bool:
    """Whether the constraints hold between the named activities (``Obliged``, ``Context``,
    ``Scope``); an end still to come holds them if some end from ``now`` to the horizon
    does."""
    for spec in specs:
        a = acts[spec.args[0]]
        b = acts[spec.args[1]] if len(spec.args) > 1 else None
        pts: dict[str, tuple[int, int]] = {"O": (0, 0), "AS": (a.start, a.start)}
        pts["AE"] = _end_range(a, now, horizon)
        if b is not None:
            pts["BS"] = (b.start, b.start)
            pts["BE"] = _end_range(b, now, horizon)
        for x, y, lo, hi in symbolic_differences(RELATIONS[spec.type], spec.bounds, horizon):
            # y - x ranges over [y.lo - x.hi, y.hi - x.lo]
            dlo, dhi = pts[y][0] - pts[x][1], pts[y][1] - pts[x][0]
            if (lo is not None and dhi < lo) or (hi is not None and dlo > hi):
                return False
    return True


def _end_range(a: Held, now: int, horizon: int) -> tuple[int, int]:
    return (a.end, a.end) if a.end is not None else (max(now, a.start), max(horizon, now))


# -- the rule --------------------------------------------------------------------------------


def _named(context: Held, scope: Held | None) -> dict[str, Held]:
    acts = {"Context": context}
    if scope is not None:
        acts["Scope"] = scope
    return acts


def _period(context: Held, scope: Held | None, now: int) -> Span:
    lo = max(context.start, scope.start if scope is not None else context.start)
    hi = min(context.until(now), scope.until(now) if scope is not None else context.until(now))
    return lo, hi


def forbidden_violations(
    norm: SocialNorm,
    behaviour: Held,
    contexts: Sequence[Held],
    scopes: Sequence[Held] | None,
    windows: Sequence[Window],
    *,
    mode: NormMode,
    weight: Weight | None,
    now: int,
    horizon: int,
) -> list[Violation]:
    """The violations of a forbidden behaviour (see the module docstring)."""
    out = []
    span = (behaviour.start, behaviour.until(now))
    for c in contexts:
        for sc in [None] if scopes is None else scopes:
            if not holds(conditions(norm), _named(c, sc), now, horizon):
                continue
            period = _period(c, sc, now)
            for lo, hi in enabled(period, windows):
                if span[0] < hi and lo < span[1]:
                    members = [behaviour, c] + ([sc] if sc is not None else [])
                    out.append(
                        Violation(
                            norm.name,
                            mode,
                            weight,
                            max(span[0], lo),
                            min(span[1], hi),
                            tuple(x.id for x in members),
                            tuple(str(x.ref) for x in members),
                            ViolationKind.FORBIDDEN,
                        )
                    )
    return out


def due(
    norm: SocialNorm,
    context: Held,
    scope: Held | None,
    windows: Sequence[Window],
    *,
    since: int,
    now: int,
    horizon: int,
) -> Span | None:
    """The hull of the part of the period of one context (and scope) in which its obligation
    is due: the enabled part from ``since`` on; None when there is none (or the norm's
    conditions fail)."""
    if not holds(conditions(norm), _named(context, scope), now, horizon):
        return None
    lo, hi = _period(context, scope, now)
    parts = enabled((max(lo, since), hi), windows)
    return (parts[0][0], parts[-1][1]) if parts else None


def obligation_violation(
    domain: Domain,
    norm: SocialNorm,
    context: Held,
    scope: Held | None,
    candidates: Iterable[Held],
    windows: Sequence[Window],
    *,
    since: int,
    mode: NormMode,
    weight: Weight | None,
    now: int,
    horizon: int,
) -> Violation | None:
    """The violation of the obligation of one context (and scope), or None: it is not due
    (its conditions fail, or its period has no enabled part from ``since`` on) or it is met
    by one of the ``candidates`` (see the module docstring)."""
    span = due(norm, context, scope, windows, since=since, now=now, horizon=horizon)
    if span is None:
        return None
    acts = _named(context, scope)
    place = placements(norm)
    for o in candidates:
        if any(domain.matches(p, o.ref) for p in norm.obliged) and holds(
            place, {**acts, "Obliged": o}, now, horizon
        ):
            return None
    members = [context] + ([scope] if scope is not None else [])
    return Violation(
        norm.name,
        mode,
        weight,
        span[0],
        span[1],
        tuple(x.id for x in members),
        tuple(str(x.ref) for x in members),
        ViolationKind.OBLIGATION,
    )


def measure(
    domain: Domain,
    activities: Sequence[Held],
    *,
    judged: set[int],
    windows: Sequence[NormWindow] | None,
    weights: Mapping[str, Weight],
    mode: NormMode,
    since: int,
    now: int,
    horizon: int,
) -> list[Violation]:
    """Every violation of the domain's norms among ``activities``: the forbidden behaviours
    among ``judged`` (ids), and the obligations due from ``since`` on, in norm order."""
    by_ref: dict[ActivityRef, list[Held]] = {}
    for a in activities:
        by_ref.setdefault(a.ref, []).append(a)
    out: list[Violation] = []
    for norm in domain.norms:
        weight = weights.get(norm.name, norm.weight)
        wins = windows_of(norm.name, windows)
        contexts = by_ref.get(norm.context, [])
        scopes = by_ref.get(norm.scope, []) if norm.scope is not None else None
        if norm.forbidden:
            for a in activities:
                if a.id in judged and any(domain.matches(p, a.ref) for p in norm.forbidden):
                    out += forbidden_violations(
                        norm, a, contexts, scopes, wins,
                        mode=mode, weight=weight, now=now, horizon=horizon,
                    )  # fmt: skip
        if norm.obliged:
            for c in contexts:
                for sc in [None] if scopes is None else scopes:
                    v = obligation_violation(
                        domain, norm, c, sc, activities, wins,
                        since=since, mode=mode, weight=weight, now=now, horizon=horizon,
                    )  # fmt: skip
                    if v is not None:
                        out.append(v)
    return out
