"""Golden cases: the meta-CSP examples, reproducing what the original was observed to do
(``metacsp-semantics.md`` section 8) and where it fails."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.planning.helpers import SCENARIOS, constraint, ids, plan_file, plan_text

pytestmark = pytest.mark.usefixtures("corpus_dir")


def test_simple_planner_shares_one_localization_on_the_laser() -> None:
    plan = plan_file(SCENARIOS / "simple_planner.toml")
    assert plan.status == "plan" and plan.optimal
    (m1,), (m2,) = ids(plan, "Robot1::MoveTo()"), ids(plan, "Robot2::MoveTo()")
    # Robot2's Localization is unified with Robot1's: one Localization in the plan
    (loc,) = ids(plan, "LocalizationService::Localization()")
    (laser,) = ids(plan, "LaserScanner1::On()")
    # RFID needs usbport 7 > capacity 6: impossible
    assert ids(plan, "RFIDReader1::On()") == []
    assert constraint(plan, "During", m1, loc) and constraint(plan, "During", m2, loc)
    assert constraint(plan, "During", loc, laser)
    # the original's observed bounds
    assert plan.activity(m1).start == (2, 591) and plan.activity(m2).start == (2, 591)
    assert plan.activity(loc).start[0] == 1 and plan.activity(laser).start[0] == 0


def test_proactive_planning_offline() -> None:
    plan = plan_file(SCENARIOS / "proactive_offline.toml")
    assert plan.status == "plan"
    (cooking,) = ids(plan, "Human::Cooking()")
    a = plan.activity(cooking)
    assert a.start == (2, 3) and a.end[0] == 15
    # the Kitchen and Stove requirements are unified with the given facts: no new ones
    assert len(ids(plan, "Location::Kitchen()")) == 1 and len(ids(plan, "Stove::On()")) == 1
    assert not plan.activity(ids(plan, "Location::Kitchen()")[0]).new
    for ref in (
        "Robot::SayWarning()",
        "Robot::MoveTo()",
        "LocalizationService::Localization()",
        "LaserScanner::On()",
    ):
        assert len(ids(plan, ref)) == 1, ref
    assert ids(plan, "RFIDReader::On()") == []
    (say,), (move,) = ids(plan, "Robot::SayWarning()"), ids(plan, "Robot::MoveTo()")
    assert constraint(plan, "Overlaps", cooking, say) and constraint(plan, "MetBy", say, move)


def test_planning_effects_place_for_its_effect_and_arms_in_sequence() -> None:
    plan = plan_file(SCENARIOS / "planning_effects.toml")
    assert plan.status == "plan"
    (place,), (pick,) = ids(plan, "Robot1::Place()"), ids(plan, "Robot1::Pick()")
    arms = ids(plan, "Arm::Used()")
    assert len(arms) == 2
    net, iv = plan.network, plan.intervals
    a, b = arms
    # capacity 1: in every schedule of the flexible plan one ends before the other starts
    ab = net.distance(iv[a].end, iv[b].start)[0]
    ba = net.distance(iv[b].end, iv[a].start)[0]
    assert (ab is not None and ab >= 0) or (ba is not None and ba >= 0)
    (ontrue,) = ids(plan, "OnTable::true")
    assert constraint(plan, "Overlaps", place, ontrue)
    del pick


def test_causal_planning_finds_the_plan_the_original_cannot() -> None:
    # The original returns false: Robot is undeclared, so At(?from) can be neither unified nor
    # achieved.  smtplan lets an undeclared requirement be met by the current state (the fact
    # At(?from)); the scenario declares Robot's timeline shared, since the domain makes MoveTo
    # overlap At(?from) on that one component.
    plan = plan_file(SCENARIOS / "causal_planning.toml")
    assert plan.status == "plan"
    (frm,) = ids(plan, "Robot::At(?from)")
    assert not plan.activity(frm).new
    (move,) = ids(plan, "Robot::MoveTo(?from,?to)")
    assert constraint(plan, "Overlaps", frm, move)
    assert ids(plan, "LaserScanner::On()") and not ids(plan, "RFIDReader::On()")


def test_causal_planning_without_a_shared_timeline_is_explained(tmp_path: Path) -> None:
    text = (SCENARIOS / "causal_planning.toml").read_text()
    text = text.replace('[planner]\nshared_timelines = ["Robot"]\n', "")
    text = text.replace('domain = "../../../../', f'domain = "{SCENARIOS.parents[3]}/')
    plan = plan_text(tmp_path, text)
    assert plan.status == "partial"
    (u,) = plan.unplanned
    assert u.goal == "Robot::At(?to)"
    assert "one value at a time on Robot" in u.reason
    assert "testCausalPlanningDomain.ddl:42" in u.reason  # Overlaps(req2,Head)
