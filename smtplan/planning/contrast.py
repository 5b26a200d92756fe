"""Contrastive questions: "why display rather than speak?"

Users of planners ask contrastive questions (Krarup et al., JAIR 72, 2021): why this plan and not
that one?  The answer is computed, not guessed: the problem is solved again with one norm
dropped (``--drop-norm``) or made hard (``--harden``), and the two plans are compared: the
behaviours that appear or disappear, the change in violations and costs, the goals that become
(un)plannable.  If dropping a norm changes the plan, that norm is why the plan is as it is.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from smtplan.core.errors import SmtPlanError
from smtplan.core.refs import Role
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Problem
from smtplan.planning.solve import plan

__all__ = ["Contrast", "contrast"]


@dataclass(frozen=True)
class Contrast:
    """Two plans of one moment and what differs between them."""

    base: Plan
    alternative: Plan
    change: str
    added: tuple[str, ...]
    removed: tuple[str, ...]
    dropped: tuple[str, ...] = ()
    hardened: tuple[str, ...] = ()

    @property
    def differs(self) -> bool:
        return bool(self.added or self.removed) or (
            self.base.status != self.alternative.status
            or self.base.cost_violations != self.alternative.cost_violations
            or self.base.cost_behaviours != self.alternative.cost_behaviours
        )

    def to_text(self) -> str:
        b, a = self.base, self.alternative
        lines = [f"{self.change}:"]
        if not self.differs:
            lines.append("  the plan is the same, so this change is not why the plan is as it is")
            return "\n".join(lines)
        for ref in self.added:
            lines.append(f"  + {ref}")
        for ref in self.removed:
            lines.append(f"  - {ref}")
        if b.status != a.status:
            lines.append(f"  status {b.status} -> {a.status}")
        if (b.cost_violations, b.cost_behaviours) != (a.cost_violations, a.cost_behaviours):
            lines.append(
                f"  cost: violations {b.cost_violations} -> {a.cost_violations}, "
                f"behaviours {b.cost_behaviours} -> {a.cost_behaviours}"
            )
        for u in a.unplanned:
            if u.key not in {x.key for x in b.unplanned}:
                lines.append(f"  now unplanned: {u.goal} ({u.reason})")
        for u in b.unplanned:
            if u.key not in {x.key for x in a.unplanned}:
                lines.append(f"  now planned: {u.goal}")
        lines.append(f"  {self.verdict}")
        return "\n".join(lines)

    @property
    def verdict(self) -> str:
        """The answer in one sentence."""
        if not (self.added or self.removed):
            # the same behaviours: what differs is the status or the costs
            b, a = self.base, self.alternative
            before = f"{b.status}, costs {b.cost_violations} + {b.cost_behaviours}"
            after = f"{a.status}, costs {a.cost_violations} + {a.cost_behaviours}"
            if self.dropped:
                return (
                    f"so {', '.join(self.dropped)} is why the plan, with the same behaviours, "
                    f"is {before} (violations + behaviours) rather than {after}"
                )
            return (
                f"with {', '.join(self.hardened)} hard the plan would keep its behaviours and be "
                f"{after} (violations + behaviours) instead of {before}"
            )
        had = ", ".join(self.removed) or "nothing more"
        would = ", ".join(self.added) or "nothing more"
        if self.dropped:
            return f"so {', '.join(self.dropped)} is why the plan has {had} rather than {would}"
        return f"with {', '.join(self.hardened)} hard the plan would have {would} instead of {had}"

    def to_json(self) -> dict[str, Any]:
        return {
            "change": self.change,
            "differs": self.differs,
            "verdict": self.verdict if self.differs else None,
            "added": list(self.added),
            "removed": list(self.removed),
            "base": self.base.to_json(),
            "alternative": self.alternative.to_json(),
        }


def _behaviours(p: Plan) -> Counter[str]:
    return Counter(str(a.ref) for a in p.activities if a.new and a.role is not Role.CONTEXT)


def contrast(
    problem: Problem,
    *,
    drop: Sequence[str] = (),
    harden: Sequence[str] = (),
    base: Plan | None = None,
) -> Contrast:
    """Plan ``problem`` as it is and with the given norms dropped or hardened; compare.

    Raises
    ------
    SmtPlanError
        If a norm name is not one of the domain's.
    """
    dom = problem.domain
    for name in (*drop, *harden):
        if dom.norm(name) is None:
            known = ", ".join(n.name for n in dom.norms) or "none"
            raise SmtPlanError(f"no norm {name!r} in domain {dom.name} (norms: {known})")
    first = base if base is not None else plan(problem)
    norms = tuple(n for n in dom.norms if n.name not in drop)
    norms = tuple(replace(n, weight=None) if n.name in harden else n for n in norms)
    weights = tuple((k, w) for k, w in problem.settings.norm_weights if k not in harden)
    alt_problem = replace(
        problem,
        domain=replace(dom, norms=norms),
        settings=replace(problem.settings, norm_weights=weights),
    )
    second = plan(alt_problem)
    parts = [f"without {n}" for n in drop] + [f"with {n} hard" for n in harden]
    change = " and ".join(parts) or "unchanged"
    change = change[0].upper() + change[1:]
    before, after = _behaviours(first), _behaviours(second)
    added = tuple(sorted((after - before).elements()))
    removed = tuple(sorted((before - after).elements()))
    return Contrast(first, second, change, added, removed, tuple(drop), tuple(harden))
