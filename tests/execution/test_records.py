"""The history of records: ids, the value index, freezing; the states' meaning."""

from __future__ import annotations

from smtplan.core.refs import ActivityRef
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.execution.records import History, RecordStatus
from smtplan.planning.problem import ExistingConstraint, Status
from tests.execution.parts import record

S = RecordStatus


def _constraint(frm: int, to: int | None) -> ExistingConstraint:
    return ExistingConstraint(ConstraintSpec("Before", (), ()), frm, to, Why("domain", "t"))


def test_ids_after_a_record_are_fresh() -> None:
    h = History()
    h.add(record(4, "S::a", S.OBSERVED, (0, 0)))
    assert h.new_id() == 5 and h.new_id() == 6
    h.reserve(9)
    assert h.new_id() == 10
    assert 4 in h and 5 not in h and h.get(5) is None and h[4].label == "S::a"


def test_records_of_a_value_in_the_order_added() -> None:
    h = History()
    for rid, ref in enumerate(["S::a", "S::b", "S::a"]):
        h.add(record(rid, ref, S.OBSERVED, (rid, rid)))
    h.add(record(0, "S::a", S.OBSERVED, (0, 0), end=(1, 1)))  # replaced, not added twice
    assert [r.id for r in h.of_ref(ActivityRef("S", "a"))] == [0, 2]
    assert h[0].end == (1, 1) and h.unfrozen() == [0, 1, 2]


def test_freezing_drops_the_constraints_on_what_it_freezes() -> None:
    h = History()
    for rid in range(3):
        h.add(record(rid, "S::a", S.OBSERVED, (rid, rid)))
    h.constraints += [_constraint(0, 1), _constraint(1, 2), _constraint(2, None)]
    h.freeze([])
    assert len(h.constraints) == 3
    h.freeze([1])
    assert h.unfrozen() == [0, 2] and len(h.records) == 3
    assert [(c.frm, c.to) for c in h.constraints] == [(2, None)]


def test_what_each_state_means() -> None:
    held = {s for s in S if s.held}
    assert held == {S.OBSERVED, S.INFERRED, S.RUNNING, S.FINISHED}
    assert {s for s in S if s.existing} == {S.OBSERVED, S.INFERRED}
    assert [s.problem_status() for s in sorted(held)] == [
        Status.FINISHED,
        Status.INFERRED,
        Status.OBSERVED,
        Status.RUNNING,
    ]


def test_goal_keys_put_the_first_goal_first() -> None:
    rec = record(1, "R::Beep", S.PLANNED, (0, 0), goal="g1", goals=("g0", "g1"))
    assert rec.goal_keys() == ["g0", "g1"]
    rec.goal = "g2"
    assert rec.goal_keys() == ["g2", "g0", "g1"]
