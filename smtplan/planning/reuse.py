"""What a step of a run takes from the step before: its graph and encoding, when only the clock
moved.

From one tick to the next, a run's problem usually changes in its moment only: ``now``, and the
bounds that say "until now" (an ongoing reading lasts at least until now, a running behaviour
has not ended before now).  Unrolling, pruning and encoding read the moment in two ways only:
they compare it with the problem's own times (an end before now, a norm's window still open,
an expected end still to come), and a ``moment`` encoding writes a bound that *is* the moment
with the moment's variable.  So when a problem is the last one with its moment moved (every
time of an existing activity that was the old moment is the new one, and nothing else
differs), and none of its other times lies between the two moments or on either (each compares
with both alike; a norm's window that ends at the old moment does not move with it), its graph
and encoding are the last ones', except for the assertion that fixes the moment's variable.

:class:`StepMemo` keeps the last step and gives the next one its graph and encoding in that
case, without unrolling, pruning or encoding again: a tick in which nothing happened costs the
search only.  The encoding is the same text as a fresh one, so the solver, and the plans, see
no difference.  The times a problem is compared with are listed once, in :func:`times`.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence
from dataclasses import replace

from smtplan.planning.encoder import Encoding
from smtplan.planning.entail import Lasting
from smtplan.planning.problem import Existing, Problem
from smtplan.planning.unroll import Graph, Node

__all__ = ["StepMemo", "moved", "times"]


def times(problem: Problem) -> Iterator[int]:
    """The times of a problem that a step compares with its moment: the bounds and expected
    ends of its existing activities (:func:`_existing_times`), and the ends of its norms'
    enabled windows (:func:`_window_times`)."""
    yield from _existing_times(problem)
    yield from _window_times(problem)


def _times_of(ex: Existing) -> tuple[int | None, ...]:
    """An activity's times (None where a bound is open), the ones a moment may equal."""
    return (*ex.start, *ex.end, ex.expected_end)


def _existing_times(problem: Problem) -> Iterator[int]:
    for ex in problem.existing:
        for t in _times_of(ex):
            if t is not None:
                yield t


def _window_times(problem: Problem) -> Iterator[int]:
    for w in problem.norm_windows or ():
        yield w.start
        if w.end is not None:
            yield w.end


def _moved_existing(ex: Existing, old: int, new: int) -> Existing:
    """The activity with every time that was ``old`` made ``new``."""
    if old not in _times_of(ex):
        return ex
    (s0, s1), (e0, e1), x = ex.start, ex.end, ex.expected_end

    def f(t: int | None) -> int | None:
        return new if t == old else t

    return replace(ex, start=(f(s0), f(s1)), end=(f(e0), f(e1)), expected_end=f(x))


def moved(last: Problem, problem: Problem) -> bool:
    """Whether ``problem`` is ``last`` with its moment moved, so that a step on it unrolls,
    prunes and encodes as the step on ``last`` did (see the module docstring)."""
    old, new = last.now, problem.now
    if old != new:
        lo, hi = (old, new) if old < new else (new, old)
        # an existing activity's time at the old moment moves with it; a window's does not
        if any(lo <= t <= hi and t != old for t in _existing_times(last)):
            return False
        if any(lo <= t <= hi for t in _window_times(last)):
            return False
    if problem.domain is not last.domain or len(problem.existing) != len(last.existing):
        return False
    shifted = tuple(_moved_existing(ex, old, new) for ex in last.existing)
    return replace(last, now=new, existing=shifted) == problem


class StepMemo:
    """The last step of a run (its problem, graph and encoding), for the next step to take
    (see the module docstring).  ``reused`` counts the steps that took it."""

    def __init__(self) -> None:
        self._last: tuple[Problem, Graph, Encoding] | None = None
        self.reused = 0
        #: the contexts found to last so far at the moments of the last step's encoding, not
        #: later than the last one (see :mod:`smtplan.planning.entail`)
        self.lasting: list[Lasting] = []

    def keep(self, problem: Problem, graph: Graph, enc: Encoding) -> None:
        """Keep a step (a moment encoding: an encoding that says "now" with a constant cannot
        be moved, and is not kept)."""
        self._last = (problem, graph, enc) if enc.moment_index is not None else None
        self.lasting = []

    def found(self, lasting: Sequence[Lasting]) -> None:
        """What the step found to last (once each: the latest finding of a node under the
        same decisions)."""
        kept = {(f.node, f.decisions): f for f in [*self.lasting, *lasting]}
        self.lasting = list(kept.values())

    def take(self, problem: Problem) -> tuple[Graph, Encoding] | None:
        """The graph and encoding of ``problem`` if the last step's are them (kept as the
        last step in turn); None if it must be unrolled and encoded afresh."""
        if self._last is None:
            return None
        last, graph, enc = self._last
        if not moved(last, problem):
            return None
        if problem.now < last.now:
            self.lasting = []  # found for later moments only
        graph = _graph_at(graph, last.now, problem)
        enc = enc.at_moment(graph)
        self._last = (problem, graph, enc)
        self.reused += 1
        return graph, enc

    def clear(self) -> None:
        self._last = None
        self.lasting = []


def _graph_at(graph: Graph, old: int, problem: Problem) -> Graph:
    """The pruned ``graph`` (and its unpruned one) of the problem at moment ``old``, for
    ``problem``, the same problem at another moment: its nodes of the existing activities that
    had a time at ``old`` hold ``problem``'s (the others are equal to theirs)."""
    by_id = {ex.id: ex for ex in problem.existing}

    def at(nodes: list[Node]) -> list[Node]:
        if old == problem.now:
            return nodes
        out = []
        for node in nodes:
            ex = node.existing
            if ex is not None and old in _times_of(ex):
                node = copy.copy(node)
                node.existing = by_id[ex.id]
            out.append(node)
        return out

    out = copy.copy(graph)
    out.problem, out.nodes = problem, at(graph.nodes)
    full = graph.full
    if full is not None:
        # pruning shares the unpruned graph's node list
        out.full = copy.copy(full)
        out.full.problem = problem
        out.full.nodes = out.nodes if full.nodes is graph.nodes else at(full.nodes)
    return out
