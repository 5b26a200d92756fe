"""Building the chosen network from a model made by hand: ids, links, the model's orders
posted as constraints, exact bounds, the violation records, inconsistent facts."""

from __future__ import annotations

import pytest

from smtplan.core.norms import NormMode
from smtplan.encode.smt import SmtResult, SmtStatus
from smtplan.encode.terms import IntVar
from smtplan.planning.build import Builder, build, makespan
from smtplan.planning.encoder import Encoding, Model, encode, end_var, presence_var, start_var
from smtplan.planning.problem import Origin
from smtplan.planning.prune import prune
from smtplan.planning.unroll import unroll
from smtplan.planning.violations import Violation, ViolationKind
from smtplan.temporal.stn import NegativeCycleError
from tests.planning.tiny import NORM, goal, hall, problem

S, E, P = start_var, end_var, presence_var


def _model(enc: Encoding, **times: tuple[int, int]) -> Model:
    """A model with the hypothesis out, the greeting and its walk in, at the given times."""
    values: dict[IntVar | object, int | bool] = {P(1): False, P(2): True, P(3): False, P(4): True}
    spans = {"hall": (0, 10000), "greet": (1600, 1700), "walk": (1000, 1500), **times}
    for nid, name in ((0, "hall"), (2, "greet"), (4, "walk")):
        values[S(nid)], values[E(nid)] = spans[name]
    return enc.model(SmtResult(SmtStatus.SAT, values, has_model=True))  # type: ignore[arg-type]


def _enc(**kw: object) -> Encoding:
    return encode(prune(unroll(problem(goal(), **kw))))  # type: ignore[arg-type]


def test_the_network_of_a_model() -> None:
    enc = _enc()
    built = build(enc.graph, _model(enc))
    acts = {a.id: a for a in built.activities}
    # the reading keeps its id; new activities are numbered after it, in node order
    assert built.ids == {0: 0, 2: 1, 4: 2}
    hall_, greet, walk = acts[0], acts[1], acts[2]
    assert (str(greet.ref), greet.origin, greet.new) == ("Robot::Greet", Origin.GOAL, True)
    assert greet.goal == "g0" and greet.links == (("req1", 2),)
    assert (str(walk.ref), walk.origin, walk.goal) == ("Robot::Walk", Origin.PLANNED, "g0")
    assert not hall_.new and hall_.end == (10000, 10000)  # lasts through the horizon
    # exact bounds: the walk starts at now, lasts 500 at least, the greeting follows
    assert walk.start == (1000, 9399) and walk.end == (1500, 9899)
    assert greet.start == (1501, 9900) and greet.end == (1601, 10000)
    types = {(c.spec.type, c.frm, c.to) for c in built.constraints}
    assert ("Before", 2, 1) in types  # Before(req1,Head) of the operator
    assert ("BeforeOrMeets", 2, 1) in types  # the model's order on the robot's timeline
    assert built.violations == () and built.retracted == () and built.moot == ()
    assert makespan(built) == 1601


def test_the_models_order_decides_the_posted_order() -> None:
    # the walk after the greeting is not what the operator allows: the network says so
    enc = _enc()
    with pytest.raises(NegativeCycleError):
        build(enc.graph, _model(enc, greet=(1000, 1100), walk=(1200, 1700)))


def test_a_broken_soft_norm_is_one_violation_record_on_the_earliest_schedule() -> None:
    enc = _enc(norm=NORM, norms=NormMode.SOFT)
    m = _model(enc)
    inst = next(i for i in enc.norm_instances if i.context == 0)
    assert inst.violation is not None
    m.res.values[inst.violation] = True
    built = build(enc.graph, m)
    assert built.violations == (
        Violation(
            "NoGreetInHall",
            NormMode.SOFT,
            4,
            1501,
            1601,
            (1, 0),
            ("Robot::Greet", "Place::Hall"),
            ViolationKind.FORBIDDEN,
        ),
    )
    assert built.violations[0].duration_ms == 100


def test_facts_that_contradict_each_other_make_no_network() -> None:
    p = problem(existing=(hall(start=(3000, 3000), end=(2000, 2000), ongoing=False),))
    enc = encode(prune(unroll(p)))
    with pytest.raises(NegativeCycleError):
        build(enc.graph, enc.model(SmtResult(SmtStatus.SAT, {}, has_model=True)))


def test_the_builder_builds_each_model_once() -> None:
    enc = _enc()
    builder = Builder(enc.graph)
    m = _model(enc)
    first = builder.build(m)
    assert builder.build(Model(enc, m.res)) is first  # the same answer
    assert builder.makespan(m) == 1601
    assert builder.build(_model(enc, greet=(1700, 1800))) is not first
