"""Encode an unrolled candidate graph as one SMT problem (difference logic plus Booleans).

For every node ``n`` there are integer time points, its start and end (``0 <= s <= e <= H``)
and, when it may be absent, a presence literal; each resolver ``k`` of ``n`` has a choice
literal (:func:`start_var`, :func:`end_var`, :func:`presence_var`, :func:`choice_var`: the
variables are keyed by node ids and resolver indices, so the pruned and the full encoding of a
graph share them).  The problem is built from the typed terms of :mod:`smtplan.encode.terms`.
The encoding states:

* a present node that needs justification takes exactly one resolver; a resolver's new nodes are
  present exactly when it is chosen (goals of context nodes may stay unplanned);
* unification is ``Equals``; an expansion posts its operator's constraints, with ``Head`` and the
  requirement keys mapped to nodes; new robot behaviours start no earlier than ``now``;
* existing activities keep their bounds and constraints; an ongoing reading lasts through the
  horizon (or exactly until its expected end) unless a planned activity on its timeline ends it;
* a context hypothesis holds now or earlier, after the last inference on its variable;
* one value at a time on every timeline (except shared ones), reusable resources within their
  capacity (pairs eagerly; larger critical sets lazily, see :mod:`smtplan.planning.search`);
* hard norms forbid overlaps of new forbidden behaviours with the norm's context and scope;
  soft norms pay their weight for such an overlap;
* a norm's conditions (its constraints between ``Context`` and ``Scope``) take part in the
  guard of each of its instances: a pair that breaks them makes no period;
* an obligation is *due* (a literal of its own) exactly when its context and scope triggers are
  present, overlap, meet the norm's conditions and their common period is still to come (it
  ends after ``now`` and has a part in an enabled window of the norm); an alternative is
  planned only while it is due, under the norm's constraints; a due obligation without an
  alternative costs a goal (a hard norm whose triggers were observed or inferred), is
  impossible (a hard norm triggered by what the plan adds) or costs the norm's weight (a soft
  one).

The objective is lexicographic (each group is a MaxSAT objective of Z3's ``Optimize``):
keep committed inferences, adopt every inference that can be justified, plan as many goals as
possible, then minimise norm violations plus behaviour costs, then the number of new
activities, then the makespan.

In *explain* mode nothing is optimised: every meaningful assertion is tracked by its
:class:`~smtplan.planning.problem.Why`, chosen decisions can be fixed as tracked facts, and an
unsat core names the domain lines, readings and norms in conflict.

A solver's answer is read back through the encoding: :meth:`Encoding.model` gives a
:class:`Model`, which says which nodes are present, which resolver each chose and when it
starts and ends.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace

from smtplan.core.norms import NormMode, Weight, scale
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.relations import RELATIONS
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec, Pattern, SocialNorm
from smtplan.encode.smt import SmtProblem, SmtResult
from smtplan.encode.terms import (
    FALSE,
    TRUE,
    BoolConst,
    BoolTerm,
    BoolVar,
    Iff,
    IntTerm,
    IntVar,
    and_,
    at_most_one,
    difference,
    eq,
    ge,
    implies,
    le,
    lt,
    not_,
    or_,
    sub,
)
from smtplan.planning.problem import Problem, Status, apart
from smtplan.planning.templates import applies_while
from smtplan.planning.unroll import (
    Graph,
    Node,
    NodeKind,
    Obligation,
    ResolverKind,
    condition_constraints,
    goal_parent_constraints,
    obligation_constraints,
    resolver_constraints,
)
from smtplan.planning.violations import windows_of
from smtplan.temporal.stn import symbolic_differences

__all__ = [
    "MAKESPAN",
    "Encoding",
    "Model",
    "NormInstance",
    "ObligationInstance",
    "choice_var",
    "encode",
    "end_var",
    "presence_var",
    "relation_atoms",
    "start_var",
]

GROUPS = ("keep", "infer", "goals", "cost", "new")
#: groups whose terms cannot all hold in any useful plan (every new activity breaks one)
DENSE = ("new",)

#: above this many conflicting pairs of users, a resource's pairs are added lazily
EAGER_RESOURCE_PAIRS = 200


# -- the variables -----------------------------------------------------------------------------


def start_var(nid: int) -> IntVar:
    """The start of node ``nid`` (unless it is an alias of another node's points)."""
    return IntVar("s", (nid,))


def end_var(nid: int) -> IntVar:
    return IntVar("e", (nid,))


def presence_var(nid: int) -> BoolVar:
    """Whether node ``nid`` is in the plan (for a node that may be absent)."""
    return BoolVar("p", (nid,))


def choice_var(nid: int, k: int) -> BoolVar:
    """Whether node ``nid`` is justified by its resolver ``k`` (when it has a choice)."""
    return BoolVar("r", (nid, k))


def _blocked_var(nid: int, j: int) -> BoolVar:
    return BoolVar("b", (nid, j))


def _violation_var(i: int) -> BoolVar:
    return BoolVar("v", (i,))


def _due_var(i: int) -> BoolVar:
    return BoolVar("od", (i,))


#: the latest end of the new activities
MAKESPAN = IntVar("makespan")
#: the current moment, as a variable (``moment`` encodings: see :func:`encode`)
NOW = IntVar("now")


def _moment(now: int) -> BoolTerm:
    """The assertion that fixes the moment's variable."""
    return eq(NOW, now)


@dataclass(frozen=True)
class NormInstance:
    """One (norm, forbidden node, context node, scope node, window) combination encoded."""

    norm: SocialNorm
    forbidden: int
    context: int
    scope: int | None
    window: tuple[int, int | None]
    weight: Weight | None
    violation: BoolVar | None  # true when the overlap happens (soft norms)


@dataclass(frozen=True)
class ObligationInstance:
    """One obligation encoded: its weight (None: hard) and the literal that is true exactly
    when it is due (see the module docstring)."""

    obligation: Obligation
    weight: Weight | None
    due: BoolVar


#: a user of a resource: the node holding it, the amount, the literal of its resolver
#: (``TRUE`` for a behaviour already running)
ResourceUser = tuple[int, int, BoolVar | BoolConst]


@dataclass
class Encoding:
    """An encoded graph: the SMT problem and the literals that stand for its decisions."""

    graph: Graph
    smt: SmtProblem
    presence: dict[int, BoolVar] = field(default_factory=dict)
    choice: dict[tuple[int, int], BoolVar] = field(default_factory=dict)
    new_lit: dict[int, BoolTerm] = field(default_factory=dict)
    norm_instances: list[NormInstance] = field(default_factory=list)
    obligations: list[ObligationInstance] = field(default_factory=list)
    exclusive_pairs: list[tuple[int, int, Why]] = field(default_factory=list)
    #: (running behaviour, new node of its value): the node, when it is a behaviour of its
    #: own, starts after the running one ends
    after_running: list[tuple[int, int, Why]] = field(default_factory=list)
    resource_pairs: list[tuple[int, int, Why]] = field(default_factory=list)
    resource_users: dict[str, list[ResourceUser]] = field(default_factory=dict)
    lazy_resources: set[str] = field(default_factory=set)
    #: nodes that share another node's time points (a forced unification)
    alias: dict[int, int] = field(default_factory=dict)
    #: the makespan variable (None: no new activity can be planned)
    makespan: IntVar | None = None
    #: the index of the assertion that fixes the moment's variable (None: not a ``moment``
    #: encoding, which says "now" with a constant)
    moment_index: int | None = None
    _points: dict[int, tuple[IntVar, IntVar]] = field(default_factory=dict, repr=False)

    def root(self, nid: int) -> int:
        """The node whose time points ``nid`` uses."""
        while nid in self.alias:
            nid = self.alias[nid]
        return nid

    def points(self, nid: int) -> tuple[IntVar, IntVar]:
        """The start and end of a node (its root's, for an alias)."""
        pts = self._points.get(nid)
        if pts is None:
            r = self.root(nid)
            pts = self._points[nid] = (start_var(r), end_var(r))
        return pts

    def start(self, nid: int) -> IntVar:
        return self.points(nid)[0]

    def end(self, nid: int) -> IntVar:
        return self.points(nid)[1]

    def p(self, nid: int) -> BoolTerm:
        """The presence literal of a node (``TRUE`` for nodes that are always there,
        ``FALSE`` for nodes pruned as impossible)."""
        lit = self.presence.get(nid)
        if lit is not None:
            return lit
        return TRUE if self.graph.is_alive(nid) else FALSE

    def apart(self, members: Sequence[tuple[int, BoolVar | BoolConst]]) -> BoolTerm:
        """Not all of these resource users (holder, literal) may overlap: some pair is apart."""
        seps: list[BoolTerm] = []
        for i, (a, _) in enumerate(members):
            for b, _ in members[i + 1 :]:
                seps.append(le(self.end(a), self.start(b)))
                seps.append(le(self.end(b), self.start(a)))
        return implies(and_(*(lit for _, lit in members)), or_(*seps))

    def model(self, res: SmtResult) -> Model:
        """The decisions of a solver's answer."""
        return Model(self, res)

    def at_moment(self, graph: Graph) -> Encoding:
        """This ``moment`` encoding for ``graph``, whose problem is this one's at another
        moment with the same encoding (see :mod:`smtplan.planning.reuse`): only the assertion
        that fixes the moment's variable differs."""
        if self.moment_index is None:
            raise ValueError("only a moment encoding can be moved to another moment")
        smt = self.smt.with_assertion(self.moment_index, _moment(graph.problem.now))
        return replace(self, graph=graph, smt=smt)


@dataclass(frozen=True)
class Model:
    """The decisions of one answer of the solver, read through the encoding."""

    enc: Encoding
    res: SmtResult

    def present(self, nid: int) -> bool:
        lit = self.enc.presence.get(nid)
        if lit is None:
            g = self.enc.graph
            return g.is_alive(nid) or nid in g.passive
        return self.res[lit]

    def real(self, nid: int) -> bool:
        """Whether a present node is an activity of its own (not unified with another)."""
        if not self.present(nid):
            return False
        node = self.enc.graph.node(nid)
        if node.existing is not None or not node.needs_justification:
            return True
        k = self.chosen(nid)
        return k is not None and node.resolvers[k].new

    def chosen(self, nid: int) -> int | None:
        """The resolver that justifies a node (None: none is chosen)."""
        node = self.enc.graph.node(nid)
        choice = self.enc.choice
        for k in range(len(node.resolvers)):
            lit = choice.get((nid, k))
            if lit is not None and self.res[lit]:
                return k
        return None

    def s(self, nid: int) -> int:
        return self.res[self.enc.start(nid)]

    def e(self, nid: int) -> int:
        return self.res[self.enc.end(nid)]

    def true(self, lit: BoolVar | BoolConst | None) -> bool:
        if isinstance(lit, BoolConst):
            return lit.value
        return lit is not None and self.res[lit]


def _conflicting_pairs(
    users: Sequence[ResourceUser], capacity: int, limit: int | None
) -> list[tuple[ResourceUser, ResourceUser]] | None:
    """Pairs of users that together exceed the capacity; None as soon as there are more than
    ``limit`` (then they are added lazily, and counting them all would cost quadratic time)."""
    out = []
    for i, a in enumerate(users):
        for b in users[i + 1 :]:
            if a[1] + b[1] > capacity:
                out.append((a, b))
                if limit is not None and len(out) > limit:
                    return None
    return out


def relation_atoms(
    spec: ConstraintSpec,
    a: tuple[IntVar, IntVar],
    b: tuple[IntVar, IntVar] | None,
    horizon: int,
) -> list[BoolTerm]:
    """The difference atoms of one constraint between the intervals ``a`` and ``b``.

    ``a`` and ``b`` are (start, end) variable pairs; unary relations ignore ``b``.
    """
    pts: dict[str, IntTerm] = {"AS": a[0], "AE": a[1], "O": 0}
    if b is not None:
        pts["BS"], pts["BE"] = b
    atoms: list[BoolTerm] = []
    for x, y, lo, hi in symbolic_differences(RELATIONS[spec.type], spec.bounds, horizon):
        atoms.extend(difference(pts[x], pts[y], lo, hi))
    return atoms


def _partners(keys: Sequence[tuple[str, bool]]) -> Iterator[list[int]]:
    """For each node of a timeline, given as (value, whether it runs now), the later nodes
    (their indices, ascending) it is scheduled against: every one of another value, and of
    its own value those where one of the two runs (the only such pairs with a constraint,
    see :meth:`_Encoder._after_running`).

    The pairs all pairs would give, in the same order, without visiting the pairs of one value
    of which neither runs: a timeline of a thousand candidates of one value (a shared service
    every robot needs) has half a million of them (a quarter of a second).
    """
    at: dict[str, list[int]] = {}  # a value's nodes, ascending
    running_at: dict[str, list[int]] = {}  # the running ones among them
    for i, (value, running) in enumerate(keys):
        at.setdefault(value, []).append(i)
        if running:
            running_at.setdefault(value, []).append(i)
    for i, (value, running) in enumerate(keys):
        out = [j for v, idx in at.items() if v != value for j in idx[bisect_right(idx, i) :]]
        same = at[value] if running else running_at.get(value, [])
        out += same[bisect_right(same, i) :]
        out.sort()
        yield out


def _running(n: Node) -> bool:
    """Whether a node is an activity running now."""
    return n.existing is not None and n.existing.status is Status.RUNNING


class _Encoder:
    def __init__(self, graph: Graph, *, explain: bool, moment: bool = False) -> None:
        self.g = graph
        self.p: Problem = graph.problem
        self.explain = explain
        self.moment = moment
        # a moment encoding is for a kept solver; any other is parsed whole by a fresh one
        self.smt = SmtProblem(whole_equalities=not moment)
        self.enc = Encoding(graph, self.smt)
        self.H = self.p.horizon
        self.now = self.p.now
        # what constraints say "now" with: the moment itself, or its variable
        self.now_t: IntTerm = NOW if moment else self.now
        # the labels every node of a kind shares (made once per step, not once per node)
        self._now_why = Why("now", f"robot behaviours cannot start before now ({self.now})")
        self._horizon_why = Why("horizon", f"the horizon ({self.H} ms)")
        # the live nodes in id order, and indexed by value and by timeline: the scans by
        # value below (norms, persistence) were quadratic (a third of encoding 3,800 nodes)
        self.nodes: list[Node] = list(graph)
        self.by_ref: dict[ActivityRef, list[Node]] = {}
        self.by_var: dict[str, list[Node]] = {}
        for node in self.nodes:
            self.by_ref.setdefault(node.ref, []).append(node)
            self.by_var.setdefault(node.ref.variable, []).append(node)
        self._matched: dict[Pattern, list[ActivityRef]] = {}
        # weights and costs are exact decimals; the solver's objective is in integers
        dom = self.p.domain
        self._scale = scale(
            [n.weight for n in dom.norms]
            + [w for _, w in self.p.settings.norm_weights]
            + [c.cost for c in dom.costs]
        )

    # -- helpers ---------------------------------------------------------------------------

    def scaled(self, weight: Weight) -> int:
        """A weight or cost as the integer the objective uses (all scaled alike)."""
        return int(weight * self._scale)

    def s(self, nid: int) -> IntVar:
        return self.enc.points(nid)[0]

    def e(self, nid: int) -> IntVar:
        return self.enc.points(nid)[1]

    def _aliases(self) -> None:
        """Nodes whose only possible resolver is a unification share their target's time
        points: the ``Equals`` is made by naming, not by constraints (a smaller problem)."""
        if self.explain:
            return
        for node in self.nodes:
            if not node.needs_justification or node.blocked:
                continue
            live = [k for k in range(len(node.resolvers)) if not self.g.is_dead(node.nid, k)]
            if len(live) == 1 and node.resolvers[live[0]].kind is ResolverKind.UNIFY:
                target = node.resolvers[live[0]].target
                assert target is not None
                self.enc.alias[node.nid] = target

    def hard(self, expr: BoolTerm, why: Why | None) -> None:
        """Assert, tracking ``why`` in explain mode (structure is never tracked)."""
        if self.explain and why is not None and why.kind != "structure":
            self.smt.track(expr, why)
        else:
            self.smt.add(expr)

    def atoms(self, spec: ConstraintSpec, a: int, b: int | None) -> list[BoolTerm]:
        return relation_atoms(
            spec, self.enc.points(a), self.enc.points(b) if b is not None else None, self.H
        )

    # -- main ------------------------------------------------------------------------------

    def run(self) -> Encoding:
        g = self.g
        if self.moment:
            self.smt.declare(NOW)
            self.enc.moment_index = len(self.smt.assertions)
            self.smt.add(_moment(self.now))
        self._aliases()
        for node in self.nodes:
            self._declare(node)
        for node in self.nodes:
            if node.existing is not None:
                self._existing(node)
        self._existing_constraints()
        for node in self.nodes:
            if node.needs_justification:
                self._justify(node)
            if node.kind is NodeKind.HEAD and node.role is Role.ACTUATOR:
                self.hard(
                    implies(self.enc.p(node.nid), ge(self.s(node.nid), self.now_t)),
                    self._now_why,
                )
        for nid in g.hypotheses:
            self._hypothesis(g.node(nid))
        for nid in g.goals:
            self._goal(g.node(nid))
        for group in g.goal_groups.values():
            self.smt.add(at_most_one([self.enc.p(a) for a in group]))
        self._persistence()
        self._exclusivity()
        self._resources()
        self._norms()
        self._obligations()
        if not self.explain:
            self._objectives()
            self.smt.order_groups(GROUPS)
        return self.enc

    def _declare(self, node: Node) -> None:
        nid = node.nid
        if nid in self.enc.alias:
            if node.optional:
                self._presence(nid)
            return
        s, e = self.enc.points(nid)
        self.smt.declare(s, e)
        self.smt.add(le(0, s))
        self.smt.add(le(s, e))
        self.hard(le(e, self.H), self._horizon_why)
        if node.optional:
            self._presence(nid)

    def _presence(self, nid: int) -> None:
        lit = self.enc.presence[nid] = presence_var(nid)
        self.smt.declare(lit)

    def _at(self, t: int) -> IntTerm:
        """A bound at ``t``: said with the moment's variable when ``t`` is now."""
        return self.now_t if t == self.now else t

    def _existing(self, node: Node) -> None:
        ex = node.existing
        assert ex is not None
        why = ex.why or Why("commitment", f"{ex.ref}")
        p = self.enc.p(node.nid)
        parts: list[BoolTerm] = []
        (slo, shi), (elo, ehi) = ex.start, ex.end
        s, e = self.enc.points(node.nid)
        at = self._at
        if slo is not None:
            parts.append(ge(s, at(slo)))
        if shi is not None:
            parts.append(le(s, at(shi)))
        if elo is not None:
            parts.append(ge(e, at(elo)))
        if ehi is not None:
            parts.append(le(e, at(ehi)))
        if parts:
            self.hard(implies(p, and_(*parts)), why)

    def _existing_constraints(self) -> None:
        idx = self.g.by_existing
        for c in self.p.constraints:
            a = idx.get(c.frm)
            b = idx.get(c.to) if c.to is not None else None
            if a is None or (c.to is not None and b is None):
                continue
            guard = and_(self.enc.p(a), self.enc.p(b) if b is not None else TRUE)
            self.hard(implies(guard, and_(*self.atoms(c.spec, a, b))), c.why)

    def _persistence(self) -> None:
        """An ongoing reading lasts through the horizon, or exactly until its expected end
        while that is still to come: its end is not the planner's to choose (the next reading
        says what really happened)."""
        for node in self.nodes:
            ex = node.existing
            if ex is None or not ex.ongoing:
                continue
            end = (
                ex.expected_end
                if ex.expected_end is not None and ex.expected_end > self.now
                else self.H
            )
            why = Why(
                "reading",
                f"{ex.ref} is ongoing and assumed to last "
                + (
                    "until its expected end " + str(end) if end != self.H else "through the horizon"
                ),
                ex.why.pos if ex.why else None,
            )
            # a planned activity on the same timeline may end it (the plan changes the value)
            cutters = [
                n.nid
                for n in self.by_var[ex.ref.variable]
                if n.existing is None and n.ref.value != ex.ref.value
            ]
            e = self.e(node.nid)
            options: list[BoolTerm] = [ge(e, end) if end == self.H else eq(e, end)]
            for c in cutters:
                options.append(and_(self.enc.p(c), eq(e, self.s(c))))
            self.hard(implies(self.enc.p(node.nid), or_(*options)), why)
            self.hard(implies(self.enc.p(node.nid), ge(e, self.now_t)), why)

    # -- justification ---------------------------------------------------------------------

    def _justify(self, node: Node) -> None:
        nid = node.nid
        p = self.enc.p(nid)
        lits: list[BoolVar] = []
        live = []
        alive = [k for k in range(len(node.resolvers)) if not self.g.is_dead(nid, k)]
        # an expansion never made (a sensor value it needs cannot be met) is blocked: it can
        # be alive only in the unpruned graph of explanations, which must name why
        whys = [*node.blocked, *(node.resolvers[k].missing for k in alive)]
        blocked_whys = [w for w in whys if w is not None]
        alive = [k for k in alive if node.resolvers[k].missing is None]
        single = len(alive) == 1 and not blocked_whys and not self.explain
        for k in alive:
            res = node.resolvers[k]
            live.append(res)
            # a node with one way to be justified is justified that way exactly when present
            if single:
                assert isinstance(p, BoolVar)  # a node that needs justification may be absent
                lit = p
            else:
                lit = choice_var(nid, k)
                self.smt.declare(lit)
            self.enc.choice[(nid, k)] = lit
            lits.append(lit)
            self._resolver(node, k, lit, None if single else p)
        blocked_lits = []
        for j, why in enumerate(blocked_whys):
            blocked = _blocked_var(nid, j)
            self.smt.declare(blocked)
            blocked_lits.append(blocked)
            self.hard(not_(blocked), why)
        if not single:
            self.smt.add(implies(p, or_(*lits, *blocked_lits)))
            self.smt.add(at_most_one(lits))
        new = [lit for lit, res in zip(lits, live, strict=True) if res.new]
        self.enc.new_lit[nid] = or_(*new)

    def _resolver(self, node: Node, k: int, lit: BoolVar, present: BoolTerm | None) -> None:
        """The constraints of resolver ``k`` of ``node`` under its literal; ``present``: the
        node's presence, which the literal implies (None: the literal is the presence)."""
        nid = node.nid
        res = node.resolvers[k]
        if res.kind is ResolverKind.UNIFY:
            t = res.target
            assert t is not None
            # one assertion: the node and its target are there, at the same times
            there = (present, self.enc.p(t)) if present is not None else (self.enc.p(t),)
            if self.enc.alias.get(nid) == t:
                self.smt.add(implies(lit, and_(*there)))  # same time points by name
                return
            self.smt.add(
                implies(
                    lit,
                    and_(*there, eq(self.s(nid), self.s(t)), eq(self.e(nid), self.e(t))),
                )
            )
            return
        if present is not None:
            self.smt.add(implies(lit, present))
        if node.role is Role.ACTUATOR and res.kind in (ResolverKind.EXPAND, ResolverKind.PRIMITIVE):
            self.hard(
                implies(lit, ge(self.s(nid), self.now_t)),
                self._now_why,
            )
        if res.kind is ResolverKind.PRIMITIVE:
            return
        if res.kind is ResolverKind.ACHIEVE:
            assert res.head is not None
            self.smt.add(implies(lit, self.enc.p(res.head)))
            self.smt.add(implies(self.enc.p(res.head), lit))
        for child in res.children.values():
            cnode = self.g.node(child)
            self.smt.add(implies(self.enc.p(child), lit))
            if not cnode.optional_goal:
                self.smt.add(implies(lit, self.enc.p(child)))
        for spec, a, b, why in resolver_constraints(self.g, node, res):
            # a constraint on a goal that may stay unplanned holds only if it is planned
            guard = [lit] + [
                self.enc.p(i) for i in (a, b) if i is not None and self.g.node(i).optional_goal
            ]
            self.hard(implies(and_(*guard), and_(*self.atoms(spec, a, b))), why)

    def _hypothesis(self, node: Node) -> None:
        p = self.enc.p(node.nid)
        self.hard(
            implies(p, le(self.s(node.nid), self.now_t)),
            Why("inference", f"an inference holds now or in the past ({node.ref})"),
        )
        last = dict(self.p.last_inference).get(node.ref.variable)
        if last is not None and last in self.g.by_existing:
            ln = self.g.by_existing[last]
            self.hard(
                implies(and_(p, self.enc.p(ln)), ge(sub(self.s(node.nid), self.e(ln)), 1)),
                Why("inference", f"a new {node.ref.variable} inference starts after the last one"),
            )
        # its goals are only live while it holds
        for res in node.resolvers:
            for child in res.children.values():
                cnode = self.g.node(child)
                if cnode.optional_goal:
                    self.hard(
                        implies(self.enc.p(child), ge(self.e(node.nid), self.now_t)),
                        Why("moot", f"{cnode.ref} is only wanted while {node.ref} holds"),
                    )

    def _goal(self, node: Node) -> None:
        goal = node.goal
        assert goal is not None
        p = self.enc.p(node.nid)
        for spec in goal.constraints:
            self.hard(
                implies(p, and_(*self.atoms(spec, node.nid, None))),
                Why("goal", f"goal constraint {spec}", spec.pos),
            )
        if goal.parent is not None and goal.parent in self.g.by_existing:
            parent = self.g.by_existing[goal.parent]
            pex = self.g.node(parent).existing
            assert pex is not None
            self.hard(implies(p, self.enc.p(parent)), Why("structure", "goal of a context"))
            self.hard(
                implies(p, ge(self.e(parent), self.now_t)),
                Why("moot", f"{goal.ref} is only wanted while {pex.ref} holds"),
            )
            for spec, a, b, why in goal_parent_constraints(self.g, node):
                self.hard(implies(p, and_(*self.atoms(spec, a, b))), why)

    # -- scheduling --------------------------------------------------------------------------

    def _may_overlap(self, a: Node, b: Node) -> bool:
        """False when static bounds already keep two nodes apart."""
        ea, eb = a.existing, b.existing
        if ea is not None and eb is not None and apart(ea, eb):
            return False
        for x, y in ((a, b), (b, a)):
            # a new behaviour starts at or after now; an activity that ended before now is past
            ex = x.existing
            if (
                ex is not None
                and ex.end[1] is not None
                and ex.end[1] <= self.now
                and y.existing is None
                and y.is_new_behaviour
            ):
                return False
        return True

    def _exclusivity(self) -> None:
        """One value at a time on every timeline (the paper's state-variable scheduler), and
        one behaviour at a time on an actuator that runs one: a new behaviour of the value it
        runs is that behaviour (unified with it) or comes after it, since dispatching it
        would pre-empt the one running."""
        shared = self.p.settings.shared_timelines
        for var, nodes in self.by_var.items():
            if var in shared:
                continue
            why = Why("scheduler", f"one value at a time on {var}")
            keys = [(n.ref.value, _running(n)) for n in nodes]
            for a, partners in zip(nodes, _partners(keys), strict=True):
                for j in partners:
                    b = nodes[j]
                    if a.ref.value == b.ref.value:
                        self._after_running(a, b)
                        continue
                    if not self._may_overlap(a, b):
                        continue
                    if (
                        a.existing is not None
                        and b.existing is not None
                        and a.existing.reading
                        and b.existing.reading
                    ):
                        # successive readings of one sensor are ordered by construction (a
                        # fact is not: it may contradict a reading, or another fact)
                        continue
                    self.enc.exclusive_pairs.append((a.nid, b.nid, why))
                    guard = and_(self.enc.p(a.nid), self.enc.p(b.nid))
                    sep = or_(le(self.e(a.nid), self.s(b.nid)), le(self.e(b.nid), self.s(a.nid)))
                    self.hard(implies(guard, sep), why)

    def _after_running(self, a: Node, b: Node) -> None:
        """A new behaviour of the value a running one has starts after it ends, unless it is
        that behaviour (see :meth:`_exclusivity`)."""
        for run, new in ((a, b), (b, a)):
            ex = run.existing
            if ex is None or not _running(run) or new.existing is not None:
                continue
            if not new.is_new_behaviour:
                continue
            why = Why("scheduler", f"{ex.ref} is running: the actuator does one thing at a time")
            self.enc.after_running.append((run.nid, new.nid, why))
            guard = and_(self.enc.p(run.nid), self._real(new))
            self.hard(implies(guard, le(self.e(run.nid), self.s(new.nid))), why)

    def _resources(self) -> None:
        """Reusable resources: single over-consumers are impossible, pairs are separated.

        The users are the heads of the chosen expansions and the behaviours already running
        (their operator's resources are in use until they end).  Pairs are encoded eagerly
        when there are few of them; otherwise (many optional users, most of which no plan will
        use) conflicts are added lazily by the solve loop, like the peaks of three or more
        users.
        """
        dom = self.p.domain
        users: dict[str, list[ResourceUser]] = {}
        for node in self.nodes:
            ex = node.existing
            if ex is not None and ex.status is Status.RUNNING and ex.operator is not None:
                for use in dom.operators[ex.operator].resources:
                    users.setdefault(use.resource, []).append((node.nid, use.amount, TRUE))
        for node in self.nodes:
            for k, res in enumerate(node.resolvers):
                if res.kind not in (ResolverKind.EXPAND, ResolverKind.ACHIEVE) or res.op is None:
                    continue
                if (node.nid, k) not in self.enc.choice:
                    continue  # pruned
                holder = res.head if res.kind is ResolverKind.ACHIEVE else node.nid
                assert holder is not None
                lit = self.enc.choice[(node.nid, k)]
                for use in res.op.resources:
                    users.setdefault(use.resource, []).append((holder, use.amount, lit))
        self.enc.resource_users = users
        # a pair of users of two resources is separated once (the same disjunction; in explain
        # mode once per resource, so that a core names each)
        separated: set[tuple[int, BoolTerm, int, BoolTerm]] = set()
        for name, us in users.items():
            r = dom.resource(name)
            if r is None:
                continue
            why = Why("resource", f"resource {name} has capacity {r.capacity}", r.pos)
            fitting: list[ResourceUser] = []
            for holder, amount, used in us:
                if amount > r.capacity and used is TRUE:
                    continue  # running already (the domain's capacity was lowered since)
                if amount > r.capacity:
                    hnode = self.g.node(holder)
                    self.hard(
                        not_(used),
                        Why(
                            "resource",
                            f"{hnode.ref} needs {amount} of {name}, more than its "
                            f"capacity {r.capacity}",
                            r.pos,
                        ),
                    )
                else:
                    fitting.append((holder, amount, used))
            pairs = _conflicting_pairs(
                fitting, r.capacity, None if self.explain else EAGER_RESOURCE_PAIRS
            )
            if pairs is None:
                self.enc.lazy_resources.add(name)
                continue
            for (ha, _, la), (hb, _, lb) in pairs:
                self.enc.resource_pairs.append((ha, hb, why))
                if not self.explain:
                    if (ha, la, hb, lb) in separated or (hb, lb, ha, la) in separated:
                        continue
                    separated.add((ha, la, hb, lb))
                sep = or_(le(self.e(ha), self.s(hb)), le(self.e(hb), self.s(ha)))
                self.hard(implies(and_(la, lb), sep), why)

    # -- norms -------------------------------------------------------------------------------

    def _norm_weight(self, norm: SocialNorm) -> Weight | None:
        """None for a hard norm under the current mode, else its weight."""
        mode = self.p.norms
        if mode is NormMode.HARD:
            return None
        weights = dict(self.p.settings.norm_weights)
        w = weights.get(norm.name, norm.weight)
        return w

    def _windows(self, norm: SocialNorm) -> list[tuple[int, int | None]]:
        return windows_of(norm.name, self.p.norm_windows)

    def _conditions(self, norm: SocialNorm, c: int, sc: int | None) -> BoolTerm:
        """Whether a context (and scope) meet the norm's conditions (see
        :func:`~smtplan.planning.violations.conditions`)."""
        atoms: list[BoolTerm] = []
        for spec, x, y, _ in condition_constraints(self.g, norm, c, sc):
            atoms.extend(self.atoms(spec, x, y))
        return and_(*atoms)

    def _matching(self, pattern: Pattern) -> list[ActivityRef]:
        """The values of live nodes that match a norm pattern (once per pattern: the norms of
        every room share theirs)."""
        found = self._matched.get(pattern)
        if found is None:
            values = self.p.domain.matching(pattern)
            if len(values) < len(self.by_ref):
                found = [r for r in values if r in self.by_ref]
            else:
                found = [r for r in self.by_ref if r in values]
            self._matched[pattern] = found
        return found

    def _norms(self) -> None:
        if self.p.norms is NormMode.OFF:
            return
        dom = self.p.domain
        for norm in dom.norms:
            if not norm.forbidden:
                continue
            weight = self._norm_weight(norm)
            contexts = self.by_ref.get(norm.context, [])
            scopes: list[Node | None] = (
                list(self.by_ref.get(norm.scope, [])) if norm.scope is not None else [None]
            )
            refs = {ref for pat in norm.forbidden for ref in self._matching(pat)}
            forbidden = sorted(
                (n for ref in refs for n in self.by_ref[ref] if n.existing is None),
                key=lambda n: n.nid,
            )
            for window in self._windows(norm):
                for f in forbidden:
                    for c in contexts:
                        if not self._may_overlap(c, f):
                            continue
                        for sc in scopes:
                            if sc is not None and not self._may_overlap(sc, f):
                                continue
                            self._norm_instance(norm, f, c, sc, window, weight)

    def _real(self, node: Node) -> BoolTerm:
        """True when the node is an activity of its own (present and not unified away).

        A unified node is a copy of its target, so counting it too would count one overlap
        twice.
        """
        if node.existing is not None:
            return self.enc.p(node.nid)
        return self.enc.new_lit.get(node.nid, self.enc.p(node.nid))

    def _norm_instance(
        self,
        norm: SocialNorm,
        f: Node,
        c: Node,
        sc: Node | None,
        window: tuple[int, int | None],
        weight: Weight | None,
    ) -> None:
        fid = f.nid
        guard = [self._real(f), self._real(c)]
        overlap: list[BoolTerm] = [lt(self.s(fid), self.e(c.nid)), lt(self.s(c.nid), self.e(fid))]
        if sc is not None:
            guard.append(self._real(sc))
            overlap += [lt(self.s(fid), self.e(sc.nid)), lt(self.s(sc.nid), self.e(fid))]
        w0, w1 = window
        if w0 > 0:
            overlap.append(lt(w0, self.e(fid)))
        if w1 is not None:
            overlap.append(lt(self.s(fid), w1))
        where = f" and {sc.ref} hold" if sc is not None else " holds"
        text = f"norm {norm.name} forbids {f.ref} while {c.ref}{where}"
        why = Why("norm", text, norm.pos)
        guard.append(self._conditions(norm, c.nid, sc.nid if sc is not None else None))
        if weight is None:
            self.hard(implies(and_(*guard), not_(and_(*overlap))), why)
            lit = None
        else:
            lit = _violation_var(len(self.enc.norm_instances))
            self.smt.declare(lit)
            self.smt.add(implies(and_(*guard, *overlap), lit))
            if not self.explain:
                self.smt.soft(not_(lit), self.scaled(weight), "cost")
        self.enc.norm_instances.append(
            NormInstance(norm, fid, c.nid, sc.nid if sc is not None else None, window, weight, lit)
        )

    def _obligations(self) -> None:
        for ob in self.g.obligations:
            if not all(self.g.is_alive(t) for t in ob.triggers):
                continue  # a trigger that can never be present: never due
            name = ob.norm.name
            triggers = ob.triggers
            # the period in which the norm applies: both triggers hold (and meet the norm's
            # conditions); it is due if its part in an enabled window from now on is not empty
            period: list[BoolTerm] = [lt(self.s(x), self.e(y)) for x in triggers for y in triggers]
            period += [lt(self.now_t, self.e(y)) for y in triggers]
            period.append(self._conditions(ob.norm, ob.context, ob.scope))
            enabled: list[BoolTerm] = []
            for w0, w1 in ob.windows:
                inside: list[BoolTerm] = []
                if w1 is not None:
                    inside += [lt(self.s(x), w1) for x in triggers]
                if w0 > 0:
                    inside += [lt(w0, self.e(x)) for x in triggers]
                enabled.append(and_(*inside))
            due = _due_var(len(self.enc.obligations))
            self.smt.declare(due)
            present = [self._real(self.g.node(x)) for x in triggers]
            self.smt.add(Iff(due, and_(*present, *period, or_(*enabled))))
            why = Why(
                "moot",
                f"norm {name} only obliges while {applies_while(ob.norm)} (and it is enabled), "
                "from now on",
            )
            lits = [self.enc.p(a) for a in ob.alternatives]
            for a, lit in zip(ob.alternatives, lits, strict=True):
                self.hard(implies(lit, due), why)
                for spec, x, y, cwhy in obligation_constraints(self.g, ob, a):
                    self.hard(implies(lit, and_(*self.atoms(spec, x, y))), cwhy)
            # at most one alternative is planned per obligation
            self.smt.add(at_most_one(lits))
            weight = self._norm_weight(ob.norm)
            if weight is None and ob.planned:
                # a hard obligation of what the robot itself plans: met whenever it is due
                # (entering and knocking are decided together)
                self.hard(implies(due, or_(*lits)), ob.why)
            self.enc.obligations.append(ObligationInstance(ob, weight, due))

    # -- objectives --------------------------------------------------------------------------

    def _objectives(self) -> None:
        smt, enc, g = self.smt, self.enc, self.g
        for node in g:
            if node.existing is not None and node.existing.retractable:
                smt.soft(enc.p(node.nid), 1, "keep")
        for nid in g.hypotheses:
            smt.soft(enc.p(nid), 1, "infer")
        for group in g.goal_groups.values():
            smt.soft(or_(*(enc.p(n) for n in group)), 1, "goals")
        for node in g.nodes:  # dead goals too: choosing their parent's resolver costs a goal
            if node.optional_goal and node.parent is not None and g.is_alive(node.parent):
                parent = g.node(node.parent)
                lit = enc.choice.get((node.parent, node.parent_resolver or 0), FALSE)
                live = ge(self.e(parent.nid), self.now_t)
                smt.soft(implies(and_(lit, live), enc.p(node.nid)), 1, "goals")
        for inst in enc.obligations:
            met = implies(inst.due, or_(*(enc.p(a) for a in inst.obligation.alternatives)))
            if inst.weight is None and inst.obligation.planned:
                continue  # hard (see _obligations)
            if inst.weight is None:
                smt.soft(met, 1, "goals")
            else:
                smt.soft(met, self.scaled(inst.weight), "cost")
        dom = self.p.domain
        for node in g:
            if node.existing is not None:
                continue
            cost = dom.cost(node.ref)
            new = enc.new_lit.get(node.nid, enc.p(node.nid))
            if cost > 0:
                smt.soft(not_(new), self.scaled(cost), "cost")
        for node in g:
            if node.existing is not None:
                continue
            if node.kind in (NodeKind.HEAD, NodeKind.EFFECT):
                smt.soft(not_(enc.p(node.nid)), 1, "new")
                continue
            # one term per node: at most one resolver is chosen, so this counts new activities
            new = enc.new_lit.get(node.nid, FALSE)
            if new is not FALSE:
                smt.soft(not_(new), 1, "new")
        # makespan: the latest end of a new activity that the plan adds (not of contexts and
        # readings, which last as long as their evidence, nor of unified copies)
        ends = [n for n in g if n.existing is None and n.role not in (Role.CONTEXT, Role.SENSOR)]
        if ends:
            m = enc.makespan = MAKESPAN
            smt.declare(m)
            smt.add(ge(m, self.now_t))
            for n in ends:
                new = enc.p(n.nid) if not n.needs_justification else enc.new_lit.get(n.nid, FALSE)
                smt.add(implies(new, ge(sub(m, self.e(n.nid)), 0)))
            smt.minimize(m)


def encode(graph: Graph, *, explain: bool = False, moment: bool = False) -> Encoding:
    """Encode ``graph``; in explain mode track every meaningful assertion by its Why.

    A ``moment`` encoding says "now" with a variable fixed by one assertion, so that the
    encodings of successive moments of a run share every other assertion that does not
    change (what a kept solver reuses); the answers are the same problem's.
    """
    return _Encoder(graph, explain=explain, moment=moment).run()
