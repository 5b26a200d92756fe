"""An independent check of a plan: its minimal network rebuilt from the plan's JSON (with the
validator's own relation table and Floyd-Warshall, none of the planner's temporal code), and
the questions a plan must answer right in *every* schedule of that network.

* :func:`peaks`: the sets of users of a resource that exceed its capacity and can all overlap
  in some schedule.  Every set is tried (brute force over sets, small plans only); whether a
  set can overlap is exact, since intervals that pairwise overlap share a point (Helly) and the
  minimal network is decomposable.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from smtplan.app.validator import RELATIONS, _bound_groups, _end, _Network, _start
from smtplan.ddl.model import Domain
from smtplan.planning.plan import Plan

__all__ = ["Network", "network", "peaks"]


class Network:
    """The minimal network of a plan's JSON: activity ids to indices, and the distances."""

    def __init__(self, data: dict[str, Any], horizon: int) -> None:
        self.acts = list(data["activities"])
        self.index = {a["id"]: i for i, a in enumerate(self.acts)}
        self.net = _Network(len(self.acts), horizon)
        for c in data["constraints"]:
            rel = RELATIONS[c["type"]]
            problems: list[str] = []
            groups = _bound_groups(rel, c["bounds"], "", problems)
            assert groups is not None and not problems
            ia = self.index[c["from"]]
            ib = self.index[c["to"]] if c["to"] is not None else ia
            pts = {
                "AS": _start(ia),
                "AE": _end(ia),
                "BS": _start(ib),
                "BE": _end(ib),
                "O": 0,
                "H": 1,
            }
            for x, y, b in rel.diffs:
                lo, hi = groups[b] if isinstance(b, int) else b
                self.net.post(pts[x], pts[y], lo, hi)
        self.net.close()
        assert not self.net.negative(), "the plan's network is inconsistent"

    def can_overlap(self, ids: Sequence[int]) -> bool:
        """Whether some schedule has the activities pairwise overlapping (strictly)."""
        members = [self.index[i] for i in ids]
        points = [p for m in members for p in (_start(m), _end(m))]
        extra = [(_end(y), _start(x), -1) for x, y in itertools.permutations(members, 2)]
        return self.net.can_hold(points, extra)

    def bounds(self, aid: int, which: str) -> tuple[int, int | None]:
        i = self.index[aid]
        lo, hi = self.net.bounds(_start(i) if which == "start" else _end(i))
        return int(lo), None if hi == np.inf else int(hi)


def network(plan: Plan) -> Network:
    return Network(plan.to_json(), plan.horizon)


def peaks(plan: Plan, domain: Domain, net: Network | None = None) -> list[tuple[str, list[int]]]:
    """Every set of users of a resource above its capacity that can overlap: (resource, ids)."""
    net = net or network(plan)
    users: dict[str, list[tuple[int, int]]] = {}
    for a in plan.activities:
        if (
            a.operator is None
            or a.role.value != "actuator"
            or a.status
            not in (
                "planned",
                "running",
            )
        ):
            continue
        for use in domain.operators[a.operator].resources:
            users.setdefault(use.resource, []).append((a.id, use.amount))
    out = []
    for name, us in users.items():
        r = domain.resource(name)
        assert r is not None
        for size in range(2, len(us) + 1):
            for group in itertools.combinations(us, size):
                if sum(x for _, x in group) > r.capacity and net.can_overlap([i for i, _ in group]):
                    out.append((name, [i for i, _ in group]))
    return out
