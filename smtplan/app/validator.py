"""Validate a plan's JSON independently of the planner: network, bounds, timelines, norms.

The planner encodes its choices in Z3 and computes bounds with its own temporal core; this
module checks the result from the outside, from nothing but the ``plan --json`` object and
the domain (read with :mod:`smtplan.ddl`; none of smtplan's planning or temporal code is used,
and a test keeps it so):

1. **The network.**  Every activity is an interval ``[S, E]`` with ``S <= E`` inside
   ``[0, horizon]``; every constraint of the JSON is turned into difference constraints by
   this module's own table of the Allen relations (:data:`RELATIONS`, written from the
   meta-CSP semantics with smtplan's documented corrections).  An unknown relation type, a
   wrong number of bound groups or a constraint on an unknown activity is an error.
2. **Consistency and the minimal network.**  All-pairs shortest paths on the distance graph
   (Floyd-Warshall, vectorised with numpy); the network is consistent iff no point is on a
   negative cycle (Dechter, Meiri & Pearl, *Temporal constraint networks*, AIJ 49, 1991), and
   then every point ``p`` lies in ``[-d(p, O), d(O, p)]``.  Every reported ``[est, lst]`` and
   ``[eet, let]`` must equal these bounds exactly.
3. **One value at a time.**  For every two activities with different values on one variable,
   the network must force one to end no later than the other starts (``d(b.S, a.E) <= 0`` or
   ``d(a.S, b.E) <= 0``), so that *every* schedule of the flexible plan is free of overlaps.
4. **Norms.**  For every norm with forbidden patterns that is hard under the plan's norm mode
   (``hard``: all of them; ``soft``: those without a weight), no forbidden new behaviour may
   overlap (strictly, in integer time) the norm's context and scope in *any* schedule.  The
   minimal network is decomposable, so whether the overlap is possible is decided exactly on
   the sub-network of the six end points plus the strict overlap constraints.  Under ``soft``
   a weighted norm may be broken, but then the plan must report the violation.

The JSON contract carries neither the horizon nor which behaviours are new; both can be given
(``horizon=``, ``new=``) or added to the JSON as ``"horizon"`` and ``"new"`` keys.  Without a
horizon the largest finite bound of the JSON is used; without ``new`` every behaviour is
checked against the norms.  Norm schedules (``[[norms.schedule]]``) are not in the JSON either
and are not checked.

    python -m smtplan.app.validator PLAN.json DOMAIN.ddl [--horizon MS]
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from smtplan.core.refs import ActivityRef
from smtplan.ddl import load_domain
from smtplan.ddl.model import Domain

__all__ = ["RELATIONS", "PlanLike", "Relation", "plan_json", "validate"]

Bound = tuple[int | None, int | None]

_GAP: Bound = (1, None)  # the strict default of the basic relations
_ANY: Bound = (0, None)  # the default of the non-strict forms and unary relations


@dataclass(frozen=True)
class Relation:
    """A relation type: its default bound groups and its difference constraints.

    Each entry of ``diffs`` is ``(x, y, b)``: ``y - x`` lies in bound group ``b`` when ``b`` is
    an int, or in the fixed ``[lo, hi]`` when ``b`` is a pair.  Points are ``AS``, ``AE``,
    ``BS``, ``BE`` (the two intervals), ``O`` (time 0) and ``H`` (the horizon).
    """

    defaults: tuple[Bound, ...]
    diffs: tuple[tuple[str, str, int | Bound], ...]
    unary: bool = False


_EQ: Bound = (0, 0)
_POS: Bound = (1, None)
_NONNEG: Bound = (0, None)

#: The relation types of the DDL, as difference constraints (see the module docstring).
RELATIONS: Mapping[str, Relation] = {
    # the thirteen basic relations (strict gaps by default)
    "Before": Relation((_GAP,), (("AE", "BS", 0),)),
    "After": Relation((_GAP,), (("BE", "AS", 0),)),
    "Meets": Relation((), (("AE", "BS", _EQ),)),
    "MetBy": Relation((), (("BE", "AS", _EQ),)),
    "Equals": Relation((), (("AS", "BS", _EQ), ("AE", "BE", _EQ))),
    "Starts": Relation((_GAP,), (("AS", "BS", _EQ), ("AE", "BE", 0))),
    "StartedBy": Relation((_GAP,), (("AS", "BS", _EQ), ("BE", "AE", 0))),
    "During": Relation((_GAP, _GAP), (("BS", "AS", 0), ("AE", "BE", 1))),
    "Contains": Relation((_GAP, _GAP), (("AS", "BS", 0), ("BE", "AE", 1))),
    "Finishes": Relation((_GAP,), (("BS", "AS", 0), ("AE", "BE", _EQ))),
    "FinishedBy": Relation((_GAP,), (("AS", "BS", 0), ("AE", "BE", _EQ))),
    "Overlaps": Relation((_GAP,) * 3, (("AS", "BS", 0), ("BS", "AE", 1), ("AE", "BE", 2))),
    "OverlappedBy": Relation((_GAP,) * 3, (("BS", "AS", 0), ("AS", "BE", 1), ("BE", "AE", 2))),
    # unary relations; Release, Deadline and At bound absolute times
    "Release": Relation((_ANY,), (("O", "AS", 0),), unary=True),
    "Deadline": Relation((_ANY,), (("O", "AE", 0),), unary=True),
    "At": Relation((_ANY, _ANY), (("O", "AS", 0), ("O", "AE", 1)), unary=True),
    "Duration": Relation((_ANY,), (("AS", "AE", 0),), unary=True),
    "Forever": Relation((), (("AE", "H", _EQ),), unary=True),
    # non-strict forms and named unions
    "BeforeOrMeets": Relation((_ANY,), (("AE", "BS", 0),)),
    "MetByOrAfter": Relation((_ANY,), (("BE", "AS", 0),)),
    "MetByOrOverlappedBy": Relation(
        (_ANY,), (("BS", "AS", _POS), ("AS", "BE", 0), ("BE", "AE", _POS))
    ),
    "MetByOrOverlappedByOrAfter": Relation((), (("BS", "AS", _POS), ("BE", "AE", _POS))),
    "MetByOrOverlappedByOrIsFinishedByOrDuring": Relation(
        (_ANY,), (("BS", "AS", _POS), ("AS", "BE", 0))
    ),
    # smtplan posts the meaning, A.S < B.S and A.E < B.E (the original posts the converse)
    "MeetsOrOverlapsOrBefore": Relation((), (("AS", "BS", _POS), ("AE", "BE", _POS))),
    "DuringOrEquals": Relation((_ANY, _ANY), (("BS", "AS", 0), ("AE", "BE", 1))),
    "DuringOrEqualsOrStartsOrFinishes": Relation((_ANY, _ANY), (("BS", "AS", 0), ("AE", "BE", 1))),
    "MeetsOrOverlapsOrFinishedByOrContains": Relation(
        (_ANY,), (("AS", "BS", _POS), ("BS", "AE", 0))
    ),
    "ContainsOrStartedByOrOverlappedByOrMetBy": Relation(
        (_ANY,), (("BE", "AE", _POS), ("AS", "BE", 0))
    ),
    "StartsOrStartedBy": Relation((_ANY,), (("AS", "BS", 0),)),
    "StartStart": Relation((_ANY,), (("AS", "BS", 0),)),
    "EndsOrEndedBy": Relation((_ANY,), (("AE", "BE", 0),)),
    "EndEnd": Relation((_ANY,), (("AE", "BE", 0),)),
    "NotBeforeAndNotAfter": Relation((), (("AS", "BE", _NONNEG), ("BS", "AE", _NONNEG))),
    # smtplan posts the meaning, B.S < A.E < B.E (the original posts nothing)
    "EndsDuring": Relation((), (("BS", "AE", _POS), ("AE", "BE", _POS))),
    "DisjunctionRelation": Relation((), ()),
}

_O, _H = 0, 1


def _start(i: int) -> int:
    return 2 + 2 * i


def _end(i: int) -> int:
    return 3 + 2 * i


def _fmt(b: int | float | None) -> str:
    if b is None or b == float("inf") or b == float("-inf"):
        return "INF"
    return str(int(b))


class _Network:
    """The distance graph of the plan: ``d[u, v]`` bounds ``v - u`` from above."""

    def __init__(self, n_activities: int, horizon: int) -> None:
        n = 2 + 2 * n_activities
        self.d = np.full((n, n), np.inf)
        np.fill_diagonal(self.d, 0.0)
        self.post(_O, _H, horizon, horizon)
        for i in range(n_activities):
            s, e = _start(i), _end(i)
            self.post(_O, s, 0, horizon)
            self.post(_O, e, 0, horizon)
            self.post(s, e, 0, None)

    def post(self, x: int, y: int, lo: int | None, hi: int | None) -> None:
        """Add ``y - x in [lo, hi]`` (``None``: unbounded)."""
        if hi is not None:
            self.d[x, y] = min(self.d[x, y], hi)
        if lo is not None:
            self.d[y, x] = min(self.d[y, x], -lo)

    def close(self) -> None:
        """Floyd-Warshall: all-pairs shortest paths, in place."""
        d = self.d
        for k in range(d.shape[0]):
            np.minimum(d, d[:, k : k + 1] + d[k : k + 1, :], out=d)

    def negative(self) -> list[int]:
        """The points on a negative cycle (empty when the network is consistent)."""
        return [int(i) for i in np.flatnonzero(np.diag(self.d) < 0)]

    def bounds(self, p: int) -> tuple[float, float]:
        """The minimal network's ``[earliest, latest]`` of point ``p``."""
        return -self.d[p, _O], self.d[_O, p]

    def can_hold(self, points: Sequence[int], extra: Iterable[tuple[int, int, int]]) -> bool:
        """Whether some schedule also satisfies ``v - u <= w`` for every ``(u, v, w)``.

        The minimal network is decomposable: any assignment to ``points`` consistent with its
        restriction to them extends to a schedule.  So the question is a small STN of
        ``points`` with the extra edges, decided by Floyd-Warshall on it.
        """
        idx = {p: i for i, p in enumerate(points)}
        sub = self.d[np.ix_(points, points)].copy()
        for u, v, w in extra:
            sub[idx[u], idx[v]] = min(sub[idx[u], idx[v]], w)
        for k in range(len(points)):
            np.minimum(sub, sub[:, k : k + 1] + sub[k : k + 1, :], out=sub)
        return not bool((np.diag(sub) < 0).any())


class _ActivityLike(Protocol):
    @property
    def id(self) -> int: ...

    @property
    def new(self) -> bool: ...


class PlanLike(Protocol):
    """What :func:`plan_json` reads of a plan (smtplan's ``Plan`` has it)."""

    @property
    def horizon(self) -> int: ...

    @property
    def activities(self) -> Sequence[_ActivityLike]: ...

    def to_json(self) -> dict[str, Any]: ...


def plan_json(plan: PlanLike) -> dict[str, Any]:
    """A plan's JSON with the two keys the validator uses that the contract leaves out:
    ``horizon`` and ``new`` (the ids of the behaviours the plan adds)."""
    data = plan.to_json()
    data["horizon"] = plan.horizon
    data["new"] = [a.id for a in plan.activities if a.new]
    return data


def _bound_groups(
    rel: Relation, given: Sequence[Any], where: str, problems: list[str]
) -> list[Bound] | None:
    if not given:
        return list(rel.defaults)
    if len(given) != len(rel.defaults):
        problems.append(
            f"{where}: {len(given)} bound group(s) where the relation takes {len(rel.defaults)}"
        )
        return None
    out: list[Bound] = []
    for g in given:
        if not isinstance(g, list | tuple) or len(g) != 2:
            problems.append(f"{where}: a bound group must be [lo, hi], not {g!r}")
            return None
        lo, hi = g
        out.append((None if lo is None else int(lo), None if hi is None else int(hi)))
    return out


def _infer_horizon(plan: Mapping[str, Any]) -> int:
    values = [int(plan.get("now", 0))]
    for a in plan["activities"]:
        values += [int(v) for v in (*a["start"], *a["end"]) if v is not None]
    for c in plan["constraints"]:
        for g in c.get("bounds", []):
            values += [int(v) for v in g if v is not None]
    return max(values)


def validate(
    plan_json: Mapping[str, Any],
    domain: Domain,
    *,
    horizon: int | None = None,
    new: Iterable[int] | None = None,
) -> list[str]:
    """Check a plan's JSON against its domain; return the violations (empty: valid).

    Parameters
    ----------
    plan_json:
        The ``plan --json`` object (``Plan.to_json()``), optionally with ``"horizon"`` and
        ``"new"`` (the ids of the behaviours this plan adds).
    domain:
        The plan's domain (its roles, values, properties and norms).
    horizon:
        The planning horizon (ms); default: the JSON's ``"horizon"``, else its largest
        finite bound.
    new:
        The ids of the new behaviours (only they are checked against the norms); default:
        the JSON's ``"new"``, else every behaviour.

    Returns
    -------
    list[str]
        One line per violation, in the order of the checks of the module docstring.  When
        the network itself cannot be built or is inconsistent, only those problems are
        listed (the later checks need the minimal network).
    """
    problems: list[str] = []
    if plan_json.get("status") == "no-plan":
        return problems  # no network to check: the planner says the observations conflict
    acts = list(plan_json["activities"])
    index: dict[int, int] = {}
    for i, a in enumerate(acts):
        if a["id"] in index:
            problems.append(f"activity id {a['id']} appears twice")
        index[a["id"]] = i
    if horizon is None:
        horizon = plan_json.get("horizon")
    if horizon is None:
        horizon = _infer_horizon(plan_json)
    h = int(horizon)
    for a in acts:
        ref = ActivityRef(a["variable"], a["value"])
        declared = domain.role(ref.variable).value
        if a["role"] != declared:
            problems.append(f"#{a['id']} {ref}: role {a['role']}, the domain says {declared}")
        var = domain.variable(ref.variable)
        if var is not None and var.values is not None and ref.value not in var.values:
            problems.append(f"#{a['id']} {ref}: {ref.value} is not a value of {ref.variable}")
    net = _Network(len(acts), h)
    for n, c in enumerate(plan_json["constraints"]):
        ctype = c.get("type")
        where = f"constraint {n} ({ctype} from {c.get('from')} to {c.get('to')})"
        rel = RELATIONS.get(ctype) if isinstance(ctype, str) else None
        if rel is None:
            problems.append(f"{where}: unknown relation type {ctype!r}")
            continue
        groups = _bound_groups(rel, c.get("bounds") or [], where, problems)
        if groups is None:
            continue
        a_id, b_id = c.get("from"), c.get("to")
        if a_id not in index:
            problems.append(f"{where}: no activity {a_id}")
            continue
        if rel.unary:
            if b_id is not None:
                problems.append(f"{where}: a unary relation with a second activity")
                continue
        elif b_id is None or b_id not in index:
            problems.append(f"{where}: no activity {b_id}")
            continue
        ia = index[a_id]
        ib = index[b_id] if b_id is not None else ia
        pts = {"AS": _start(ia), "AE": _end(ia), "BS": _start(ib), "BE": _end(ib), "O": _O, "H": _H}
        for x, y, b in rel.diffs:
            lo, hi = groups[b] if isinstance(b, int) else b
            net.post(pts[x], pts[y], lo, hi)
    if problems:
        return problems
    net.close()
    neg = net.negative()
    if neg:
        names = ", ".join(_point_name(acts, p) for p in neg[:6])
        more = f" and {len(neg) - 6} more" if len(neg) > 6 else ""
        return [f"the network is inconsistent: negative cycle through {names}{more}"]
    # 2. the reported bounds are the minimal network's
    for i, a in enumerate(acts):
        for which, p in (("start", _start(i)), ("end", _end(i))):
            earliest, latest = net.bounds(p)
            got = a[which]
            want = [int(earliest), None if latest == np.inf else int(latest)]
            if [got[0], got[1]] != want:
                problems.append(
                    f"#{a['id']} {a['variable']}::{a['value']}: {which} "
                    f"[{_fmt(got[0])},{_fmt(got[1])}] reported, the minimal network gives "
                    f"[{_fmt(want[0])},{_fmt(want[1])}]"
                )
    # 3. one value at a time on every timeline, in every schedule
    by_var: dict[str, list[int]] = {}
    for i, a in enumerate(acts):
        by_var.setdefault(a["variable"], []).append(i)
    d = net.d
    for timeline, members in by_var.items():
        for i, j in itertools.combinations(members, 2):
            if acts[i]["value"] == acts[j]["value"]:
                continue
            if d[_start(j), _end(i)] <= 0 or d[_start(i), _end(j)] <= 0:
                continue
            problems.append(
                f"timeline {timeline}: #{acts[i]['id']} {acts[i]['value']} and #{acts[j]['id']} "
                f"{acts[j]['value']} can overlap (neither must end before the other starts)"
            )
    # 4. norms
    if new is None:
        new = plan_json.get("new")
    new_ids = None if new is None else set(new)
    problems += _check_norms(plan_json, acts, domain, net, new_ids)
    return problems


def _point_name(acts: Sequence[Mapping[str, Any]], p: int) -> str:
    if p == _O:
        return "the origin"
    if p == _H:
        return "the horizon"
    a = acts[(p - 2) // 2]
    return f"#{a['id']}.{'start' if p % 2 == 0 else 'end'}"


def _check_norms(
    plan_json: Mapping[str, Any],
    acts: Sequence[Mapping[str, Any]],
    domain: Domain,
    net: _Network,
    new_ids: set[int] | None,
) -> list[str]:
    mode = plan_json.get("norms", "hard")
    if mode == "off":
        return []
    problems: list[str] = []
    reported: dict[str, set[int]] = {}
    for v in plan_json.get("violations", []):
        if domain.norm(v["norm"]) is None:
            problems.append(f"violation of {v['norm']}, which the domain does not declare")
        reported.setdefault(v["norm"], set()).update(v["activities"])
    refs = [ActivityRef(a["variable"], a["value"]) for a in acts]
    for norm in domain.norms:
        if not norm.forbidden:
            continue
        hard = mode == "hard" or norm.weight is None
        contexts = [i for i, r in enumerate(refs) if r == norm.context]
        scopes: list[int | None] = (
            [i for i, r in enumerate(refs) if r == norm.scope] if norm.scope is not None else [None]
        )
        forbidden = [
            i
            for i, r in enumerate(refs)
            if acts[i]["role"] == "actuator"
            and (new_ids is None or acts[i]["id"] in new_ids)
            and any(domain.matches(p, r) for p in norm.forbidden)
        ]
        for f in forbidden:
            for c in contexts:
                for sc in scopes:
                    if not _may_overlap(net, f, c, sc):
                        continue
                    fa, ca = acts[f], acts[c]
                    what = f"#{fa['id']} {refs[f]} can overlap #{ca['id']} {refs[c]}" + (
                        "" if sc is None else f" and #{acts[sc]['id']} {refs[sc]}"
                    )
                    if hard:
                        problems.append(f"hard norm {norm.name}: {what}")
                    elif fa["id"] not in reported.get(norm.name, set()):
                        problems.append(
                            f"soft norm {norm.name}: {what}, and the plan reports no violation"
                        )
    return problems


def _may_overlap(net: _Network, f: int, c: int, sc: int | None) -> bool:
    """Whether some schedule has ``f``, ``c`` (and ``sc``) pairwise overlapping (strictly).

    In integer time ``x < y`` is ``x - y <= -1``; three intervals that overlap pairwise share a
    point (Helly), so this is "``f`` overlaps the context's intersection with the scope".
    """
    members = [f, c] + ([sc] if sc is not None else [])
    points = [p for m in members for p in (_start(m), _end(m))]
    extra = []
    for x, y in itertools.combinations(members, 2):
        # x.S < y.E and y.S < x.E
        extra.append((_end(y), _start(x), -1))
        extra.append((_end(x), _start(y), -1))
    return net.can_hold(points, extra)


def main(argv: list[str] | None = None) -> int:
    """Validate a plan JSON file against a domain file (the command line)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("plan", type=Path, help="the plan's JSON (smtplan plan --json)")
    ap.add_argument("domain", type=Path, help="the domain's .ddl")
    ap.add_argument("--horizon", type=int, help="the planning horizon (ms)")
    args = ap.parse_args(argv)
    try:
        plan_json = json.loads(args.plan.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        print(f"{args.plan}: {exc}", file=sys.stderr)
        return 2
    problems = validate(plan_json, load_domain(args.domain), horizon=args.horizon)
    for p in problems:
        print(p)
    n = len(plan_json.get("activities", []))
    print(
        f"{args.plan}: {'valid' if not problems else f'{len(problems)} problem(s)'} "
        f"({n} activities, {len(plan_json.get('constraints', []))} constraints)"
    )
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
