"""Unroll a problem into a graph of candidate activities and their resolvers.

Every activity that may appear in a plan is a :class:`Node`: the existing ones (always there,
except retractable inferences), context *hypotheses* (one per context value that may be
inferred now), goals, and the requirements, effects and heads that operators would add.  Each
node that needs justification lists its :class:`Resolver` s, following the role table of the
original meta-CSP framework, with smtplan's differences:

============  ===============================================  =========  ========  =========
role          unification with                                 head exp.  effect    primitive
============  ===============================================  =========  ========  =========
sensor        observed readings and facts; planned effects     no         exact     no
context       existing inferences; earlier context nodes       yes        yes       no
actuator      behaviours done for the same goal; earlier nodes yes        yes       if no head
undeclared    existing facts; planned effects                  yes        yes       no
============  ===============================================  =========  ========  =========

An expansion whose operator requires a sensor value that nothing can meet (no reading of it,
no planned effect, no operator achieving it) is not unrolled: it is kept as a resolver that
says why (:attr:`Resolver.missing`) and has no candidates under it.  Pruning would remove them
all again; on a hospital with a hypothesis per child and robot, they were nine in ten of the
candidates.

Values match exactly (the original tests substrings).  An undeclared component may use the
current state (a fact or observation) and planned effects, which the original cannot (its
``TestCausalPlanning`` fails for that reason), but two planned requirements on it are never
merged, as in the original.

A norm's obligation (:class:`Obligation`) is instantiated for every pair of a *trigger* of its
``Context`` and one of its ``Scope`` (when it has one): existing activities that may still hold
at ``now``, context hypotheses, and every activity the plan may add (a behaviour, a
requirement, an effect: the robot entering an office obliges it to knock), except what an
obligation of the same norm made (so obligations do not chain without end).  The obligation
applies while both hold, the norm's conditions hold and it is enabled, and part of that period
is still to come; then one of its alternative nodes (one per obliged value) must be in the
plan, placed by the norm's constraints that name ``Obliged`` (its arguments ``Obliged``,
``Context`` and ``Scope`` name the alternative, the context trigger and the scope trigger).
A norm without such constraints does not place the obliged activity.

The graph is finite: a node is never expanded by an operator whose head value already appears
on its path of ancestors (such a requirement can only be met by unification: "to achieve X,
first achieve X" is circular), and paths are bounded by ``Settings.max_depth`` (reaching it is
a :class:`~smtplan.core.errors.PlanningError` naming the chain of operators).  Unification only
targets existing activities and nodes created earlier, so chosen resolvers never form a cycle
of unifications.  :func:`~smtplan.planning.prune.prune` then drops the candidates that can never
be present, and the Z3 encoding (:mod:`smtplan.planning.encoder`) chooses all resolvers at
once.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum

from smtplan.core.errors import PlanningError, SourcePos
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec, Domain, Operator, Requirement, SocialNorm
from smtplan.planning.problem import Existing, ExistingConstraint, Goal, Problem, Status
from smtplan.planning.templates import Obliged, Placing, Templates, templates
from smtplan.planning.violations import windows_of

__all__ = [
    "Graph",
    "Node",
    "NodeKind",
    "Obligation",
    "Resolver",
    "ResolverKind",
    "anchored",
    "condition_constraints",
    "goal_parent_constraints",
    "obligation_constraints",
    "resolver_constraints",
    "unroll",
]


#: how many of the earliest and of the nearest earlier nodes of one value a node may unify with
UNIFY_FIRST = 2
UNIFY_NEAR = 2


class NodeKind(StrEnum):
    EXISTING = "existing"
    HYPOTHESIS = "hypothesis"  # a context value that may be inferred now
    GOAL = "goal"  # a scenario goal or a pending goal of a committed inference
    REQUIREMENT = "requirement"  # a RequiredState of an operator instance
    EFFECT = "effect"  # an AchievedState of a PlanningOperator instance (justified)
    HEAD = "head"  # the head of an operator chosen for one of its effects (justified)
    OBLIGATION = "obligation"  # one alternative of a norm's obligation


class ResolverKind(StrEnum):
    """How a resolver justifies its node (see :class:`Resolver`)."""

    UNIFY = "unify"
    EXPAND = "expand"
    ACHIEVE = "achieve"
    PRIMITIVE = "primitive"


@dataclass
class Resolver:
    """One way to justify a node.

    ``kind`` is ``UNIFY`` (``target``: the node it is merged with), ``EXPAND`` (head
    expansion by ``op``; ``children`` maps the op's keys to new nodes), ``ACHIEVE`` (effect
    expansion: the node takes effect ``effect_key`` of ``op``, ``head`` is the new head node,
    ``children`` the op's other keys) or ``PRIMITIVE`` (an actuator value no operator has as
    head, accepted as it is).

    ``missing`` marks an expansion that was not made because the operator requires a sensor
    value nothing can meet (never observed, no operator achieves it): it has no children,
    can never be chosen, and says why (what the unmet requirement's node would have said).
    Its slot is kept, so the indices of the node's other resolvers do not depend on it.
    """

    kind: ResolverKind
    target: int | None = None
    op: Operator | None = None
    effect_key: str | None = None
    head: int | None = None
    children: dict[str, int] = field(default_factory=dict)
    missing: Why | None = None

    @property
    def new(self) -> bool:
        """Whether choosing it adds a new activity (every resolver except unification)."""
        return self.kind is not ResolverKind.UNIFY


@dataclass
class Node:
    """A candidate activity (see the module docstring)."""

    nid: int
    ref: ActivityRef
    role: Role
    kind: NodeKind
    why: Why
    existing: Existing | None = None
    parent: int | None = None
    parent_resolver: int | None = None
    key: str | None = None
    goal_key: str | None = None
    goal: Goal | None = None
    depth: int = 0
    path: tuple[ActivityRef, ...] = ()
    #: an actuator requirement of a context node: a goal that may stay unplanned
    optional_goal: bool = False
    resolvers: list[Resolver] = field(default_factory=list)
    #: why some resolvers are missing (unavailable value, excluded, cut cycle, never observed)
    blocked: list[Why] = field(default_factory=list)
    #: the obligation this node is an alternative of (its index in ``Graph.obligations``)
    obligation: int | None = None
    #: the norms whose obligations made this node or an ancestor (they do not trigger again)
    norms: frozenset[str] = frozenset()

    @property
    def optional(self) -> bool:
        """Whether the node may be absent from a plan."""
        if self.existing is not None:
            return self.existing.retractable
        return True

    @property
    def needs_justification(self) -> bool:
        return self.existing is None and self.kind not in (NodeKind.EFFECT, NodeKind.HEAD)

    @property
    def is_new_behaviour(self) -> bool:
        return self.existing is None and self.role is Role.ACTUATOR


@dataclass(frozen=True)
class Obligation:
    """One instance of a norm's obligation: its context and scope triggers (node ids), the
    norm's enabled windows that reach past ``now`` (``[start, end)``, ``end`` None: open), the
    alternative nodes (one per obliged value, at most one is planned), the goal key of its
    alternatives, and what it says in plain words (with the norm's line).  ``planned`` says
    whether a trigger is a planned activity (the robot's own: entering and knocking are
    decided together)."""

    norm: SocialNorm
    context: int
    scope: int | None
    windows: tuple[tuple[int, int | None], ...]
    alternatives: tuple[int, ...]
    key: str
    why: Why
    planned: bool = False
    #: how ``key`` names each trigger, and the triggers' anchors: the goal key each planned
    #: trigger is planned for and the requirement keys down to it (None: no anchor)
    tags: tuple[str, ...] = ()
    anchors: tuple[tuple[str, str] | None, ...] = ()

    @property
    def triggers(self) -> tuple[int, ...]:
        return (self.context,) if self.scope is None else (self.context, self.scope)


def anchored(goal_key: str, chain: str) -> str:
    """A planned trigger's name in an obligation's key: its goal's key and the requirement
    keys down to it (the goal's key alone for the goal itself)."""
    return f"{goal_key}/{chain}" if chain else goal_key


@dataclass
class Graph:
    """The unrolled candidates of one problem."""

    problem: Problem
    nodes: list[Node] = field(default_factory=list)
    by_existing: dict[int, int] = field(default_factory=dict)
    hypotheses: list[int] = field(default_factory=list)
    goals: list[int] = field(default_factory=list)
    #: obligation instances, in the order they were made
    obligations: list[Obligation] = field(default_factory=list)
    #: goal key -> the goal nodes that are alternatives of one goal (at most one is planned)
    goal_groups: dict[str, list[int]] = field(default_factory=dict)
    #: after pruning (:mod:`smtplan.planning.prune`): the nodes that can be present (None: all)
    #: and the unpruned graph
    alive: set[int] | None = None
    full: Graph | None = None
    dead: set[tuple[int, int]] = field(default_factory=set)
    #: existing activities that nothing can interact with (kept out of the encoding)
    passive: set[int] = field(default_factory=set)
    _by_key: dict[str, Obligation] = field(default_factory=dict, repr=False)
    _by_key_of: list[Obligation] = field(default_factory=list, repr=False)

    def __iter__(self) -> Iterator[Node]:
        if self.alive is None:
            return iter(self.nodes)
        return (n for n in self.nodes if n.nid in self.alive)

    def is_alive(self, nid: int) -> bool:
        return self.alive is None or nid in self.alive

    def is_dead(self, nid: int, k: int) -> bool:
        """Whether resolver ``k`` of a node was pruned as impossible."""
        return (nid, k) in self.dead

    def node(self, nid: int) -> Node:
        return self.nodes[nid]

    @property
    def templates(self) -> Templates:
        """The compiled templates of the problem's domain."""
        return templates(self.problem.domain)

    @property
    def obligation_by_key(self) -> dict[str, Obligation]:
        """The obligations by goal key (the first of a key: the others are alternatives of
        it, exclusive with it, and named alike)."""
        if len(self._by_key_of) != len(self.obligations):
            self._by_key_of = list(self.obligations)
            self._by_key = {}
            for ob in self.obligations:
                self._by_key.setdefault(ob.key, ob)
        return self._by_key

    def tied(self, seeds: set[int], constraints: Iterable[ExistingConstraint]) -> set[int]:
        """``seeds`` (node ids of existing activities) and every existing activity tied to
        them by ``constraints`` (the problem's, between existing activities), through any
        chain of them: what the network cannot separate from the seeds."""
        ties: dict[int, set[int]] = {}
        by_existing = self.by_existing
        for c in constraints:
            a = by_existing.get(c.frm)
            b = by_existing.get(c.to) if c.to is not None else None
            if a is not None and b is not None:
                ties.setdefault(a, set()).add(b)
                ties.setdefault(b, set()).add(a)
        out = set(seeds)
        stack = list(seeds)
        while stack:
            for other in ties.get(stack.pop(), ()):
                if other not in out:
                    out.add(other)
                    stack.append(other)
        return out

    def children(self, nid: int) -> Iterator[int]:
        for res in self.nodes[nid].resolvers:
            yield from res.children.values()
            if res.head is not None:
                yield res.head


class _Unroller:
    def __init__(self, problem: Problem) -> None:
        self.p = problem
        self.d: Domain = problem.domain
        self.t = templates(problem.domain)
        self.g = Graph(problem)
        self.queue: list[int] = []
        self._resolved = 0  # how many of the queue are resolved
        self._existing_by_ref: dict[ActivityRef, list[int]] = {}
        self._effects_by_ref: dict[ActivityRef, list[int]] = {}
        self._others_by_ref: dict[ActivityRef, list[int]] = {}
        self._roles: dict[str, Role] = {}  # by variable
        # the evidence each committed inference rests on, by its value: a new inference of
        # the value may not rest on it again (one context, one inference)
        self._evidence: dict[ActivityRef, set[int]] = {}
        # sensor values by whether they may go unobserved; the reasons of expansions not made
        self._sensor: dict[ActivityRef, bool] = {}
        self._unobserved: dict[tuple[ActivityRef, ActivityRef, SourcePos | None], Why] = {}
        for ex in problem.existing:
            if ex.status is Status.INFERRED:
                self._evidence.setdefault(ex.ref, set()).update(i for _, i in ex.links)

    # -- node creation ---------------------------------------------------------------------

    def _add(self, node: Node) -> int:
        node.nid = len(self.g.nodes)
        self.g.nodes.append(node)
        if node.existing is not None:
            self._existing_by_ref.setdefault(node.ref, []).append(node.nid)
        elif node.kind is NodeKind.EFFECT:
            self._effects_by_ref.setdefault(node.ref, []).append(node.nid)
        else:
            self._others_by_ref.setdefault(node.ref, []).append(node.nid)
        if node.needs_justification:
            self.queue.append(node.nid)
        return node.nid

    def _new(self, ref: ActivityRef, kind: NodeKind, why: Why, **kw: object) -> int:
        role = self._roles.get(ref.variable)
        if role is None:
            role = self._roles[ref.variable] = self.d.role(ref.variable)
        return self._add(Node(-1, ref, role, kind, why, **kw))  # type: ignore[arg-type]

    def run(self) -> Graph:
        for ex in self.p.existing:
            nid = self._new(
                ex.ref,
                NodeKind.EXISTING,
                ex.why or Why("commitment", str(ex.ref)),
                existing=ex,
                goal_key=ex.goal_key,
            )
            self.g.by_existing[ex.id] = nid
        if self.p.settings.infer:
            self._hypotheses()
        for goal in self.p.goals:
            group = self.g.goal_groups.setdefault(goal.key, [])
            for option in (goal, *goal.alternatives):
                option = replace(option, excluded=goal.excluded, key=goal.key)
                nid = self._new(
                    option.ref,
                    NodeKind.GOAL,
                    option.why,
                    goal_key=goal.key,
                    goal=option,
                    path=(option.ref,),
                )
                self.g.goals.append(nid)
                group.append(nid)
        self._drain()
        # obligations, until their alternatives (and what those need) trigger no more
        self._seen_triggers: dict[tuple[str, ActivityRef], list[int]] = {}
        self._scanned = 0
        while self._obligations():
            self._drain()
        return self.g

    def _obligations(self) -> bool:
        """For each norm obligation and each new pair of a context and a scope trigger, one
        alternative node per obliged value; whether any was made.

        Triggers are the nodes made since the last call: existing activities that may still
        hold now, hypotheses, and planned activities (behaviours, requirements, effects:
        whatever the plan may add), except those that an obligation of the same norm made.
        """
        if self.p.norms is NormMode.OFF:
            return False
        nodes = self.g.nodes
        # the new nodes by value, in id order: one pass over them for all the norms
        new: dict[ActivityRef, list[int]] = {}
        for i in range(self._scanned, len(nodes)):
            new.setdefault(nodes[i].ref, []).append(i)
        self._scanned = len(nodes)
        made = False
        for norm in self.d.norms:
            windows = self._windows_ahead(norm.name)
            if not norm.obliged or not windows:
                continue
            obliged = self.t.obliged(norm)
            old_c = list(self._seen_triggers.get((norm.name, norm.context), []))
            new_c = [
                i for i in new.get(norm.context, ()) if self._is_trigger(i, norm.context, norm.name)
            ]
            self._seen_triggers[(norm.name, norm.context)] = old_c + new_c
            pairs: list[tuple[int, int | None]]
            if norm.scope is None:
                pairs = [(c, None) for c in new_c]
            else:
                old_s = list(self._seen_triggers.get((norm.name, norm.scope), []))
                new_s = [
                    i for i in new.get(norm.scope, ()) if self._is_trigger(i, norm.scope, norm.name)
                ]
                self._seen_triggers[(norm.name, norm.scope)] = old_s + new_s
                pairs = [(c, sc) for c in new_c for sc in old_s + new_s]
                pairs += [(c, sc) for c in old_c for sc in new_s]
            for cid, sid in sorted(pairs, key=lambda x: (x[0], -1 if x[1] is None else x[1])):
                self._obligation(norm, cid, sid, windows, obliged)
                made = True
        return made

    def _obligation(
        self,
        norm: SocialNorm,
        cid: int,
        sid: int | None,
        windows: tuple[tuple[int, int | None], ...],
        obliged: Obliged,
    ) -> None:
        nids = (cid,) if sid is None else (cid, sid)
        anchors = tuple(self._anchor(self.g.nodes[n]) for n in nids)
        tags = tuple(
            self._tag(n) if a is None else anchored(*a) for n, a in zip(nids, anchors, strict=True)
        )
        key = f"{norm.name}@" + "&".join(tags)
        triggers = [self.g.nodes[cid]] + ([self.g.nodes[sid]] if sid is not None else [])
        above = frozenset({norm.name}).union(*(t.norms for t in triggers))
        index = len(self.g.obligations)
        alts = tuple(
            self._new(
                ref,
                NodeKind.OBLIGATION,
                why,
                goal_key=key,
                obligation=index,
                path=(ref,),
                norms=above,
            )
            for ref, why in zip(obliged.values, obliged.alternative_whys, strict=True)
        )
        planned = any(t.existing is None and t.kind is not NodeKind.HYPOTHESIS for t in triggers)
        self.g.obligations.append(
            Obligation(
                norm,
                cid,
                sid,
                windows,
                alts,
                key,
                obliged.why,
                planned,
                tags,
                anchors,
            )
        )

    def _is_trigger(self, nid: int, ref: ActivityRef, norm: str) -> bool:
        """Whether a node may make a norm's context or scope hold from now on."""
        node = self.g.nodes[nid]
        if node.ref != ref or norm in node.norms:
            return False
        if node.existing is not None:
            return _holds_from(node.existing, self.p.now)
        # a node that can only be merged into another is never an activity of its own
        return not node.resolvers or any(r.kind is not ResolverKind.UNIFY for r in node.resolvers)

    def _tag(self, nid: int) -> str:
        """A trigger without an anchor in an obligation's goal key: ``x`` and the id of an
        existing activity, ``h`` and the node id of a new one (the plan renames it after the
        id it gets)."""
        ex = self.g.nodes[nid].existing
        return f"x{ex.id}" if ex is not None else f"h{nid}"

    def _anchor(self, node: Node) -> tuple[str, str] | None:
        """Where a planned trigger stands under the goal it is planned for: the goal's key (as
        written in the graph) and the requirement keys down to it (``("2/req2", "req1")``).

        A planned activity gets a new id in each replan until it is dispatched, so an
        obligation named after that id would be a new obligation every time, and what was
        done for it (the move to the door before a knock) would no longer be its own; named
        after its place under its goal it stays the same.  None for an existing activity, a
        hypothesis, or a node that no goal asks for (they are named ``x``/``h`` and an id).
        """
        if node.existing is not None:
            return None
        chain: list[str] = []
        cur = node
        while cur.goal is None and cur.kind is not NodeKind.OBLIGATION and not cur.optional_goal:
            if cur.parent is None or cur.key is None:
                return None
            chain.append(cur.key)
            cur = self.g.nodes[cur.parent]
        if cur.goal_key is None:
            return None
        return (cur.goal_key, "/".join(reversed(chain)))

    def _windows_ahead(self, name: str) -> tuple[tuple[int, int | None], ...]:
        """The enabled windows of a norm that have not ended by now."""
        now = self.p.now
        return tuple(
            (w0, w1) for w0, w1 in windows_of(name, self.p.norm_windows) if w1 is None or now < w1
        )

    def _hypotheses(self) -> None:
        """A hypothesis for every context value heading an operator, unless it is current."""
        for ref, why in self.t.context_heads:
            if ref in self.p.current_contexts:
                continue
            nid = self._new(ref, NodeKind.HYPOTHESIS, why, path=(ref,))
            self.g.hypotheses.append(nid)

    def _drain(self) -> None:
        """Resolve every queued node not resolved yet (resolving may queue more)."""
        while self._resolved < len(self.queue):
            self._resolve(self.queue[self._resolved])
            self._resolved += 1

    # -- resolvers ---------------------------------------------------------------------------

    def _resolve(self, nid: int) -> None:
        node = self.g.nodes[nid]
        role = node.role
        if node.depth > self.p.settings.max_depth:
            raise self._too_deep(node)
        if node.kind is not NodeKind.HYPOTHESIS:
            for target in self._unify_targets(node):
                node.resolvers.append(Resolver(ResolverKind.UNIFY, target=target))
        blocked_new = self._blocked_new(node)
        if blocked_new is not None:
            node.blocked.append(blocked_new)
            return
        circular = node.kind is not NodeKind.HYPOTHESIS and node.ref in node.path[:-1]
        heads = self.d.operators_with_head(node.ref) if role is not Role.SENSOR else ()
        if circular and heads:
            chain = " -> ".join(str(r) for r in node.path)
            node.blocked.append(Why("cycle", f"{node.ref} would have to justify itself ({chain})"))
        elif heads:
            for op in heads:
                node.resolvers.append(self._expand(node, op))
        if role is Role.ACTUATOR and not self.d.operators_with_head(node.ref):
            node.resolvers.append(Resolver(ResolverKind.PRIMITIVE))
        if node.kind is not NodeKind.HYPOTHESIS:
            for op, eff in self.d.achievers(node.ref):
                if op.head in node.path:
                    continue
                node.resolvers.append(self._achieve(node, op, eff.key))
        if not node.resolvers and not node.blocked:
            node.blocked.append(self._why_unjustifiable(node))

    def _too_deep(self, node: Node) -> PlanningError:
        """The error of a node past the depth bound: it names the goal (or inference, or
        obligation) at the root of the chain and the operator that went on expanding, with
        their positions, at the operator's."""
        root = node
        while root.parent is not None:
            root = self.g.nodes[root.parent]
        what = {NodeKind.HYPOTHESIS: "inference", NodeKind.OBLIGATION: "obligation"}.get(
            root.kind, "goal"
        )
        where = f" ({root.why.pos.short})" if root.why.pos is not None else ""
        op = None
        if node.parent is not None and node.parent_resolver is not None:
            op = self.g.nodes[node.parent].resolvers[node.parent_resolver].op
        by = ""
        if op is not None:
            by = f" through operator {op.head}" + (f" ({op.pos.short})" if op.pos else "")
        chain = " -> ".join(str(r) for r in node.path)
        return PlanningError(
            f"expansion depth bound {self.p.settings.max_depth} reached: {what} "
            f"{root.ref}{where} recursed{by} along {chain}; raise [planner] max_depth if the "
            "domain really needs deeper plans",
            op.pos if op is not None else root.why.pos,
        )

    def _blocked_new(self, node: Node) -> Why | None:
        """Why the node may not be a new activity (unavailable or excluded value), if so."""
        s = self.p.settings
        if node.ref in s.unavailable:
            return s.unavailable_why or Why("unavailable", f"{node.ref} is unavailable")
        goal = self._root_goal(node)
        if goal is not None and node.ref in goal.excluded:
            return Why(
                "excluded", f"{node.ref} is excluded for goal {goal.ref} after failing three times"
            )
        return None

    def _root_goal(self, node: Node) -> Goal | None:
        cur: Node | None = node
        while cur is not None:
            if cur.goal is not None:
                return cur.goal
            cur = self.g.nodes[cur.parent] if cur.parent is not None else None
        return None

    def _why_unjustifiable(self, node: Node) -> Why:
        role = node.role
        by = ""
        if node.parent is not None:
            by = f", required by {self.g.nodes[node.parent].ref},"
        pos = node.why.pos
        if role is Role.SENSOR:
            parent = self.g.nodes[node.parent].ref if node.parent is not None else None
            return _unobserved(node.ref, parent, pos)
        if role is Role.CONTEXT:
            return Why("evidence", f"no operator infers {node.ref}{by.rstrip(',')}", pos)
        return Why(
            "evidence",
            f"no operator has {node.ref} as head or effect and no existing "
            f"activity has this value{by.rstrip(',')}",
            pos,
        )

    def _unify_targets(self, node: Node) -> list[int]:
        """Existing activities and earlier nodes this node may be merged with.

        Every existing candidate is offered, except, to the requirements of an inference (a
        hypothesis, or a context value required and expanded by its operators), the evidence
        a committed inference of the same value rests on: one context, one inference until
        its evidence ends (a committed inference's end is open, so the same readings would
        otherwise justify the inference again after it at every replan; and a behaviour that
        needs the context is served by the committed inference, not by a second one resting
        on the same readings).  Among the
        other candidates of the same value only
        the first :data:`UNIFY_FIRST` and the nearest :data:`UNIFY_NEAR` earlier ones, so the
        encoding stays linear in the number of nodes (a value needed by a thousand robots is
        not offered a million pairs).  A merge is transitive, so the first nodes of a value
        act as its shared representatives.
        """
        role = node.role
        out: list[int] = []
        used: set[int] = set()
        if node.parent is not None and node.kind is NodeKind.REQUIREMENT:
            parent = self.g.nodes[node.parent]
            if parent.role is Role.CONTEXT:
                used = self._evidence.get(parent.ref, set())
        for other in self._existing_by_ref.get(node.ref, ()):
            ex = self.g.nodes[other].existing
            assert ex is not None
            if ex.id in used:
                continue  # the evidence of a committed inference of the same value
            if (
                role is Role.ACTUATOR
                and ex.status in (Status.RUNNING, Status.FINISHED)
                and node.kind is not NodeKind.OBLIGATION
                and node.goal_key not in (ex.goal_keys | {ex.goal_key} - {None})
            ):
                # a goal's new plan may build on what was already done for it, not on
                # behaviours done for another purpose (an obligation takes any)
                continue
            out.append(other)
        # earlier optional nodes of the value: effects (for every role), others (not for
        # sensors and undeclared components); each list is in id order, so bisect finds the
        # earlier ones and only the first and the nearest few are offered
        lists = [self._effects_by_ref.get(node.ref, [])]
        if role not in (Role.SENSOR, Role.UNDECLARED):
            lists.append(self._others_by_ref.get(node.ref, []))
        optional: list[int] = []
        for ids in lists:
            end = bisect.bisect_left(ids, node.nid)
            picked = ids[:end]
            if node.kind is NodeKind.OBLIGATION:
                picked = [i for i in picked if self.g.nodes[i].kind is not NodeKind.OBLIGATION]
            if len(picked) > UNIFY_FIRST + UNIFY_NEAR:
                picked = picked[:UNIFY_FIRST] + picked[-UNIFY_NEAR:]
            optional.extend(picked)
        optional.sort()
        return out + optional

    def _child(
        self, parent: Node, res_index: int, ref: ActivityRef, kind: NodeKind, key: str, why: Why
    ) -> int:
        optional_goal = (
            parent.role is Role.CONTEXT
            and self.d.role(ref.variable) is Role.ACTUATOR
            and kind is NodeKind.REQUIREMENT
        )
        if optional_goal and parent.kind in (NodeKind.HYPOTHESIS,):
            goal_key: str | None = f"h{parent.nid}/{key}"
        elif optional_goal:
            goal_key = f"n{parent.nid}/{key}"
        else:
            goal_key = parent.goal_key
        return self._new(
            ref,
            kind,
            why,
            parent=parent.nid,
            parent_resolver=res_index,
            key=key,
            goal_key=goal_key,
            depth=parent.depth + 1,
            path=(*parent.path, ref),
            optional_goal=optional_goal,
            norms=parent.norms,
        )

    def _expand(self, node: Node, op: Operator) -> Resolver:
        requirements = self.t.operator(op).requirements
        missing = self._unmet_sensor(node, requirements)
        if missing is not None:
            return Resolver(ResolverKind.EXPAND, op=op, missing=missing)
        res = Resolver(ResolverKind.EXPAND, op=op)
        index = len(node.resolvers)
        for req, why in requirements:
            kind = NodeKind.EFFECT if req.effect else NodeKind.REQUIREMENT
            res.children[req.key] = self._child(node, index, req.ref, kind, req.key, why)
        return res

    def _unmet_sensor(
        self, node: Node, requirements: Sequence[tuple[Requirement, Why]]
    ) -> Why | None:
        """Why an expansion of ``node`` with these requirements can never be chosen, if one
        of them is a sensor value that nothing can meet: no reading of it (that the node may
        use as evidence), no planned effect of it so far, and no operator achieving it.

        Such a requirement's node would be left without resolvers, and the expansion with
        it, whatever else it needs: the expansion is not made (a hospital's hypotheses, one
        per child and robot, would otherwise unroll thousands of candidates that pruning
        removes again).  The reason is the one the requirement's node would give.  A node
        past the depth bound, or one that would be blocked as a new activity, is left to
        the general path (which reports it as it always has).
        """
        if node.depth + 1 > self.p.settings.max_depth:
            return None
        effects: set[ActivityRef] = set()
        for req, why in requirements:
            ref = req.ref
            if req.effect:
                effects.add(ref)
                continue
            if not self._unobservable(ref) or ref in effects or self._effects_by_ref.get(ref):
                continue
            if node.role is Role.CONTEXT and ref in self._existing_by_ref:
                # only readings a committed inference of the value rests on: not evidence
                used = self._evidence.get(node.ref, set())
                nodes = self.g.nodes
                if any(nodes[i].existing.id not in used for i in self._existing_by_ref[ref]):  # type: ignore[union-attr]
                    continue
            elif ref in self._existing_by_ref:
                continue
            path = (*node.path, ref)
            if any(op.head not in path for op, _ in self.d.achievers(ref)):
                continue
            goal = self._root_goal(node)
            if goal is not None and ref in goal.excluded:
                continue  # the node would be blocked as excluded: said so there
            key = (ref, node.ref, why.pos)
            out = self._unobserved.get(key)
            if out is None:
                out = self._unobserved[key] = _unobserved(ref, node.ref, why.pos)
            return out
        return None

    def _unobservable(self, ref: ActivityRef) -> bool:
        """Whether ``ref`` is a sensor value that may lack a reading (not unavailable: an
        unavailable value's node says so itself)."""
        known = self._sensor.get(ref)
        if known is None:
            role = self._roles.get(ref.variable)
            if role is None:
                role = self._roles[ref.variable] = self.d.role(ref.variable)
            known = self._sensor[ref] = (
                role is Role.SENSOR and ref not in self.p.settings.unavailable
            )
        return known

    def _achieve(self, node: Node, op: Operator, effect_key: str) -> Resolver:
        index = len(node.resolvers)
        res = Resolver(ResolverKind.ACHIEVE, op=op, effect_key=effect_key)
        tpl = self.t.operator(op)
        why = tpl.achieving[effect_key]
        res.head = self._child(node, index, op.head, NodeKind.HEAD, "Head", why)
        head = self.g.nodes[res.head]
        for req, rwhy in tpl.requirements:
            if req.key == effect_key:
                continue
            kind = NodeKind.EFFECT if req.effect else NodeKind.REQUIREMENT
            res.children[req.key] = self._child(head, index, req.ref, kind, req.key, rwhy)
            # children hang off the new head but are created by this node's resolver
            self.g.nodes[res.children[req.key]].parent = node.nid
        return res


Placed = tuple[ConstraintSpec, int, int | None, Why]


def _place(placing: Placing, ids: Mapping[str, int]) -> Placed:
    """A compiled constraint with its arguments mapped to node ids (the second only if
    binary)."""
    spec = placing.spec
    args = spec.args
    return (spec, ids[args[0]], ids[args[1]] if placing.binary else None, placing.why)


def resolver_constraints(graph: Graph, node: Node, res: Resolver) -> list[Placed]:
    """The operator constraints an expansion or effect expansion posts, on node ids."""
    op = res.op
    if op is None:
        return []
    head = res.head if res.kind is ResolverKind.ACHIEVE else node.nid
    assert head is not None
    keymap: dict[str, int] = dict(res.children)
    if res.effect_key is not None:
        keymap[res.effect_key] = node.nid
    keymap["Head"] = head
    return [_place(c, keymap) for c in graph.templates.operator(op).constraints]


def goal_parent_constraints(graph: Graph, node: Node) -> list[Placed]:
    """The constraints between a committed inference and the goal it posted: those of the
    inference's operator that mention the goal's requirement key (and otherwise only the head
    and requirements already linked to existing activities)."""
    goal = node.goal
    if goal is None or goal.parent is None or goal.operator is None or goal.req_key is None:
        return []
    parent = graph.by_existing.get(goal.parent)
    if parent is None:
        return []
    pex = graph.node(parent).existing
    assert pex is not None
    op = graph.problem.domain.operators[goal.operator]
    links = dict(pex.links)
    out = []
    for placing in graph.templates.operator(op).constraints:
        spec = placing.spec
        if goal.req_key not in spec.args:
            continue
        ids: list[int] = []
        for arg in spec.args:
            if arg == "Head":
                ids.append(parent)
            elif arg == goal.req_key:
                ids.append(node.nid)
            elif arg in links and links[arg] in graph.by_existing:
                ids.append(graph.by_existing[links[arg]])
            else:
                break
        else:
            out.append((spec, ids[0], ids[1] if placing.binary else None, placing.why))
    return out


def obligation_constraints(graph: Graph, ob: Obligation, alternative: int) -> list[Placed]:
    """A norm's constraints that place one alternative of an obligation (those that name
    ``Obliged``): ``Obliged``, ``Context`` and ``Scope`` name the alternative, the context
    trigger and the scope trigger."""
    placings = graph.templates.norm(ob.norm).placements
    return _norm_constraints(ob.norm, placings, alternative, ob.context, ob.scope)


def condition_constraints(
    graph: Graph, norm: SocialNorm, context: int, scope: int | None
) -> list[Placed]:
    """A norm's conditions on a context and a scope (its constraints that do not name
    ``Obliged``: a pair that breaks them makes no period in which the norm applies)."""
    return _norm_constraints(norm, graph.templates.norm(norm).conditions, None, context, scope)


def _norm_constraints(
    norm: SocialNorm,
    placings: Sequence[Placing],
    obliged: int | None,
    context: int,
    scope: int | None,
) -> list[Placed]:
    if not placings:
        return []
    nodes = {"Context": context}
    if obliged is not None:
        nodes["Obliged"] = obliged
    if scope is not None:
        nodes["Scope"] = scope
    out = []
    for placing in placings:
        spec = placing.spec
        missing = [a for a in spec.args if a not in nodes]
        if missing:
            # the DDL reader refuses these; a norm built in code may still have them
            raise PlanningError(
                f"{spec} of norm {norm.name} relates {missing[0]}, which the norm lacks"
            )
        out.append(_place(placing, nodes))
    return out


def _unobserved(ref: ActivityRef, parent: ActivityRef | None, pos: SourcePos | None) -> Why:
    """Why a sensor value (required by ``parent``, if any) cannot be met."""
    by = f", required by {parent}," if parent is not None else ""
    return Why(
        "evidence",
        f"{ref}{by} has not been observed (a sensor value can only be met by a reading)",
        pos,
    )


def _holds_from(ex: Existing, now: int) -> bool:
    """Whether an existing activity may still hold at ``now`` (its end is not before it)."""
    return ex.ongoing or ex.end[1] is None or ex.end[1] >= now


def unroll(problem: Problem) -> Graph:
    """Build the candidate graph of ``problem`` (see the module docstring)."""
    return _Unroller(problem).run()
