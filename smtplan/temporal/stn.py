"""An incremental simple temporal network (STN) with exact flexible bounds and explanations.

A simple temporal problem (Dechter, Meiri & Pearl, *Temporal constraint networks*, AIJ 49, 1991)
is a set of time points and difference constraints ``v - u in [lo, hi]``.  It is encoded as its
*distance graph*: an edge ``u -> v`` of weight ``hi`` and an edge ``v -> u`` of weight ``-lo``.
The network is consistent iff the graph has no negative cycle, and the bounds of the minimal
network are shortest-path distances: ``v - u`` lies in ``[-d(v, u), d(u, v)]``.  In particular
every point ``p`` lies in ``[est, lst] = [-d(p, O), d(O, p)]`` for the origin ``O`` (time 0).

Only the origin's two shortest-path trees are kept (distances *to* the origin, giving the
earliest times, and *from* it, giving the latest ones), never an ``n x n`` matrix, so memory
grows with the number of constraints.  Every point lies in ``[0, horizon]``; these implicit
bounds are edges ``p -> O`` of weight 0 and ``O -> p`` of weight ``horizon`` that are never stored.

Algorithms
----------
* **Adding one edge** repairs the distances to the origin (the earliest times)
  incrementally, visiting only the points whose distance improves (the insertion phase of
  Ramalingam & Reps, *An incremental algorithm for a generalization of the shortest-path
  problem*, J. Algorithms 21, 1996; in temporal planning the incremental STN propagation of
  Cesta & Oddi, TIME 1996).  The repair is a Dijkstra search on *reduced costs*: the old
  distances are a feasible potential, so every reduced edge weight is non-negative even though
  the graph has negative edges (Johnson's reweighting, JACM 24, 1977).  The new edge ``x -> y``
  closes a negative cycle exactly when the repair improves ``y`` (or the origin itself, or
  pushes a point past the horizon); the cycle is then recovered as the shortest path ``y ~> x``
  of the old network plus the new edge.
* **Latest times are settled lazily.**  The distances from the origin are needed only to answer
  a bound, never to decide consistency, so an addition only records its new edges; the first
  query afterwards settles all of them in one multi-source Dijkstra on reduced costs (the
  earliest times are the potential).  A long run of additions between two queries therefore
  costs what the affected points cost once, not once per addition: a chain built forward one
  constraint at a time is linear instead of quadratic.
* **A large batch** is propagated in one wave: a Bellman-Ford search in Goldberg & Radzik's
  topological-order passes for the earliest times, with negative cycles caught by the
  parent-graph cycle test (Cherkassky & Goldberg, *Negative-cycle detection algorithms*, Math.
  Programming 85, 1999); its latest times are settled lazily like any addition's.  The same
  wave from the all-zero earliest times, then one Dijkstra for the latest times, is the
  from-scratch computation (:meth:`STN.recompute`).
* **Removing a constraint** can only loosen bounds, and the old distances remain a feasible
  potential, so a direction whose tree used the removed edge is recomputed by one Dijkstra on
  reduced costs, ``O(m log n)``; a direction whose tree did not use it is left alone.
* **Atomicity.** Every change of a distance is written to an undo log.  A rejected constraint
  or batch is rolled back exactly, so the network is left as it was (the original meta-CSP
  solver keeps the tightening of a partly applied batch).

The module also holds the interval layer used by the planner: :class:`Interval`,
:func:`add_interval`, :func:`relation_constraints` (an Allen relation as difference constraints,
from the table in :mod:`smtplan.core.relations`) and :func:`add_relation`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from enum import StrEnum
from heapq import heapify, heappop, heappush
from typing import ClassVar, NamedTuple

from smtplan.core.errors import InfeasibleError
from smtplan.core.relations import RelationSpec, hull, relation

__all__ = [
    "STN",
    "Constraint",
    "CycleEdge",
    "EdgeKind",
    "Interval",
    "NegativeCycleError",
    "add_interval",
    "add_relation",
    "hull",
    "relation_constraints",
    "symbolic_differences",
]

_INF = math.inf

#: Batches with more distance-graph edges than this are propagated in one label-correcting wave
#: instead of one Dijkstra repair per edge (a repair per edge can revisit a long chain once per
#: edge: quadratic when a plan is built in one go).
_WAVE_MIN_EDGES = 48

Bound = int | None
Item = tuple[int, int, Bound, Bound, Hashable]


class Constraint(NamedTuple):
    """A stored constraint ``v - u in [lo, hi]`` (``None``: unbounded) and its label."""

    u: int
    v: int
    lo: int | None
    hi: int | None
    label: Hashable


class EdgeKind(StrEnum):
    """Where an edge of the distance graph comes from."""

    CONSTRAINT = "constraint"  # posted by a constraint
    ORIGIN = "origin"  # the implicit bound ``t >= 0``
    HORIZON = "horizon"  # the implicit bound ``t <= horizon``


@dataclass(frozen=True)
class CycleEdge:
    """One edge of a negative cycle of the distance graph: ``head - tail <= weight``.

    ``kind`` is ``CONSTRAINT`` for an edge posted by a constraint (its ``label`` and ``cid``
    are set; ``cid`` is None for the rejected constraint of a batch that was rolled back),
    ``ORIGIN`` for the implicit bound ``tail >= 0`` and ``HORIZON`` for ``head <= horizon``.
    """

    tail: int
    head: int
    weight: int
    kind: EdgeKind
    label: Hashable = None
    cid: int | None = None


class NegativeCycleError(InfeasibleError):
    """A constraint (or batch) was rejected because it closes a negative cycle.

    Attributes
    ----------
    cycle:
        The edges of one negative cycle, in order (the head of each is the tail of the next).
    labels:
        The labels of the constraints on the cycle, in cycle order and without repetitions:
        the explanation.  The implicit bounds ``0 <= t <= horizon`` are not constraints and
        are not listed here; ``uses_origin`` / ``uses_horizon`` say whether they take part.
    """

    def __init__(self, message: str, cycle: Sequence[CycleEdge], names: Sequence[str]) -> None:
        self.cycle = tuple(cycle)
        labels: list[Hashable] = []
        for e in self.cycle:
            if e.kind is EdgeKind.CONSTRAINT and e.label not in labels:
                labels.append(e.label)
        self.labels: tuple[Hashable, ...] = tuple(labels)
        self.uses_origin = any(e.kind is EdgeKind.ORIGIN for e in self.cycle)
        self.uses_horizon = any(e.kind is EdgeKind.HORIZON for e in self.cycle)
        explanation = [str(lab) for lab in labels]
        for e in self.cycle:
            if e.kind is EdgeKind.ORIGIN:
                explanation.append(f"{names[e.tail]} >= 0 (no time point before the origin)")
            elif e.kind is EdgeKind.HORIZON:
                explanation.append(f"{names[e.head]} <= {e.weight} (the horizon)")
        length = sum(e.weight for e in self.cycle)
        super().__init__(f"{message} (a negative cycle of length {length})", tuple(explanation))

    @property
    def length(self) -> int:
        """The total weight of the cycle (negative)."""
        return sum(e.weight for e in self.cycle)


class _Rejected(Exception):
    """Internal: the edge ``tail -> head`` closes a negative cycle (raised before rollback)."""

    def __init__(self, tail: int, head: int, weight: int, cid: int) -> None:
        super().__init__(tail, head, weight, cid)
        self.tail, self.head, self.weight, self.cid = tail, head, weight, cid


class _WaveFailed(Exception):
    """Internal: a batch wave found a negative cycle; the batch is retried edge by edge."""


class STN:
    """A simple temporal network with exact, incrementally maintained bounds.

    Parameters
    ----------
    horizon:
        When given, every time point lies in ``[0, horizon]``; otherwise in ``[0, +inf)``.

    Notes
    -----
    The network is always consistent: a constraint that would make it inconsistent is
    rejected with a :class:`NegativeCycleError` and leaves it exactly as it was.  Several
    constraints between the same two points are all kept; their intersection applies, and
    removing one restores the others.
    """

    #: The origin, time 0.  It is point 0 of every network.
    ORIGIN: ClassVar[int] = 0

    def __init__(self, horizon: int | None = None) -> None:
        if horizon is not None:
            horizon = operator.index(horizon)
            if horizon < 0:
                raise ValueError(f"the horizon must be >= 0, not {horizon}")
        self._h = horizon
        self._names: list[str] = ["origin"]
        # Distance graph: _out[x][y] = _in[y][x] = the least weight of the edges x -> y.
        self._out: list[dict[int, int]] = [{}]
        self._in: list[dict[int, int]] = [{}]
        # The constraints that post each edge x -> y (parallel constraints are all kept; a
        # tuple, replaced on a change, so that a copy of the network shares them).
        self._pair: dict[tuple[int, int], tuple[int, ...]] = {}
        # _db[p] = d(p, O) <= 0 (earliest time -_db[p]); _df[p] = d(O, p) (latest time).
        self._db: list[int] = [0]
        self._df: list[float] = [0]
        # Edges added since _df was last settled (their tails and heads), how many of them
        # were committed, and whether _df must be recomputed from scratch instead.
        self._pend: list[tuple[int, int]] = []
        self._pend_mark = 0
        self._df_lost = False
        self._cons: dict[int, Constraint] = {}
        self._next_cid = 0
        # Undo logs of the change in progress: (point, old distance) and added edges.
        self._logb: list[tuple[int, int]] = []
        self._slog: list[tuple[int, int, int]] = []

    # -- points -------------------------------------------------------------------------------

    @property
    def horizon(self) -> int | None:
        """The horizon, or None when time is unbounded."""
        return self._h

    @property
    def n_points(self) -> int:
        """The number of time points, the origin included."""
        return len(self._db)

    @property
    def n_constraints(self) -> int:
        """The number of constraints (the implicit bounds ``0 <= t <= horizon`` excluded)."""
        return len(self._cons)

    @property
    def consistent(self) -> bool:
        """Return True: the network is kept consistent (inconsistent additions are rejected)."""
        return True

    def add_point(self, name: str = "") -> int:
        """Add a time point, free in ``[0, horizon]``, and return its id."""
        p = len(self._db)
        self._names.append(name or f"t{p}")
        self._out.append({})
        self._in.append({})
        self._db.append(0)
        self._df.append(_INF if self._h is None else self._h)
        return p

    def name(self, p: int) -> str:
        """Return the name of point ``p`` (``t<p>`` when it was added without one)."""
        return self._names[p]

    # -- bounds ---------------------------------------------------------------------------------

    def bounds(self, p: int) -> tuple[int, int | None]:
        """Return ``(earliest, latest)`` of point ``p`` in the minimal network.

        The latest time is None when ``p`` is unbounded above (no horizon and no upper bound).
        """
        self._settle()
        lst = self._df[p]
        return -self._db[p], None if lst == _INF else int(lst)

    def earliest(self, p: int) -> int:
        """Return the earliest time of point ``p``."""
        return -self._db[p]

    def latest(self, p: int) -> int | None:
        """Return the latest time of point ``p`` (None when unbounded)."""
        self._settle()
        lst = self._df[p]
        return None if lst == _INF else int(lst)

    def all_bounds(self) -> list[tuple[int, int | None]]:
        """Return the bounds of every point, indexed by point id."""
        self._settle()
        return [
            (-b, None if f == _INF else int(f)) for b, f in zip(self._db, self._df, strict=True)
        ]

    def earliest_schedule(self) -> list[int]:
        """Return the earliest time of every point: a schedule satisfying every constraint."""
        return [-b for b in self._db]

    def distance(self, u: int, v: int) -> tuple[int | None, int | None]:
        """Return the exact bounds ``(lo, hi)`` of ``v - u`` in the minimal network.

        Each side is one Dijkstra search on reduced costs (``O(m log n)``), stopped when it
        reaches its target; None stands for an unbounded side.
        """
        self._check_point(u)
        self._check_point(v)
        if u == v:
            return 0, 0
        if u == self.ORIGIN:
            return self.bounds(v)
        if v == self.ORIGIN:
            lo, hi = self.bounds(u)
            return None if hi is None else -hi, -lo
        up = self._shortest_path(u, v, want_path=False)[0]
        down = self._shortest_path(v, u, want_path=False)[0]
        return (None if down == _INF else -int(down)), (None if up == _INF else int(up))

    # -- constraints ---------------------------------------------------------------------------

    def constraint(self, cid: int) -> Constraint:
        """Return the constraint with id ``cid``."""
        return self._cons[cid]

    def constraints(self) -> Iterator[tuple[int, Constraint]]:
        """Iterate over ``(cid, constraint)`` in the order they were added."""
        return iter(list(self._cons.items()))

    def add_constraint(
        self, u: int, v: int, lo: int | None, hi: int | None, label: Hashable = None
    ) -> int:
        """Post ``v - u in [lo, hi]`` (None: unbounded) and return the constraint's id.

        Parameters
        ----------
        u, v:
            Point ids.
        lo, hi:
            The bounds of ``v - u``; None is infinite.
        label:
            Where the constraint comes from (a domain ``file:line``, a reading, a goal); it is
            what an explanation lists.  Default: ``"c<id>"``.

        Raises
        ------
        NegativeCycleError
            If the constraint makes the network inconsistent; the network is unchanged.
        """
        return self.add_constraints([(u, v, lo, hi, label)])[0]

    def add_constraints(self, items: Iterable[Item]) -> list[int]:
        """Post several constraints atomically and return their ids.

        ``items`` are ``(u, v, lo, hi, label)`` tuples as for :meth:`add_constraint`.  Either
        every constraint is added, or (on a :class:`NegativeCycleError`) none is and every
        bound is as before.
        """
        checked = [self._checked(item) for item in items]
        n_edges = sum((c.lo is not None) + (c.hi is not None) for c in checked)
        if n_edges > _WAVE_MIN_EDGES:
            try:
                return self._commit(self._add_wave(checked))
            except _WaveFailed:
                self._rollback()
            except BaseException:
                self._rollback()
                raise
            # Retried edge by edge only to find the exact cycle; the same batch must fail.
        try:
            return self._commit(self._add_each(checked))
        except _Rejected as rej:
            cycle = self._explain(rej)
            self._rollback()
            raise NegativeCycleError(
                "inconsistent temporal constraints", cycle, self._names
            ) from None
        except BaseException:
            self._rollback()
            raise

    def admits(self, items: Iterable[Item]) -> bool:
        """Whether the network stays consistent with the constraints ``items`` added too.

        ``items`` are as for :meth:`add_constraints`.  The network is left exactly as it was
        (every bound, and the ids the next constraints get): the additions are propagated,
        then rolled back through the undo log, so a question costs what the additions touch,
        not a recomputation, and a rejection is not explained.
        """
        checked = [self._checked(item) for item in items]
        n_edges = sum((c.lo is not None) + (c.hi is not None) for c in checked)
        try:
            if n_edges > _WAVE_MIN_EDGES:
                self._add_wave(checked)
            else:
                self._add_each(checked)
        except (_WaveFailed, _Rejected):
            return False
        finally:
            self._rollback()
        return True

    def remove_constraint(self, cid: int) -> None:
        """Remove constraint ``cid`` and loosen the bounds accordingly.

        Raises
        ------
        KeyError
            If there is no constraint ``cid``.
        """
        con = self._cons[cid]
        self._settle()  # the test below reads the latest times
        del self._cons[cid]
        if con.u == con.v:
            return  # a trivially true self-constraint posts no edge
        redo_b = redo_f = False
        db, df = self._db, self._df
        for x, y, w in _edges(con):
            old = self._out[x][y]
            new = self._remove_edge(x, y, cid)
            if new is not None and new == old:
                continue  # a parallel constraint is as tight: nothing changes
            # Only a tight edge (one on a shortest path) can support a distance.
            if w + db[y] == db[x]:
                redo_b = True
            if df[x] != _INF and df[x] + w == df[y]:
                redo_f = True
        if redo_b:
            self._recompute_back()
        if redo_f:
            self._recompute_fwd()

    def copy(self) -> STN:
        """Return an independent copy of the network."""
        new = STN.__new__(STN)
        new._h = self._h
        new._names = list(self._names)
        new._out = [d.copy() for d in self._out]
        new._in = [d.copy() for d in self._in]
        new._pair = dict(self._pair)
        new._db = list(self._db)
        new._df = list(self._df)
        new._pend = list(self._pend)
        new._pend_mark = self._pend_mark
        new._df_lost = self._df_lost
        new._cons = dict(self._cons)
        new._next_cid = self._next_cid
        new._logb, new._slog = [], []
        return new

    def recompute(self) -> None:
        """Recompute every bound from scratch (Goldberg-Radzik, then Dijkstra, reduced costs).

        The bounds are maintained incrementally, so this is never needed for correctness; it
        is the from-scratch computation the benchmark compares with Bellman-Ford.
        """
        n = len(self._db)
        self._db = [0] * n
        try:
            self._wave_back(range(n), log=False)
        except _WaveFailed:  # pragma: no cover - the network is consistent by construction
            raise AssertionError("inconsistent STN") from None
        self._recompute_fwd()
        self._pend.clear()
        self._pend_mark = 0
        self._df_lost = False

    # -- internals: checking and bookkeeping ------------------------------------------------

    def _check_point(self, p: int) -> None:
        if not 0 <= p < len(self._db):
            raise IndexError(f"no time point {p} (the network has {len(self._db)})")

    def _checked(self, item: Item) -> Constraint:
        u, v, lo, hi, label = item
        n = len(self._db)
        if (
            type(u) is int
            and type(v) is int
            and 0 <= u < n
            and 0 <= v < n
            and (lo is None or type(lo) is int)
            and (hi is None or type(hi) is int)
        ):
            # plain ints, the usual case: nothing to convert (nor the keyword constructor)
            return tuple.__new__(Constraint, (u, v, lo, hi, label))
        u, v = operator.index(u), operator.index(v)
        self._check_point(u)
        self._check_point(v)
        lo = None if lo is None else operator.index(lo)
        hi = None if hi is None else operator.index(hi)
        return Constraint(u, v, lo, hi, label)

    def _commit(self, cids: list[int]) -> list[int]:
        self._logb.clear()
        self._slog.clear()
        self._pend_mark = len(self._pend)
        return cids

    def _rollback(self) -> None:
        """Undo every change logged since the last commit (distances, then edges)."""
        db = self._db
        for p, old in reversed(self._logb):
            db[p] = old
        del self._pend[self._pend_mark :]
        # Newest first, so that a pair's remaining constraints all still have their records.
        for x, y, cid in reversed(self._slog):
            if x < 0:
                del self._cons[cid]
            else:
                self._remove_edge(x, y, cid)
        if self._slog:
            self._next_cid = min(cid for _, _, cid in self._slog)
        self._logb.clear()
        self._slog.clear()

    def _new_constraint(self, c: Constraint) -> int:
        cid = self._next_cid
        self._next_cid += 1
        self._cons[cid] = c if c.label is not None else c._replace(label=f"c{cid}")
        self._slog.append((-1, -1, cid))  # marks the constraint record for rollback
        return cid

    def _insert_edge(self, x: int, y: int, w: int, cid: int) -> bool:
        """Add edge ``x -> y`` of constraint ``cid``; return whether it tightens the graph."""
        self._slog.append((x, y, cid))
        key = (x, y)
        cids = self._pair.get(key)
        if cids is None:
            self._pair[key] = (cid,)
            self._out[x][y] = w
            self._in[y][x] = w
            return True
        self._pair[key] = (*cids, cid)
        if w < self._out[x][y]:
            self._out[x][y] = w
            self._in[y][x] = w
            return True
        return False

    def _remove_edge(self, x: int, y: int, cid: int) -> int | None:
        """Remove edge ``x -> y`` of constraint ``cid``; return the new least weight, if any."""
        key = (x, y)
        cids = tuple(c for c in self._pair[key] if c != cid)
        self._pair[key] = cids
        if not cids:
            del self._pair[key]
            del self._out[x][y]
            del self._in[y][x]
            return None
        w = min(self._weight(c, x, y) for c in cids)
        self._out[x][y] = w
        self._in[y][x] = w
        return w

    def _weight(self, cid: int, x: int, y: int) -> int:
        """The weight of the edge ``x -> y`` that constraint ``cid`` posts."""
        c = self._cons[cid]
        if c.u == x and c.v == y and c.hi is not None:
            return c.hi
        assert c.lo is not None
        return -c.lo

    def _witness(self, x: int, y: int) -> int:
        """The id of a constraint that posts the tightest edge ``x -> y``."""
        w = self._out[x][y]
        return min(c for c in self._pair[(x, y)] if self._weight(c, x, y) == w)

    # -- internals: adding ----------------------------------------------------------------------

    def _add_each(self, checked: list[Constraint]) -> list[int]:
        """Add constraints one edge at a time with exact Dijkstra repairs."""
        cids = []
        for c in checked:
            cid = self._new_constraint(c)
            cids.append(cid)
            if c.u == c.v:
                # A self-constraint is true (no edge) or a negative self-loop.
                if c.hi is not None and c.hi < 0:
                    raise _Rejected(c.u, c.u, c.hi, cid)
                if c.lo is not None and c.lo > 0:
                    raise _Rejected(c.u, c.u, -c.lo, cid)
                continue
            if c.lo is not None and c.hi is not None and c.lo > c.hi:
                raise _Rejected(c.u, c.v, c.hi, cid)  # the 2-cycle u -> v -> u is negative
            for x, y, w in _edges(c):
                if self._insert_edge(x, y, w, cid):
                    self._repair_back(x, y, w, cid)
                    self._pend.append((x, y))
        return cids

    def _repair_back(self, x: int, y: int, w: int, cid: int) -> None:
        """Repair the distances to the origin after adding ``x -> y`` (reversed Dijkstra).

        The potential is the old distance itself (Ramalingam-Reps): keys are the amounts by
        which a distance improves, popped most-improved first; reduced costs are >= 0.
        """
        db = self._db
        c = w + db[y]
        if c >= db[x]:
            return
        log = self._logb
        h = self._h
        start = len(log)
        if x == 0 or (h is not None and c < -h):
            raise _Rejected(x, y, w, cid)
        pot = {x: db[x]}
        log.append((x, db[x]))
        db[x] = c
        heap = [(c - pot[x], x)]
        inn = self._in
        try:
            while heap:
                k, z = heappop(heap)
                dz = db[z]
                if k != dz - pot[z]:
                    continue  # stale heap entry
                for p, wp in inn[z].items():
                    cp = dz + wp
                    if cp < db[p]:
                        # y improves: the new edge closes a negative cycle.  The origin
                        # improving, or a point forced past the horizon, is one too.
                        if p == y or p == 0 or (h is not None and cp < -h):
                            raise _Rejected(x, y, w, cid)
                        op = pot.get(p)
                        if op is None:
                            op = pot[p] = db[p]
                            log.append((p, op))
                        db[p] = cp
                        heappush(heap, (cp - op, p))
        except _Rejected:
            # Undo this edge's partial repair now, so that the explanation search runs on
            # the consistent network without it (the batch rollback comes later).
            for p, old in reversed(log[start:]):
                db[p] = old
            del log[start:]
            raise

    def _add_wave(self, checked: list[Constraint]) -> list[int]:
        """Add a large batch: insert every edge, then propagate the earliest times once."""
        cids = []
        new_edges: list[tuple[int, int, int]] = []
        cons, slog, pair, out, inn = self._cons, self._slog, self._pair, self._out, self._in
        cid = self._next_cid
        for c in checked:
            # the bookkeeping of _new_constraint and _insert_edge, inlined (a plan's network
            # is a few hundred constraints built in one batch, several times a step)
            u, v, lo, hi, label = c
            cons[cid] = c if label is not None else c._replace(label=f"c{cid}")
            slog.append((-1, -1, cid))
            cids.append(cid)
            if u == v or (lo is not None and hi is not None and lo > hi):
                if u != v or (lo is not None and lo > 0) or (hi is not None and hi < 0):
                    self._next_cid = cid + 1
                    raise _WaveFailed
                cid += 1
                continue
            if hi is not None:
                slog.append((u, v, cid))
                ids = pair.get((u, v))
                if ids is None:
                    pair[u, v] = (cid,)
                    out[u][v] = inn[v][u] = hi
                    new_edges.append((u, v, hi))
                else:
                    pair[u, v] = (*ids, cid)
                    if hi < out[u][v]:
                        out[u][v] = inn[v][u] = hi
                        new_edges.append((u, v, hi))
            if lo is not None:
                slog.append((v, u, cid))
                ids = pair.get((v, u))
                if ids is None:
                    pair[v, u] = (cid,)
                    out[v][u] = inn[u][v] = -lo
                    new_edges.append((v, u, -lo))
                else:
                    pair[v, u] = (*ids, cid)
                    if -lo < out[v][u]:
                        out[v][u] = inn[u][v] = -lo
                        new_edges.append((v, u, -lo))
            cid += 1
        self._next_cid = cid
        db = self._db
        h = self._h
        seeds = []
        parent: dict[int, int] = {}
        for x, y, _ in new_edges:
            dist = out[x][y] + db[y]
            if dist < db[x]:
                if x == 0 or (h is not None and dist < -h):
                    raise _WaveFailed
                self._logb.append((x, db[x]))
                db[x] = dist
                seeds.append(x)
                parent[x] = y
        if seeds:
            self._wave_back(seeds, log=True, parent=parent)
        self._pend.extend([(x, y) for x, y, _ in new_edges])
        return cids

    def _wave_back(
        self, seeds: Iterable[int], *, log: bool, parent: dict[int, int] | None = None
    ) -> None:
        """Propagate improved distances to the origin from ``seeds`` (Goldberg-Radzik).

        Each pass scans, in topological order, the points reachable from the improved ones
        through *admissible* edges (reduced cost <= 0, i.e. tight or improving), so a long
        chain of tightenings is propagated in one pass instead of one pass per step as FIFO
        label correcting does (Goldberg & Radzik, *A heuristic improvement of the Bellman-Ford
        algorithm*, Appl. Math. Lett. 6, 1993).  The order is a depth-first reverse postorder;
        on a zero-weight cycle (equalities) it is not topological, which costs a pass at most.

        Raises ``_WaveFailed`` on a negative cycle: the origin improving, a point pushed past
        the horizon, a cycle in the parent graph (checked after every pass; such a cycle is
        always negative, and one appears if a negative cycle exists), or more than ``n``
        passes (a guaranteed stop: without a negative cycle ``n`` passes suffice).
        """
        db = self._db
        inn = self._in
        h = self._h
        n = len(db)
        logb = self._logb
        if parent is None:
            parent = {}
        dirty = set(seeds)  # points whose distance improved since they were last scanned
        passes = 0
        while dirty:
            passes += 1
            if passes > n + 1:
                raise _WaveFailed
            mark = bytearray(n)
            order: list[int] = []
            for b in dirty:
                if mark[b]:
                    continue
                db_b = db[b]
                if not any(db_b + w < db[p] for p, w in inn[b].items()):
                    continue  # nothing to improve from b
                mark[b] = 1
                stack = [(b, iter(inn[b].items()))]
                while stack:
                    z, it = stack[-1]
                    dz = db[z]
                    for p, wp in it:
                        if not mark[p] and dz + wp <= db[p]:
                            mark[p] = 1
                            stack.append((p, iter(inn[p].items())))
                            break
                    else:
                        stack.pop()
                        order.append(z)
            dirty = set()
            for z in reversed(order):
                dirty.discard(z)
                dz = db[z]
                for p, wp in inn[z].items():
                    cp = dz + wp
                    if cp < db[p]:
                        if p == 0 or (h is not None and cp < -h):
                            raise _WaveFailed
                        if log:
                            logb.append((p, db[p]))
                        db[p] = cp
                        parent[p] = z
                        dirty.add(p)
            # The parent-graph test costs O(n); a consistent wave rarely needs more than a
            # few passes, so it starts with the fourth.
            if dirty and passes >= 4 and _has_cycle(parent):
                raise _WaveFailed

    def _settle(self) -> None:
        """Bring the latest times up to date with the edges added since they were last exact.

        One multi-source Dijkstra on reduced costs from the heads of the pending edges that
        improve: the old distances are upper bounds, every improved point relaxes all its
        edges, and an edge that improved nothing when seeded cannot later (its tail's
        distance would have to improve, and then the tail relaxes it).
        """
        if self._df_lost:
            self._recompute_fwd()
        elif self._pend:
            df, db, out = self._df, self._db, self._out
            heap: list[tuple[float, int]] = []
            for x, y in self._pend:
                w = out[x].get(y)
                dx = df[x]
                if w is None or dx == _INF:
                    continue
                reach = dx + w
                if reach < df[y]:
                    df[y] = reach
                    heap.append((reach + db[y], y))
            if heap:
                heapify(heap)
                self._df_lost = True  # until the search has finished (it may be interrupted)
                self._dijkstra_fwd(heap)
        self._pend.clear()
        self._pend_mark = 0
        self._df_lost = False

    def _dijkstra_fwd(self, heap: list[tuple[float, int]]) -> None:
        """Settle the distances from the origin from a heap of (reduced key, point) entries."""
        df, db, out = self._df, self._db, self._out
        while heap:
            k, z = heappop(heap)
            dz = df[z]
            if k != dz + db[z]:
                continue
            for q, wq in out[z].items():
                cq = dz + wq
                if cq < df[q]:
                    df[q] = cq
                    heappush(heap, (cq + db[q], q))

    # -- internals: recomputing after a removal ------------------------------------------------

    def _recompute_back(self) -> None:
        """Recompute the distances to the origin by Dijkstra on reduced costs.

        The old distances stay a feasible potential after an edge is removed.  Every point
        starts at 0 (its implicit edge to the origin), with key ``0 - old = old earliest time``.
        """
        pot = self._db
        n = len(pot)
        db = [0] * n
        heap = [(-pot[p], p) for p in range(n)]
        heapify(heap)
        inn = self._in
        while heap:
            k, z = heappop(heap)
            dz = db[z]
            if k != dz - pot[z]:
                continue
            for p, wp in inn[z].items():
                cp = dz + wp
                if cp < db[p]:
                    db[p] = cp
                    heappush(heap, (cp - pot[p], p))
        self._db = db

    def _recompute_fwd(self) -> None:
        """Recompute the distances from the origin by Dijkstra (potential: earliest times)."""
        n = len(self._db)
        h = self._h
        db = self._db
        if h is None:
            self._df = [_INF] * n
            heap: list[tuple[float, int]] = []
        else:
            self._df = [h] * n
            heap = [(h + db[p], p) for p in range(n)]
        self._df[0] = 0
        heap.append((0, 0))
        heapify(heap)
        self._dijkstra_fwd(heap)

    # -- internals: explanations -------------------------------------------------------------

    def _explain(self, rej: _Rejected) -> list[CycleEdge]:
        """Return the negative cycle closed by the rejected edge ``tail -> head``.

        Called after the rejected edge's partial repair is undone; the edge is taken out of
        the graph, the shortest path ``head ~> tail`` of the (consistent) rest is found, and
        the edge is put back so that the batch rollback finds the state it expects.
        """
        x, y, w, cid = rej.tail, rej.head, rej.weight, rej.cid
        con = self._cons[cid]
        first = CycleEdge(x, y, w, EdgeKind.CONSTRAINT, con.label, None)
        if x == y:
            return [first]
        if con.lo is not None and con.hi is not None and con.lo > con.hi:
            return [
                CycleEdge(con.u, con.v, con.hi, EdgeKind.CONSTRAINT, con.label, None),
                CycleEdge(con.v, con.u, -con.lo, EdgeKind.CONSTRAINT, con.label, None),
            ]
        self._remove_edge(x, y, cid)
        try:
            _, path = self._shortest_path(y, x, want_path=True)
        finally:
            self._reinsert(x, y, w, cid)
        assert path is not None
        cycle = [first]
        for a, b, kind in path:
            if kind is EdgeKind.CONSTRAINT:
                wid = self._witness(a, b)
                cycle.append(CycleEdge(a, b, self._out[a][b], kind, self._cons[wid].label, wid))
            elif kind is EdgeKind.ORIGIN:
                cycle.append(CycleEdge(a, b, 0, kind))
            else:
                cycle.append(CycleEdge(a, b, int(self._h or 0), kind))
        # A constraint of the rejected batch is reported without an id: it is rolled back.
        batch = {c for _, _, c in self._slog}
        return [
            CycleEdge(e.tail, e.head, e.weight, e.kind, e.label, None)
            if e.cid is not None and e.cid in batch
            else e
            for e in cycle
        ]

    def _reinsert(self, x: int, y: int, w: int, cid: int) -> None:
        key = (x, y)
        cids = self._pair.get(key)
        if cids is None:
            self._pair[key] = (cid,)
            self._out[x][y] = self._in[y][x] = w
        else:
            self._pair[key] = (*cids, cid)
            if w < self._out[x][y]:
                self._out[x][y] = self._in[y][x] = w

    def _shortest_path(
        self, s: int, t: int, *, want_path: bool
    ) -> tuple[float, list[tuple[int, int, EdgeKind]] | None]:
        """Dijkstra from ``s`` to ``t`` over all edges, implicit bounds included.

        The potential is the earliest-time schedule (feasible for every edge, and for the
        implicit ``p -> O`` (weight 0) and ``O -> p`` (weight horizon) edges too).
        """
        db, out = self._db, self._out
        h = self._h
        dist: dict[int, float] = {s: 0}
        prev: dict[int, tuple[int, EdgeKind]] = {}
        done: set[int] = set()
        heap: list[tuple[float, int]] = [(db[s], s)]
        while heap:
            _, z = heappop(heap)
            if z in done:
                continue
            done.add(z)
            dz = dist[z]
            if z == t:
                break
            succ: Iterable[tuple[int, int, EdgeKind]]
            if z == 0:
                succ = [(q, wq, EdgeKind.CONSTRAINT) for q, wq in out[z].items()]
                if h is not None:
                    succ += [(q, h, EdgeKind.HORIZON) for q in range(1, len(db)) if q not in out[z]]
                    succ += [(q, h, EdgeKind.HORIZON) for q, wq in out[z].items() if h < wq]
            else:
                succ = [(q, wq, EdgeKind.CONSTRAINT) for q, wq in out[z].items()]
                if out[z].get(0, 1) > 0:  # the implicit z >= 0 is tighter than any edge
                    succ.append((0, 0, EdgeKind.ORIGIN))
            for q, wq, kind in succ:
                cq = dz + wq
                if cq < dist.get(q, _INF):
                    dist[q] = cq
                    prev[q] = (z, kind)
                    heappush(heap, (cq + db[q], q))
        d = dist.get(t, _INF)
        if not want_path or d == _INF:
            return d, None
        path = []
        node = t
        while node != s:
            a, kind = prev[node]
            path.append((a, node, kind))
            node = a
        path.reverse()
        return d, path


def _edges(c: Constraint) -> Iterator[tuple[int, int, int]]:
    """The distance-graph edges of a constraint: ``u -> v`` (hi) and ``v -> u`` (-lo)."""
    if c.hi is not None:
        yield c.u, c.v, c.hi
    if c.lo is not None:
        yield c.v, c.u, -c.lo


def _has_cycle(parent: dict[int, int]) -> bool:
    """Whether the parent graph (a functional graph: node -> parent) has a cycle."""
    state: dict[int, int] = {}  # 1: on the current walk, 2: known to reach a root
    for start in parent:
        if start in state:
            continue
        walk = []
        node: int | None = start
        while node is not None and node not in state:
            state[node] = 1
            walk.append(node)
            node = parent.get(node)
        if node is not None and state[node] == 1:
            return True
        for w in walk:
            state[w] = 2
    return False


# -- intervals and relations ------------------------------------------------------------------


@dataclass(frozen=True)
class Interval:
    """An interval ``[start, end]`` of a network, given by its two point ids."""

    start: int
    end: int


def add_interval(
    stn: STN, name: str, *, label: Hashable = None, batch: list[Item] | None = None
) -> Interval:
    """Add an interval: two points ``name.S`` and ``name.E`` with ``S <= E``.

    Zero-length intervals are allowed, as in the original (its automatic ``Duration[0,INF]``).
    With ``batch``, the constraint ``S <= E`` is appended to it instead of being posted, so
    that many intervals and their relations go into one :meth:`STN.add_constraints` (one
    propagation instead of one per interval: 3 ms saved on a plan of 130 activities).
    """
    s = stn.add_point(f"{name}.S")
    e = stn.add_point(f"{name}.E")
    item: Item = (s, e, 0, None, label if label is not None else f"{name}: start <= end")
    if batch is not None:
        batch.append(item)
    else:
        stn.add_constraints([item])
    return Interval(s, e)


def relation_constraints(
    type: str | RelationSpec,
    bounds: Sequence[tuple[int | None, int | None]],
    a: Interval,
    b: Interval | None = None,
    *,
    horizon: int | None,
) -> list[tuple[int, int, int | None, int | None]]:
    """Return the difference constraints ``(u, v, lo, hi)`` (``v - u in [lo, hi]``) of a relation.

    Parameters
    ----------
    type:
        A relation name of :data:`~smtplan.core.relations.RELATIONS`, or a
        :class:`~smtplan.core.relations.RelationSpec` such as a :func:`hull`.
    bounds:
        The written bound groups ``[(lo, hi), ...]`` (None: INF); empty for the defaults.
    a, b:
        The intervals of ``a TYPE b``; ``b`` is None (or ``a``) for a unary relation.
    horizon:
        The network's horizon.  An infinite upper bound of an absolute relation (Release,
        Deadline, At) means the horizon; ``Forever`` needs one.

    Raises
    ------
    ValueError
        For an unknown type, a wrong number of bound groups, an empty bound group, a lower
        bound below 1 for a strict relation (the original's ``MalformedBoundsException``), a
        missing second interval, or a relation that needs a horizon when there is none.
    """
    spec = type if isinstance(type, RelationSpec) else _spec(type)
    if spec.arity == 2 and b is None:
        raise ValueError(f"{spec.name} relates two intervals; only one was given")
    if spec.arity == 1 and b is not None and b != a:
        raise ValueError(f"{spec.name} is unary: it constrains one interval, not two")
    # the points in the order of _POINT: AS AE BS BE O (a unary relation names no B point)
    pts = (
        (a.start, a.end, a.start, a.end, STN.ORIGIN)
        if b is None
        else (a.start, a.end, b.start, b.end, STN.ORIGIN)
    )
    return [(pts[x], pts[y], lo, hi) for x, y, lo, hi in _memoised(spec, bounds, horizon)[1]]


def symbolic_differences(
    spec: RelationSpec, bounds: Sequence[tuple[int | None, int | None]], horizon: int | None
) -> list[tuple[str, str, int | None, int | None]]:
    """A relation's difference constraints over the symbolic points ``AS AE BS BE O``.

    ``(x, y, lo, hi)`` means ``y - x in [lo, hi]``; the horizon ``H`` is folded into the
    origin with an offset.  Shared by the STN (:func:`relation_constraints`) and the SMT
    encoding of the planner, so the table is translated in one place.

    Raises
    ------
    ValueError
        As :func:`relation_constraints`.
    """
    return list(_memoised(spec, bounds, horizon)[0])


Diff = tuple[str, str, int | None, int | None]
#: a difference over the points numbered as in :data:`_POINT`
IndexedDiff = tuple[int, int, int | None, int | None]
_POINT = {"AS": 0, "AE": 1, "BS": 2, "BE": 3, "O": 4}

#: the differences of each (relation, bound groups, horizon) seen, by name and by point
#: number, kept with the relation (a key is its id: the relation is checked to be the same
#: object); a pure function's memo, cleared when full, so it changes no answer and stays
#: bounded
_DIFFS: dict[Hashable, tuple[RelationSpec, tuple[Diff, ...], tuple[IndexedDiff, ...]]] = {}
_DIFFS_MAX = 4096


def _memoised(
    spec: RelationSpec, bounds: Sequence[tuple[int | None, int | None]], horizon: int | None
) -> tuple[tuple[Diff, ...], tuple[IndexedDiff, ...]]:
    """The differences of a relation, by point name and by point number (memoised)."""
    try:
        key: Hashable = (id(spec), tuple(bounds), horizon)
        hit = _DIFFS.get(key)
    except TypeError:  # bounds written as lists: computed every time
        key, hit = None, None
    if hit is not None and hit[0] is spec:
        return hit[1], hit[2]
    named = tuple(_differences(spec, bounds, horizon))
    indexed = tuple((_POINT[x], _POINT[y], lo, hi) for x, y, lo, hi in named)
    if key is not None:
        if len(_DIFFS) >= _DIFFS_MAX:
            _DIFFS.clear()
        _DIFFS[key] = (spec, named, indexed)
    return named, indexed


def _differences(
    spec: RelationSpec, bounds: Sequence[tuple[int | None, int | None]], horizon: int | None
) -> list[tuple[str, str, int | None, int | None]]:
    """:func:`symbolic_differences`, computed."""
    groups = _bound_groups(spec, bounds, horizon)
    out: list[tuple[str, str, int | None, int | None]] = []
    for d in spec.diffs:
        if "H" in (d.x, d.y) and horizon is None:
            raise ValueError(f"{spec.name} refers to the horizon, but the network has none")
        lo, hi = groups[d.param] if d.param is not None else (d.lo, d.hi)
        x, ox = ("O", horizon or 0) if d.x == "H" else (d.x, 0)
        y, oy = ("O", horizon or 0) if d.y == "H" else (d.y, 0)
        shift = oy - ox  # y - x = (py - px) + shift
        out.append((x, y, None if lo is None else lo - shift, None if hi is None else hi - shift))
    return out


def add_relation(
    stn: STN,
    type: str | RelationSpec,
    bounds: Sequence[tuple[int | None, int | None]],
    a: Interval,
    b: Interval | None = None,
    *,
    label: Hashable = None,
) -> list[int]:
    """Post ``a TYPE b`` (or ``TYPE(a)``) on ``stn`` atomically; return the constraint ids.

    Every constraint of the relation gets ``label`` (default: the relation written out, e.g.
    ``Before[1,INF](A,B)``).

    Raises
    ------
    NegativeCycleError
        If the relation is inconsistent with the network; nothing is added.
    ValueError
        As :func:`relation_constraints`.
    """
    spec = type if isinstance(type, RelationSpec) else _spec(type)
    diffs = relation_constraints(spec, bounds, a, b, horizon=stn.horizon)
    if label is None:
        label = _describe(stn, spec, bounds, a, b)
    return stn.add_constraints([(u, v, lo, hi, label) for u, v, lo, hi in diffs])


def _spec(name: str) -> RelationSpec:
    try:
        return relation(name)
    except KeyError:
        raise ValueError(f"unknown relation type {name!r}") from None


def _bound_groups(
    spec: RelationSpec, bounds: Sequence[tuple[int | None, int | None]], horizon: int | None
) -> list[tuple[int | None, int | None]]:
    """Check the written bound groups (or take the defaults); resolve INF for absolute types."""
    if len(bounds) == 0:
        groups = list(spec.defaults)
    elif len(bounds) != spec.params:
        raise ValueError(
            f"{spec.name} takes {spec.params} bound group(s) [lb,ub], not {len(bounds)}"
        )
    else:
        groups = [
            (None if lo is None else operator.index(lo), None if hi is None else operator.index(hi))
            for lo, hi in bounds
        ]
    for i, (lo, hi) in enumerate(groups):
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"{spec.name}: the bound [{lo},{hi}] is empty")
        if spec.strict and spec.strict[i] and (lo is None or lo < 1):
            raise ValueError(
                f"{spec.name} is strict: its lower bound must be at least 1, not {lo} "
                f"(use the non-strict form, e.g. BeforeOrMeets, for 0)"
            )
        if spec.absolute and hi is None and horizon is not None:
            groups[i] = (lo, horizon)
    return groups


def _describe(
    stn: STN,
    spec: RelationSpec,
    bounds: Sequence[tuple[int | None, int | None]],
    a: Interval,
    b: Interval | None,
) -> str:
    def iv(x: Interval) -> str:
        n = stn.name(x.start)
        return n[:-2] if n.endswith(".S") else f"[{x.start},{x.end}]"

    def fmt(v: int | None) -> str:
        return "INF" if v is None else str(v)

    text = "".join(f"[{fmt(lo)},{fmt(hi)}]" for lo, hi in bounds)
    args = iv(a) if b is None or spec.arity == 1 else f"{iv(a)},{iv(b)}"
    return f"{spec.name}{text}({args})"
