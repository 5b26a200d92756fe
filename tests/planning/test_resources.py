"""Reusable resources: no schedule of a plan exceeds a capacity (checked against every set of
users on an independent network), and behaviours already running hold what they use."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.ddl import parse_domain
from smtplan.planning.problem import Existing, Goal, Origin, Problem, Status
from smtplan.planning.solve import plan
from tests.planning.helpers import constraint, ids, plan_text
from tests.planning.oracle import peaks


def _domain(durations: list[int], amounts: list[int], capacity: int) -> str:
    lines = ["(Domain Power)", f"(Resource power {capacity})"]
    for i, (d, a) in enumerate(zip(durations, amounts, strict=True)):
        lines.append(f"(Actuator A{i})")
        lines.append(
            f"(Operator (Head A{i}::a) (RequiredResource power({a})) "
            f"(Constraint Duration[{d},{d}](Head)))"
        )
    return "\n".join(lines)


def _goals(n: int) -> str:
    return "".join(f'[[goal]]\nactivity = "A{i}::a"\n' for i in range(n))


def test_five_users_of_a_capacity_of_two_never_run_three_at_once(tmp_path: Path) -> None:
    # the makespan step took a new model and never checked it for peaks of three users: A0, A1
    # and A3 were left unordered, all able to start at 0
    (tmp_path / "d.ddl").write_text(_domain([100] * 5, [1] * 5, 2), encoding="utf-8")
    p = plan_text(tmp_path, 'domain = "d.ddl"\nhorizon = 1000\n' + _goals(5), 0)
    assert p.status == "plan" and p.optimal
    dom = parse_domain(_domain([100] * 5, [1] * 5, 2))
    assert peaks(p, dom) == []
    # the earliest end: three rounds of two
    assert max(a.end[0] or 0 for a in p.activities) == 300


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    spec=st.lists(st.tuples(st.integers(1, 4), st.integers(1, 3)), min_size=2, max_size=5),
    capacity=st.integers(1, 4),
    slack=st.integers(0, 3),
)
def test_no_schedule_of_a_plan_exceeds_a_capacity(
    tmp_path: Path, spec: list[tuple[int, int]], capacity: int, slack: int
) -> None:
    durations = [100 * d for d, _ in spec]
    amounts = [a for _, a in spec]
    text = _domain(durations, amounts, capacity)
    (tmp_path / "d.ddl").write_text(text, encoding="utf-8")
    horizon = max(durations) * (1 + slack)
    p = plan_text(tmp_path, f'domain = "d.ddl"\nhorizon = {horizon}\n' + _goals(len(spec)), 0)
    dom = parse_domain(text)
    assert peaks(p, dom) == []
    planned = {a.ref.variable for a in p.activities if a.new}
    for i, a in enumerate(amounts):
        if a > capacity:  # can never be applied
            assert f"A{i}" not in planned
    assert {u.goal for u in p.unplanned} | {f"{v}::a" for v in planned} == {
        f"A{i}::a" for i in range(len(spec))
    }


def test_a_running_behaviour_holds_its_resource() -> None:
    # two Arms(1) users ran at once: a running behaviour's use was not counted when replanning
    dom = parse_domain(_domain([2000, 2000], [1, 1], 1), "d.ddl")
    running = Existing(
        7,
        ActivityRef("A0", "a"),
        Status.RUNNING,
        Origin.PLANNED,
        start=(1000, 1000),
        end=(3001, 4000),
        operator=0,
    )
    goal = Goal("g", ActivityRef("A1", "a"), Why("goal", "goal A1::a"))
    p = plan(Problem(dom, now=3000, horizon=100000, existing=(running,), goals=(goal,)))
    (a1,) = ids(p, "A1::a")
    assert p.activity(a1).start[0] >= 3001
    assert constraint(p, "BeforeOrMeets", 7, a1)
    assert peaks(p, dom) == []


def test_a_pair_of_users_of_two_resources_is_separated_once_and_once_per_resource_in_explain() -> (
    None
):
    # each LaserScanner1::On() uses power (5 of 5) and serialport (1 of 1): every pair of them
    # conflicts on both
    from smtplan.app.bench.planner import problem
    from smtplan.planning.encoder import encode
    from smtplan.planning.prune import prune
    from smtplan.planning.unroll import unroll

    graph = prune(unroll(problem(4)))
    plain, explained = encode(graph), encode(graph, explain=True)
    pairs = [(a, b) for a, b, _ in plain.resource_pairs]
    resources = {why.text for _, _, why in plain.resource_pairs}
    assert resources == {
        "resource power has capacity 5",
        "resource serialport has capacity 1",
    }
    assert len(pairs) == 2 * len(set(pairs)) == 12
    for a, b in set(pairs):
        sep = f"(or (<= e{a} s{b}) (<= e{b} s{a}))"
        assert plain.smt.text().count(sep) == 1
        assert explained.smt.text().count(sep) == 2  # one tracked assertion per resource
