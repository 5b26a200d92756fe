"""Dispatching: due steps start in network order, with their timeouts; stale plans are seen."""

from __future__ import annotations

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.execution.dispatch import Agenda, Dispatcher, ExecNetwork
from smtplan.execution.events import EventLog
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.records import History, RecordStatus
from smtplan.planning.plan import Plan, PlanActivity, PlanConstraint, PlanStatus
from smtplan.planning.problem import Origin
from smtplan.temporal.stn import STN, add_interval
from tests.execution.parts import record

S = RecordStatus
BEEP, HUM = ActivityRef("R", "Beep"), ActivityRef("R", "Hum")


def _plan(deadline: int | None = None) -> Plan:
    """Beep (#1) from 1 s for 1 to 5 s, then Hum (#2) after it (starting by ``deadline``)."""
    stn = STN(horizon=100_000)
    a, b = add_interval(stn, "a1"), add_interval(stn, "a2")
    stn.add_constraint(stn.ORIGIN, a.start, 1000, None, "release")
    stn.add_constraint(a.start, a.end, 1000, 5000, "duration")
    stn.add_constraint(a.end, b.start, 0, None, "Hum after Beep")
    if deadline is not None:
        stn.add_constraint(stn.ORIGIN, b.start, None, deadline, "deadline")
    acts = tuple(
        PlanActivity(i, ref, Role.ACTUATOR, Origin.PLANNED, (1000, None), (2000, None), new=True)
        for i, ref in ((1, BEEP), (2, HUM))
    )
    duration = PlanConstraint(
        ConstraintSpec("Duration", ((1000, 5000),), ()), 1, None, Why("d", "")
    )
    return Plan(
        PlanStatus.PLAN,
        0,
        100_000,
        NormMode.HARD,
        acts,
        (duration,),
        network=stn,
        intervals={1: a, 2: b},
    )


def _dispatcher(plan: Plan) -> tuple[Dispatcher, Agenda, BuiltinExecutor, EventLog]:
    agenda, history, log = Agenda(), History(), EventLog()
    executor = BuiltinExecutor(targets={BEEP: (1.5, 2.0)})
    steps = [record(a.id, str(a.ref), S.PLANNED, a.start, a.end) for a in plan.activities]
    agenda.adopt(plan, steps)
    return Dispatcher(agenda, history, executor, log, 60_000), agenda, executor, log


def test_due_steps_start_once_their_predecessors_are_done() -> None:
    d, agenda, executor, log = _dispatcher(_plan())
    assert not d.dispatch(0) and not agenda.running  # not before its earliest start
    d.dispatch(1000)
    (msg,) = agenda.running.values()
    assert (msg.activity_id, msg.time, msg.timeout_ms, msg.min_duration_ms, msg.target) == (
        1,
        1000,
        5000,  # the declared Duration's upper bound
        1000,
        (1.5, 2.0),
    )
    rec = d.history[1]
    assert rec.status is S.RUNNING and rec.start == (1000, 1000) and 1 not in agenda.pending
    assert executor.log == [(1000, "dispatch", 1)]
    assert log.of_type("dispatch") == [
        {"t": 1000, "type": "dispatch", "activity": "R::Beep", "id": 1, "timeout_ms": 5000,
         "target": [1.5, 2.0]}
    ]  # fmt: skip
    d.dispatch(3000)  # Hum waits for Beep, which is still running
    assert list(agenda.running) == [1] and d.dispatched == ["R::Beep"]
    del agenda.running[1]
    assert agenda.network is not None and agenda.network.fix(1, "end", 3000)
    d.dispatch(3000)
    assert list(agenda.running) == [2] and agenda.running[2].timeout_ms == 60_000
    assert d.dispatched == ["R::Beep", "R::Hum"]


def test_a_step_that_can_no_longer_start_in_time_makes_the_plan_stale() -> None:
    d, _, _, _ = _dispatcher(_plan(deadline=4000))
    d.dispatch(1000)
    assert d.stale(4000) is None
    stale = d.stale(4001)
    assert stale is not None and stale.id == 2


def test_without_a_plan_nothing_is_dispatched() -> None:
    plan = _plan()
    d, agenda, _, _ = _dispatcher(plan)
    agenda.drop(plan)
    assert not d.dispatch(1000) and d.stale(1000) is None and agenda.pending == {}


def test_the_followed_network_is_a_copy() -> None:
    plan = _plan()
    net = ExecNetwork(plan)
    assert net.start_bounds(2) == (2000, 100_000) and net.duration(1) == (1000, 5000)
    assert net.must_precede(1, 2) and not net.must_precede(2, 1)
    assert net.fix(1, "start", 1500) and net.start_bounds(1) == (1500, 1500)
    assert not net.fix(1, "end", 1600)  # shorter than its duration: refused
    assert plan.network.bounds(plan.intervals[1].start) == (1000, 99_000)
    # activities the network does not know are unconstrained
    assert net.start_bounds(9) == (0, None) and net.fix(9, "start", 5)
