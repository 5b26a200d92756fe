"""Plan adoption: commitments, retractions, moot goals, steps with their first windows."""

from __future__ import annotations

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Role
from smtplan.core.why import Why
from smtplan.ddl.model import ConstraintSpec
from smtplan.execution.adoption import Adoption, alternatives
from smtplan.execution.dispatch import Agenda
from smtplan.execution.events import EventLog
from smtplan.execution.feedback import Outcomes
from smtplan.execution.records import (
    GoalRecord,
    GoalStatus,
    History,
    PlannedWindow,
    RecordStatus,
)
from smtplan.planning.plan import Plan, PlanActivity, PlanConstraint, PlanStatus, Unplanned
from smtplan.planning.problem import Goal, Origin
from tests.execution.parts import DOMAIN, record

S = RecordStatus
BEEP, HUM, CTX = ActivityRef("R", "Beep"), ActivityRef("R", "Hum"), ActivityRef("C", "c")


def _plan(now: int, *acts: PlanActivity, **kw) -> Plan:
    return Plan(kw.pop("status", PlanStatus.PLAN), now, 100_000, NormMode.HARD, acts, **kw)


def _step(aid: int, ref: ActivityRef, goal: str, start: int, end: tuple[int, int | None]):
    return PlanActivity(
        aid, ref, Role.ACTUATOR, Origin.PLANNED, (start, None), end, new=True, goal=goal
    )


class _Setup:
    def __init__(self) -> None:
        self.history, self.log, self.agenda = History(), EventLog(), Agenda()
        self.goals: dict[str, GoalRecord] = {}
        self.outcomes = Outcomes()
        self.adoption = Adoption(
            DOMAIN, self.history, self.goals, self.agenda, self.outcomes, self.log
        )


def test_a_new_inference_is_committed_with_its_goals_and_ties() -> None:
    s = _Setup()
    s.history.add(record(0, "S::b", S.OBSERVED, (0, 0), (0, None), ongoing=True))
    inf = PlanActivity(
        1, CTX, Role.CONTEXT, Origin.INFERRED, (1, 1), (2, None), new=True, operator=0,
        links=(("r1", 0),),
    )  # fmt: skip
    during = PlanConstraint(ConstraintSpec("During", (), ()), 1, 0, Why("domain", "op"))
    again = s.adoption.adopt(_plan(1000, inf, constraints=(during,)), 1000, quiet=True)
    assert again  # the goal it posted was not planned by this plan: plan again next tick
    rec = s.history[1]
    assert (rec.status, rec.origin, rec.created, rec.links) == (
        S.INFERRED,
        Origin.INFERRED,
        1000,
        (("r1", 0),),
    )
    (goal,) = s.goals.values()
    assert goal.goal.key == "1/r2" and goal.goal.ref == BEEP and goal.goal.parent == 1
    assert [a.ref for a in goal.goal.alternatives] == [HUM]
    assert [(c.frm, c.to, c.spec.type) for c in s.history.constraints] == [(1, 0, "During")]
    types = [e["type"] for e in s.log.events]
    assert types == ["inference", "goal", "plan"]
    # adopted again, nothing new: no second goal, and not quiet: no retry asked for
    assert not s.adoption.adopt(_plan(2000), 2000, quiet=False)
    assert len(s.goals) == 1


def test_steps_keep_their_first_window_across_replans() -> None:
    s = _Setup()
    s.adoption.adopt(_plan(1000, _step(5, BEEP, "g", 1000, (2000, 9000))), 1000, quiet=False)
    first = PlannedWindow(1000, 1000, 2000, 9000)
    assert s.agenda.pending[5].window == first and s.history.next_id == 6
    # a replan renumbers the step and moves it: it keeps its window; a new one gets its own
    s.adoption.adopt(
        _plan(
            3000,
            _step(7, BEEP, "g", 4000, (5000, 9000)),
            _step(8, BEEP, "h", 4000, (5000, None)),
        ),
        3000,
        quiet=False,
    )
    assert list(s.agenda.pending) == [7, 8]
    assert s.agenda.pending[7].window == first
    assert s.agenda.pending[8].window == PlannedWindow(3000, 4000, 5000, None)
    (_, plan) = s.log.events
    assert plan["activities"] == ["R::Beep#7", "R::Beep#8"] and plan["status"] == "plan"
    # after a plan that found none, a step starts a new window
    s.adoption.adopt(_plan(4000, status=PlanStatus.NO_PLAN, explanation=("x", "y")), 4000, False)
    assert s.agenda.pending == {} and s.agenda.network is None
    assert s.outcomes.explanations == ["x; y"]
    s.adoption.adopt(_plan(5000, _step(9, BEEP, "g", 6000, (7000, 9000))), 5000, quiet=False)
    assert s.agenda.pending[9].window == PlannedWindow(5000, 6000, 7000, 9000)


def test_retractions_and_moot_goals_drop_what_they_posted() -> None:
    s = _Setup()
    s.history.add(record(1, "C::c", S.INFERRED, (0, 0), (0, None)))
    for key, parent in (("1/r2", 1), ("x", None)):
        s.goals[key] = GoalRecord(Goal(key, BEEP, Why("goal", key), parent=parent))
    s.adoption.adopt(_plan(3000, retracted=(1,), moot=("x",)), 3000, quiet=False)
    assert s.history[1].status is S.RETRACTED and s.history[1].end == (3000, 3000)
    assert {k: g.status for k, g in s.goals.items()} == {
        "1/r2": GoalStatus.DROPPED,
        "x": GoalStatus.DROPPED,
    }
    drops = [e["reason"] for e in s.log.of_type("drop")]
    assert drops == [
        "its context C::c was retracted",
        "its context ended before it started (moot)",
    ]


def test_unplanned_goals_are_logged_when_their_reason_changes() -> None:
    s = _Setup()
    s.goals["g"] = GoalRecord(Goal("g", BEEP, Why("goal", "g")))
    blocked = Unplanned("R::Beep", "g", "blocked by Quiet")
    other = Unplanned("R::Hum", "obl", "no time")
    for t in (1000, 2000):
        s.adoption.adopt(_plan(t, unplanned=(blocked, other), status=PlanStatus.PARTIAL), t, False)
    s.adoption.adopt(_plan(3000, unplanned=(other,)), 3000, quiet=True)
    unplanned = [(e["t"], e["key"]) for e in s.log.of_type("unplanned")]
    assert unplanned == [(1000, "g"), (1000, "obl"), (2000, "obl")]
    assert s.goals["g"].unplanned_reason is None


def test_alternatives_rest_on_the_same_evidence() -> None:
    (alt,) = alternatives(DOMAIN, 0, "r2", 4)
    assert (alt.ref, alt.operator, alt.parent, alt.req_key) == (HUM, 1, 4, "r2")
    assert alternatives(DOMAIN, 2, "r2", 4) == ()  # Beep's own operator: no other of its head
