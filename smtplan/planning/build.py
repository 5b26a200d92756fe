"""Build the chosen network of a model: the plan's activities, constraints and exact bounds.

From the solver's decisions (:class:`~smtplan.planning.encoder.Model`) :func:`build` makes the
plan's network:

* the present activities (unified requirements merged into the activity they unify with), each
  with an id (existing activities keep theirs, new ones are numbered after them);
* the existing activities' bounds and constraints, the persistence of ongoing readings, the
  operators' constraints of the chosen resolvers, the goals' and obligations' constraints;
* the choices the model made for every disjunction (the order of two values on one timeline,
  of two users of a resource, the side of a norm's context a behaviour keeps to) posted as
  ``BeforeOrMeets`` constraints, so that *every* schedule of the flexible plan is free of
  conflicts, not only the earliest one;
* the exact bounds of that network (shortest paths in the temporal core), and the violations
  of soft norms the plan breaks, measured on its earliest schedule: a forbidden behaviour
  overlapping the norm's period, or an obligation due and unmet (see
  :func:`~smtplan.planning.violations.due` for its period).

A :class:`Builder` builds the networks of one step's models (the search checks several); the
passive activities, which no model touches, are the same in all of them, so their part of the
network (constraints, records, bounds, points) is built once and each model's network starts
from a copy of it.  A :class:`PassiveCache` keeps that part from one step of a run to the next
while the settled past (the passive activities other than ongoing readings) is unchanged.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, replace
from operator import attrgetter

from smtplan.core.norms import NormMode, Weight
from smtplan.core.refs import Role
from smtplan.core.relations import RELATIONS
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec, Operator
from smtplan.planning.encoder import Model, NormInstance
from smtplan.planning.plan import PlanActivity, PlanConstraint
from smtplan.planning.problem import Existing, ExistingConstraint, Origin
from smtplan.planning.templates import applies_while
from smtplan.planning.unroll import (
    Graph,
    Node,
    NodeKind,
    Obligation,
    ResolverKind,
    anchored,
    condition_constraints,
    goal_parent_constraints,
    obligation_constraints,
    resolver_constraints,
)
from smtplan.planning.violations import (
    Held,
    Violation,
    ViolationKind,
    due,
    forbidden_violations,
    measure,
)
from smtplan.temporal.stn import (
    STN,
    Interval,
    NegativeCycleError,
    add_interval,
    relation_constraints,
    symbolic_differences,
)

__all__ = [
    "Builder",
    "Built",
    "PassiveCache",
    "build",
    "known",
    "makespan",
    "obligation_key",
    "plan_key",
]

_BEFORE = "BeforeOrMeets"

Bounds = tuple[int | None, int | None]


@dataclass
class Built:
    """The network built from one model.

    ``ids`` maps each present representative node to its activity id, ``bounds`` each
    activity id to the exact bounds of its start and end; ``network`` is the STN of the
    chosen network and ``intervals`` each activity's interval in it.
    """

    activities: tuple[PlanActivity, ...]
    constraints: tuple[PlanConstraint, ...]
    violations: tuple[Violation, ...]
    behaviour_cost: Weight
    retracted: tuple[int, ...]
    moot: tuple[str, ...]
    ids: dict[int, int]
    bounds: dict[int, tuple[Bounds, Bounds]]
    network: STN
    intervals: dict[int, Interval]
    #: the node each node stands for in the network (a unified node: its target's)
    representative: Callable[[int], int]

    def key(self, graph: Graph, key: str) -> str:
        """A goal key of the graph as this plan names it (see :func:`plan_key`)."""
        return plan_key(graph, self.ids, self.representative, key)


def _spec(type_: str, *bounds: tuple[int | None, int | None]) -> ConstraintSpec:
    """The spec of a constraint the plan posts (one object per type and bounds: a spec is
    immutable, and a network posts thousands of them)."""
    key = (type_, bounds)
    spec = _SPECS.get(key)
    if spec is None:
        if len(_SPECS) >= _SPECS_MAX:
            _SPECS.clear()
        spec = _SPECS[key] = ConstraintSpec(type_, bounds, ())
    return spec


_SPECS: dict[tuple[str, tuple[tuple[int | None, int | None], ...]], ConstraintSpec] = {}
_SPECS_MAX = 4096


class _Network:
    """The chosen network under construction: representatives, activity ids, constraints."""

    def __init__(self, graph: Graph, m: Model) -> None:
        self.g = graph
        self.m = m
        self.p = graph.problem
        self.rep: dict[int, int] = {}
        self.ids: dict[int, int] = {}
        self.constraints: list[PlanConstraint] = []
        #: those posted here (not taken whole from the passive part)
        self.posted: list[PlanConstraint] = []
        self._seen: set[tuple[str, tuple[Bounds, ...], int, int | None]] = set()

    def representative(self, nid: int) -> int:
        if nid in self.rep:
            return self.rep[nid]
        node = self.g.node(nid)
        k = self.m.chosen(nid) if node.needs_justification else None
        if k is not None and node.resolvers[k].kind is ResolverKind.UNIFY:
            target = node.resolvers[k].target
            assert target is not None
            r = self.representative(target)
        else:
            r = nid
        self.rep[nid] = r
        return r

    def post(self, spec: ConstraintSpec, a: int, b: int | None, why: Why) -> None:
        """Add a constraint between nodes (mapped to their representatives' activity ids)."""
        rep = self.rep
        ra = self.ids.get(rep[a] if a in rep else self.representative(a))
        if ra is None:
            return
        if b is None:
            rb = None
        else:
            rb = self.ids.get(rep[b] if b in rep else self.representative(b))
            if rb is None or ra == rb:
                return
        key = (spec.type, spec.bounds, ra, rb)
        if key in self._seen:
            return
        self._seen.add(key)
        c = PlanConstraint(spec, ra, rb, why)
        self.constraints.append(c)
        self.posted.append(c)

    def may_hold(self, nid: int, bounds: Mapping[int, tuple[Bounds, Bounds]], t: int) -> bool:
        """Whether the node's activity may last until ``t`` in the plan's network (its latest
        end is not before ``t``)."""
        aid = self.ids.get(self.representative(nid))
        if aid is None:
            return False
        latest = bounds[aid][1][1]
        return latest is None or latest >= t

    def order(self, a: int, b: int, why: Why) -> None:
        """Post the model's order of two activities that must not overlap."""
        if self.m.e(a) <= self.m.s(b):
            self.post(_spec(_BEFORE, (0, None)), a, b, why)
        else:
            self.post(_spec(_BEFORE, (0, None)), b, a, why)


def build(graph: Graph, m: Model, *, _builder: Builder | None = None) -> Built:
    """The plan's network of the model ``m`` (see the module docstring); ``_builder``: the
    :class:`Builder` of the graph's models whose shared passive part it takes.

    Raises
    ------
    NegativeCycleError
        If the network is inconsistent: facts that no choice touches (kept out of the
        encoding) contradict each other.
    """
    if _builder is not None:
        return _build(graph, m, _builder._shared())
    return _build(graph, m, _Step(graph, None), whole=True)


class _Step:
    """What the networks of one graph's models share: the nodes that are not passive (in
    order), the passive ones (by node id), the part of those taken whole from ``base`` and
    the others (built with each network)."""

    def __init__(self, graph: Graph, base: _Passive | None) -> None:
        p = graph.problem
        self.alive = [n for n in graph if n.nid not in graph.passive]
        self.passive = [graph.node(i) for i in sorted(graph.passive)]
        self.base = base
        self.rest = (
            self.passive if base is None else [n for n in self.passive if n.nid not in base.ids]
        )
        #: the id of the first new activity
        self.first_id = (
            p.first_new_id
            if p.first_new_id is not None
            else max((e.id for e in p.existing), default=-1) + 1
        )
        #: the passive activities in order, a run of those of ``base`` as what is posted for
        #: them (so a network takes them in one step)
        self.passive_order: list[Node | tuple[PlanConstraint, ...]] = []
        order = self.passive_order
        run: list[PlanConstraint] = []  # the run of base's activities being gathered
        for n in self.passive:
            if base is None or n.nid not in base.ids:
                if run:
                    order.append(tuple(run))
                    run = []
                order.append(n)
                continue
            run.extend(base.posted[n.existing.id])  # type: ignore[union-attr]
        if run:
            order.append(tuple(run))


def _build(graph: Graph, m: Model, step: _Step, *, whole: bool = False) -> Built:
    """:func:`build`, with part of the passive activities taken from the step's ``base``
    (unless ``whole``).

    Their constraints, records and bounds are the ones the base holds, and the network
    starts as a copy of its network: nothing a model decides touches them.  Where that does
    not hold (a constraint of the model's network joins one of them, or the network is
    inconsistent) the network is built again whole, so the answer, and the explanation of an
    inconsistency, are those of building it whole.
    """
    p = graph.problem
    b = _Network(graph, m)
    base = None if whole else step.base
    present = [n for n in step.alive if m.present(n.nid)]
    n_alive = len(present)
    present += step.passive if base is None else step.rest
    next_id = step.first_id
    for node in present:
        if b.representative(node.nid) != node.nid:
            continue
        if node.existing is not None:
            b.ids[node.nid] = node.existing.id
        else:
            b.ids[node.nid] = next_id
            next_id += 1
    if base is not None:
        b.ids.update(base.ids)
    now_why = Why("now", f"robot behaviours cannot start before now ({p.now})")
    # existing activities: bounds, persistence and their constraints
    for item in present[:n_alive] + (step.passive if base is None else step.passive_order):
        if isinstance(item, tuple):  # taken whole from the passive part
            b.constraints.extend(item)
            continue
        node, ex = item, item.existing
        if ex is None:
            continue
        why = _known_bounds(b, node.nid, ex)
        if ex.ongoing:
            # a passive one is not in the model: its assumed end, as encoded
            passive = node.nid in graph.passive
            end = _assumed_end(ex, p.now, p.horizon) if passive else m.e(node.nid)
            cut = [
                c
                for c in present
                if c.existing is None
                and c.ref.variable == ex.ref.variable
                and c.ref.value != ex.ref.value
                and m.s(c.nid) == end
            ]
            if cut and end < p.horizon:
                b.post(_spec("Meets"), node.nid, cut[0].nid, why)
            else:
                b.post(
                    _spec("Deadline", (end, end)),
                    node.nid,
                    None,
                    Why("reading", f"{ex.ref} is ongoing and assumed to last", why.pos),
                )
    among = iter(base.among) if base is not None else None
    for ec in p.constraints:
        a = graph.by_existing.get(ec.frm)
        if among is not None and a in base.ids:  # type: ignore[union-attr]
            c = next(among)
            if c is not None:
                b.constraints.append(c)
            continue
        z = graph.by_existing.get(ec.to) if ec.to is not None else None
        if a is None or not m.present(a) or (ec.to is not None and (z is None or not m.present(z))):
            continue
        b.post(ec.spec, a, z, ec.why)
    # new activities and the resolvers chosen for them
    for node in present:
        if node.kind is NodeKind.HYPOTHESIS:
            b.post(
                _spec("Release", (0, p.now)),
                node.nid,
                None,
                Why("inference", "an inference holds now or in the past"),
            )
            last = dict(p.last_inference).get(node.ref.variable)
            if (
                last is not None
                and last in graph.by_existing
                and m.present(graph.by_existing[last])
            ):
                b.post(
                    _spec("Before", (1, None)),
                    graph.by_existing[last],
                    node.nid,
                    Why("inference", f"a new {node.ref.variable} inference follows the last"),
                )
        if node.goal is not None:
            for spec in node.goal.constraints:
                b.post(spec, node.nid, None, Why("goal", f"goal constraint {spec}", spec.pos))
            _goal_parent_constraints(b, node)
        if node.kind is NodeKind.HEAD and node.role is Role.ACTUATOR:
            b.post(_spec("Release", (p.now, None)), node.nid, None, now_why)
        if not node.needs_justification:
            continue
        k = m.chosen(node.nid)
        if k is None:
            continue
        res = node.resolvers[k]
        if res.kind is ResolverKind.UNIFY:
            continue
        if node.role is Role.ACTUATOR:
            b.post(_spec("Release", (p.now, None)), node.nid, None, now_why)
        for spec, x, y, why in resolver_constraints(graph, node, res):
            if m.present(x) and (y is None or m.present(y)):
                b.post(spec, x, y, why)
    # obligations: the norm's constraints on the chosen alternative
    for ob in graph.obligations:
        for a in ob.alternatives:
            if m.present(a):
                for spec, x, y, why in obligation_constraints(graph, ob, a):
                    b.post(spec, x, y, why)
    # the model's choices for every disjunction
    for x, y, why in m.enc.exclusive_pairs:
        if m.present(x) and m.present(y) and b.representative(x) != b.representative(y):
            b.order(x, y, why)
    for run, new, why in m.enc.after_running:
        if m.present(run) and m.real(new):
            b.post(_spec(_BEFORE, (0, None)), run, new, why)
    _resource_pairs(b, m)
    for inst in m.enc.norm_instances:
        if _instance_present(b, m, inst) and not m.true(inst.violation):
            _keep_apart(b, inst, m.s, m.e)
    for oi in m.enc.obligations:
        if m.true(oi.due) and not any(m.present(x) for x in oi.obligation.alternatives):
            _keep_due(b, oi.obligation, m)
    # the network, free of resource peaks in every schedule, and its bounds
    try:
        net = _network(b, p.horizon, base)
        _no_peaks(b, m, net)
        violations = _violations(b, m, net)
    except NegativeCycleError:
        if base is None:
            raise
        return _build(graph, m, step, whole=True)
    if net.joined:
        return _build(graph, m, step, whole=True)
    bounds = net.bounds()
    activities, cost, moot = _activities(graph, m, b, net, bounds, present[:n_alive])
    retracted = tuple(
        n.existing.id for n in step.alive if n.existing is not None and not m.present(n.nid)
    )
    return Built(
        activities,
        tuple(b.constraints),
        tuple(violations),
        cost,
        retracted,
        moot,
        b.ids,
        bounds,
        net.stn,
        net.intervals,
        b.representative,
    )


def _assumed_end(ex: Existing, now: int, horizon: int) -> int:
    """The end an ongoing reading left out of the encoding is assumed to have, as encoded:
    the expected end if it is still to come, else the horizon."""
    exp = ex.expected_end
    return exp if exp is not None and exp > now else horizon


class _NoModel:
    """The decisions of no model: nothing new is present, nothing is chosen."""

    def chosen(self, nid: int) -> int | None:
        return None


def known(graph: Graph) -> Built | None:
    """The network of what is known when the search found no model in time: the existing
    activities (committed inferences kept) with their bounds and constraints, an ongoing
    reading lasting as assumed; None if even that is inconsistent.
    """
    p = graph.problem
    b = _Network(graph, _NoModel())  # type: ignore[arg-type]
    nodes = [n for n in graph.nodes if n.existing is not None]
    for node in nodes:
        b.ids[node.nid] = node.existing.id  # type: ignore[union-attr]
    for node in nodes:
        ex = node.existing
        assert ex is not None
        why = _known_bounds(b, node.nid, ex)
        if ex.ongoing:
            b.post(
                _spec("Deadline", (_assumed_end(ex, p.now, p.horizon),) * 2), node.nid, None, why
            )
    for ec in p.constraints:
        x, z = graph.by_existing.get(ec.frm), graph.by_existing.get(ec.to) if ec.to else None
        if x is not None and (ec.to is None or z is not None):
            b.post(ec.spec, x, z, ec.why)
    try:
        net = _network(b, p.horizon, None)
    except NegativeCycleError:
        return None
    bounds = net.bounds()
    activities = []
    for node in nodes:
        ex = node.existing
        assert ex is not None
        sb, eb = bounds[ex.id]
        activities.append(_existing_activity(node, ex, ex.id, sb, eb))
    activities.sort(key=lambda a: a.id)
    return Built(
        tuple(activities),
        tuple(b.constraints),
        (),
        0,
        (),
        (),
        b.ids,
        bounds,
        net.stn,
        net.intervals,
        b.representative,
    )


def _existing_activity(node: Node, ex: Existing, aid: int, sb: Bounds, eb: Bounds) -> PlanActivity:
    """The plan's record of an existing activity, with its bounds in the plan."""
    return PlanActivity(
        aid,
        node.ref,
        node.role,
        ex.origin,
        sb,
        eb,
        new=False,
        status=ex.status.value,
        goal=ex.goal_key,
        operator=ex.operator,
        links=ex.links,
        ongoing=ex.ongoing,
        why=ex.why,
    )


def _known_bounds(b: _Network, nid: int, ex: Existing) -> Why:
    """Post an existing activity's known bounds; the reason they hold (its record's)."""
    why = ex.why or Why("commitment", str(ex.ref))
    if ex.start != (None, None):
        b.post(_spec("Release", ex.start), nid, None, why)
    if ex.end != (None, None):
        b.post(_spec("Deadline", ex.end), nid, None, why)
    return why


def _instance_present(b: _Network, m: Model, inst: NormInstance) -> bool:
    """Whether a forbidden behaviour, its context and scope are all in the plan, the
    behaviour as an activity of its own."""
    members = [inst.forbidden, inst.context] + ([inst.scope] if inst.scope is not None else [])
    return (
        all(m.present(x) for x in members)
        and b.representative(inst.forbidden) in b.ids
        and (b.representative(inst.forbidden) == inst.forbidden)
    )


def _keep_apart(
    b: _Network, inst: NormInstance, s: Callable[[int], int], e: Callable[[int], int]
) -> None:
    """Post, as the schedule ``s``/``e`` has it, why a forbidden behaviour never overlaps its
    norm's period: an order with the context or the scope, the side of the enabled window, or
    the negation of a condition the context and scope break."""
    f, c, sc = inst.forbidden, inst.context, inst.scope
    why = Why(
        "norm",
        f"norm {inst.norm.name} keeps {b.g.node(f).ref} apart from {b.g.node(c).ref}",
        inst.norm.pos,
    )
    sides: list[tuple[int, int]] = [(f, c), (c, f)]
    if sc is not None:
        sides += [(f, sc), (sc, f)]
    for u, v in sides:
        if e(u) <= s(v):
            b.post(_spec(_BEFORE, (0, None)), u, v, why)
            return
    w0, w1 = inst.window
    if w0 > 0 and e(f) <= w0:
        b.post(_spec("Deadline", (0, w0)), f, None, why)
        return
    if w1 is not None and s(f) >= w1:
        b.post(_spec("Release", (w1, None)), f, None, why)
        return
    for spec, x, y, cwhy in condition_constraints(b.g, inst.norm, c, sc):
        broken = _broken_difference(spec, x, y, s, e, b.p.horizon)
        if broken is not None:
            _post_difference(b, *broken, cwhy)
            return


def _keep_due(b: _Network, ob: Obligation, m: Model) -> None:
    """Post, as the model has it, why an obligation the plan leaves unmet is due: its triggers
    overlap, meet the norm's conditions, last past now and share the enabled window the model
    puts them in (so the violation's period is one of the plan's network, not of the model)."""
    if any(b.representative(t) not in b.ids for t in ob.triggers):
        return
    why = Why("norm", f"norm {ob.norm.name} is due ({applies_while(ob.norm)})", ob.norm.pos)
    now = b.p.now
    for x in ob.triggers:
        _post_difference(b, None, "O", x, "E", now + 1, None, why)
        for y in ob.triggers:
            if x != y:
                _post_difference(b, x, "S", y, "E", 1, None, why)
    for spec, cx, cy, cwhy in condition_constraints(b.g, ob.norm, ob.context, ob.scope):
        b.post(spec, cx, cy, cwhy)
    for w0, w1 in ob.windows:
        if all((w1 is None or m.s(x) < w1) and (w0 <= 0 or w0 < m.e(x)) for x in ob.triggers):
            for x in ob.triggers:
                if w1 is not None:
                    _post_difference(b, None, "O", x, "S", None, w1 - 1, why)
                if w0 > 0:
                    _post_difference(b, None, "O", x, "E", w0 + 1, None, why)
            break


Point = tuple[int | None, str]  # (node, "S" or "E"); (None, "O") is the origin


def _broken_difference(
    spec: ConstraintSpec,
    x: int,
    y: int | None,
    s: Callable[[int], int],
    e: Callable[[int], int],
    horizon: int,
) -> tuple[int | None, str, int | None, str, int | None, int | None] | None:
    """A difference of a constraint between nodes ``x`` and ``y`` that the schedule breaks,
    negated: ``(u, pu, v, pv, lo, hi)`` for ``v.pv - u.pu in [lo, hi]``; None if it holds."""
    names = {"AS": (x, "S"), "AE": (x, "E"), "O": (None, "O")}
    if y is not None:
        names.update(BS=(y, "S"), BE=(y, "E"))

    def value(pt: Point) -> int:
        node, which = pt
        if node is None:
            return 0
        return s(node) if which == "S" else e(node)

    for px, py, lo, hi in symbolic_differences(RELATIONS[spec.type], spec.bounds, horizon):
        (u, pu), (v, pv) = names[px], names[py]
        d = value((v, pv)) - value((u, pu))
        if lo is not None and d < lo:
            return u, pu, v, pv, None, lo - 1
        if hi is not None and d > hi:
            return u, pu, v, pv, hi + 1, None
    return None


def _neg(b: int | None) -> int | None:
    return None if b is None else -b


def _post_difference(
    b: _Network,
    u: int | None,
    pu: str,
    v: int | None,
    pv: str,
    lo: int | None,
    hi: int | None,
    why: Why,
) -> None:
    """Post ``v.pv - u.pu in [lo, hi]`` as the relation that says it."""
    if u is None and v is not None:  # v.pv - 0
        b.post(_spec("Release" if pv == "S" else "Deadline", (lo, hi)), v, None, why)
    elif v is None and u is not None:  # 0 - u.pu
        b.post(_spec("Release" if pu == "S" else "Deadline", (_neg(hi), _neg(lo))), u, None, why)
    elif u is not None and v is not None and u == v:
        if (pu, pv) == ("S", "E"):
            b.post(_spec("Duration", (lo, hi)), u, None, why)
        else:
            b.post(_spec("Duration", (_neg(hi), _neg(lo))), u, None, why)
    elif u is not None and v is not None:
        if (pu, pv) == ("S", "S"):
            b.post(_spec("StartsOrStartedBy", (lo, hi)), u, v, why)
        elif (pu, pv) == ("E", "E"):
            b.post(_spec("EndsOrEndedBy", (lo, hi)), u, v, why)
        elif (pu, pv) == ("E", "S"):
            b.post(_spec(_BEFORE, (lo, hi)), u, v, why)
        else:  # v.E - u.S in [lo, hi]: u.S - v.E in [-hi, -lo]
            b.post(_spec("MetByOrAfter", (_neg(hi), _neg(lo))), u, v, why)


def _held(b: _Network, nid: int, est: Mapping[int, tuple[int, int]]) -> Held:
    """A node of the plan as the violation rule sees it: its earliest schedule."""
    aid = b.ids[b.representative(nid)]
    return Held(aid, b.g.node(nid).ref, *est[aid])


def _violations(b: _Network, m: Model, net: _Net) -> list[Violation]:
    """The violations of the plan, with their times in its earliest schedule (by the rule of
    :mod:`~smtplan.planning.violations`).

    Under ``off`` the plan is measured as it is.  Otherwise a soft norm the model breaks is a
    violation where the earliest schedule breaks it (where it does not, the network is made
    to keep it so, as for the norms the model keeps); a due obligation the model leaves unmet
    is one, soft or (observed and inferred triggers only) hard.
    """
    p = b.p
    weights = dict(p.settings.norm_weights)
    est = net.earliest()
    nid_of = {aid: nid for nid, aid in b.ids.items() if aid in net.own}
    if p.norms is NormMode.OFF:
        acts = [Held(aid, b.g.node(nid).ref, *est[aid]) for aid, nid in sorted(nid_of.items())]
        if net.base is not None:
            acts = sorted(acts + list(net.base.held), key=attrgetter("id"))
        judged = {aid for aid, nid in nid_of.items() if b.g.node(nid).existing is None}
        return measure(
            p.domain, acts, judged=judged, windows=p.norm_windows, weights=weights,
            mode=p.norms, since=p.now, now=p.now, horizon=p.horizon,
        )  # fmt: skip
    out: list[Violation] = []
    for inst in m.enc.norm_instances:
        if not _instance_present(b, m, inst) or not m.true(inst.violation):
            continue
        norm = inst.norm
        scope = [_held(b, inst.scope, est)] if inst.scope is not None else None
        found = forbidden_violations(
            norm, _held(b, inst.forbidden, est), [_held(b, inst.context, est)], scope,
            [inst.window], mode=p.norms, weight=weights.get(norm.name, norm.weight),
            now=p.now, horizon=p.horizon,
        )  # fmt: skip
        if found:
            out.extend(found)
            continue
        # the earliest schedule keeps it: so must every schedule
        before = len(b.constraints)

        def s_(nid: int) -> int:
            return est[b.ids[b.representative(nid)]][0]

        def e_(nid: int) -> int:
            return est[b.ids[b.representative(nid)]][1]

        _keep_apart(b, inst, s_, e_)
        net.add(b.constraints[before:])
    for oi in m.enc.obligations:
        ob = oi.obligation
        if not m.true(oi.due) or any(m.present(a) for a in ob.alternatives):
            continue
        if oi.weight is None and ob.planned:
            continue  # hard: never unmet
        if any(b.representative(t) not in b.ids for t in ob.triggers):
            continue
        norm = ob.norm
        ctx = _held(b, ob.context, est)
        sc = _held(b, ob.scope, est) if ob.scope is not None else None
        span = due(norm, ctx, sc, ob.windows, since=p.now, now=p.now, horizon=p.horizon)
        lo, hi = span if span is not None else (p.now, p.now)
        members = [ctx] + ([sc] if sc is not None else [])
        out.append(
            Violation(
                norm.name,
                p.norms,
                weights.get(norm.name, norm.weight),
                lo,
                hi,
                tuple(x.id for x in members),
                tuple(str(x.ref) for x in members),
                ViolationKind.OBLIGATION,
            )
        )
    return out


def _present_users(b: _Network, m: Model, name: str) -> list[tuple[int, int, int]]:
    """The users of a resource in the plan: (activity id, amount, node), by activity id."""
    r = b.p.domain.resource(name)
    assert r is not None
    out = set()
    for h, amount, lit in m.enc.resource_users.get(name, ()):
        aid = b.ids.get(b.representative(h))
        if m.true(lit) and amount <= r.capacity and aid is not None:
            out.add((aid, amount, h))
    return sorted(out)


def _resource_pairs(b: _Network, m: Model) -> None:
    """Order, as the model does, every two present users of a resource that together exceed
    its capacity (the model keeps them apart: the encoding separates such pairs)."""
    dom = b.p.domain
    for name in m.enc.resource_users:
        r = dom.resource(name)
        if r is None:
            continue
        why = Why("resource", f"resource {name} has capacity {r.capacity}", r.pos)
        users = _present_users(b, m, name)
        for (_, ax, x), (_, ay, y) in itertools.combinations(users, 2):
            if ax + ay > r.capacity and (m.e(x) <= m.s(y) or m.e(y) <= m.s(x)):
                b.order(x, y, why)


def _no_peaks(b: _Network, m: Model, net: _Net) -> None:
    """Make every schedule of the network free of resource peaks.

    While some set of present users of a resource that together exceed its capacity can
    overlap in a schedule of the network (found by :func:`_peak`, checked exactly on the
    temporal network), one pair of it that the model keeps apart is ordered as in the model.
    Such a pair exists: intervals that pairwise overlap share a point, so a model in which
    the whole set overlapped would have a peak, and the search keeps no such model.
    """
    dom = b.p.domain
    for name in m.enc.resource_users:
        r = dom.resource(name)
        if r is None:
            continue
        users = _present_users(b, m, name)
        if sum(a for _, a, _ in users) <= r.capacity:
            continue
        why = Why("resource", f"resource {name} has capacity {r.capacity}", r.pos)
        while True:
            peak = _peak(net.stn, net.intervals, [(aid, a) for aid, a, _ in users], r.capacity)
            if peak is None:
                break
            nodes = [users[i][2] for i in peak]
            apart = next(
                (
                    (x, y)
                    for x, y in itertools.combinations(nodes, 2)
                    if m.e(x) <= m.s(y) or m.e(y) <= m.s(x)
                ),
                None,
            )
            if apart is None:  # the model itself has the peak: nothing to follow
                break
            before = len(b.constraints)
            b.order(*apart, why)
            net.add(b.constraints[before:])


def _peak(
    stn: STN, intervals: dict[int, Interval], users: list[tuple[int, int]], capacity: int
) -> list[int] | None:
    """The indices of a set of users (activity id, amount) above ``capacity`` that can all
    overlap in some schedule of ``stn``, or None.

    A depth-first search over sets in index order, growing a set only by users that can
    overlap each of its members (pairs checked once); a set above the capacity is checked as a
    whole (if it cannot overlap, no larger set can) and is the answer if it can.
    """
    pairs: dict[tuple[int, int], bool] = {}

    def together(members: list[int]) -> bool:
        return _can_overlap(stn, [intervals[users[i][0]] for i in members])

    def pair(i: int, j: int) -> bool:
        key = (i, j)
        if key not in pairs:
            pairs[key] = together([i, j])
        return pairs[key]

    def grow(first: int, chosen: list[int], total: int) -> list[int] | None:
        for k in range(first, len(users)):
            if not all(pair(c, k) for c in chosen):
                continue
            members, amount = [*chosen, k], total + users[k][1]
            if amount > capacity:
                if len(members) > 2 and not together(members):
                    continue
                return members
            found = grow(k + 1, members, amount)
            if found is not None:
                return found
        return None

    return grow(0, [], 0)


def _can_overlap(stn: STN, members: list[Interval]) -> bool:
    """Whether some schedule of ``stn`` has the intervals pairwise overlapping (strictly, in
    integer time: each starts before every other ends); the network is left as it was."""
    return stn.admits(
        (x.start, y.end, 1, None, "overlap") for x, y in itertools.permutations(members, 2)
    )


def _goal_parent_constraints(b: _Network, node: Node) -> None:
    for spec, x, y, why in goal_parent_constraints(b.g, node):
        b.post(spec, x, y, why)


def _edges_of(
    c: PlanConstraint, intervals: dict[int, Interval], horizon: int | None
) -> list[tuple[int, int, int | None, int | None, Hashable]]:
    """The difference constraints of one constraint of the plan, labelled by its Why."""
    a = intervals[c.frm]
    z = intervals[c.to] if c.to is not None else None
    return [
        (u, v, lo, hi, c.why)
        for u, v, lo, hi in relation_constraints(c.spec.type, c.spec.bounds, a, z, horizon=horizon)
    ]


class _Net:
    """The temporal network of a plan under construction: the STN, the interval of each
    activity, and the passive part it started from (None: it holds every activity)."""

    def __init__(self, stn: STN, intervals: dict[int, Interval], base: _Passive | None) -> None:
        self.stn = stn
        self.intervals = intervals
        self.base = base
        #: the activities whose bounds this network computes (not the passive part's)
        self.own = intervals.keys() - base.aids if base is not None else intervals.keys()
        #: whether a constraint joins the passive part to the rest (its bounds would not hold)
        self.joined = False

    def add(self, constraints: Sequence[PlanConstraint]) -> None:
        """Post constraints of the plan, each at once."""
        passive = self.base.aids if self.base is not None else ()
        for c in constraints:
            if c.frm in passive or c.to in passive:
                self.joined = True
            self.stn.add_constraints(_edges_of(c, self.intervals, self.stn.horizon))

    def earliest(self) -> dict[int, tuple[int, int]]:
        """The earliest schedule: each activity's earliest start and end."""
        stn = self.stn
        base = self.base
        est = dict(base.est) if base is not None else {}
        for aid in self.own:
            iv = self.intervals[aid]
            est[aid] = (stn.earliest(iv.start), stn.earliest(iv.end))
        return est

    def bounds(self) -> dict[int, tuple[Bounds, Bounds]]:
        """Exact bounds of every activity's start and end (shortest paths), by activity id."""
        stn = self.stn
        if self.base is None:
            every = stn.all_bounds()
            return {aid: (every[iv.start], every[iv.end]) for aid, iv in self.intervals.items()}
        own = {
            aid: (stn.bounds(iv.start), stn.bounds(iv.end))
            for aid, iv in self.intervals.items()
            if aid in self.own
        }
        return self.base.bounds | own


def _network(b: _Network, horizon: int, base: _Passive | None) -> _Net:
    """The temporal network of the constraints posted so far, with each activity's interval
    (from a copy of the passive part's network, when given, adding the rest)."""
    edges: list[tuple[int, int, int | None, int | None, Hashable]] = []
    if base is None:
        stn = STN(horizon)
        intervals = {
            aid: add_interval(stn, f"a{aid}", batch=edges) for aid in sorted(b.ids.values())
        }
        for c in b.constraints:
            edges.extend(_edges_of(c, intervals, horizon))
        stn.add_constraints(edges)
        return _Net(stn, intervals, None)
    stn = base.network.copy()
    own = {
        aid: add_interval(stn, f"a{aid}", batch=edges)
        for aid in sorted(aid for aid in b.ids.values() if aid not in base.aids)
    }
    merged = base.intervals | own
    net = _Net(stn, {aid: merged[aid] for aid in sorted(merged)}, base)
    passive = base.aids
    for c in b.posted:
        if c.frm in passive or c.to in passive:
            net.joined = True
        edges.extend(_edges_of(c, net.intervals, horizon))
    stn.add_constraints(edges)
    return net


def _activities(
    graph: Graph,
    m: Model,
    b: _Network,
    net: _Net,
    bounds: dict[int, tuple[Bounds, Bounds]],
    present: Sequence[Node],
) -> tuple[tuple[PlanActivity, ...], Weight, tuple[str, ...]]:
    """The plan's activities by id (``present``: the model's present nodes that are not
    passive), the cost of its behaviours, and the goals it leaves moot."""
    p = graph.problem
    dom = p.domain
    out: list[PlanActivity] = []
    cost: Weight = 0
    moot: list[str] = []
    nid_of = {aid: nid for nid, aid in b.ids.items() if aid in net.own}

    def key_of(node: Node) -> str | None:
        k = node.goal_key
        return None if k is None else plan_key(graph, b.ids, b.representative, k)

    served: dict[int, list[str]] = {}
    for node in present:
        rep = b.representative(node.nid)
        key = key_of(node)
        if rep in b.ids and key is not None and key not in served.setdefault(rep, []):
            served[rep].append(key)
    for aid in sorted(nid_of):
        nid = nid_of[aid]
        node = graph.node(nid)
        sb, eb = bounds[aid]
        ex = node.existing
        if ex is not None:
            out.append(_existing_activity(node, ex, aid, sb, eb))
            continue
        k = m.chosen(nid) if node.needs_justification else None
        op_index = None
        links: list[tuple[str, int]] = []
        res = node.resolvers[k] if k is not None else None
        if res is not None and res.op is not None and res.kind is ResolverKind.EXPAND:
            op_index = _operator_index(graph, res.op)
            for key, child in res.children.items():
                if m.present(child):
                    links.append((key, b.ids[b.representative(child)]))
        if node.kind is NodeKind.HEAD and node.parent is not None:
            pk = m.chosen(node.parent)
            pres = graph.node(node.parent).resolvers[pk] if pk is not None else None
            if pres is not None and pres.op is not None:
                op_index = _operator_index(graph, pres.op)
                for key, child in pres.children.items():
                    if m.present(child):
                        links.append((key, b.ids[b.representative(child)]))
                if pres.effect_key is not None:
                    links.append((pres.effect_key, b.ids[b.representative(node.parent)]))
        if node.kind is NodeKind.HYPOTHESIS or node.role is Role.CONTEXT:
            origin = Origin.INFERRED
        elif node.kind is NodeKind.GOAL:
            origin = Origin.GOAL
        else:
            origin = Origin.PLANNED
        cost += dom.cost(node.ref)
        keys = served.get(nid, [])
        primary = key_of(node)
        if primary is not None and primary in keys:
            keys = [primary] + [k for k in keys if k != primary]
        out.append(
            PlanActivity(
                aid,
                node.ref,
                node.role,
                origin,
                sb,
                eb,
                new=True,
                goals=tuple(keys),
                status="inferred" if origin is Origin.INFERRED else "planned",
                goal=key_of(node),
                operator=op_index,
                links=tuple(links),
                why=node.why,
            )
        )
    for key, group in graph.goal_groups.items():
        node = graph.node(group[0])
        if any(m.present(n) for n in group) or node.goal is None or node.goal.parent is None:
            continue
        # moot only when the plan's network entails that its context has ended
        parent = graph.by_existing.get(node.goal.parent)
        if parent is None or not m.present(parent) or not b.may_hold(parent, bounds, p.now):
            moot.append(key)
    if net.base is not None:  # two runs sorted by id: merged in linear time
        out = sorted(out + list(net.base.activities), key=attrgetter("id"))
    return tuple(out), cost, tuple(moot)


def _operator_index(graph: Graph, op: Operator) -> int:
    """The position of an operator among the domain's."""
    index = graph.templates.operator(op).index
    return index if index >= 0 else graph.problem.domain.operators.index(op)


def plan_key(
    graph: Graph, ids: dict[int, int], representative: Callable[[int], int], key: str
) -> str:
    """A goal key as the plan gives it: the graph's names of new nodes replaced by the ids
    those get (the executive then posts and finds the goal under that key).

    Keys of goals posted by a hypothesis (``h<node>/req``) or by a context planned now
    (``n<node>/req``) name the context's id; an obligation's key names each trigger by the
    id of an existing one, or of a hypothesis (``Norm@x<id>``), and a planned trigger by
    its place under its goal (``Norm@<goal key>/req1``), in the plan's names too.
    """
    ob = graph.obligation_by_key.get(key)
    if ob is not None:
        return obligation_key(graph, ob, ids, representative)
    for prefix, node_of in (("h", lambda n: n), ("n", representative)):
        if key.startswith(prefix) and "/" in key:
            hid, rest = key[1:].split("/", 1)
            if hid.isdigit() and node_of(int(hid)) in ids:
                return f"{ids[node_of(int(hid))]}/{rest}"
    return key


def obligation_key(
    graph: Graph, ob: Obligation, ids: dict[int, int], representative: Callable[[int], int]
) -> str:
    """The goal key of an obligation in the plan (see :func:`plan_key`)."""
    nids = [ob.context] + ([ob.scope] if ob.scope is not None else [])
    tags = []
    for nid, written, anchor in zip(nids, ob.tags, ob.anchors, strict=True):
        if anchor is not None:
            written = anchored(plan_key(graph, ids, representative, anchor[0]), anchor[1])
        elif written == f"h{nid}" and nid in ids:
            written = f"x{ids[nid]}"
        tags.append(written)
    return f"{ob.norm.name}@" + "&".join(tags)


def makespan(built: Built) -> int | None:
    """The earliest end of the last new behaviour of a built plan (None: it adds none)."""
    ends = [
        a.end[0]
        for a in built.activities
        if a.new and a.role not in (Role.CONTEXT, Role.SENSOR) and a.end[0] is not None
    ]
    return max(ends) if ends else None


@dataclass(frozen=True)
class _Passive:
    """The part of a step's plan networks that no model changes and time does not move: the
    passive activities (see :func:`~smtplan.planning.prune.prune`) apart from ongoing
    readings, with their bounds and the constraints among them.

    Nothing a model decides touches passive activities, so every model's network has the same
    passive part, and its bounds are those of the part alone: the bounds of a point depend
    only on the points it is joined to by constraints (paths to and from the origin).  An
    ongoing reading (its end known to be at least now) changes from one step to the next, so
    it and what is tied to it are left out and built with each network.  ``posted`` is what
    the plan posts for each activity (its known bounds), ``among`` what it posts for each
    constraint of the problem on them, in order (None: a duplicate, not posted again).
    ``ids`` maps the nodes of the graph it serves to activity ids; the rest holds for every
    graph with the same ``key`` (the records, the constraints on them, the domain and the
    horizon), so a run's steps can share it.
    """

    key: tuple[Hashable, ...]
    ids: dict[int, int]
    aids: frozenset[int]
    posted: dict[int, tuple[PlanConstraint, ...]]
    among: tuple[PlanConstraint | None, ...]
    network: STN
    intervals: dict[int, Interval]
    bounds: dict[int, tuple[Bounds, Bounds]]
    est: dict[int, tuple[int, int]]
    activities: tuple[PlanActivity, ...]
    held: tuple[Held, ...]


def _settled(graph: Graph) -> tuple[list[Node], list[ExistingConstraint]]:
    """The passive activities that no ongoing reading is tied to (by the problem's
    constraints, through any others), by node id, and the constraints on them in order."""
    passive, by_existing = graph.passive, graph.by_existing
    on = [ec for ec in graph.problem.constraints if by_existing.get(ec.frm) in passive]
    nodes = [graph.node(i) for i in sorted(passive)]
    live = {n.nid for n in nodes if n.existing is not None and n.existing.ongoing}
    if live and on:  # what is tied to them, through any chain of constraints
        live = graph.tied(live, on)
    if live:
        nodes = [n for n in nodes if n.nid not in live]
        on = [ec for ec in on if by_existing[ec.frm] not in live]
    return nodes, on


def _passive_part(
    graph: Graph, key: tuple[Hashable, ...], nodes: list[Node], on: list[ExistingConstraint]
) -> _Passive | None:
    """The part of the graph's networks made of the passive ``nodes`` (see
    :func:`_settled`), built as :func:`build` builds it; None if it is not apart from the
    rest (a constraint joins it to an activity that is not passive) or is inconsistent (a
    build without it explains why)."""
    p = graph.problem
    mine = {n.nid for n in nodes}
    b = _Network(graph, _NoModel())  # type: ignore[arg-type]
    for node in nodes:
        assert node.existing is not None
        b.ids[node.nid] = node.existing.id
    posted: dict[int, tuple[PlanConstraint, ...]] = {}
    for node in nodes:
        assert node.existing is not None
        before = len(b.constraints)
        _known_bounds(b, node.nid, node.existing)
        posted[node.existing.id] = tuple(b.constraints[before:])
    among: list[PlanConstraint | None] = []
    for ec in on:
        a = graph.by_existing[ec.frm]
        z = graph.by_existing.get(ec.to) if ec.to is not None else None
        if z is not None and z not in mine:
            return None
        before = len(b.constraints)
        if ec.to is None or z is not None:
            b.post(ec.spec, a, z, ec.why)
        among.append(b.constraints[-1] if len(b.constraints) > before else None)
    try:
        net = _network(b, p.horizon, None)
    except NegativeCycleError:
        return None
    bounds = net.bounds()
    est = net.earliest()
    acts = []
    for node in nodes:
        ex = node.existing
        assert ex is not None
        acts.append(_existing_activity(node, ex, ex.id, *bounds[ex.id]))
    acts.sort(key=attrgetter("id"))
    return _Passive(
        key,
        b.ids,
        frozenset(b.ids.values()),
        posted,
        tuple(among),
        net.stn,
        net.intervals,
        bounds,
        est,
        tuple(acts),
        tuple(Held(a.id, a.ref, *est[a.id]) for a in acts),
    )


class PassiveCache:
    """The passive part of the plan networks of a run's steps, kept from one step to the next.

    Consecutive steps of a run mostly share their passive activities (the past that nothing
    can touch any more): a step whose passive part is the one before's reuses its constraints,
    activities, bounds and network instead of building them again.  One part is kept, the
    last; a :class:`Builder` without a cache keeps its own for the models of one step.
    """

    def __init__(self) -> None:
        self._last: tuple[tuple[Hashable, ...], _Passive | None] | None = None

    def part(self, graph: Graph) -> _Passive | None:
        """The passive part of ``graph``'s networks (None: it has none, or it must be built
        with the rest)."""
        if not graph.passive:
            return None
        nodes, on = _settled(graph)
        if not nodes:
            return None
        p = graph.problem
        key = (p.domain, p.horizon, tuple(n.existing for n in nodes), tuple(on))
        last = self._last
        if last is None or last[0] != key:
            last = self._last = (key, _passive_part(graph, key, nodes, on))
        part = last[1]
        if part is None:
            return None
        ids = {n.nid: n.existing.id for n in nodes}  # type: ignore[union-attr]
        return part if ids == part.ids else replace(part, ids=ids)


class Builder:
    """Builds the networks of one graph's models, keeping the last.

    The search measures every model it finds by the makespan of its plan, and the plan of the
    last model it keeps is the answer: building it once serves both.  The passive part of the
    networks is taken from ``passive`` (a run's cache, kept across its steps); without one it
    is built for the step's second network and shared by the later ones (a step that builds
    one network builds it whole, as building the part first would cost more).
    """

    def __init__(self, graph: Graph, passive: PassiveCache | None = None) -> None:
        self.graph = graph
        self._last: tuple[Model, Built] | None = None
        self._cache = passive
        self._step = _Step(graph, None)
        self._parted = False

    def build(self, m: Model) -> Built:
        """The network of ``m`` (see :func:`build`)."""
        last = self._last
        if last is not None and last[0].res is m.res:
            return last[1]
        built = build(self.graph, m, _builder=self)
        self._last = (m, built)
        return built

    def _shared(self) -> _Step:
        """What the next network shares with the others of the step (its passive part taken
        from the cache from the step's first network on, or its second without a cache)."""
        if not self._parted and (self._cache is not None or self._last is not None):
            cache = self._cache if self._cache is not None else PassiveCache()
            self._step = _Step(self.graph, cache.part(self.graph))
            self._parted = True
        return self._step

    def makespan(self, m: Model) -> int | None:
        """The makespan of the plan of ``m`` (see :func:`makespan`)."""
        return makespan(self.build(m))
