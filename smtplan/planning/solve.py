"""Plan one moment: unroll, prune, encode, search, build, explain.

:func:`plan` is the whole planner in one pipeline, each step a module of its own:

1. :func:`~smtplan.planning.unroll.unroll` the problem into candidate activities and the ways
   each could be justified;
2. :func:`~smtplan.planning.prune.prune` the candidates that can never be present;
3. :func:`~smtplan.planning.encoder.encode` the rest as one SMT problem (difference logic and
   Booleans), so that Z3 chooses every resolver, inference and order at once;
4. :func:`~smtplan.planning.search.search` it: the lexicographic optimum under the time limit,
   then the earliest makespan, refusing models that assume what the plan's network does not
   entail (:mod:`~smtplan.planning.entail`: a context ended, an obligation not due);
5. :func:`~smtplan.planning.build.build` the chosen network and its exact bounds;
6. :mod:`~smtplan.planning.explain` the goals it leaves unplanned, or why there is no plan.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Sequence
from fractions import Fraction

from smtplan.core.norms import exact
from smtplan.core.why import Why
from smtplan.encode.smt import SolverCache
from smtplan.planning import explain
from smtplan.planning.build import Builder, Built, PassiveCache, known
from smtplan.planning.encoder import Encoding, encode
from smtplan.planning.entail import Lasting, lasting, refine
from smtplan.planning.plan import Outcome, Plan, PlanStatus, Unplanned
from smtplan.planning.problem import Problem
from smtplan.planning.prune import prune
from smtplan.planning.reuse import StepMemo
from smtplan.planning.search import Found, search
from smtplan.planning.unroll import Graph, unroll
from smtplan.temporal.stn import NegativeCycleError

__all__ = ["Planner", "plan"]


class Planner:
    """The planner of one run: plans its steps one after another, keeping its Z3 solver.

    A step of a run differs little from the one before, so the solver keeps what it was given
    (:class:`~smtplan.encode.smt.SolverCache`): a step parses and internalises only the
    assertions that are new, which is most of what a fresh step costs on small problems.  The
    part of the plan networks that only the settled past makes is kept too
    (:class:`~smtplan.planning.build.PassiveCache`), while it stays the same.
    Every step is answered over exactly its problem; among equally good plans the one chosen
    may differ from a fresh :func:`plan`'s, and the same sequence of problems gets the same
    sequence of plans in every process.  A step whose problem is the last one's at a later
    moment, with nothing else changed, takes the last step's graph and encoding
    (:class:`~smtplan.planning.reuse.StepMemo`): it is not unrolled or encoded again.
    ``fresh=True`` plans every step from nothing.
    """

    def __init__(self, *, fresh: bool = False) -> None:
        self._cache = None if fresh else SolverCache()
        # the past nothing can touch any more: its part of the plan networks, kept
        self._passive = None if fresh else PassiveCache()
        self._memo = None if fresh else StepMemo()

    def __call__(self, problem: Problem, /) -> Plan:
        return plan(problem, _cache=self._cache, _passive=self._passive, _memo=self._memo)

    @property
    def reuse(self) -> dict[str, int]:
        """What the kept solver saved: assertions ``parsed`` and ``reused`` over the steps so
        far, how many times the solver was started afresh (``rebuilds``), and the steps that
        took the last step's graph and encoding (``steps_moved``)."""
        c, m = self._cache, self._memo
        return {
            "parsed": c.parsed if c is not None else 0,
            "reused": c.reused if c is not None else 0,
            "rebuilds": c.rebuilds if c is not None else 0,
            "steps_moved": m.reused if m is not None else 0,
        }

    def close(self) -> None:
        """Free the kept solver and network part (a later step starts afresh)."""
        if self._cache is not None:
            self._cache.close()
        if self._passive is not None:
            self._passive = PassiveCache()
        if self._memo is not None:
            self._memo.clear()


def plan(
    problem: Problem,
    *,
    _cache: SolverCache | None = None,
    _passive: PassiveCache | None = None,
    _memo: StepMemo | None = None,
) -> Plan:
    """Plan ``problem``: infer, choose resolvers and schedule in one Z3 problem.

    Returns
    -------
    Plan
        With status ``plan``, ``partial`` or ``no-plan`` (see :class:`Plan`).

    Raises
    ------
    PlanningError
        If the expansion bound is reached (the message names the chain of operators).

    Notes
    -----
    The step runs with Python's cyclic garbage collector paused (reference counting still
    frees what the step drops; the collector resumes when the step ends, if it was running).
    A step allocates tens of thousands of objects, nearly none in cycles, and each of the
    collections they set off scans the whole heap: on a hospital of 64 children that was a
    fifth of the step.
    """
    if not gc.isenabled():
        return _plan_step(problem, _cache, _passive, _memo)
    gc.disable()
    try:
        return _plan_step(problem, _cache, _passive, _memo)
    finally:
        gc.enable()


def _plan_step(
    problem: Problem,
    _cache: SolverCache | None,
    _passive: PassiveCache | None,
    _memo: StepMemo | None,
) -> Plan:
    t0 = time.perf_counter()
    # a kept solver is given moment encodings (the same text from one moment to the next)
    moment = _cache is not None
    last = _memo.take(problem) if _memo is not None and moment else None
    if last is not None:
        graph, enc = last
    else:
        graph = prune(unroll(problem))
        enc = encode(graph, moment=moment)
        if _memo is not None:
            _memo.keep(problem, graph, enc)
    builder = Builder(graph, _passive)
    # the contexts found to last at earlier moments of a moved encoding hold now too
    known = lasting(enc, _memo.lasting) if _memo is not None and last is not None else []
    lasts: list[Lasting] = []
    try:
        found = search(
            enc,
            problem.settings.timeout_ms,
            builder.makespan,
            refine(enc, builder.build, lasts),
            _cache,
            known,
        )
        if _memo is not None:
            _memo.found(lasts)
        if found.model is None:
            return _no_model(graph, found, time.perf_counter() - t0)
        built = builder.build(found.model)
    except NegativeCycleError as exc:
        # facts that no choice touches (kept out of the encoding) contradict each other
        whys = [w for w in exc.labels if isinstance(w, Why)]
        return _no_plan(problem, whys, str(exc), time.perf_counter() - t0)
    unplanned = explain.unplanned(graph, found.model, built)
    return _plan(problem, enc, found, built, unplanned, time.perf_counter() - t0)


def _plan(
    p: Problem,
    enc: Encoding,
    found: Found,
    built: Built,
    unplanned: tuple[Unplanned, ...],
    seconds: float,
) -> Plan:
    """The plan record of a model's network."""
    stats = {
        "nodes": len(enc.graph.nodes),
        "solves": found.checks,
        "checks": found.checks,
        "makespan_checks": found.makespan_checks,
        "smt_size": enc.smt.size,
        "build_seconds": found.parse_seconds,
    }
    return Plan(
        status=PlanStatus.PARTIAL if unplanned else PlanStatus.PLAN,
        now=p.now,
        horizon=p.horizon,
        norms=p.norms,
        activities=built.activities,
        constraints=built.constraints,
        violations=built.violations,
        cost_violations=exact(sum((v.cost for v in built.violations), Fraction(0))),
        cost_behaviours=exact(built.behaviour_cost),
        unplanned=unplanned,
        outcome=found.outcome,
        retracted=built.retracted,
        moot=built.moot,
        solve_seconds=seconds,
        stats=stats,
        network=built.network,
        intervals=built.intervals,
    )


def _no_model(graph: Graph, found: Found, seconds: float) -> Plan:
    """The answer when the search kept no model: the time limit expired first (the answer
    keeps what is known: the existing activities), or the hard part is inconsistent
    (explained by an unsat core)."""
    p = graph.problem
    if found.outcome is Outcome.INCONSISTENT:
        whys = explain.inconsistency(graph)
        return _no_plan(p, whys, "the observations and commitments are inconsistent", seconds)
    reason = (
        f"the solver's time limit ({p.settings.timeout_ms} ms) expired before any plan was found"
    )
    unplanned = tuple(
        Unplanned(str(graph.node(group[0]).ref), key, reason)
        for key, group in graph.goal_groups.items()
    )
    # what is known stays in the answer: the observations and commitments
    kept = known(graph)
    return Plan(
        status=PlanStatus.PARTIAL if unplanned else PlanStatus.PLAN,
        now=p.now,
        horizon=p.horizon,
        norms=p.norms,
        activities=kept.activities if kept is not None else (),
        constraints=kept.constraints if kept is not None else (),
        unplanned=unplanned,
        outcome=Outcome.TIMEOUT,
        solve_seconds=seconds,
        explanation=(reason,),
        network=kept.network if kept is not None else None,
        intervals=kept.intervals if kept is not None else {},
    )


def _no_plan(p: Problem, whys: Sequence[Why], fallback: str, seconds: float) -> Plan:
    """A ``no-plan`` answer explained by the labels of an unsat core or a negative cycle."""
    explanation = tuple(dict.fromkeys(str(w) for w in whys)) or (fallback,)
    return Plan(
        status=PlanStatus.NO_PLAN,
        now=p.now,
        horizon=p.horizon,
        norms=p.norms,
        explanation=explanation,
        outcome=Outcome.INCONSISTENT,
        solve_seconds=seconds,
    )
