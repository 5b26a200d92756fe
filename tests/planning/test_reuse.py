"""A step that only the clock moved takes the last step's graph and encoding: exactly what a
fresh unroll, prune and encode would give, and the same plans in a run.

The oracle is the pipeline itself: wherever :func:`~smtplan.planning.reuse.moved` says a
problem is the last one at another moment, the moved graph and encoding must equal a fresh
one's, field by field and in the encoding's text; the moments tried sit on, just before and
just after every time of the scenarios (where a comparison with the moment flips).
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import fields, replace
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from smtplan.app.hospitals import generate, spec_for
from smtplan.core.norms import NormMode, NormWindow
from smtplan.encode.terms import BoolVar, IntVar, eq
from smtplan.planning.encoder import Encoding, encode
from smtplan.planning.entail import Lasting
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Problem
from smtplan.planning.prune import prune
from smtplan.planning.reuse import StepMemo, moved, times
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import Planner
from smtplan.planning.unroll import Graph, unroll
from smtplan.scenario.loader import load_scenario
from smtplan.scenario.model import Scenario
from tests.planning import tiny
from tests.planning.helpers import DOMAINS, SCENARIOS, TRIALS

CASES = [
    (TRIALS / "trial2.toml", DOMAINS / "hospital-norms.ddl"),
    (TRIALS / "trial1.toml", DOMAINS / "hospital.ddl"),
    (TRIALS / "screen_broken.toml", DOMAINS / "hospital-norms.ddl"),
    (TRIALS / "rounds.toml", None),
    (TRIALS / "office.toml", None),
    (SCENARIOS / "causal_planning.toml", None),
    (SCENARIOS / "proactive_offline.toml", None),
]


def _fresh(problem: Problem) -> tuple[Graph, Encoding]:
    graph = prune(unroll(problem))
    return graph, encode(graph, moment=True)


def _graph_fields(g: Graph) -> dict[str, object]:
    return {
        "problem": g.problem,
        "nodes": g.nodes,
        "by_existing": g.by_existing,
        "hypotheses": g.hypotheses,
        "goals": g.goals,
        "obligations": g.obligations,
        "goal_groups": g.goal_groups,
        "alive": g.alive,
        "dead": g.dead,
        "passive": g.passive,
    }


def _assert_same(got: tuple[Graph, Encoding], want: tuple[Graph, Encoding]) -> None:
    (g, e), (fg, fe) = got, want
    assert _graph_fields(g) == _graph_fields(fg)
    assert g.full is not None and fg.full is not None
    assert _graph_fields(g.full) == _graph_fields(fg.full)
    assert e.smt.text() == fe.smt.text()
    assert e.smt.variables == fe.smt.variables
    assert e.smt.assertions == fe.smt.assertions
    skip = {"graph", "smt", "_points"}
    for f in fields(Encoding):
        if f.name not in skip:
            assert getattr(e, f.name) == getattr(fe, f.name), f.name


def _moments(sc: Scenario, problem: Problem) -> list[int]:
    """Moments on, just before and just after every time of the problem (and of the
    scenario's readings), and a regular beat."""
    out = set(range(0, 60000, 2500))
    for t in times(problem):
        out.update((t - 1, t, t + 1))
    events = [r.time for s in sc.sensors for r in s.readings] + [g.at for g in sc.goals]
    events += [e.at for e in sc.norm_events]
    for at in events:
        out.update((at - 1, at, at + 1))
    return sorted(t for t in out if t >= 0)


@pytest.mark.parametrize("mode", [NormMode.HARD, NormMode.SOFT])
@pytest.mark.parametrize(("path", "domain"), CASES, ids=lambda c: getattr(c, "stem", None))
def test_a_moved_step_is_a_fresh_one(path: Path, domain: Path | None, mode: NormMode) -> None:
    _check_moves(load_scenario(path, domain=domain), mode)


#: both hospital norms switched off at 10 s and on again at 30 s
SCHEDULE = "".join(
    f'[[norms.schedule]]\nat = {at}\n{switch} = "{norm}"\n'
    for at, switch in ((10000, "disable"), (30000, "enable"))
    for norm in ("QuietNearSleepers", "WelcomeAtSchool")
)

#: trial 2 with both norms switched off from 10 s to 30 s (a prohibition's and an obligation's
#: windows: only an obligation's are compared with the moment)
SCHEDULED = f"""name = "trial 2, scheduled"
domain = "{DOMAINS / "hospital-norms.ddl"}"
horizon = 600000
end = 60000
{SCHEDULE}[[sensor]]
name = "ChildLocation"
readings = [[0, "Bedroom"], [20000, "Corridor"], [45000, "School"]]
[[sensor]]
name = "OtherChild"
readings = [[0, "Sleeping"], [25000, "None"]]
"""


@pytest.fixture(scope="module")
def other_scenarios(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Scenario]:
    tmp = tmp_path_factory.mktemp("moved")
    (tmp / "scheduled.toml").write_text(SCHEDULED, encoding="utf-8")
    _, hospital = generate(spec_for(4, 2)).write(tmp)
    return {
        "scheduled": load_scenario(tmp / "scheduled.toml"),
        "hospital": load_scenario(hospital),
    }


@pytest.mark.parametrize("mode", [NormMode.HARD, NormMode.SOFT])
@pytest.mark.parametrize("name", ["scheduled", "hospital"])
def test_a_moved_step_is_a_fresh_one_on_norm_windows_and_a_generated_hospital(
    other_scenarios: dict[str, Scenario], name: str, mode: NormMode
) -> None:
    _check_moves(other_scenarios[name], mode)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(0, 40000), min_size=2, max_size=8))
@example([10000, 9000]).via("a window that ends at the old moment, the clock going back")
@example([30000, 29999, 30001])
def test_any_order_of_moments_across_norm_windows_moves_only_when_fresh_agrees(
    moments: list[int],
) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scheduled.toml"
        path.write_text(SCHEDULED, encoding="utf-8")
        sc = load_scenario(path)
    _check_order(sc, moments)


def _check_moves(sc: Scenario, mode: NormMode) -> None:
    """Every moment the memo moves to is a fresh step (see the module docstring)."""
    moments = _moments(sc, problem_at(sc, 60000, norms=mode))
    memo = StepMemo()
    hits = misses = 0
    for t in moments:
        problem = problem_at(sc, t, norms=mode)
        fresh = _fresh(problem)
        got = memo.take(problem)
        if got is None:
            misses += 1
            memo.keep(problem, *fresh)
            continue
        hits += 1
        _assert_same(got, fresh)
    # most moments move the last step; every change of a reading (and the first) does not
    assert hits > misses >= 1 + len({r.time for s in sc.sensors for r in s.readings} - {0}) // 2


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 40000), min_size=2, max_size=8))
def test_any_order_of_moments_moves_only_when_fresh_agrees(moments: list[int]) -> None:
    _check_order(
        load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl"), moments
    )


def _check_order(sc: Scenario, moments: list[int]) -> None:
    memo = StepMemo()
    for t in moments:
        problem = problem_at(sc, t)
        fresh = _fresh(problem)
        got = memo.take(problem)
        if got is None:
            memo.keep(problem, *fresh)
        else:
            _assert_same(got, fresh)


def _json(p: Plan) -> str:
    j = p.to_json()
    j.pop("solve_seconds", None)
    j.pop("stats", None)
    return json.dumps(j, sort_keys=True)


@pytest.mark.parametrize(("path", "domain"), CASES[:4], ids=lambda c: getattr(c, "stem", None))
def test_a_run_plans_the_same_with_and_without_moving_steps(
    path: Path, domain: Path | None
) -> None:
    sc = load_scenario(path, domain=domain)
    problems = [problem_at(sc, t, norms=NormMode.SOFT) for t in range(1000, 40000, 350)]
    moving, plain = Planner(), Planner()
    plain._memo = None  # the kept solver and network part only
    try:
        assert [_json(moving(p)) for p in problems] == [_json(plain(p)) for p in problems]
        assert moving.reuse["steps_moved"] > len(problems) // 2
        assert moving.reuse["parsed"] == plain.reuse["parsed"]
    finally:
        moving.close()
        plain.close()


def test_contexts_found_to_last_are_stated_from_the_start_at_later_moments() -> None:
    # on the medication round the search found the round's context ending before now, model
    # after model (two more rounds of optimisation every step); moved steps state them at once
    sc = load_scenario(TRIALS / "rounds.toml")
    problems = [problem_at(sc, t) for t in range(2000, 4000, 50)]
    moving, plain = Planner(), Planner()
    plain._memo = None
    try:
        a = [moving(p) for p in problems]
        b = [plain(p) for p in problems]
        assert [_json(p) for p in a] == [_json(p) for p in b]
        checks = [p.stats["checks"] for p in a], [p.stats["checks"] for p in b]
        assert sum(checks[0][1:]) < sum(checks[1][1:]) - 2 * (len(problems) - 1)
        assert moving._memo is not None and moving._memo.lasting
    finally:
        moving.close()
        plain.close()


@pytest.mark.parametrize(
    ("latest", "found_at", "now", "target"),
    [
        (None, 1000, 1000, 1001),
        (None, 1000, 1500, 1501),
        (1200, 1000, 1500, 1200),
        (5000, 1000, 1500, 1501),
        (1000, 1000, 1000, 1000),
    ],
)
def test_the_end_a_context_found_to_last_must_reach(
    latest: int | None, found_at: int, now: int, target: int
) -> None:
    assert Lasting(0, BoolVar("p", (0,)), latest, found_at).target(now) == target


def test_a_context_found_to_last_says_nothing_about_earlier_moments() -> None:
    with pytest.raises(ValueError, match="a context found to last at 1000 says nothing at 999"):
        Lasting(0, BoolVar("p", (0,)), None, 1000).target(999)


# -- when a problem is the last one moved (a table of the cases) ------------------------------

BASE = tiny.problem(tiny.goal())  # now 1000; the hall reading from 0, ongoing, end >= 1000


def _at(p: Problem, now: int, **hall: object) -> Problem:
    """``p`` at ``now``, its reading's end lower bound at ``now`` unless given."""
    ex = tiny.hall(end=(now, None), **hall) if "end" not in hall else tiny.hall(**hall)
    return replace(p, now=now, existing=(ex,))


WINDOWED = replace(BASE, norm_windows=(NormWindow("N", 0, 1500),))


@pytest.mark.parametrize(
    ("last", "problem", "expected"),
    [
        (BASE, _at(BASE, 1000), True),  # the same moment
        (BASE, _at(BASE, 1400), True),  # the bound at now moves with it
        (BASE, _at(BASE, 600), True),  # backwards too
        (BASE, _at(BASE, 1400, end=(1000, None)), False),  # a bound that stayed at the old now
        (BASE, _at(BASE, 1400, ongoing=False), False),  # anything else changed
        (BASE, replace(_at(BASE, 1400), goals=()), False),
        (BASE, replace(_at(BASE, 1400), domain=tiny.domain()), False),  # another domain
        (_at(BASE, 1000, start=(0, 1200)), _at(BASE, 1100, start=(0, 1200)), True),
        (_at(BASE, 1000, start=(0, 1200)), _at(BASE, 1200, start=(0, 1200)), False),  # on it
        (_at(BASE, 1000, start=(0, 1200)), _at(BASE, 1300, start=(0, 1200)), False),  # past it
        (_at(BASE, 1300, start=(0, 1200)), _at(BASE, 1250, start=(0, 1200)), True),
        (_at(BASE, 1300, start=(0, 1200)), _at(BASE, 1200, start=(0, 1200)), False),
        (_at(BASE, 1000, expected_end=1500), _at(BASE, 1499, expected_end=1500), True),
        (_at(BASE, 1000, expected_end=1500), _at(BASE, 1500, expected_end=1500), False),
        (replace(WINDOWED, existing=_at(BASE, 1000).existing), _at(WINDOWED, 1499), True),
        (replace(WINDOWED, existing=_at(BASE, 1000).existing), _at(WINDOWED, 1500), False),
        (replace(BASE, existing=()), replace(BASE, now=5000, existing=()), True),
        # a window that ends at the old moment does not move with it (backwards it is open)
        (_at(WINDOWED, 1500), _at(WINDOWED, 1200), False),
        (_at(WINDOWED, 1500), _at(WINDOWED, 1600), False),
        (_at(WINDOWED, 1600), _at(WINDOWED, 1700), True),
    ],
)
def test_when_a_problem_is_the_last_one_moved(
    last: Problem, problem: Problem, expected: bool
) -> None:
    assert moved(last, problem) is expected
    if expected:  # and then the step is a fresh one
        memo = StepMemo()
        memo.keep(last, *_fresh(last))
        got = memo.take(problem)
        assert got is not None
        _assert_same(got, _fresh(problem))


def test_an_encoding_that_says_now_with_a_constant_is_not_kept() -> None:
    graph = prune(unroll(BASE))
    memo = StepMemo()
    memo.keep(BASE, graph, encode(graph))
    assert memo.take(_at(BASE, 1400)) is None
    with pytest.raises(ValueError, match="only a moment encoding can be moved"):
        encode(graph).at_moment(graph)


def test_replacing_an_assertion_leaves_the_problem_as_it_was() -> None:
    _, enc = _fresh(BASE)
    smt = enc.smt
    text, n = smt.text(), len(smt.assertions)
    assert enc.moment_index is not None
    other = smt.with_assertion(enc.moment_index, eq(IntVar("now"), 7))
    assert smt.text() == text
    assert other.text() == text.replace("(>= now 1000)", "(>= now 7)").replace(
        "(<= now 1000)", "(<= now 7)"
    )
    assert len(other.assertions) == n
    with pytest.raises(IndexError, match=f"no assertion {n}: the problem has {n}"):
        smt.with_assertion(n, eq(IntVar("now"), 7))
    with pytest.raises(ValueError, match="may not use variables the problem lacks"):
        smt.with_assertion(0, BoolVar("fresh"))
    assert smt.text() == text
