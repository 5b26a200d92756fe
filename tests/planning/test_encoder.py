"""The encoder: the terms a small problem produces, what explain mode tracks, the model read
back through the encoding."""

from __future__ import annotations

from smtplan.app.bench.planner import problem as simple_planner_problem
from smtplan.core.norms import NormMode
from smtplan.ddl.model import ConstraintSpec
from smtplan.encode.smt import SmtResult, SmtStatus
from smtplan.encode.terms import (
    FALSE,
    And,
    BoolVar,
    Implies,
    Or,
    Sub,
    eq,
    ge,
    le,
    lt,
)
from smtplan.planning.encoder import (
    GROUPS,
    MAKESPAN,
    Encoding,
    choice_var,
    encode,
    end_var,
    presence_var,
    relation_atoms,
    start_var,
)
from smtplan.planning.prune import prune
from smtplan.planning.unroll import ResolverKind, unroll
from tests.planning.tiny import NORM, goal, hall, problem

S, E, P = start_var, end_var, presence_var


def _enc(**kw: object) -> Encoding:
    return encode(prune(unroll(problem(goal(), **kw))))  # type: ignore[arg-type]


def test_the_terms_of_a_small_problem() -> None:
    enc = _enc()
    terms = set(enc.smt.assertions)
    # the requirement Place::Hall can only unify with the reading: it shares its points
    assert enc.alias == {3: 0} and enc.points(3) == (S(0), E(0))
    assert not enc.smt.has(S(3))
    # one resolver each: a node is justified exactly when present
    assert enc.choice == {(n, 0): P(n) for n in (1, 2, 3, 4)}
    expected = {
        le(0, S(2)),
        le(S(2), E(2)),
        le(E(2), 10000),
        # the reading: observed at 0, ongoing, lasting through the horizon
        And((ge(S(0), 0), le(S(0), 0), ge(E(0), 1000))),
        ge(E(0), 10000),
        # the expansions: present together, under the operators' constraints
        Implies(P(2), P(4)),
        Implies(P(4), P(2)),
        Implies(P(2), ge(Sub(S(2), E(4)), 1)),  # Before(req1,Head)
        Implies(P(2), And((ge(Sub(E(2), S(2)), 100), le(Sub(E(2), S(2)), 200)))),
        Implies(P(1), And((ge(Sub(S(1), S(0)), 1), ge(Sub(E(0), E(1)), 1)))),  # During
        # robot behaviours start at now or later; an inference holds now or earlier
        Implies(P(2), ge(S(2), 1000)),
        Implies(P(1), le(S(1), 1000)),
        # one value at a time on the robot
        Implies(And((P(2), P(4))), Or((le(E(2), S(4)), le(E(4), S(2))))),
        # the makespan: after every new behaviour
        ge(MAKESPAN, 1000),
        Implies(P(2), ge(Sub(MAKESPAN, E(2)), 0)),
        Implies(P(4), ge(Sub(MAKESPAN, E(4)), 0)),
    }
    assert expected <= terms
    assert enc.exclusive_pairs == [(2, 4, enc.exclusive_pairs[0][2])]
    assert enc.makespan == MAKESPAN and enc.smt.groups == GROUPS


def test_a_soft_norm_gets_a_violation_literal_that_an_overlap_forces() -> None:
    enc = _enc(norm=NORM, norms=NormMode.SOFT)
    # contexts: the reading, and the requirement that unifies with it (a copy, never counted)
    inst, copy = enc.norm_instances
    assert (inst.forbidden, inst.context, inst.weight) == (2, 0, 4) and copy.context == 3
    v = inst.violation
    assert v == BoolVar("v", (0,))
    overlap = And((P(2), lt(S(2), E(0)), lt(S(0), E(2))))
    assert Implies(overlap, v) in enc.smt.assertions
    # the hard norm forbids the overlap instead
    hard = _enc(norm=NORM)
    assert all(i.violation is None and i.weight is None for i in hard.norm_instances)


def test_explain_mode_tracks_each_reason_once_and_never_the_structure() -> None:
    xenc = encode(unroll(problem(goal())), explain=True)
    labels = {str(w) for w in xenc.smt._tracks.values()}
    assert {
        "the horizon (10000 ms)",
        "robot behaviours cannot start before now (1000)",
        "Before(req1,Head) in operator Robot::Greet (tiny.ddl:8)",
        "one value at a time on Robot",
    } <= labels
    assert not any("structure" in label for label in labels)
    # no aliases and a choice literal per resolver, so cores can name every decision
    assert xenc.alias == {} and xenc.choice[(3, 0)] == choice_var(3, 0)


def test_relation_atoms_write_the_relation_table_on_two_intervals() -> None:
    a, b = (S(1), E(1)), (S(2), E(2))
    spec = ConstraintSpec("Before", ((5, None),), ())
    assert relation_atoms(spec, a, b, 100) == [ge(Sub(S(2), E(1)), 5)]
    release = ConstraintSpec("Release", ((10, 20),), ())
    assert relation_atoms(release, a, None, 100) == [ge(S(1), 10), le(S(1), 20)]


def test_a_model_is_read_back_through_the_encoding() -> None:
    enc = _enc()
    values = {P(1): False, P(2): True, P(3): False, P(4): True, S(0): 0, E(0): 10000}
    values.update({S(2): 1600, E(2): 1700, S(4): 1000, E(4): 1500})
    m = enc.model(SmtResult(SmtStatus.SAT, dict(values), has_model=True))
    assert [m.present(n) for n in range(5)] == [True, False, True, False, True]
    assert m.chosen(2) == 0 and m.chosen(1) is None
    assert (m.s(2), m.e(2), m.s(3), m.e(3)) == (1600, 1700, 0, 10000)  # 3 is an alias of 0
    assert m.true(P(4)) and not m.true(None)
    assert enc.p(0) is not FALSE  # an existing activity is always there


def test_an_expected_end_is_the_end_the_plan_assumes() -> None:
    # the reading is predicted to end at 5000: it lasts exactly until then (it was only a lower
    # bound, and a plan cut off by the time limit kept whatever end the solver had picked)
    enc = encode(prune(unroll(problem(goal(), existing=(hall(expected_end=5000),)))))
    for late in (le(5001, E(0)), le(E(0), 4999)):
        enc.smt.add(late)
        assert enc.smt.solve(optimize=False).status is SmtStatus.UNSAT
        enc = encode(prune(unroll(problem(goal(), existing=(hall(expected_end=5000),)))))
    assert enc.smt.solve(optimize=False).status is SmtStatus.SAT


def test_a_choice_implies_its_node_and_a_unification_its_target_at_the_same_times() -> None:
    # testSimplePlanner with three robots: each Localization may unify with an earlier one
    enc = encode(prune(unroll(simple_planner_problem(3))))
    terms = set(enc.smt.assertions)
    unifications = 0
    for (nid, k), lit in enc.choice.items():
        if lit == P(nid):
            continue  # the node's one way: its presence is its choice
        res = enc.graph.node(nid).resolvers[k]
        if res.kind is not ResolverKind.UNIFY:
            assert Implies(lit, P(nid)) in terms
            continue
        t = res.target
        assert t is not None
        unifications += 1
        # one assertion: the choice brings the node and its target, with the same points
        same = (eq(S(nid), S(t)), eq(E(nid), E(t))) if enc.alias.get(nid) != t else ()
        assert Implies(lit, And((P(nid), enc.p(t), *same))) in terms
        assert Implies(lit, P(nid)) not in terms
    assert unifications >= 3
