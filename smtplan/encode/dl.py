"""The Z3 encoding of simple temporal networks: integer difference logic with explanations.

A network's time points become integer variables (:func:`point`; point 0 is the origin) and
each constraint ``v - u in [lo, hi]`` the difference atoms ``t_v - t_u >= lo`` and
``t_v - t_u <= hi`` (written by :func:`~smtplan.encode.terms.difference`, as the planner's
relations are).  Everything is pure difference logic, so the problem goes to Z3's Bellman-Ford
based difference-logic solver (``smt.arith.solver=1``, set by
:class:`~smtplan.encode.smt.SmtProblem`): with Z3's default integer arithmetic a 1,000-point
network takes over a minute, with difference logic about 0.1 s (measured on a 2-core machine).
The origin is a variable like the others, because a bound ``t <= c`` is not a difference atom;
values are reported relative to it.

Every constraint is *tracked* under its label, so an inconsistent network is explained by an
unsat core of labels.  The difference-logic theory explains a conflict by a negative cycle
(Cotton & Maler, *Fast and flexible difference constraint propagation for DPLL(T)*, SAT 2006),
so the core of a network with one negative cycle is that cycle, the same explanation as
:class:`~smtplan.temporal.stn.NegativeCycleError`.  The implicit bounds ``0 <= t <= horizon``
are asserted untracked, as they are implicit in the STN.

This is the encoding the planner extends with choices (:func:`encode_edges` can write into an
existing :class:`~smtplan.encode.smt.SmtProblem`); no Z3 type crosses this module's interface.
"""

from __future__ import annotations

import time
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field

from smtplan.encode.smt import SmtProblem, SmtStatus
from smtplan.encode.terms import IntVar, and_, difference
from smtplan.temporal.stn import STN

__all__ = [
    "Edge",
    "Z3Verdict",
    "check_with_z3",
    "encode_edges",
    "encode_stn",
    "point",
]

#: A constraint as a plain tuple: ``(u, v, lo, hi, label)`` for ``v - u in [lo, hi]``.
Edge = tuple[int, int, int | None, int | None, Hashable]


def point(p: int, kind: str = "t") -> IntVar:
    """The variable of time point ``p``."""
    return IntVar(kind, (p,))


@dataclass
class Z3Verdict:
    """Z3's answer on a network.

    Attributes
    ----------
    consistent:
        True when Z3 found a schedule (``status == "sat"``).
    core_labels:
        For an inconsistent network, the labels of an unsat core (each label once).
    values:
        For a consistent one, a schedule: point id -> time (relative to the origin).
    seconds:
        Z3's solving time; ``build_seconds`` is the time to write and parse the problem.
    status:
        Z3's answer (``UNKNOWN``: a time limit).
    """

    consistent: bool
    core_labels: tuple[Hashable, ...] = ()
    values: dict[int, int] = field(default_factory=dict)
    seconds: float = 0.0
    build_seconds: float = 0.0
    status: SmtStatus = SmtStatus.UNKNOWN


def encode_edges(
    n_points: int,
    edges: Sequence[Edge],
    *,
    horizon: int | None = None,
    track: bool = True,
    problem: SmtProblem | None = None,
    kind: str = "t",
) -> tuple[SmtProblem, dict[int, IntVar]]:
    """Encode ``n_points`` time points (point 0 the origin) and the constraints ``edges``.

    Parameters
    ----------
    n_points:
        The number of points, the origin included.
    edges:
        ``(u, v, lo, hi, label)`` constraints ``v - u in [lo, hi]`` (None: unbounded); the
        network may be inconsistent.
    horizon:
        When given, every point is asserted to lie in ``[0, horizon]``; otherwise ``>= 0``.
    track:
        Track each constraint under its label (needed for cores; slower to solve).
    problem:
        An existing problem to add to (the planner's); default a new one.
    kind:
        The kind of the point variables.

    Returns
    -------
    tuple
        The problem and the map point id -> variable.
    """
    prob = problem if problem is not None else SmtProblem()
    names = {p: point(p, kind) for p in range(n_points)}
    prob.declare(*names.values())
    o = names[STN.ORIGIN]
    for p in range(1, n_points):
        t = names[p]
        prob.add(and_(*difference(o, t, 0, horizon)))  # origin <= t (<= origin + horizon)
    for i, (u, v, lo, hi, label) in enumerate(edges):
        expr = and_(*difference(names[u], names[v], lo, hi))
        if track:
            prob.track(expr, label if label is not None else f"c{i}")
        else:
            prob.add(expr)
    return prob, names


def encode_stn(
    stn: STN, *, track: bool = True, problem: SmtProblem | None = None, kind: str = "t"
) -> tuple[SmtProblem, dict[int, IntVar]]:
    """Encode an STN: its points, the implicit bounds and every constraint under its label.

    The constraints are written latest first (by the larger earliest time of their two
    points).  Z3's difference-logic solver starts from the all-zero assignment and repairs it
    edge by edge, only ever decreasing values (Cotton-Maler); in this order each point is
    moved about once instead of once per constraint behind it, which on a 10,000-point
    plan-shaped network cuts Z3's propagation steps from 16 million to 17 thousand and its
    check time about threefold.  The order does not change the verdict or the core.
    """
    est = stn.earliest_schedule()
    items = [(c.u, c.v, c.lo, c.hi, c.label) for _, c in stn.constraints()]
    items.sort(key=lambda e: -max(est[e[0]], est[e[1]]))
    return encode_edges(
        stn.n_points, items, horizon=stn.horizon, track=track, problem=problem, kind=kind
    )


def check_with_z3(
    stn_or_edges: STN | Sequence[Edge],
    n_points: int | None = None,
    *,
    horizon: int | None = None,
    track: bool = True,
    timeout_ms: int | None = None,
    minimize_core: bool = False,
) -> Z3Verdict:
    """Decide a network with Z3 and return its verdict, core and schedule.

    Parameters
    ----------
    stn_or_edges:
        An :class:`~smtplan.temporal.stn.STN` (always consistent), or a list of
        ``(u, v, lo, hi, label)`` constraints over ``n_points`` points (may be inconsistent).
    n_points:
        With a list: the number of points (default: one more than the largest id).
    horizon:
        With a list: the horizon (an STN carries its own).
    track:
        Track the constraints (for an unsat core).
    timeout_ms:
        A time limit for Z3.
    minimize_core:
        Ask Z3 to minimise the core (slower; the difference-logic core is a cycle anyway).
    """
    t0 = time.perf_counter()
    if isinstance(stn_or_edges, STN):
        prob, names = encode_stn(stn_or_edges, track=track)
    else:
        edges = list(stn_or_edges)
        if n_points is None:
            n_points = 1 + max((max(u, v) for u, v, *_ in edges), default=0)
        prob, names = encode_edges(n_points, edges, horizon=horizon, track=track)
    encode_seconds = time.perf_counter() - t0
    res = prob.solve(timeout_ms=timeout_ms, minimize_core=minimize_core)
    verdict = Z3Verdict(
        consistent=res.status is SmtStatus.SAT,
        seconds=res.seconds,
        build_seconds=encode_seconds + res.build_seconds,
        status=res.status,
    )
    if res.status is SmtStatus.UNSAT:
        labels: list[Hashable] = []
        for lab in res.core:
            if lab not in labels:
                labels.append(lab)
        verdict.core_labels = tuple(labels)
    elif res.status is SmtStatus.SAT:
        base = res[names[STN.ORIGIN]]
        verdict.values = {p: res[v] - base for p, v in names.items()}
    return verdict
