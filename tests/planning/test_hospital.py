"""Golden cases for the paper's trials (section 4.1) on both hospital encodings and all norm
modes, soft norms, the broken screen, scoped and scheduled norms, and inference edge cases."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from smtplan.core.norms import NormMode
from smtplan.ddl import load_domain
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario
from tests.planning.helpers import DOMAINS, TRIALS, ids, plan_file, plan_text

ENCODINGS = ["hospital.ddl", "hospital-norms.ddl"]
MODES = ["hard", "soft", "off"]


def trial(n: int, at: int, domain: str, norms: str):
    return plan_file(TRIALS / f"trial{n}.toml", at, norms=norms, domain=DOMAINS / domain)


def values(p, variable: str) -> list[str]:
    return [a.ref.value for a in p.activities if a.ref.variable == variable]


def min_duration(p, aid: int) -> int:
    iv = p.intervals[aid]
    return p.network.distance(iv.start, iv.end)[0]


@pytest.mark.parametrize("domain", ENCODINGS)
@pytest.mark.parametrize("norms", MODES)
def test_trial1_speaks(domain: str, norms: str) -> None:
    p = trial(1, 2000, domain, norms)
    assert p.status == "plan"
    assert values(p, "ChildState") == ["SkippingSchool"]
    assert values(p, "SocialContext") == ["NoContext"]
    (move,), (follow,) = ids(p, "RobotMoveTo::Bedroom"), ids(p, "RobotInteraction::FollowMe")
    assert ids(p, "RobotInteraction::DisplayFollowMe") == []
    # FollowMe after the move, which lasts at least 1500 ms (the paper's Duration[1500,INF])
    assert p.activity(follow).start[0] > p.activity(move).end[0]
    assert min_duration(p, move) >= 1500
    assert p.activity(move).start[0] == 2000  # not before now
    assert p.violations == ()


@pytest.mark.parametrize("domain", ENCODINGS)
@pytest.mark.parametrize("norms", MODES)
def test_trial2_displays(domain: str, norms: str) -> None:
    p = trial(2, 2000, domain, norms)
    assert p.status == "plan"
    assert values(p, "SocialContext") == ["Silent"]
    if domain == "hospital-norms.ddl" and norms == "off":
        # no norm: the cheaper spoken FollowMe (so John can be woken)
        assert ids(p, "RobotInteraction::FollowMe") and not ids(
            p, "RobotInteraction::DisplayFollowMe"
        )
        return
    assert ids(p, "RobotInteraction::DisplayFollowMe")
    assert ids(p, "RobotInteraction::FollowMe") == []
    assert ids(p, "RobotMoveTo::Bedroom")
    assert p.violations == ()


def test_only_persistence_keeps_followme_from_waiting_for_john_to_wake() -> None:
    # With first-class norms, nothing in the operators forbids FollowMe; the norm only forbids
    # it while John sleeps.  If the ongoing reading's end were free, the cheapest plan would
    # speak "after John stops sleeping" -- the persistence of ongoing observations forbids that.
    scenario = load_scenario(TRIALS / "trial2.toml", domain=DOMAINS / "hospital-norms.ddl")
    problem = problem_at(scenario, 2000, norms=NormMode.HARD)
    free = tuple(
        replace(e, ongoing=False) if e.ref.variable == "OtherChild" else e for e in problem.existing
    )
    p = plan(replace(problem, existing=free))
    (follow,) = ids(p, "RobotInteraction::FollowMe")
    (sleeping,) = ids(p, "OtherChild::Sleeping")
    assert p.activity(follow).start[0] >= p.activity(sleeping).end[0]
    p2 = plan(problem)
    assert ids(p2, "RobotInteraction::FollowMe") == [] and ids(
        p2, "RobotInteraction::DisplayFollowMe"
    )


@pytest.mark.parametrize("domain", ENCODINGS)
@pytest.mark.parametrize("norms", MODES)
@pytest.mark.parametrize("n", [1, 2])
def test_corridor_then_school(domain: str, norms: str, n: int) -> None:
    p = trial(n, 25000, domain, norms)
    assert p.status == "plan"
    assert values(p, "ChildState")[-1] == "Engaged"
    assert ids(p, "EscortTo::School")
    # the interaction goal of the ended SkippingSchool is moot: nothing to say any more
    assert ids(p, "RobotInteraction::FollowMe") == ids(p, "RobotInteraction::DisplayFollowMe") == []
    p = trial(n, 50000, domain, norms)
    assert p.status == "plan"
    assert values(p, "ChildState")[-1] == "InTheSchool"
    # Welcome is a sound, allowed in the schoolroom even while John still sleeps (trial 2);
    # one Welcome serves both InTheSchool's requirement and the WelcomeAtSchool obligation
    assert len(ids(p, "RobotInteraction::Welcome")) == 1
    assert p.violations == () and p.cost_violations == 0


SOFT = """domain = "{domain}"
horizon = 600000
norms = {{mode = "soft", weights = {{QuietNearSleepers = {weight}}}}}
[[sensor]]
name = "ChildLocation"
readings = [[0, "Bedroom"]]
[[sensor]]
name = "OtherChild"
readings = [[0, "Sleeping"]]
"""


def test_soft_norm_heavier_than_the_cost_difference_displays(tmp_path: Path) -> None:
    p = plan_text(tmp_path, SOFT.format(domain=DOMAINS / "hospital-norms.ddl", weight=10), 2000)
    assert ids(p, "RobotInteraction::DisplayFollowMe") and not ids(p, "RobotInteraction::FollowMe")
    assert p.cost_behaviours == 3 and p.cost_violations == 0 and p.violations == ()


def test_soft_norm_lighter_than_the_cost_difference_speaks_and_pays(tmp_path: Path) -> None:
    p = plan_text(tmp_path, SOFT.format(domain=DOMAINS / "hospital-norms.ddl", weight=2), 2000)
    (follow,) = ids(p, "RobotInteraction::FollowMe")
    (v,) = p.violations
    assert v.norm == "QuietNearSleepers" and v.weight == 2
    assert follow in v.activities and v.duration_ms >= 2000
    assert p.cost_violations == 2 and p.cost_behaviours == 0
    # the record: the behaviour, the context and the scope; the overlap in the earliest
    # schedule (FollowMe's earliest start to its earliest end)
    (silent,), (bedroom,) = ids(p, "SocialContext::Silent"), ids(p, "ChildLocation::Bedroom")
    start, end = p.activity(follow).start[0], p.activity(follow).end[0]
    assert p.to_json()["violations"] == [
        {
            "norm": "QuietNearSleepers",
            "kind": "forbidden",
            "mode": "soft",
            "weight": 2,
            "start": start,
            "end": end,
            "duration_ms": end - start,
            "activities": [follow, silent, bedroom],
            "labels": [
                "RobotInteraction::FollowMe",
                "SocialContext::Silent",
                "ChildLocation::Bedroom",
            ],
        }
    ]


BROKEN = """domain = "{domain}"
horizon = 600000
[planner]
unavailable = ["RobotInteraction::DisplayFollowMe"]
[[sensor]]
name = "ChildLocation"
readings = [[0, "Bedroom"]]
[[sensor]]
name = "OtherChild"
readings = [[0, "Sleeping"{wake}]]
"""


def test_screen_broken_hard_norms_leave_the_goal_unplanned(tmp_path: Path) -> None:
    p = plan_text(tmp_path, BROKEN.format(domain=DOMAINS / "hospital-norms.ddl", wake=""), 2000)
    assert p.status == "partial"
    assert values(p, "ChildState") == ["SkippingSchool"]  # the context holds all the same
    (u,) = p.unplanned
    assert u.goal == "RobotInteraction::FollowMe"
    assert "norm QuietNearSleepers forbids RobotInteraction::FollowMe" in u.reason
    norm = load_domain(DOMAINS / "hospital-norms.ddl").norm("QuietNearSleepers")
    assert norm is not None and norm.pos is not None
    assert f"hospital-norms.ddl:{norm.pos.line}" in u.reason  # the norm's line
    assert "DisplayFollowMe unavailable in this scenario" in u.reason


def test_screen_broken_with_a_predicted_wake_waits_then_speaks(tmp_path: Path) -> None:
    p = plan_text(
        tmp_path, BROKEN.format(domain=DOMAINS / "hospital-norms.ddl", wake=", 60000"), 2000
    )
    assert p.status == "plan"
    (follow,), (sleeping,) = ids(p, "RobotInteraction::FollowMe"), ids(p, "OtherChild::Sleeping")
    # John sleeps until he is predicted to wake, and FollowMe follows at once
    assert p.activity(sleeping).end == (60000, 60000)
    assert p.activity(follow).start[0] == 60000
    assert p.violations == ()
    # proven optimal, so within the 10 s limit: the first model ends near the horizon, and the
    # makespan comes down from there in a number of checks logarithmic in the drop (one
    # millisecond per check took the whole limit and was not proven)
    assert p.optimal
    drop = 600000 - 60000
    assert p.stats["makespan_checks"] <= 2 * math.ceil(math.log2(drop)) + 1


def test_screen_broken_soft_norms_speak_now_and_report_the_price(tmp_path: Path) -> None:
    p = plan_text(
        tmp_path, BROKEN.format(domain=DOMAINS / "hospital-norms.ddl", wake=""), 2000, norms="soft"
    )
    assert p.status == "plan"
    (follow,) = ids(p, "RobotInteraction::FollowMe")
    assert p.activity(follow).start[0] < 10000
    (v,) = p.violations
    assert v.norm == "QuietNearSleepers" and v.weight == 10 and p.cost_violations == 10


def test_a_general_sound_norm_is_scoped_to_the_bedroom(tmp_path: Path) -> None:
    # Silent persists (John sleeps on) while Tom is in school: Welcome, a sound, is allowed
    # there because the norm's Scope (ChildLocation::Bedroom) no longer holds.
    text = (
        SOFT.format(domain=DOMAINS / "hospital-norms.ddl", weight=10)
        .replace('norms = {mode = "soft", weights = {QuietNearSleepers = 10}}', 'norms = "hard"')
        .replace('[[0, "Bedroom"]]', '[[0, "Bedroom"], [20000, "Corridor"], [40000, "School"]]')
    )
    p = plan_text(tmp_path, text, 45000)
    assert values(p, "SocialContext") == ["Silent"]
    assert ids(p, "RobotInteraction::Welcome") and p.violations == ()
    p = plan_text(tmp_path, text, 2000)
    assert not ids(p, "RobotInteraction::FollowMe")


def test_a_norm_disabled_at_a_time_stops_applying(tmp_path: Path) -> None:
    text = SOFT.format(domain=DOMAINS / "hospital-norms.ddl", weight=10).replace(
        'norms = {mode = "soft", weights = {QuietNearSleepers = 10}}',
        '[norms]\nmode = "hard"\n[[norms.schedule]]\nat = 30000\ndisable = "QuietNearSleepers"',
    )
    p = plan_text(tmp_path, text, 2000)
    # speaking (cost 0) after the norm is off beats displaying now (cost 3)
    (follow,) = ids(p, "RobotInteraction::FollowMe")
    assert p.activity(follow).start[0] >= 30000
    p = plan_text(tmp_path, text, 35000)
    (follow,) = ids(p, "RobotInteraction::FollowMe")
    assert p.activity(follow).start[0] == 35000 + 1501  # right after the 1500 ms move


def test_an_unsupported_hypothesis_changes_nothing() -> None:
    # trial 1 at 2000: Silent, Engaged and InTheSchool cannot be supported; the rest is inferred
    p = trial(1, 2000, "hospital.ddl", "hard")
    assert values(p, "ChildState") == ["SkippingSchool"]
    assert values(p, "SocialContext") == ["NoContext"]
    # nothing at all observed yet: no inference, no goal, a plan with nothing in it
    p = trial(1, 0, "hospital.ddl", "hard")
    assert p.status == "plan" and not p.new_activities()
