"""Search the encoding: the lexicographic optimum, lazy constraints, the earliest makespan.

:func:`search` runs one incremental solving session over an
:class:`~smtplan.planning.encoder.Encoding`:

1. the lexicographic optimisation of its soft groups under the time limit (expiry is a normal
   outcome: the best model so far, not proven optimal); the proofs that no plan has fewer new
   activities are bounded by :data:`PROOF_CONFLICTS` (a plan whose proof was cut off is not
   proven optimal either);
2. while the model breaks a *lazy* constraint, that constraint is added and the levels
   optimised again: resource peaks of three or more users (pairs are encoded eagerly, or
   lazily for resources with many users), and what the caller's ``refine`` finds wrong with
   the plan built from the model (a context taken to have ended although the plan's network
   lets it go on);
3. then the earliest makespan of the plan (:func:`descend`): an exponential search downwards
   from the current plan's makespan, then a binary search once a bound fails, so the number
   of checks grows with the logarithm of how much the makespan drops.  Every model of this
   step is checked for lazy constraints too: one that breaks some is not taken, the
   constraints are added and the same bound is asked again.

The makespan of a model is that of the plan built from it (the earliest end of its last new
behaviour in the chosen network), which the caller measures: a model's own values are one
schedule of that plan, often a later one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from smtplan.encode.smt import Session, SmtResult, SmtStatus, SolverCache
from smtplan.encode.terms import BoolConst, BoolTerm, BoolVar, le
from smtplan.planning.encoder import DENSE, GROUPS, Encoding, Model
from smtplan.planning.plan import Outcome
from smtplan.planning.unroll import Graph

__all__ = ["PROOF_CONFLICTS", "Found", "descend", "search"]

#: Z3 conflicts allowed to each check that can only prove a bound (fewer new activities, an
#: earlier makespan): on the trials these finish in a few; on a hospital of 16 children and
#: 4 robots the unbounded proof of the count took longer than the 10 s limit.  Counting
#: conflicts, not time, keeps the answer the same on every machine and run.
PROOF_CONFLICTS = 1000

#: rounds of adding lazy constraints before the model found is taken as it is
CRITICAL_ROUNDS = 50

#: what a model breaks that the encoding left to be checked lazily: constraints to add
Refine = Callable[[Model], Sequence[BoolTerm]]


@dataclass(frozen=True)
class Found:
    """What the search found: its outcome, the model kept (None: there is none), the
    solver's checks in all and those of the makespan search, and the time Z3 took to parse
    the problem."""

    outcome: Outcome
    model: Model | None
    checks: int
    makespan_checks: int = 0
    parse_seconds: float = 0.0


def search(
    enc: Encoding,
    timeout_ms: int | None,
    makespan: Callable[[Model], int | None],
    refine: Refine | None = None,
    cache: SolverCache | None = None,
    known: Sequence[BoolTerm] = (),
) -> Found:
    """Search the encoding for the best plan (see the module docstring).

    ``makespan`` gives the makespan of the plan built from a model (None: it adds no
    activity that counts); ``refine`` the lazy constraints the plan of a model breaks (none:
    the model may be taken); ``cache`` a solver kept from earlier steps (None: a fresh one);
    ``known`` lazy constraints known to hold already, added before the first check.
    """
    sess = enc.smt.session(timeout_ms, PROOF_CONFLICTS, cache)
    try:
        for term in known:
            sess.add(term)
        return _search(enc, sess, makespan, _lazy(enc, refine), floors=cache is not None)
    finally:
        sess.close()


def _lazy(enc: Encoding, refine: Refine | None) -> Refine:
    """The lazy constraints a model breaks: its resource peaks, then the caller's."""

    def check(m: Model) -> Sequence[BoolTerm]:
        out: list[BoolTerm] = [enc.apart(members) for members in _critical_sets(enc.graph, m)]
        if not out and refine is not None:
            out.extend(refine(m))
        return out

    return check


def _search(
    enc: Encoding,
    sess: Session,
    makespan: Callable[[Model], int | None],
    lazy: Refine,
    floors: bool = False,
) -> Found:
    """The search of one session; with ``floors``, a re-optimisation after lazy constraints
    starts from the levels reached before them (:meth:`Session.minimize_groups`)."""
    graph = enc.graph
    # the first group's check finds out whether the hard part is satisfiable at all
    if not sess.minimize_groups(GROUPS, dense=DENSE) and not sess.has_model:
        outcome = Outcome.TIMEOUT if sess.timed_out else Outcome.INCONSISTENT
        return Found(outcome, None, sess.checks, parse_seconds=sess.build_seconds)
    model = enc.model(sess.result())
    # what the model breaks of the lazy constraints is added, then the levels re-optimised
    for _ in range(CRITICAL_ROUNDS):
        terms = lazy(model)
        if not terms:
            break
        levels = dict(sess.levels) if floors else None
        sess.relax()
        for term in terms:
            sess.add(term)
        sess.forget_model()
        sess.minimize_groups(GROUPS, dense=DENSE, floors=levels)
        if not sess.has_model:
            return Found(Outcome.TIMEOUT, None, sess.checks, parse_seconds=sess.build_seconds)
        model = enc.model(sess.result())
    before = sess.checks
    if enc.makespan is not None and _has_choices(graph, model):
        model = _earliest_makespan(sess, enc, model, makespan, lazy)
    res = sess.result()
    return Found(
        Outcome.OPTIMAL if res.optimal else Outcome.FEASIBLE,
        model,
        sess.checks,
        sess.checks - before,
        sess.build_seconds,
    )


def _earliest_makespan(
    sess: Session,
    enc: Encoding,
    model: Model,
    makespan: Callable[[Model], int | None],
    lazy: Refine,
) -> Model:
    """The model of the plan with the earliest makespan, the other levels kept optimal (a
    bound that holds is kept for the rest of the session; see :func:`descend`); a model
    that breaks a lazy constraint is never kept."""
    var = enc.makespan
    assert var is not None
    span = makespan(model)
    if span is None:
        return model
    kept = model

    def accept(res: SmtResult) -> Sequence[BoolTerm]:
        return lazy(enc.model(res))

    def attempt(bound: int) -> tuple[SmtStatus, int | None]:
        nonlocal kept
        answer = sess.improve(le(var, bound), accept, CRITICAL_ROUNDS)
        if answer is not SmtStatus.SAT:
            return answer, None
        kept = enc.model(sess.result())
        return answer, makespan(kept)

    descend(span, enc.graph.problem.now, attempt)
    return kept


def descend(
    span: int, lo: int, attempt: Callable[[int], tuple[SmtStatus, int | None]]
) -> tuple[int, bool]:
    """Lower a makespan from ``span`` to the earliest one, knowing none is below ``lo``.

    ``attempt(b)`` asks for a plan ending at ``b`` or earlier: ``SAT`` with that plan's
    makespan, ``UNSAT`` if there is none, ``UNKNOWN`` if the check was cut off.  Bounds are
    tried ``1, 2, 4, ...`` below the current makespan until one fails, then halfway between
    the failed bound and the current makespan: the optimum is reached in a number of checks
    logarithmic in the drop (at most about twice its binary logarithm), and a plan already at
    its optimum costs one check, as the step-by-step descent it replaces did.

    Returns
    -------
    tuple
        The makespan reached, and whether it is proven the earliest (False: a check was cut
        off, or a plan did not end earlier than asked).
    """
    step = 1
    failed = False  # a bound has failed: bisect from now on
    while lo < span:
        bound = (lo + span - 1) // 2 if failed else max(lo, span - step)
        answer, new_span = attempt(bound)
        if answer is SmtStatus.UNSAT:
            lo, failed = bound + 1, True
        elif answer is SmtStatus.SAT and new_span is not None and new_span < span:
            span = new_span
            step *= 2
        else:
            return span, False
    return span, True


def _critical_sets(graph: Graph, m: Model) -> list[list[tuple[int, BoolVar | BoolConst]]]:
    """Resource peaks of the model above a capacity that the encoding did not forbid: sets of
    three or more users, or pairs of a resource whose pairs are added lazily."""
    dom = graph.problem.domain
    out: list[list[tuple[int, BoolVar | BoolConst]]] = []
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


def _has_choices(graph: Graph, m: Model) -> bool:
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
