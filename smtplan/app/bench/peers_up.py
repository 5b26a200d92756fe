"""The unified-planning side of the peers benchmark (:mod:`smtplan.app.bench.peers`).

It runs in an interpreter that has unified-planning, up-aries and up-tamer but maybe not
smtplan, started by its path: only the standard library is imported at module level, and UP
inside the functions.  A *situation* (plain JSON, written by the peers benchmark from the
generator's :class:`~smtplan.app.hospitals.Description`) says everything: the rooms, robots and
children, who sleeps, the skipping child, the children to welcome, and the durations and the
cost of displaying that smtplan's domain states.

    python smtplan/app/bench/peers_up.py SITUATION.json ENGINE [--repeats N] [--limit-s S]
                                         [--warm-s S | --no-warm]

Both sides time their solves with :func:`smtplan.app.bench.timing.solve_times` (the module is
standard library only, and imported from this file's directory where smtplan is not installed).
Prints the result as one JSON line and exits 0; a situation it cannot read (``PATH:LINE:COL``
for bad JSON), one that lacks what the problem needs, or a planner unified-planning does not
have ends it with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path
from typing import Any

try:
    from smtplan.app.bench.timing import WARM_S, solve_times
except ModuleNotFoundError:  # run by its path without smtplan: its directory is on the path
    from timing import WARM_S, solve_times  # type: ignore[no-redef,import-not-found]

__all__ = ["SituationError", "build_problem", "worker"]


class SituationError(Exception):
    """A situation the worker cannot solve: not the data the problem needs, or a planner
    unified-planning does not have."""


def build_problem(situation: dict[str, Any], costs: bool) -> tuple[Any, dict[str, Any]]:
    """The UP temporal problem of a situation (see the module docstring).

    ``situation`` holds ``description`` (:meth:`smtplan.app.hospitals.Description.to_dict`),
    ``skipping`` (the child in its bedroom), ``in_school`` (the children to welcome),
    ``durations`` (``move``, ``tell`` and ``welcome``: ``[min, max]`` in ms) and
    ``display_cost``.  Returns the problem and its actions by name.
    """
    from unified_planning.shortcuts import (
        BoolType,
        ClosedTimeInterval,
        DurativeAction,
        EndTiming,
        Fluent,
        MinimizeActionCosts,
        Not,
        Object,
        Problem,
        StartTiming,
        UserType,
    )

    desc = situation["description"]
    durations = situation["durations"]
    robot_t, place_t, child_t = UserType("Robot"), UserType("Place"), UserType("Child")
    robot_at = Fluent("robot_at", BoolType(), r=robot_t, p=place_t)
    free_int = Fluent("free_int", BoolType(), r=robot_t)
    free_mov = Fluent("free_mov", BoolType(), r=robot_t)
    asleep = Fluent("asleep", BoolType(), p=place_t)
    in_bedroom = Fluent("in_bedroom", BoolType(), c=child_t, p=place_t)
    in_school = Fluent("in_school", BoolType(), c=child_t)
    told = Fluent("told", BoolType(), c=child_t)
    welcomed = Fluent("welcomed", BoolType(), c=child_t)

    move = DurativeAction("move", r=robot_t, to=place_t)
    r, to = move.parameters
    move.set_closed_duration_interval(*durations["move"])
    move.add_condition(StartTiming(), free_mov(r))
    move.add_effect(StartTiming(), free_mov(r), False)
    move.add_effect(EndTiming(), free_mov(r), True)
    move.add_effect(EndTiming(), robot_at(r, to), True)

    def tell(name: str, quiet: bool) -> Any:
        act = DurativeAction(name, r=robot_t, c=child_t, p=place_t)
        ar, ac, ap = act.parameters
        act.set_closed_duration_interval(*durations["tell"])
        act.add_condition(StartTiming(), robot_at(ar, ap))
        act.add_condition(StartTiming(), in_bedroom(ac, ap))
        act.add_condition(StartTiming(), free_int(ar))
        if quiet:
            # the norm: no sound in a room while its roommate sleeps
            act.add_condition(ClosedTimeInterval(StartTiming(), EndTiming()), Not(asleep(ap)))
        act.add_effect(StartTiming(), free_int(ar), False)
        act.add_effect(EndTiming(), free_int(ar), True)
        act.add_effect(EndTiming(), told(ac), True)
        return act

    say = tell("say_follow_me", quiet=True)
    display = tell("display_follow_me", quiet=False)
    welcome = DurativeAction("welcome", r=robot_t, c=child_t)
    wr, wc = welcome.parameters
    welcome.set_closed_duration_interval(*durations["welcome"])
    welcome.add_condition(StartTiming(), in_school(wc))
    welcome.add_condition(StartTiming(), free_int(wr))
    welcome.add_effect(StartTiming(), free_int(wr), False)
    welcome.add_effect(EndTiming(), free_int(wr), True)
    welcome.add_effect(EndTiming(), welcomed(wc), True)

    pb = Problem(situation.get("name", "hospital"))
    for f in (robot_at, free_int, free_mov, asleep, in_bedroom, in_school, told, welcomed):
        pb.add_fluent(f, default_initial_value=False)
    actions = {"move": move, "say_follow_me": say, "display_follow_me": display}
    if situation["in_school"]:
        actions["welcome"] = welcome
    for act in actions.values():
        pb.add_action(act)
    robots = [Object(f"robot{b}", robot_t) for b in range(1, desc["robots"] + 1)]
    corridor = Object("corridor", place_t)
    rooms = {r: Object(f"room{r}", place_t) for r in range(1, desc["rooms"] + 1)}
    children = {c["index"]: Object(f"child{c['index']}", child_t) for c in desc["children"]}
    pb.add_objects([*robots, corridor, *rooms.values(), *children.values()])
    for rob in robots:
        pb.set_initial_value(robot_at(rob, corridor), True)
        pb.set_initial_value(free_int(rob), True)
        pb.set_initial_value(free_mov(rob), True)
    for room in desc["sleeping"]:
        pb.set_initial_value(asleep(rooms[room]), True)
    k = situation["skipping"]
    bedroom = {c["index"]: c["bedroom"] for c in desc["children"]}
    pb.set_initial_value(in_bedroom(children[k], rooms[bedroom[k]]), True)
    pb.add_goal(told(children[k]))
    for j in situation["in_school"]:
        pb.set_initial_value(in_school(children[j]), True)
        pb.add_goal(welcomed(children[j]))
    if costs:
        from unified_planning.shortcuts import Int

        pb.add_quality_metric(
            MinimizeActionCosts(
                {
                    a: Int(situation["display_cost"] if n == "display_follow_me" else 0)
                    for n, a in actions.items()
                }
            )
        )
    return pb, actions


def _plan_info(plan: Any, situation: dict[str, Any]) -> dict[str, Any]:
    """The actions of a UP plan, the interaction chosen for the skipping child, the norm."""
    if plan is None:
        return {"actions": [], "behaviour": None, "norm_ok": None, "signature": None}
    items = []
    for start, ai, dur in plan.timed_actions:
        args = ",".join(str(p) for p in ai.actual_parameters)
        items.append((float(start), f"{ai.action.name}({args})", float(dur)))
    items.sort()
    k = situation["skipping"]
    desc = situation["description"]
    behaviour, norm_ok = None, True
    for _, name, _ in items:
        if name.startswith(("say_follow_me(", "display_follow_me(")) and f",child{k}," in name:
            behaviour = name.split("(")[0]
        if name.startswith("say_follow_me("):
            room = int(name.rstrip(")").split(",")[-1].removeprefix("room"))
            if room in desc["sleeping"]:
                norm_ok = False
    return {
        "actions": [f"{s:g}: {n} [{d:g}]" for s, n, d in items],
        "behaviour": behaviour,
        "norm_ok": norm_ok,
        "signature": json.dumps(items),
    }


def worker(
    situation: dict[str, Any],
    engine: str,
    repeats: int,
    limit_s: float,
    warm_s: float | None = WARM_S,
) -> dict[str, Any]:
    """Import UP, build the problem and solve it ``repeats`` times with ``engine``, after
    warm-up solves (:func:`~smtplan.app.bench.timing.solve_times`)."""
    import warnings

    warnings.filterwarnings("ignore")
    t0 = time.perf_counter()
    import unified_planning.shortcuts as up
    from unified_planning.engines import PlanGenerationResultStatus as St

    import_s = time.perf_counter() - t0
    env = up.get_environment()
    env.credits_stream = None
    factory = env.factory
    planners = [n for n in factory.engines if factory.engine(n).is_oneshot_planner()]
    if engine not in planners:
        raise SituationError(
            f"unified-planning has no planner {engine!r} (it has: {', '.join(planners)})"
        )
    from importlib.metadata import version

    versions = {p: version(p) for p in ("unified-planning", "up-aries", "up-tamer")}
    t1 = time.perf_counter()
    try:
        pb, _ = build_problem(situation, costs=True)
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        raise SituationError(f"the situation lacks what the problem needs: {exc!r}") from exc
    with up.OneshotPlanner(name=engine) as planner:
        costs = planner.supports(pb.kind)
    if not costs:
        pb, _ = build_problem(situation, costs=False)
    build_s = time.perf_counter() - t1
    runs: list[dict[str, Any]] = []

    def solve() -> tuple[float, bool]:
        with up.OneshotPlanner(name=engine) as planner:
            t2 = time.perf_counter()
            res = planner.solve(pb, timeout=limit_s)
            took = time.perf_counter() - t2
        info = _plan_info(res.plan, situation)
        info["status"] = res.status.name
        if res.plan is not None:
            with up.PlanValidator(problem_kind=pb.kind) as val:
                info["valid"] = val.validate(pb, res.plan).status.name == "VALID"
        else:
            info["valid"] = None
        runs.append(info)
        return took, res.status in (St.SOLVED_SATISFICING, St.SOLVED_OPTIMALLY)

    solves, warmed = solve_times(solve, repeats, limit_s, warm_s)
    return {
        "engine": engine,
        "versions": versions,
        "python": platform.python_version(),
        "import_s": import_s,
        "build_s": build_s,
        "costs": costs,
        "solve_s": solves,
        "warm_solves": warmed,
        "runs": runs,
    }


def main(argv: list[str] | None = None) -> int:
    """Solve one situation with one engine and print the result as one JSON line."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("situation", type=Path, help="the situation's JSON (peers.situation)")
    ap.add_argument("engine", help="a unified-planning engine: aries or tamer")
    ap.add_argument("--repeats", type=int, default=5, help="solves in this process")
    ap.add_argument("--limit-s", type=float, default=30.0, help="time limit per solve")
    warm = ap.add_mutually_exclusive_group()
    warm.add_argument(
        "--warm-s", type=float, default=WARM_S, help="seconds of untimed solving before them"
    )
    warm.add_argument("--no-warm", action="store_true", help="no untimed solve (a whole process)")
    args = ap.parse_args(argv)
    try:
        situation = json.loads(args.situation.read_text())
        if not isinstance(situation, dict):
            raise SituationError("a situation is a JSON object")
        warm_s = None if args.no_warm else args.warm_s
        result = worker(situation, args.engine, args.repeats, args.limit_s, warm_s)
    except json.JSONDecodeError as exc:
        print(f"{args.situation}:{exc.lineno}:{exc.colno}: {exc.msg}", file=sys.stderr)
        return 2
    except (OSError, UnicodeDecodeError, SituationError) as exc:
        print(f"{args.situation}: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    # run by its path: its folder (the benchmarks' modules) is no place to import from
    here = Path(__file__).resolve().parent
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != here]
    sys.exit(main())
