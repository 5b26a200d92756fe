"""The closed loop: trace-driven and scripted runs, and the faults an executor can show."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.app.paper import EXPECTED
from smtplan.core.errors import SmtPlanError
from smtplan.scenario.loader import load_scenario
from tests.execution.helpers import DOMAINS, SCENARIOS, TRIALS, events, first, run_file, run_text

PAPER = {n: list(seq) for n, seq in EXPECTED.items()}


@pytest.mark.usefixtures("corpus_dir")
def test_lucia_traces_reproduce_the_original_sequence() -> None:
    r = run_file(SCENARIOS / "lucia.toml")
    cooking = first(r, "inference", "Human::Cooking()")
    # the stove goes off at 15000: Cooking is inferred at the tick that applies that reading
    # (the original, ticking on a wall clock, needs 2 ms more and lands on the next tick)
    assert cooking["t"] == 15000
    eating = first(r, "inference", "Human::Eating()")
    assert eating["t"] == 21000  # the first tick after DiningRoom at 20000
    move = first(r, "dispatch", "Robot::MoveTo()")
    assert move["t"] == 21000
    done = first(r, "feedback", "Robot::MoveTo()")
    say = first(r, "dispatch", "Robot::SayWarning()")
    assert done["status"] == "SUCCEEDED" and say["t"] == done["t"]  # MetBy: right after it
    assert r.summary["dispatched"] == ["Robot::MoveTo()", "Robot::SayWarning()"]
    # values the domain never mentions (LivingRoom(), Off()) are warnings, not errors
    assert any("LivingRoom()" in e["text"] for e in events(r, "warning"))


@pytest.mark.parametrize("domain", ["hospital.ddl", "hospital-norms.ddl"])
@pytest.mark.parametrize("n", [1, 2])
def test_scripted_paper_trials(domain: str, n: int) -> None:
    r = run_file(TRIALS / f"trial{n}.toml", domain=DOMAINS / domain)
    assert r.summary["dispatched"] == PAPER[n]
    assert r.summary["succeeded"] == PAPER[n] and r.summary["failed"] == []
    assert r.summary["violations"] == 0
    assert set(r.summary["goals"].values()) == {"achieved"}


@pytest.mark.slow
def test_outputs_are_written(tmp_path: Path) -> None:
    r = run_file(TRIALS / "trial1.toml", out=tmp_path)
    lines = (tmp_path / "events.jsonl").read_text().splitlines()
    evs = [json.loads(x) for x in lines]
    assert all("t" in e and "type" in e for e in evs)
    assert {"reading", "inference", "plan", "dispatch", "feedback"} <= {e["type"] for e in evs}
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("dispatched", "succeeded", "violations", "replans", "sim_time_ms"):
        assert key in summary
    assert summary["dispatched"] == PAPER[1] and summary == r.summary | {}
    png = (tmp_path / "timeline.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


HOSP = """domain = "{domain}"
horizon = 600000
end = {end}
{extra}
[[sensor]]
name = "ChildLocation"
readings = {loc}
[[sensor]]
name = "OtherChild"
readings = {other}
"""


def hosp(
    domain: str = "hospital.ddl",
    end: int = 90000,
    extra: str = "",
    loc: str = '[[0, "Bedroom"], [20000, "Corridor"], [45000, "School"]]',
    other: str = '[[0, "None"]]',
) -> str:
    return HOSP.format(domain=DOMAINS / domain, end=end, extra=extra, loc=loc, other=other)


def test_failed_feedback_replans_and_retries(tmp_path: Path) -> None:
    extra = (
        '[[executor.fault]]\nbehaviour = "RobotInteraction::FollowMe"\nkind = "fail"\ntimes = 1\n'
    )
    r = run_text(tmp_path, hosp(extra=extra))
    assert r.summary["failed"] == ["RobotInteraction::FollowMe"]
    assert r.summary["dispatched"].count("RobotInteraction::FollowMe") == 2
    assert r.summary["succeeded"][:2] == ["RobotMoveTo::Bedroom", "RobotInteraction::FollowMe"]
    assert any(e["reason"] == "injected failure" for e in events(r, "replan"))
    # the move already done for this goal is not repeated
    assert r.summary["dispatched"].count("RobotMoveTo::Bedroom") == 1


def test_three_failures_exclude_a_behaviour_for_its_goal(tmp_path: Path) -> None:
    extra = '[[executor.fault]]\nbehaviour = "RobotInteraction::DisplayFollowMe"\nkind = "fail"\n'
    r = run_text(
        tmp_path,
        hosp(
            domain="hospital-norms.ddl",
            extra=extra,
            other='[[0, "Sleeping"]]',
            loc='[[0, "Bedroom"]]',
            end=40000,
        ),
    )
    assert r.summary["failed"] == ["RobotInteraction::DisplayFollowMe"] * 3
    assert "RobotInteraction::FollowMe" not in r.summary["dispatched"]  # the norm is hard
    assert any("excluded for this goal" in x for x in r.summary["explanations"])
    unplanned = events(r, "unplanned")
    assert unplanned and "QuietNearSleepers" in unplanned[-1]["reason"]
    assert "excluded" in unplanned[-1]["reason"]


def test_a_timeout_cancels_and_replans(tmp_path: Path) -> None:
    extra = (
        '[[executor.fault]]\nbehaviour = "RobotInteraction::FollowMe"\nkind = "timeout"\n'
        "times = 1\n"
    )
    r = run_text(
        tmp_path, hosp(extra=extra, loc='[[0, "Bedroom"], [40000, "Corridor"], [60000, "School"]]')
    )
    (t,) = events(r, "timeout")
    assert t["activity"] == "RobotInteraction::FollowMe" and t["timeout_ms"] == 20000
    assert r.summary["dispatched"].count("RobotInteraction::FollowMe") == 2
    assert r.summary["dispatched"][-1] == "RobotInteraction::Welcome"


def test_a_silent_sensor_blocks_what_needs_it_until_it_speaks(tmp_path: Path) -> None:
    r = run_text(tmp_path, hosp(loc='[[0, "Bedroom"]]', other='[[40000, "None"]]', end=60000))
    warn = [e for e in events(r, "warning") if e.get("sensor") == "OtherChild"]
    assert warn and warn[0]["t"] == 30000
    unplanned = events(r, "unplanned")
    assert (
        unplanned
        and "OtherChild::None, required by SocialContext::NoContext, has not been observed"
        in unplanned[0]["reason"]
    )
    assert first(r, "dispatch", "RobotInteraction::FollowMe")["t"] > 40000


def test_readings_out_of_order_in_a_trace_are_applied_in_time_order(tmp_path: Path) -> None:
    (tmp_path / "loc.st").write_text(
        "(Sensor ChildLocation)\n(SensorValue Corridor 20000)\n(SensorValue Bedroom 0)\n"
    )
    text = hosp(end=30000).replace(
        'readings = [[0, "Bedroom"], [20000, "Corridor"], [45000, "School"]]', 'trace = "loc.st"'
    )
    r = run_text(tmp_path, text)
    reads = [e["value"] for e in events(r, "reading") if e["sensor"] == "ChildLocation"]
    assert reads == ["Bedroom", "Corridor"]
    # the trace reader's warning is the scenario's, and the run logs it
    (diag,) = load_scenario(tmp_path / "scenario.toml").diagnostics
    assert str(diag) == (
        f"{tmp_path / 'loc.st'}:3:22: warning: the reading at time 0 comes after the reading "
        "at time 20000 (line 2) in the file; readings are sorted by time"
    )
    assert {"t": 0, "type": "warning", "text": str(diag)} in events(r, "warning")
    assert r.summary["dispatched"][:2] == ["RobotMoveTo::Bedroom", "RobotInteraction::FollowMe"]


def test_unknown_sensor_values(tmp_path: Path) -> None:
    # declared values: an error naming the value and the declared ones
    with pytest.raises(SmtPlanError, match=r"Kitchen.*Bedroom, Corridor, School"):
        run_text(tmp_path, hosp(loc='[[0, "Kitchen"]]', end=2000))


def test_an_infeasible_goal_idles_and_recovers(tmp_path: Path) -> None:
    extra = '[planner]\nunavailable = ["RobotInteraction::DisplayFollowMe"]\n'
    r = run_text(
        tmp_path,
        hosp(
            domain="hospital-norms.ddl",
            extra=extra,
            end=70000,
            loc='[[0, "Bedroom"]]',
            other='[[0, "Sleeping"], [40000, "None"]]',
        ),
    )
    (u, *_) = events(r, "unplanned")
    assert u["t"] <= 2000 and "QuietNearSleepers" in u["reason"]
    assert r.summary["dispatched"][0] == "RobotMoveTo::Bedroom"
    follow = first(r, "dispatch", "RobotInteraction::FollowMe")
    assert follow["t"] > 40000  # John woke: the robot speaks
    assert r.summary["violations"] == 0


def test_a_moot_goal_is_dropped(tmp_path: Path) -> None:
    # Tom walks to the corridor before the robot can tell him anything
    r = run_text(tmp_path, hosp(loc='[[0, "Bedroom"], [2000, "Corridor"]]', end=20000))
    drops = events(r, "drop")
    assert drops and drops[0]["activity"] == "RobotInteraction::FollowMe"
    assert "moot" in drops[0]["reason"]
    assert "RobotInteraction::FollowMe" not in r.summary["dispatched"]
    assert "EscortTo::School" in r.summary["dispatched"]


RETRACT = """(Domain Retract)
(Sensor ChildLocation (Values Bedroom Corridor))
(ContextVariable ChildState (Values Resting))
(Actuator RobotInteraction (Values Lullaby))
# Resting: in the bedroom for at least 10 s, the robot sings a lullaby some time later
(Operator
  (Head ChildState::Resting)
  (RequiredState req1 ChildLocation::Bedroom)
  (RequiredState req2 RobotInteraction::Lullaby)
  (Constraint During(Head, req1))
  (Constraint Duration[10000, INF](Head))
  (Constraint Before[5000, INF](Head, req2))
)
(Operator (Head RobotInteraction::Lullaby) (Constraint Duration[1000, 5000](Head)))
"""


def test_a_contradicted_inference_is_retracted_and_its_goals_dropped(tmp_path: Path) -> None:
    (tmp_path / "retract.ddl").write_text(RETRACT)
    r = run_text(
        tmp_path,
        'domain = "retract.ddl"\nhorizon = 600000\nend = 10000\n'
        '[[sensor]]\nname = "ChildLocation"\n'
        'readings = [[0, "Bedroom"], [4000, "Corridor"]]\n',
    )
    inf = first(r, "inference", "ChildState::Resting")
    assert inf["t"] == 1000  # persistence: the bedroom reading is assumed to last
    ret = first(r, "retraction", "ChildState::Resting")
    assert ret["t"] == 4000  # he left after 4 s: Resting (>= 10 s, during it) is impossible
    drop = first(r, "drop", "RobotInteraction::Lullaby")
    assert "retracted" in drop["reason"]
    assert r.summary["dispatched"] == [] and r.summary["retracted"] == ["ChildState::Resting"]


QUIET = """(Domain Quiet)
(Sensor S (Values a b))
(ContextVariable Ctx (Values Late))
(Actuator R (Values Beep))
# strictly during the reading: it can only be inferred a tick after the reading arrives
(Operator
  (Head Ctx::Late)
  (RequiredState r1 S::b)
  (RequiredState r2 R::Beep)
  (Constraint During(Head, r1))
)
(Operator (Head R::Beep) (Constraint Duration[1000, 5000](Head)))
"""


def test_a_goal_posted_on_the_quiet_retry_tick_is_planned(tmp_path: Path) -> None:
    # regression: the inference is made by the quiet replan one tick after the reading; the
    # goal it posts was not planned until some later event (here: never)
    (tmp_path / "quiet.ddl").write_text(QUIET)
    r = run_text(
        tmp_path,
        'domain = "quiet.ddl"\nhorizon = 600000\nend = 20000\n'
        '[[sensor]]\nname = "S"\nreadings = [[0, "a"], [10000, "b"]]\n',
    )
    inf = first(r, "inference", "Ctx::Late")
    assert inf["t"] == 11000  # the quiet retry after the reading at 10000
    assert first(r, "goal", "R::Beep")["t"] == 11000
    # planned with the inference (the plan may not take the context as ended: its network
    # lets it go on), so dispatched at once; it was left to the next tick's plan
    assert first(r, "dispatch", "R::Beep")["t"] == 11000
    assert r.summary["dispatched"] == ["R::Beep"]
    assert r.summary["goals"] == {f"{inf['id']}/r2": "achieved"}


LONG_REACH = """(Domain LongReach)
(Sensor S (Values a b c))
(ContextVariable Ctx (Values Late))
(Actuator R (Values Beep))
# Late: b, long (50 s or more) after an a
(Operator
  (Head Ctx::Late)
  (RequiredState r1 S::a)
  (RequiredState r2 S::b)
  (RequiredState r3 R::Beep)
  (Constraint Before[50000,INF](r1, r2))
  (Constraint During(Head, r2))
)
(Operator (Head R::Beep) (Constraint Duration[1000, 5000](Head)))
"""


def test_a_requirement_reaching_beyond_the_memory_window_needs_a_wider_window(
    tmp_path: Path,
) -> None:
    # the a ended 100 s before the b: beyond the default 60 s window it is pruned and Late,
    # which needs it, is not inferred; with the window widened it is
    (tmp_path / "reach.ddl").write_text(LONG_REACH)
    text = (
        'domain = "reach.ddl"\nhorizon = 600000\nend = 120000\n{extra}'
        '[[sensor]]\nname = "S"\nreadings = [[0, "a"], [10000, "c"], [110000, "b"]]\n'
    )
    short = run_text(tmp_path, text.format(extra=""))
    assert short.executive.cfg.memory_ms == 60_000
    assert not [e for e in events(short, "inference") if "Ctx::Late" in json.dumps(e)]
    assert short.summary["dispatched"] == []
    wide = run_text(tmp_path, text.format(extra="[executor]\nmemory_ms = 300000\n"))
    assert first(wide, "inference", "Ctx::Late")["t"] == 111000
    assert wide.summary["dispatched"] == ["R::Beep"]


def _live_ids(r) -> set[int]:
    return {e.id for e in r.executive.problem().existing}


def test_the_memory_window_is_a_scenario_setting(tmp_path: Path) -> None:
    (tmp_path / "reach.ddl").write_text(LONG_REACH)
    text = (
        'domain = "reach.ddl"\nhorizon = 600000\nend = 100000\n{extra}'
        '[[sensor]]\nname = "S"\n'
        'readings = [[0, "a"], [10000, "b"], [20000, "a"], [30000, "c"]]\n'
    )
    default = run_text(tmp_path, text.format(extra=""))
    # at 100 s the readings that ended at 10, 20 and 30 s are out of the 60 s window: pruned;
    # the current c stays
    reads = {e["time"]: e["id"] for e in events(default, "reading")}
    assert _live_ids(default) & set(reads.values()) == {reads[30000]}
    long = run_text(tmp_path, text.format(extra="[executor]\nmemory_ms = 300000\n"))
    assert long.executive.cfg.memory_ms == 300_000
    assert set(reads.values()) <= _live_ids(long)


@pytest.mark.slow
def test_the_live_network_stays_bounded_over_a_long_run(tmp_path: Path) -> None:
    # 15 minutes of a reading every 10 s, a Late episode (and a beep) each minute: the
    # history grows, the network given to the planner does not
    (tmp_path / "reach.ddl").write_text(LONG_REACH.replace("50000", "5000"))
    readings = ", ".join(f'[{t}, "{"acb"[(t // 10000) % 3]}"]' for t in range(0, 900_000, 10000))
    sizes: list[tuple[int, int, int]] = []

    def sample(ex) -> bool:
        if ex.now % 10000 == 5000:
            sizes.append(
                (len(ex.problem().existing), len(ex.constraints), len(ex.history.unfrozen()))
            )
        return False

    r = run_text(
        tmp_path,
        'domain = "reach.ddl"\nhorizon = 1000000\nend = 900000\n'
        "[executor]\nmemory_ms = 20000\n"
        f'[[sensor]]\nname = "S"\nreadings = [{readings}]\n',
        stop=sample,
    )
    assert r.summary["dispatched"].count("R::Beep") >= 25
    # the history keeps everything: 90 readings, and for each of the 30 b's one Late (one
    # inference per episode: its evidence is not used again) and one beep
    assert len(r.executive.records) == 90 + 30 + 30
    assert len(events(r, "inference")) == 30
    half = len(sizes) // 2
    for k in range(3):  # live activities, constraints among them, not yet frozen
        early, late = max(s[k] for s in sizes[:half]), max(s[k] for s in sizes[half:])
        assert late <= early <= 20, (k, early, late)


def test_one_context_one_inference_until_its_evidence_ends(tmp_path: Path) -> None:
    # the committed inference is handed back with an open end, and "a new inference starts
    # after the last one" let the same reading justify it again, 1 ms later, at each replan
    (tmp_path / "blink.ddl").write_text(
        "(Domain Blink)\n(Sensor S (Values s t))\n(ContextVariable C (Values c))\n"
        "(Operator (Head C::c) (RequiredState req1 S::s) (Constraint During(Head,req1)))\n",
        encoding="utf-8",
    )
    text = (
        'domain = "blink.ddl"\nhorizon = 100000\nend = 40000\n'
        '[[sensor]]\nname = "S"\nreadings = [[0, "s"], [5000, "t"], [20000, "s"]]\n'
    )
    r = run_text(tmp_path, text)
    # one inference per reading of S::s: the second rests on new evidence
    assert [e["t"] for e in events(r, "inference")] == [1000, 21000]


TIDY = """(Domain Toys)
(Actuator Robot (Values Tidy))
(PlanningOperator
  (Head Robot::Tidy)
  (AchievedState eff1 Toys::Away)
  (Constraint Duration[2000,2000](Head))
  (Constraint Meets(Head,eff1)))
"""


def test_a_goal_met_by_a_behaviours_effect_is_achieved_once(tmp_path: Path) -> None:
    # regression: a goal on a value that only an effect gives (Toys::Away) was never marked
    # achieved, and the behaviour was dispatched again at every tick (21 times in 20 s)
    (tmp_path / "d.ddl").write_text(TIDY, encoding="utf-8")
    text = 'domain = "d.ddl"\nhorizon = 60000\nend = 20000\n[[goal]]\nactivity = "Toys::Away"\n'
    r = run_text(tmp_path, text)
    assert r.summary["dispatched"] == ["Robot::Tidy"]
    assert r.summary["goals"] == {"goal0": "achieved"}
    assert first(r, "goal", "Toys::Away")["status"] == "posted"
    (done,) = [e for e in events(r, "goal") if e["status"] == "achieved"]
    assert (done["t"], done["activity"]) == (2000, "Toys::Away")


ARMS = """(Domain Arms)
(Resource Arms 1)
(Actuator Robot (Values Tidy))
(Actuator Arm2 (Values Lift))
(PlanningOperator (Head Robot::Tidy) (AchievedState eff1 Toys::Away) (RequiredResource Arms(1))
  (Constraint Duration[3000,3000](Head)) (Constraint Meets(Head,eff1)))
(Operator (Head Arm2::Lift) (RequiredResource Arms(1)) (Constraint Duration[3000,3000](Head)))
"""


def test_a_running_behaviour_keeps_its_resource_and_its_goal_when_replanning(
    tmp_path: Path,
) -> None:
    # regression: a replan while Tidy ran dispatched another Tidy (two Arms(1) users at once),
    # and later the goal posted at 1 s starved behind Tidy's endless re-dispatches
    (tmp_path / "d.ddl").write_text(ARMS, encoding="utf-8")
    text = (
        'domain = "d.ddl"\nhorizon = 60000\nend = 20000\n[[goal]]\nactivity = "Toys::Away"\n'
        '[[goal]]\nactivity = "Arm2::Lift"\nat = 1000\n'
    )
    r = run_text(tmp_path, text)
    spans = [(e["activity"], e["t"]) for e in events(r, "dispatch")]
    assert spans == [("Robot::Tidy", 0), ("Arm2::Lift", 3000)]
    assert r.summary["goals"] == {"goal0": "achieved", "goal1": "achieved"}
