"""The loop composes its parts and is given its planner; its config comes from a scenario."""

from __future__ import annotations

import json

from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Reading, Role
from smtplan.core.why import Why
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.records import GoalStatus, RecordStatus
from smtplan.execution.runrecord import RecordedActivity, shown_timelines
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.plan import Plan, PlanActivity, PlanStatus
from smtplan.planning.problem import Goal, Origin, Problem
from smtplan.planning.snapshot import scenario_facts, scenario_goals
from smtplan.scenario.loader import load_scenario
from tests.execution.helpers import TRIALS
from tests.execution.parts import DOMAIN, config

BEEP = ActivityRef("R", "Beep")


class _Planner:
    """Plans one Beep for every pending goal, 1 s from now, and counts its calls."""

    def __init__(self) -> None:
        self.problems: list[Problem] = []

    def __call__(self, problem: Problem) -> Plan:
        self.problems.append(problem)
        nid = problem.first_new_id or 0
        acts = tuple(
            PlanActivity(
                nid + i, g.ref, Role.ACTUATOR, Origin.PLANNED, (problem.now, None),
                (problem.now + 1, None), new=True, goal=g.key,
            )
            for i, g in enumerate(problem.goals)
        )  # fmt: skip
        return Plan(PlanStatus.PLAN, problem.now, problem.horizon, problem.norms, acts)


def test_the_loop_plans_with_the_planner_it_is_given() -> None:
    planner = _Planner()
    cfg = config(goals=((2000, Goal("g0", BEEP, Why("goal", "g0"))),))
    sensors = ScriptedSensors([Reading(0, "S", "a"), Reading(0, "Room", "Hall")])
    ex = Executive(cfg, sensors, BuiltinExecutor(), planner=planner)
    ex.run(6000)
    # a replan at the first tick and its quiet retry, again when the goal is posted (the
    # Beep is dispatched then) and after its feedback, each with its retry
    assert [p.now for p in planner.problems] == [0, 1000, 2000, 3000, 4000]
    assert [g.key for g in planner.problems[2].goals] == ["g0"]
    assert ex.dispatched == ["R::Beep"] and ex.succeeded == ["R::Beep"]
    assert ex.goals["g0"].status is GoalStatus.ACHIEVED
    summary = ex.summary()
    assert summary["solves"] == 5 and summary["goals"] == {"g0": "achieved"}
    assert summary["violations"] == 0 and summary["violation_list"] == []
    assert json.loads(json.dumps(summary)) == summary
    record = ex.run_record()
    assert record.now == 6000 and record.horizon == cfg.horizon
    assert record.timelines == shown_timelines(DOMAIN)
    beep = next(a for a in record.activities if a.ref == BEEP)
    assert beep.status is RecordStatus.FINISHED and beep.window is not None
    assert beep == RecordedActivity.of(ex.records[beep.id])
    assert [a.id for a in record.activities] == sorted(a.id for a in record.activities)


def test_the_domain_shows_its_timelines_in_order() -> None:
    assert shown_timelines(DOMAIN) == (
        ("S", Role.SENSOR),
        ("Room", Role.SENSOR),
        ("Free", Role.SENSOR),
        ("C", Role.CONTEXT),
        ("R", Role.ACTUATOR),
    )


def test_the_config_of_a_scenario_has_its_facts_goals_and_norms(tmp_path) -> None:
    (tmp_path / "s.toml").write_text(
        f'domain = "{TRIALS.parent.parent / "domains" / "hospital-norms.ddl"}"\n'
        "horizon = 600000\ntick = 500\n"
        "[executor]\nmemory_ms = 9000\ndefault_timeout_ms = 7000\n"
        '[[fact]]\nactivity = "OtherChild::Sleeping"\nconstraints = ["Duration[0,60000]"]\n'
        '[[goal]]\nactivity = "RobotInteraction::Welcome"\nat = 3000\n'
        '[norms]\nmode = "soft"\n'
        '[[norms.schedule]]\nat = 10000\ndisable = "QuietNearSleepers"\n'
    )
    sc = load_scenario(tmp_path / "s.toml")
    cfg = ExecutiveConfig.from_scenario(sc)
    assert (cfg.tick, cfg.norms, cfg.memory_ms, cfg.default_timeout_ms) == (
        500,
        NormMode.SOFT,
        9000,
        7000,
    )
    assert cfg.facts == scenario_facts(sc) and cfg.goals == scenario_goals(sc)
    (fact, (dur,)) = cfg.facts[0]
    assert fact.ref == ActivityRef("OtherChild", "Sleeping") and dur.spec.type == "Duration"
    ((at, goal),) = cfg.goals
    assert (at, goal.key, str(goal.ref)) == (3000, "goal0", "RobotInteraction::Welcome")
    assert cfg.norm_events == ((10000, "QuietNearSleepers", False),)
    assert ExecutiveConfig.from_scenario(sc, NormMode.OFF).norms is NormMode.OFF
    # the executive starts from the facts
    ex = Executive(cfg, ScriptedSensors(()), BuiltinExecutor(), planner=_Planner())
    assert ex.records[0].status is RecordStatus.OBSERVED and ex.constraints == [dur]
