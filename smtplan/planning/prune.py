"""Prune a candidate graph: drop what can never be present, before encoding.

The graph of :func:`~smtplan.planning.unroll.unroll` lists every candidate; many can never be
in a plan (a hypothesis whose evidence was never observed, an expansion that needs more of a
resource than there is).  :func:`prune` removes them, and sets aside as *passive* the existing
activities no candidate can interact with, so a typical tick's SMT problem is several times
smaller and a long run's does not grow with its past.
"""

from __future__ import annotations

import math

from smtplan.planning.problem import Existing, Status
from smtplan.planning.unroll import Graph, Node, Resolver, ResolverKind

__all__ = ["prune"]


def prune(graph: Graph) -> Graph:
    """Drop the candidates that can never be present, before encoding.

    A node that needs justification is possible if one of its resolvers is (an alternative of
    an obligation only if every trigger of the obligation is); a unification is possible if
    its target is, an expansion if all the new activities it requires are (goals
    of context nodes may stay unplanned, so they do not count) and it uses no resource beyond
    its capacity.  This is the greatest fixpoint:
    start from "everything possible" and remove what has no possible resolver until nothing
    changes.  Hypotheses whose evidence was never observed, and whole subtrees below them,
    disappear, which makes the SMT problem of a typical tick several times smaller.  The
    unpruned graph stays in ``full`` for explanations (which must name what is missing).
    """
    nodes = graph.nodes
    possible = [True] * len(nodes)
    dom = graph.problem.domain

    def over_capacity(res: Resolver) -> bool:
        for use in res.op.resources if res.op is not None else ():
            r = dom.resource(use.resource)
            if r is not None and use.amount > r.capacity:
                return True
        return False

    def res_ok(node: Node, res: Resolver) -> bool:
        if res.kind is ResolverKind.UNIFY:
            return res.target is not None and possible[res.target]
        if res.missing is not None or over_capacity(res):
            return False
        if res.head is not None and not possible[res.head]:
            return False
        return all(possible[c] or nodes[c].optional_goal for c in res.children.values())

    # existing activities that are neither children nor alternatives never change: the
    # fixpoint passes go over the others only (a long past would be scanned once per pass)
    varying = [
        n
        for n in nodes
        if n.parent is not None or n.obligation is not None or n.needs_justification
    ]
    changed = True
    while changed:
        changed = False
        for node in varying:
            if not possible[node.nid]:
                continue
            if node.parent is not None and not possible[node.parent]:
                possible[node.nid] = False
                changed = True
                continue
            if node.obligation is not None and not all(
                possible[t] for t in graph.obligations[node.obligation].triggers
            ):
                possible[node.nid] = False  # the obligation is never due
                changed = True
                continue
            if node.needs_justification and not any(res_ok(node, r) for r in node.resolvers):
                possible[node.nid] = False
                changed = True
    out = Graph(
        graph.problem,
        by_existing=graph.by_existing,
        hypotheses=[],
        goals=list(graph.goals),
        obligations=graph.obligations,
        goal_groups=graph.goal_groups,
        full=graph,
    )
    # the nodes are shared with the full graph; impossible resolvers are only listed (they
    # keep their index: children refer to their parent's resolver by it)
    out.nodes = nodes
    out.dead = {
        (node.nid, k)
        for node in nodes
        for k, r in enumerate(node.resolvers)
        if not possible[node.nid] or not res_ok(node, r)
    }
    out.passive = _passive(graph, possible, out.dead)
    out.alive = {n.nid for n in nodes if possible[n.nid] and n.nid not in out.passive}
    out.hypotheses = [h for h in graph.hypotheses if possible[h]]
    return out


def _passive(graph: Graph, possible: list[bool], dead: set[tuple[int, int]]) -> set[int]:
    """Existing activities no candidate can interact with: they stay out of the encoding.

    An existing activity matters to the choices if a candidate may unify with it, lives on a
    timeline that has candidates (one value at a time), is a norm's context or scope, may be
    retracted, is a running behaviour that holds a resource, may contradict another existing
    activity (a fact on a timeline with other values), is the parent of a goal or the last
    inference of its variable, or is tied by constraints to one that matters.  The others
    (past readings, behaviours done for other goals...) are facts whose bounds the temporal
    network alone computes, so a long run or a large hospital does not grow the SMT problem.
    """
    nodes, p = graph.nodes, graph.problem
    candidates = [n for n in nodes if n.existing is None and possible[n.nid]]
    variables = {n.ref.variable for n in candidates}
    norm_refs = {r for norm in p.domain.norms for r in (norm.context, norm.scope) if r}
    relevant: set[int] = set()
    for n in candidates:
        for k, r in enumerate(n.resolvers):
            if r.kind is ResolverKind.UNIFY and r.target is not None and (n.nid, k) not in dead:
                relevant.add(r.target)
    clashing = _may_clash(nodes, p.settings.shared_timelines)
    parents = {g.parent for g in p.goals if g.parent is not None}
    last = {i for _, i in p.last_inference}
    for n in nodes:
        ex = n.existing
        if ex is None:
            continue
        running_user = (
            ex.status is Status.RUNNING
            and ex.operator is not None
            and bool(p.domain.operators[ex.operator].resources)
        )
        if (
            ex.retractable
            or running_user
            or ex.ref.variable in variables
            or n.nid in clashing
            or ex.ref in norm_refs
            or ex.id in parents
            or ex.id in last
        ):
            relevant.add(n.nid)
    # and what the constraints among existing activities tie to them
    relevant = graph.tied(relevant, p.constraints)
    return {n.nid for n in nodes if n.existing is not None and n.nid not in relevant}


def _may_clash(nodes: list[Node], shared: frozenset[str]) -> set[int]:
    """The existing activities that may contradict another: a fact against a reading or another
    fact of a different value on one timeline, where their stated bounds let them overlap (the
    encoding keeps those apart; facts that the bounds already keep apart need nothing).

    Per timeline, the activities sorted by earliest start fall into runs in which each may
    overlap one before it (the bounds test of :func:`~smtplan.planning.problem.apart`, against
    the latest end in the run so far); a run with two values and a fact in it is kept whole.
    Linear after the sort, however long the past.
    """
    by_var: dict[str, list[Existing]] = {}
    nid_of: dict[int, int] = {}
    for n in nodes:
        if n.existing is not None and n.ref.variable not in shared:
            by_var.setdefault(n.ref.variable, []).append(n.existing)
            nid_of[id(n.existing)] = n.nid
    out: set[int] = set()
    for group in by_var.values():
        if all(ex.reading for ex in group):
            continue  # successive readings of a sensor are ordered by construction
        group.sort(key=_earliest)
        run: list[Existing] = []
        latest_end: float = -math.inf
        for ex in group:
            start = _earliest(ex)
            if run and latest_end <= start:
                _keep(run, nid_of, out)
                run, latest_end = [], -math.inf
            run.append(ex)
            end = ex.end[1]
            latest_end = max(latest_end, math.inf if end is None or ex.retractable else end)
        _keep(run, nid_of, out)
    return out


def _earliest(ex: Existing) -> float:
    """The earliest start its bounds state (a retractable activity may be anywhere)."""
    start = ex.start[0]
    return -math.inf if start is None or ex.retractable else float(start)


def _keep(run: list[Existing], nid_of: dict[int, int], out: set[int]) -> None:
    """Keep a run whose activities may contradict one another: two values, a fact among them."""
    if len(run) < 2 or len({ex.ref.value for ex in run}) < 2:
        return
    if any(not ex.reading for ex in run):
        out.update(nid_of[id(ex)] for ex in run)
