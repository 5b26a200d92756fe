"""What a plan may not assume: a context ending, an obligation not due, unless its network says so.

A model of the encoding is one schedule of its plan, and the solver picks its values to suit
the objective: it may end an inferred context before now (its goals are then moot) or keep a
context and a scope apart (the obligation they trigger is then not due), while the plan built
from the model posts no such thing.  A goal is moot, and an obligation not due, only when the
plan's own network entails it.  :func:`refine` finds the models that assume more and gives the
constraints that forbid the assumption (a lazy refinement, like the resource peaks of
:mod:`~smtplan.planning.search`):

* a context that matters (it posted goals, triggers an obligation or a norm) and that the model
  ends before now although the network lets it last past now must last past now (or as long as
  the network lets it, if that is not past now);
* an obligation the model takes as not due, whose triggers are in the plan and whose due
  conditions the network can meet all at once (checked exactly on a copy of the plan's temporal
  network), is due.

Both are stated under the model's decisions for the nodes involved (their chosen resolvers),
so another way of justifying them is not ruled out.

A context found to last is remembered (:class:`Lasting`): at a later moment of the same
encoding (:mod:`~smtplan.planning.reuse`) it is stated from the start (:func:`lasting`), so
the search does not find it again model by model.  That is as sound as finding it, under the
refinement's own approximation (it is stated under the decisions only, although the plan's
network also follows the model's schedule: the orders it keeps on timelines, the side of a
soft norm's overlap it keeps apart).  For the same schedule choices, moving the moment later
only raises bounds that were at the moment (a lower bound never shortens a path to another
point, a raised upper bound lengthens paths), so the context's latest end is no earlier then,
and the constraint with the old latest end and the new moment asks no more than the
refinement would.  A different schedule choice at the later moment could end it earlier,
as it could in another model of the same step.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass

from smtplan.core.refs import Role
from smtplan.core.relations import RELATIONS
from smtplan.encode.terms import BoolTerm, and_, ge, implies
from smtplan.planning.build import Built
from smtplan.planning.encoder import Encoding, Model, ObligationInstance
from smtplan.planning.unroll import Graph
from smtplan.planning.violations import conditions
from smtplan.temporal.stn import STN, symbolic_differences

__all__ = ["Lasting", "lasting", "refine"]


@dataclass(frozen=True)
class Lasting:
    """A context node found to last past ``now`` under some ``decisions``, where the plan's
    network let it last until ``latest`` (None: through the horizon)."""

    node: int
    decisions: BoolTerm
    latest: int | None
    now: int

    def target(self, now: int) -> int:
        """The end it must reach at moment ``now`` (not before the moment it was found)."""
        if now < self.now:
            raise ValueError(f"a context found to last at {self.now} says nothing at {now}")
        return _target(self.latest, now)


def _target(latest: int | None, now: int) -> int:
    """The end a context must reach at ``now`` when its network lets it last until ``latest``:
    past now, or as long as it may if that is not past now."""
    return now + 1 if latest is None else min(latest, now + 1)


def _lasts(enc: Encoding, node: int, decisions: BoolTerm, target: int) -> BoolTerm:
    """Under ``decisions``, the context ``node`` ends at ``target`` or later."""
    return implies(decisions, ge(enc.end(node), target))


def lasting(enc: Encoding, found: Sequence[Lasting]) -> list[BoolTerm]:
    """The constraints of contexts found to last at earlier moments of ``enc`` (the same
    encoding at another moment), stated at its moment (see the module docstring)."""
    now = enc.graph.problem.now
    return [_lasts(enc, f.node, f.decisions, f.target(now)) for f in found]


def refine(
    enc: Encoding, build: Callable[[Model], Built], found: list[Lasting] | None = None
) -> Callable[[Model], Sequence[BoolTerm]]:
    """The lazy constraints a model breaks (see the module docstring); ``build`` gives the
    plan of a model.  The contexts found to last are added to ``found``."""
    graph = enc.graph
    contexts = _contexts_that_matter(enc)

    def check(m: Model) -> Sequence[BoolTerm]:
        built = build(m)
        now = graph.problem.now
        out: list[BoolTerm] = []
        for nid in contexts:
            if not m.present(nid):
                continue
            aid = built.ids.get(nid)
            if aid is None:
                continue
            latest = built.bounds[aid][1][1]
            target = _target(latest, now)
            if m.e(nid) < target:
                decisions = _decisions(m, nid)
                out.append(_lasts(enc, nid, decisions, target))
                if found is not None:
                    found.append(Lasting(nid, decisions, latest, now))
        for oi in enc.obligations:
            if not m.true(oi.due) and _may_be_due(graph, m, built, oi):
                guard = and_(*(_decisions(m, t) for t in oi.obligation.triggers))
                out.append(implies(guard, oi.due))
        return out

    return check


def _contexts_that_matter(enc: Encoding) -> list[int]:
    """The context nodes whose end decides something: parents of goals, the nodes whose
    requirements are goals, the triggers of obligations, the contexts and scopes of norms."""
    g = enc.graph
    out: set[int] = set()
    for nid in g.goals:
        goal = g.node(nid).goal
        if goal is not None and goal.parent is not None and goal.parent in g.by_existing:
            out.add(g.by_existing[goal.parent])
    for node in g:
        if node.optional_goal and node.parent is not None:
            out.add(node.parent)
    for ob in g.obligations:
        out.update(ob.triggers)
    for inst in enc.norm_instances:
        out.add(inst.context)
        if inst.scope is not None:
            out.add(inst.scope)
    return sorted(
        n for n in out if g.node(n).role is Role.CONTEXT and g.is_alive(n) and n not in g.passive
    )


def _decisions(m: Model, nid: int) -> BoolTerm:
    """The model's decisions that justify a node: its presence, its chosen resolver and those
    of the nodes that resolver requires."""
    enc, g = m.enc, m.enc.graph
    lits: list[BoolTerm] = [enc.p(nid)]
    node = g.node(nid)
    k = m.chosen(nid) if node.needs_justification else None
    if k is not None:
        lits.append(enc.choice[(nid, k)])
        for child in node.resolvers[k].children.values():
            ck = m.chosen(child) if g.node(child).needs_justification else None
            if ck is not None:
                lits.append(enc.choice[(child, ck)])
    return and_(*lits)


def _may_be_due(graph: Graph, m: Model, built: Built, oi: ObligationInstance) -> bool:
    """Whether some schedule of the plan's network makes the obligation due: its triggers in
    the plan overlap, meet the norm's conditions, and share an enabled window from now on."""
    ob = oi.obligation
    now = graph.problem.now
    if not all(m.present(t) for t in ob.triggers):
        return False
    aids = [built.ids.get(t) for t in ob.triggers]
    if any(a is None for a in aids) or len(set(aids)) < len(aids):
        return False
    ivs = [built.intervals[a] for a in aids if a is not None]
    for iv in ivs:  # cheap first: each must be able to last past now
        latest = built.network.latest(iv.end)
        if latest is not None and latest <= now:
            return False
    stn: STN = built.network
    items: list[tuple[int, int, int | None, int | None, Hashable]] = []
    for x in ivs:
        items.append((stn.ORIGIN, x.end, now + 1, None, "due"))
        for y in ivs:
            items.append((x.start, y.end, 1, None, "due"))
    names = {"Context": 0, "Scope": 1}
    for spec in conditions(ob.norm):
        order = [names[a] for a in spec.args]
        p = {"AS": ivs[order[0]].start, "AE": ivs[order[0]].end, "O": stn.ORIGIN}
        if len(order) > 1:
            p.update(BS=ivs[order[1]].start, BE=ivs[order[1]].end)
        for u, v, lo, hi in symbolic_differences(RELATIONS[spec.type], spec.bounds, stn.horizon):
            items.append((p[u], p[v], lo, hi, "due"))
    for w0, w1 in ob.windows:
        window = list(items)
        for iv in ivs:
            if w1 is not None:
                window.append((stn.ORIGIN, iv.start, None, w1 - 1, "due"))
            if w0 > 0:
                window.append((stn.ORIGIN, iv.end, w0 + 1, None, "due"))
        if _consistent(stn, window):
            return True
    return False


def _consistent(stn: STN, items: list[tuple[int, int, int | None, int | None, Hashable]]) -> bool:
    """Whether the network admits the extra constraints too (it is left as it was)."""
    return stn.admits(items)
