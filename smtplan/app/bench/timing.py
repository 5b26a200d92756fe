"""How the benchmarks time repeated solves: untimed warm-up solves first, then the timed ones.

Standard library only: the unified-planning side of the peers benchmark
(:mod:`smtplan.app.bench.peers_up`) imports it in an interpreter that may not have smtplan.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["WARM_S", "solve_times"]

#: seconds of untimed solving (at least one solve) before a side's timed solves.  A process's
#: first solves are slower (imports, caches, the first Z3 contexts in fresh memory), and so are
#: its first after it waited: on the 2-core machine of the README, trial 2's solve took 9-10 ms
#: for about ten solves after a 2 s wait, against 5-6 ms: a single warm-up solve left that in
#: a median of five (smtplan's side of a round, timed right after the UP workers, took 7-10 ms).
WARM_S = 0.3


def solve_times(
    solve: Callable[[], tuple[float, bool]],
    repeats: int,
    limit_s: float,
    warm_s: float | None = WARM_S,
) -> tuple[list[float], int]:
    """Time ``repeats`` calls of ``solve`` (which returns its own solving time in seconds and
    whether it solved) after untimed ones that together solved for ``warm_s`` s or more (at
    least one; None: none), or for ``limit_s`` if that is less.

    Stops early when a solve fails, or when the first solve and the timed ones together exceed
    ``limit_s`` (a slow problem; the warm-up beyond its first solve does not count, so that a
    limit below ``warm_s`` still leaves the timed solves).  Returns the timed solves (if none
    was timed, the last warm-up: a slow problem's one solve is all there is) and how many
    warm-up solves there were.
    """
    warm: list[float] = []
    timed: list[float] = []
    warmed = counted = 0.0  # the warm-up's solving; the first solve's and the timed ones'
    while len(timed) < repeats:
        warming = warm_s is not None and (not warm or warmed < min(warm_s, limit_s))
        took, ok = solve()
        if warming:
            warm.append(took)
            warmed += took
            if len(warm) == 1:  # the warm-up beyond its first solve is not counted
                counted += took
        else:
            timed.append(took)
            counted += took
        if not ok or counted > limit_s:
            break
    return (timed or warm[-1:]), len(warm)
