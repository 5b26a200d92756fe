"""Plan: unroll, encode, let Z3 choose every resolver at once, then build the chosen network.

The steps of :func:`plan`:

1. :func:`~smtplan.planning.unroll.unroll` the problem into candidate activities;
2. :func:`~smtplan.planning.encoder.encode` it and solve the lexicographic optimisation under the
   time limit (expiry is a normal outcome: the best model so far, marked not optimal); the
   proofs that no plan has fewer new activities or an earlier makespan are bounded by
   :data:`PROOF_CONFLICTS` (a plan whose proof was cut off is marked not optimal);
3. check the model for resource peaks of three or more users (pairs are encoded eagerly) and,
   while there are any, forbid them and solve again (lazy critical sets);
4. build the chosen network: the present activities (unified requirements merged into the
   activity they unify with), the operators' constraints, and the choices the model made for
   every disjunction (the order of two values on one timeline, of two users of a resource, the
   side of a norm's context a behaviour keeps to) posted as ``BeforeOrMeets`` constraints, so
   that *every* schedule of the flexible plan is free of conflicts, not only the earliest one;
5. compute the exact bounds of that network with the temporal core's shortest paths, and report
   the soft norms the plan breaks: a forbidden behaviour overlapping the norm's period, or an
   obligation due and unmet (see :func:`_broken_obligations` for its duration);
6. explain each goal left unplanned by a tracked solve with the goal forced and the other
   decisions fixed: the unsat core names the norms, readings and domain lines that block it
   (an unmet hard obligation is such a goal, and its reason starts with the norm and its
   line); an inconsistent set of observations and commitments gives ``no-plan`` with its core.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass

from smtplan.core.refs import Role
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.encode.smt import Session, SmtResult, and_, implies, or_
from smtplan.planning.encoder import DENSE, GROUPS, Encoding, encode
from smtplan.planning.plan import (
    Plan,
    PlanActivity,
    PlanConstraint,
    PlanStatus,
    Unplanned,
    Violation,
)
from smtplan.planning.problem import Origin, Problem
from smtplan.planning.unroll import (
    Graph,
    Node,
    NodeKind,
    Obligation,
    goal_parent_constraints,
    obligation_constraints,
    prune,
    resolver_constraints,
    unroll,
)
from smtplan.temporal.stn import STN, NegativeCycleError, add_interval, relation_constraints

__all__ = ["PROOF_CONFLICTS", "explain_goal", "plan"]

_BEFORE = "BeforeOrMeets"

#: Z3 conflicts allowed to each check that can only prove a bound (fewer new activities, an
#: earlier makespan): on the trials these finish in a few; on a hospital of 16 children and
#: 4 robots the unbounded proof of the count took longer than the 10 s limit.  Counting
#: conflicts, not time, keeps the answer the same on every machine and run.
PROOF_CONFLICTS = 1000


@dataclass
class _Model:
    """The decoded choices of one solve."""

    enc: Encoding
    res: SmtResult

    def present(self, nid: int) -> bool:
        lit = self.enc.presence.get(nid)
        if lit is None:
            g = self.enc.graph
            return g.is_alive(nid) or nid in g.passive
        return self.res.bools.get(lit, False)

    def chosen(self, nid: int) -> int | None:
        node = self.enc.graph.node(nid)
        for k in range(len(node.resolvers)):
            if self.res.bools.get(self.enc.choice.get((nid, k), ""), False):
                return k
        return None

    def s(self, nid: int) -> int:
        return self.res.ints.get(f"s{self.enc.root(nid)}", 0)

    def e(self, nid: int) -> int:
        return self.res.ints.get(f"e{self.enc.root(nid)}", 0)

    def true(self, lit: str | None) -> bool:
        return lit is not None and self.res.bools.get(lit, False)


def plan(problem: Problem) -> Plan:
    """Plan ``problem``: infer, choose resolvers and schedule in one Z3 problem.

    Returns
    -------
    Plan
        With status ``plan``, ``partial`` or ``no-plan`` (see :class:`Plan`).

    Raises
    ------
    PlanningError
        If the expansion bound is reached (the message names the chain of operators).
    """
    t0 = time.perf_counter()
    graph = prune(unroll(problem))
    enc = encode(graph)
    sess = enc.smt.session(problem.settings.timeout_ms, PROOF_CONFLICTS)
    try:
        return _solve(problem, graph, enc, sess, t0)
    finally:
        sess.close()


def _solve(problem: Problem, graph: Graph, enc: Encoding, sess: Session, t0: float) -> Plan:
    """The choices, their plan and its explanations, from an open session."""
    # the first group's check finds out whether the hard part is satisfiable at all
    if not sess.minimize_groups(GROUPS, dense=DENSE) and not sess.has_model:
        if sess.timed_out:
            return _timed_out(graph, time.perf_counter() - t0)
        return _no_plan(graph, time.perf_counter() - t0)
    res = sess.result()
    # resource peaks of three or more users are forbidden lazily, then the levels re-optimised
    for _ in range(50):
        crit = _critical_sets(graph, _Model(enc, res))
        if not crit:
            break
        sess.relax()
        for members in crit:
            sess.add(_together_forbidden(members))
        sess.forget_model()
        sess.minimize_groups(GROUPS, dense=DENSE)
        if not sess.has_model:
            return _timed_out(graph, time.perf_counter() - t0)
        res = sess.result()
    model = _Model(enc, res)
    try:
        built = _build(graph, model)
    except NegativeCycleError as exc:
        # facts that no choice touches (kept out of the encoding) contradict each other
        return _no_plan_cycle(graph, exc, time.perf_counter() - t0)
    # then the earliest makespan: ask for a plan ending before this one's earliest end
    span = _makespan(built) if _has_choices(graph, model) else None
    while (
        span is not None
        and "makespan" in enc.smt._names
        and sess.improve(f"(<= makespan {span - 1})")
    ):
        res = sess.result()
        model = _Model(enc, res)
        built = _build(graph, model)
        new_span = _makespan(built)
        if new_span is None or new_span >= span:
            break
        span = new_span
    res = sess.result()
    optimal = res.optimal
    solves = sess.checks
    unplanned = (
        _unplanned(graph, model, built)
        if problem.settings.explain
        else tuple(
            Unplanned(str(graph.node(n).ref), key, "not explained (explanations are off)")
            for n, key in _missing_goals(graph, model, built)
        )
    )
    status = PlanStatus.PARTIAL if unplanned else PlanStatus.PLAN
    seconds = time.perf_counter() - t0
    stats = {
        "nodes": len(graph.nodes),
        "solves": solves,
        "smt_size": enc.smt.size,
        "build_seconds": res.build_seconds,
    }
    return Plan(
        status=status,
        now=problem.now,
        horizon=problem.horizon,
        norms=problem.norms,
        activities=built.activities,
        constraints=built.constraints,
        violations=built.violations,
        cost_violations=sum(v.weight for v in built.violations),
        cost_behaviours=built.behaviour_cost,
        unplanned=unplanned,
        optimal=optimal,
        retracted=built.retracted,
        moot=built.moot,
        solve_seconds=seconds,
        stats=stats,
        network=built.network,
        intervals=built.intervals,
    )


# -- lazy resource critical sets -------------------------------------------------------------------


def _critical_sets(graph: Graph, m: _Model) -> list[list[tuple[int, str]]]:
    """Resource peaks of the model above a capacity that the encoding did not forbid: sets of
    three or more users, or pairs of a resource whose pairs are added lazily."""
    dom = graph.problem.domain
    out: list[list[tuple[int, str]]] = []
    for name, users in m.enc.resource_users.items():
        r = dom.resource(name)
        if r is None:
            continue
        smallest = 2 if name in m.enc.lazy_resources else 3
        active = [(h, a, lit) for h, a, lit in users if m.true(lit) and a <= r.capacity]
        for h, _, _ in active:
            t = m.s(h)
            peak = [(h2, a2, l2) for h2, a2, l2 in active if m.s(h2) <= t < m.e(h2) or h2 == h]
            if len(peak) >= smallest and sum(a for _, a, _ in peak) > r.capacity:
                out.append([(h2, l2) for h2, _, l2 in peak])
                break
    return out


def _together_forbidden(members: Sequence[tuple[int, str]]) -> str:
    """Not all of these resource users may overlap: some pair is apart."""
    seps: list[str] = []
    for i, (a, _) in enumerate(members):
        for b, _ in members[i + 1 :]:
            seps.append(f"(<= e{a} s{b})")
            seps.append(f"(<= e{b} s{a})")
    return implies(and_(*(lit for _, lit in members)), or_(*seps))


def _has_choices(graph: Graph, m: _Model) -> bool:
    """Whether another plan could end earlier: some present node could be justified another
    way, or some disjunction (an order on a timeline or a resource, a side of a norm's
    period) is in play.  Without any, the makespan is fixed and proving it costs a check."""
    enc = m.enc
    # a choice among alternatives (of a goal, of an obligation) can change the end too
    groups = [*graph.goal_groups.values(), *(ob.alternatives for ob in graph.obligations)]
    if any(sum(1 for n in alts if graph.is_alive(n)) > 1 for alts in groups):
        return True
    for node in graph:
        if not m.present(node.nid) or not node.needs_justification:
            continue
        live = sum(1 for k in range(len(node.resolvers)) if (node.nid, k) in enc.choice)
        if live > 1:
            return True
    pairs = [(a, b) for a, b, _ in enc.exclusive_pairs + enc.resource_pairs]
    pairs += [(i.forbidden, i.context) for i in enc.norm_instances]
    if any(m.present(a) and m.present(b) for a, b in pairs):
        return True
    return any(
        m.true(lit)
        for users in enc.resource_users.values()
        for _, _, lit in users
        if len(users) > 1
    )


def _makespan(built: _Built) -> int | None:
    """The earliest end of the last new behaviour of a built plan."""
    ends = [
        a.end[0]
        for a in built.activities
        if a.new and a.role not in (Role.CONTEXT, Role.SENSOR) and a.end[0] is not None
    ]
    return max(ends) if ends else None


# -- building the chosen network -------------------------------------------------------------------


@dataclass
class _Built:
    activities: tuple[PlanActivity, ...]
    constraints: tuple[PlanConstraint, ...]
    violations: tuple[Violation, ...]
    behaviour_cost: int
    retracted: tuple[int, ...]
    moot: tuple[str, ...]
    ids: dict[int, int]
    bounds: dict[int, tuple[tuple[int, int | None], tuple[int, int | None]]]
    network: STN
    intervals: dict[int, object]


def _spec(type_: str, *bounds: tuple[int | None, int | None]) -> ConstraintSpec:
    return ConstraintSpec(type_, tuple(bounds), ())


class _Builder:
    def __init__(self, graph: Graph, m: _Model) -> None:
        self.g = graph
        self.m = m
        self.p = graph.problem
        self.rep: dict[int, int] = {}
        self.ids: dict[int, int] = {}
        self.constraints: list[PlanConstraint] = []
        self._seen: set[tuple[str, tuple, int, int | None]] = set()

    def representative(self, nid: int) -> int:
        if nid in self.rep:
            return self.rep[nid]
        node = self.g.node(nid)
        k = self.m.chosen(nid) if node.needs_justification else None
        if k is not None and node.resolvers[k].kind == "unify":
            target = node.resolvers[k].target
            assert target is not None
            r = self.representative(target)
        else:
            r = nid
        self.rep[nid] = r
        return r

    def post(self, spec: ConstraintSpec, a: int, b: int | None, why: Why) -> None:
        """Add a constraint between nodes (mapped to their representatives' activity ids)."""
        ra = self.ids.get(self.representative(a))
        rb = self.ids.get(self.representative(b)) if b is not None else None
        if ra is None or (b is not None and rb is None):
            return
        if b is not None and ra == rb:
            return
        key = (spec.type, spec.bounds, ra, rb)
        if key in self._seen:
            return
        self._seen.add(key)
        self.constraints.append(
            PlanConstraint(ConstraintSpec(spec.type, spec.bounds, spec.args, spec.pos), ra, rb, why)
        )

    def order(self, a: int, b: int, why: Why) -> None:
        """Post the model's order of two activities that must not overlap."""
        if self.m.e(a) <= self.m.s(b):
            self.post(_spec(_BEFORE, (0, None)), a, b, why)
        else:
            self.post(_spec(_BEFORE, (0, None)), b, a, why)


def _build(graph: Graph, m: _Model) -> _Built:
    p = graph.problem
    b = _Builder(graph, m)
    present = [n for n in graph if m.present(n.nid)] + [
        graph.node(i) for i in sorted(graph.passive)
    ]
    next_id = (
        p.first_new_id
        if p.first_new_id is not None
        else max((e.id for e in p.existing), default=-1) + 1
    )
    for node in present:
        if b.representative(node.nid) != node.nid:
            continue
        if node.existing is not None:
            b.ids[node.nid] = node.existing.id
        else:
            b.ids[node.nid] = next_id
            next_id += 1
    now_why = Why("now", f"robot behaviours cannot start before now ({p.now})")
    # existing activities: bounds, persistence and their constraints
    for node in present:
        ex = node.existing
        if ex is None:
            continue
        why = ex.why or Why("commitment", str(ex.ref))
        if ex.start != (None, None):
            b.post(_spec("Release", ex.start), node.nid, None, why)
        if ex.end != (None, None):
            b.post(_spec("Deadline", ex.end), node.nid, None, why)
        if ex.ongoing:
            if node.nid in graph.passive:  # not in the model: its assumed end, as encoded
                exp = ex.expected_end
                end = exp if exp is not None and exp > p.now else p.horizon
            else:
                end = m.e(node.nid)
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
    for c in p.constraints:
        a = graph.by_existing.get(c.frm)
        z = graph.by_existing.get(c.to) if c.to is not None else None
        if a is None or not m.present(a) or (c.to is not None and (z is None or not m.present(z))):
            continue
        b.post(c.spec, a, z, c.why)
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
        if res.kind == "unify":
            continue
        if node.role is Role.ACTUATOR:
            b.post(_spec("Release", (p.now, None)), node.nid, None, now_why)
        for spec, x, y, why in resolver_constraints(node, res):
            if m.present(x) and (y is None or m.present(y)):
                b.post(spec, x, y, why)
    # obligations: the norm's constraints on the chosen alternative
    for ob in graph.obligations:
        for a in ob.alternatives:
            if m.present(a):
                for spec, x, y, why in obligation_constraints(ob, a):
                    b.post(spec, x, y, why)
    # the model's choices for every disjunction
    for x, y, why in m.enc.exclusive_pairs:
        if m.present(x) and m.present(y) and b.representative(x) != b.representative(y):
            b.order(x, y, why)
    _resource_orders(b, m)
    violations: list[Violation] = []
    for inst in m.enc.norm_instances:
        f, c, sc = inst.forbidden, inst.context, inst.scope
        if not (m.present(f) and m.present(c) and (sc is None or m.present(sc))):
            continue
        if b.representative(f) != f:
            continue
        if inst.violation is not None and m.true(inst.violation):
            continue  # a soft norm the plan breaks: reported below
        why = Why(
            "norm",
            f"norm {inst.norm.name} keeps {graph.node(f).ref} apart from {graph.node(c).ref}",
            inst.norm.pos,
        )
        sides: list[tuple[int, int]] = [(f, c), (c, f)]
        if sc is not None:
            sides += [(f, sc), (sc, f)]
        w0, w1 = inst.window
        placed = False
        for u, v in sides:
            if m.e(u) <= m.s(v):
                b.post(_spec(_BEFORE, (0, None)), u, v, why)
                placed = True
                break
        if not placed and w0 > 0 and m.e(f) <= w0:
            b.post(_spec("Deadline", (0, w0)), f, None, why)
        elif not placed and w1 is not None and m.s(f) >= w1:
            b.post(_spec("Release", (w1, None)), f, None, why)
    # bounds of the chosen network
    stn, intervals, bounds, est = _bounds(b, p.horizon)
    for inst in m.enc.norm_instances:
        if inst.violation is None or not m.true(inst.violation):
            continue
        members = [inst.forbidden, inst.context] + ([inst.scope] if inst.scope is not None else [])
        reps = [b.representative(x) for x in members]
        if any(r not in b.ids for r in reps):
            continue
        lo = max([est[b.ids[r]][0] for r in reps] + [inst.window[0]])
        hi = min(
            [est[b.ids[r]][1] for r in reps]
            + ([inst.window[1]] if inst.window[1] is not None else [])
        )
        violations.append(
            Violation(
                inst.norm.name, inst.weight or 0, tuple(b.ids[r] for r in reps), max(0, hi - lo)
            )
        )
    violations += _broken_obligations(b, m, est)
    activities, cost, moot = _activities(graph, m, b, bounds)
    retracted = tuple(
        n.existing.id for n in graph if n.existing is not None and not m.present(n.nid)
    )
    return _Built(
        activities,
        tuple(b.constraints),
        tuple(violations),
        cost,
        retracted,
        moot,
        b.ids,
        bounds,
        stn,
        intervals,
    )


def _broken_obligations(b: _Builder, m: _Model, est: dict[int, tuple[int, int]]) -> list[Violation]:
    """The soft obligations the plan leaves unmet while they are due.

    A broken obligation is reported with its context and scope activities; its violated
    duration is the length of the part of the period in which the norm applies (context and
    scope both hold, the norm is enabled) from ``now`` on, in the earliest schedule of the plan:
    the time in which the obliged behaviour was due and did not happen.
    """
    out: list[Violation] = []
    now = b.p.now
    for inst in m.enc.obligations:
        ob = inst.obligation
        if inst.weight is None or not m.true(inst.due):
            continue
        if any(m.present(a) for a in ob.alternatives):
            continue
        triggers = [ob.context] + ([ob.scope] if ob.scope is not None else [])
        reps = [b.representative(x) for x in triggers]
        if any(r not in b.ids for r in reps):
            continue
        aids = [b.ids[r] for r in reps]
        lo = max([est[a][0] for a in aids] + [now, ob.window[0]])
        hi = min([est[a][1] for a in aids] + ([ob.window[1]] if ob.window[1] is not None else []))
        out.append(Violation(ob.norm.name, inst.weight, tuple(aids), max(0, hi - lo)))
    return out


def _resource_orders(b: _Builder, m: _Model) -> None:
    """Separate, as the model does, one pair of every minimal set of present users of a resource
    that together exceed its capacity, so that no schedule of the plan overloads it.

    In the model every such set has two users apart (intervals that pairwise overlap share a
    point, which would be a peak above the capacity), and that pair's order is posted.
    """
    dom = b.p.domain
    for name, users in m.enc.resource_users.items():
        r = dom.resource(name)
        if r is None:
            continue
        why = Why("resource", f"resource {name} has capacity {r.capacity}", r.pos)
        present = sorted({(h, a) for h, a, lit in users if m.true(lit) and a <= r.capacity})
        for size in range(2, min(len(present), 5) + 1):
            for group in itertools.combinations(present, size):
                if sum(a for _, a in group) <= r.capacity:
                    continue
                if any(
                    sum(a for _, a in sub) > r.capacity
                    for sub in itertools.combinations(group, size - 1)
                ):
                    continue  # not minimal: a smaller set already covers it
                for (x, _), (y, _) in itertools.combinations(group, 2):
                    if m.e(x) <= m.s(y) or m.e(y) <= m.s(x):
                        b.order(x, y, why)
                        break


def _goal_parent_constraints(b: _Builder, node: Node) -> None:
    for spec, x, y, why in goal_parent_constraints(b.g, node):
        b.post(spec, x, y, why)


def _bounds(b: _Builder, horizon: int):
    """Exact bounds of every activity in the chosen network (shortest paths)."""
    stn = STN(horizon)
    intervals = {}
    edges: list = []
    for aid in sorted(b.ids.values()):
        intervals[aid] = add_interval(stn, f"a{aid}", batch=edges)
    for c in b.constraints:
        a = intervals[c.frm]
        z = intervals[c.to] if c.to is not None else None
        for u, v, lo, hi in relation_constraints(c.spec.type, c.spec.bounds, a, z, horizon=horizon):
            edges.append((u, v, lo, hi, c.why))
    stn.add_constraints(edges)
    bounds = {}
    est: dict[int, tuple[int, int]] = {}
    for aid, iv in intervals.items():
        sb = stn.bounds(iv.start)
        eb = stn.bounds(iv.end)
        bounds[aid] = (sb, eb)
        est[aid] = (sb[0], eb[0])
    return stn, intervals, bounds, est


def _activities(graph: Graph, m: _Model, b: _Builder, bounds):
    p = graph.problem
    dom = p.domain
    out: list[PlanActivity] = []
    cost = 0
    moot: list[str] = []
    nid_of = {aid: nid for nid, aid in b.ids.items()}
    obligations = {ob.key: ob for ob in graph.obligations}

    def key_of(node: Node) -> str | None:
        k = node.goal_key
        if k is None:
            return None
        if k in obligations:  # an obligation's alternative, or what it requires
            return _obligation_key(obligations[k], b.ids)
        # keys of goals posted by hypotheses name the hypothesis node: use its new id
        if k.startswith("h") and "/" in k:
            hid, rest = k[1:].split("/", 1)
            if hid.isdigit() and int(hid) in b.ids:
                return f"{b.ids[int(hid)]}/{rest}"
        if k.startswith("n") and "/" in k:
            hid, rest = k[1:].split("/", 1)
            if hid.isdigit() and b.representative(int(hid)) in b.ids:
                return f"{b.ids[b.representative(int(hid))]}/{rest}"
        return k

    served: dict[int, list[str]] = {}
    for node in graph:
        if not m.present(node.nid):
            continue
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
            out.append(
                PlanActivity(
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
            )
            continue
        k = m.chosen(nid) if node.needs_justification else None
        op_index = None
        links: list[tuple[str, int]] = []
        res = node.resolvers[k] if k is not None else None
        if res is not None and res.op is not None and res.kind == "expand":
            op_index = dom.operators.index(res.op)
            for key, child in res.children.items():
                if m.present(child):
                    links.append((key, b.ids[b.representative(child)]))
        if node.kind is NodeKind.HEAD and node.parent is not None:
            pk = m.chosen(node.parent)
            pres = graph.node(node.parent).resolvers[pk] if pk is not None else None
            if pres is not None and pres.op is not None:
                op_index = dom.operators.index(pres.op)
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
        parent = graph.by_existing.get(node.goal.parent)
        if parent is None or not m.present(parent) or m.e(parent) < p.now:
            moot.append(key)
    return tuple(out), cost, tuple(moot)


def _obligation_key(ob: Obligation, ids: dict[int, int]) -> str:
    """The goal key of an obligation, with hypotheses named by the ids they get in the plan
    (``Norm@x<context id>`` or ``Norm@x<context id>&x<scope id>``)."""

    def tag(nid: int, written: str) -> str:
        return f"x{ids[nid]}" if written.startswith("h") and nid in ids else written

    name, tags = ob.key.split("@", 1)
    parts = tags.split("&")
    nids = [ob.context] + ([ob.scope] if ob.scope is not None else [])
    return f"{name}@" + "&".join(tag(n, t) for n, t in zip(nids, parts, strict=True))


# -- unplanned goals and their reasons -------------------------------------------------------------


def _missing_goals(graph: Graph, m: _Model, built: _Built) -> list[tuple[int, str]]:
    """Goals that are live but have no plan: (node, key)."""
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
        if h.role is not Role.CONTEXT or m.e(h.nid) < p.now:
            continue
        k = m.chosen(h.nid)
        if k is None or h.resolvers[k].kind != "expand":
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
            out.append((ob.alternatives[0], _obligation_key(ob, built.ids)))
    return out


def _unplanned(graph: Graph, m: _Model, built: _Built) -> tuple[Unplanned, ...]:
    out: list[Unplanned] = []
    for nid, key in _missing_goals(graph, m, built):
        node = graph.node(nid)
        alternatives = _alternatives(graph, m, nid)
        reasons: list[str] = []
        causes: list[Why] = []
        for alt_nid, forced in alternatives:
            whys = explain_goal(graph, m, alt_nid, forced)
            causes.extend(whys)
            text = _reason_text(whys) if whys else "it conflicts with the rest of the plan"
            if len(alternatives) > 1:
                text = f"{graph.node(alt_nid).ref}: {text}"
            reasons.append(text)
        goal_ref = graph.node(alternatives[0][0]).ref if alternatives else node.ref
        if node.obligation is not None:
            # the goal is the norm's: say so first, with the norm's line
            ob_why = graph.obligations[node.obligation].why
            reasons.insert(0, str(ob_why))
            causes.insert(0, ob_why)
        out.append(Unplanned(str(goal_ref), key, "; ".join(reasons), tuple(causes)))
    return tuple(out)


def _alternatives(graph: Graph, m: _Model, nid: int) -> list[tuple[int, dict[str, bool]]]:
    """The ways the goal at ``nid`` could be planned: (goal node, literals to force)."""
    # literal names depend only on node ids and resolver indices, so they are the same in the
    # pruned encoding and in the full one used for explanations
    node = graph.node(nid)
    if node.obligation is not None:
        alts = graph.obligations[node.obligation].alternatives
        return [(a, {f"p{a}": True}) for a in alts]
    if node.kind is NodeKind.GOAL and node.goal_key in graph.goal_groups:
        return [(a, {f"p{a}": True}) for a in graph.goal_groups[node.goal_key]]
    if node.optional_goal and node.parent is not None:
        parent = graph.node(node.parent)
        out = []
        for k, res in enumerate(parent.resolvers):
            if res.kind != "expand":
                continue
            for child in res.children.values():
                c = graph.node(child)
                if c.optional_goal and (c.key == node.key or len(parent.resolvers) > 1):
                    out.append((child, {f"r{parent.nid}_{k}": True, f"p{child}": True}))
        return out or [(nid, {f"p{nid}": True})]
    return [(nid, {f"p{nid}": True})]


def explain_goal(graph: Graph, m: _Model, nid: int, forced: dict[str, bool]) -> list[Why]:
    """Why the goal at ``nid`` cannot be planned: the labels of a minimal unsat core.

    The other decisions of the model (kept inferences, adopted hypotheses, planned goals) are
    fixed as tracked facts, so the core can also say that planning this goal would cost another.
    """
    enc = m.enc
    fixed: dict[str, bool] = {}
    decisions: dict[str, Why] = {}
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
            fixed[lit] = m.present(node.nid)
            if m.present(node.nid):
                decisions[lit] = Why("decision", f"{node.ref} is part of the plan")
    xenc = encode(graph.full or graph, explain=True)
    for lit, value in forced.items():
        xenc.smt.add(lit if value else f"(not {lit})")
    for lit, value in fixed.items():
        label = decisions.get(lit) or Why("decision", f"{lit} stays as planned")
        xenc.smt.track(lit if value else f"(not {lit})", label)
    res = xenc.smt.solve(minimize_core=True, timeout_ms=graph.problem.settings.timeout_ms)
    if res.status != "unsat":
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


# -- no plan at all --------------------------------------------------------------------------------


def _no_plan(graph: Graph, seconds: float) -> Plan:
    p = graph.problem
    xenc = encode(graph.full or graph, explain=True)
    res = xenc.smt.solve(minimize_core=True, timeout_ms=p.settings.timeout_ms)
    whys = [w for w in res.core if isinstance(w, Why)] if res.status == "unsat" else []
    return _no_plan_plan(p, whys, "the observations and commitments are inconsistent", seconds)


def _no_plan_cycle(graph: Graph, exc: NegativeCycleError, seconds: float) -> Plan:
    whys = [w for w in exc.labels if isinstance(w, Why)]
    return _no_plan_plan(graph.problem, whys, str(exc), seconds)


def _no_plan_plan(p: Problem, whys: Sequence[Why], fallback: str, seconds: float) -> Plan:
    """A ``no-plan`` answer explained by the labels of an unsat core or a negative cycle."""
    explanation = tuple(dict.fromkeys(str(w) for w in whys)) or (fallback,)
    return Plan(
        status=PlanStatus.NO_PLAN,
        now=p.now,
        horizon=p.horizon,
        norms=p.norms,
        explanation=explanation,
        optimal=True,
        solve_seconds=seconds,
    )


def _timed_out(graph: Graph, seconds: float) -> Plan:
    p = graph.problem
    reason = (
        f"the solver's time limit ({p.settings.timeout_ms} ms) expired before any plan was found"
    )
    unplanned = tuple(
        Unplanned(str(graph.node(group[0]).ref), key, reason)
        for key, group in graph.goal_groups.items()
    )
    return Plan(
        status=PlanStatus.PARTIAL if unplanned else PlanStatus.PLAN,
        now=p.now,
        horizon=p.horizon,
        norms=p.norms,
        unplanned=unplanned,
        optimal=False,
        solve_seconds=seconds,
        explanation=(reason,),
    )
