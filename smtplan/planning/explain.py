"""Explain what a plan leaves out: the reasons of unplanned goals, and of no plan at all.

A goal the plan leaves unplanned is explained by a tracked solve of the full (unpruned)
encoding with the goal forced and the plan's other decisions fixed as tracked facts: the
labels of a minimal unsat core name the norms, readings and domain lines that block it, and
whether planning it would cost another decision (:func:`explain_goal`).  An unmet hard
obligation is such a goal, and its reason starts with the norm and its line.  When the hard
part has no model at all, the core of the same tracked encoding names the observations and
commitments in conflict (:func:`inconsistency`).
"""

from __future__ import annotations

from collections.abc import Sequence

from smtplan.core.refs import Role
from smtplan.core.why import Why
from smtplan.encode.smt import SmtStatus
from smtplan.encode.terms import BoolVar, not_
from smtplan.planning.build import Built
from smtplan.planning.encoder import Model, choice_var, encode, presence_var
from smtplan.planning.plan import Unplanned
from smtplan.planning.unroll import Graph, NodeKind, ResolverKind

__all__ = ["explain_goal", "inconsistency", "missing_goals", "unplanned"]


def missing_goals(graph: Graph, m: Model, built: Built) -> list[tuple[int, str]]:
    """The goals that are live but have no plan: (node, key)."""
    p = graph.problem
    out: list[tuple[int, str]] = []
    moot = set(built.moot)
    for key, group in graph.goal_groups.items():
        if key in moot or any(m.present(n) for n in group):
            continue
        out.append((group[0], key))
    for h in graph.nodes:
        if not m.present(h.nid) or h.existing is not None or not h.needs_justification:
            continue
        if h.role is not Role.CONTEXT or not _may_hold(built, h.nid, p.now):
            continue  # its context has ended in the plan's network: moot
        k = m.chosen(h.nid)
        if k is None or h.resolvers[k].kind is not ResolverKind.EXPAND:
            continue
        if h.nid not in built.ids:
            continue
        for child in h.resolvers[k].children.values():
            c = graph.node(child)
            if c.optional_goal and not m.present(child):
                out.append((child, f"{built.ids[h.nid]}/{c.key}"))
    # hard obligations that are due and unmet (broken soft ones are violations)
    for inst in m.enc.obligations:
        ob = inst.obligation
        if inst.weight is not None or not ob.alternatives or not m.true(inst.due):
            continue
        if not any(m.present(a) for a in ob.alternatives):
            out.append((ob.alternatives[0], built.key(graph, ob.key)))
    return out


def _may_hold(built: Built, nid: int, t: int) -> bool:
    """Whether a node of the plan may last until ``t`` in the plan's network."""
    aid = built.ids.get(nid)
    if aid is None:
        return False
    latest = built.bounds[aid][1][1]
    return latest is None or latest >= t


def unplanned(graph: Graph, m: Model, built: Built) -> tuple[Unplanned, ...]:
    """The goals the plan of ``m`` leaves unplanned, each with its reason (when the
    problem's settings ask for explanations)."""
    missing = missing_goals(graph, m, built)
    if not graph.problem.settings.explain:
        return tuple(
            Unplanned(str(graph.node(n).ref), key, "not explained (explanations are off)")
            for n, key in missing
        )
    out: list[Unplanned] = []
    for nid, key in missing:
        node = graph.node(nid)
        alternatives = _alternatives(graph, m, nid)
        reasons: list[str] = []
        causes: list[Why] = []
        each: list[tuple[str, str]] = []
        for alt_nid, forced in alternatives:
            whys = explain_goal(graph, m, alt_nid, forced)
            causes.extend(whys)
            text = _reason_text(whys) if whys else "it conflicts with the rest of the plan"
            each.append((str(graph.node(alt_nid).ref), text))
            if len(alternatives) > 1:
                text = f"{graph.node(alt_nid).ref}: {text}"
            reasons.append(text)
        goal_ref = graph.node(alternatives[0][0]).ref if alternatives else node.ref
        common = ""
        if node.obligation is not None:
            # the goal is the norm's: say so first, with the norm's line
            ob_why = graph.obligations[node.obligation].why
            common = str(ob_why)
            reasons.insert(0, common)
            causes.insert(0, ob_why)
        out.append(
            Unplanned(
                str(goal_ref),
                key,
                "; ".join(reasons),
                tuple(causes),
                tuple(each) if len(each) > 1 else (),
                common,
            )
        )
    return tuple(out)


def _alternatives(graph: Graph, m: Model, nid: int) -> list[tuple[int, dict[BoolVar, bool]]]:
    """The ways the goal at ``nid`` could be planned: (goal node, literals to force)."""
    # the variables are keyed by node ids and resolver indices, so they are the same in the
    # pruned encoding and in the full one used for explanations
    node = graph.node(nid)
    if node.obligation is not None:
        alts = graph.obligations[node.obligation].alternatives
        return [(a, {presence_var(a): True}) for a in alts]
    if node.kind is NodeKind.GOAL and node.goal_key in graph.goal_groups:
        return [(a, {presence_var(a): True}) for a in graph.goal_groups[node.goal_key]]
    if node.optional_goal and node.parent is not None:
        parent = graph.node(node.parent)
        out = []
        for k, res in enumerate(parent.resolvers):
            if res.kind is not ResolverKind.EXPAND:
                continue
            for child in res.children.values():
                c = graph.node(child)
                if c.optional_goal and (c.key == node.key or len(parent.resolvers) > 1):
                    out.append(
                        (child, {choice_var(parent.nid, k): True, presence_var(child): True})
                    )
        return out or [(nid, {presence_var(nid): True})]
    return [(nid, {presence_var(nid): True})]


def explain_goal(graph: Graph, m: Model, nid: int, forced: dict[BoolVar, bool]) -> list[Why]:
    """Why the goal at ``nid`` cannot be planned: the labels of a minimal unsat core.

    The other decisions of the model (kept inferences, adopted hypotheses, planned goals) are
    fixed as tracked facts, so the core can also say that planning this goal would cost another.
    """
    enc = m.enc
    fixed: dict[BoolVar, bool] = {}
    decisions: dict[BoolVar, Why] = {}
    for node in graph:
        lit = enc.presence.get(node.nid)
        if lit is None or lit in forced:
            continue
        if (
            node.kind in (NodeKind.HYPOTHESIS, NodeKind.GOAL)
            or (node.existing is not None and node.existing.retractable)
            or (node.optional_goal and m.present(node.nid))
        ):
            if node.nid == nid:
                continue
            present = m.present(node.nid)
            fixed[lit] = present
            where = "is part of the plan" if present else "stays out of the plan"
            decisions[lit] = Why("decision", f"{node.ref} {where}")
    xenc = encode(graph.full or graph, explain=True)
    for lit, value in forced.items():
        xenc.smt.add(lit if value else not_(lit))
    for lit, value in fixed.items():
        xenc.smt.track(lit if value else not_(lit), decisions[lit])
    res = xenc.smt.solve(minimize_core=True, timeout_ms=graph.problem.settings.timeout_ms)
    if res.status is not SmtStatus.UNSAT:
        return []
    return [w for w in res.core if isinstance(w, Why)]


def _reason_text(whys: Sequence[Why]) -> str:
    order = {
        "norm": 0,
        "unavailable": 1,
        "excluded": 2,
        "evidence": 3,
        "moot": 4,
        "reading": 5,
        "domain": 6,
        "goal": 7,
        "resource": 8,
        "scheduler": 9,
        "now": 10,
        "horizon": 11,
        "inference": 12,
        "cycle": 13,
        "decision": 14,
    }
    seen: list[str] = []
    for w in sorted(whys, key=lambda w: (order.get(w.kind, 20), w.text)):
        text = str(w)
        if text not in seen:
            seen.append(text)
    return "; ".join(seen)


def inconsistency(graph: Graph) -> list[Why]:
    """Why the hard part has no model: the labels of a minimal unsat core of the tracked
    encoding of the full graph (empty if the solver found none within the time limit)."""
    xenc = encode(graph.full or graph, explain=True)
    res = xenc.smt.solve(minimize_core=True, timeout_ms=graph.problem.settings.timeout_ms)
    if res.status is not SmtStatus.UNSAT:
        return []
    return [w for w in res.core if isinstance(w, Why)]
