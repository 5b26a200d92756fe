"""The independent plan validator: it accepts the planner's real plans (closed loop and one
shot, on generated hospitals), rejects crafted bad plans with exact messages, agrees with
smtplan's relation table, and uses none of smtplan's planning code."""

from __future__ import annotations

import copy
import json
import random
from pathlib import Path
from typing import Any

import pytest

from smtplan.app import hospitals as hg
from smtplan.app import validator as vp
from smtplan.core.relations import RELATIONS as SMTPLAN_RELATIONS
from smtplan.ddl import load_domain
from smtplan.execution.config import ExecutiveConfig
from smtplan.execution.executive import Executive
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.plan import PlanStatus
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario
from tests.test_architecture import imports

ROOT = Path(__file__).resolve().parents[2]
NORMS_DDL = ROOT / "domains" / "hospital-norms.ddl"
TRIAL2 = ROOT / "experiments" / "trials" / "trial2.toml"


def test_the_validator_reads_domains_and_nothing_of_the_planner() -> None:
    # core and ddl are below temporal and planning, so nothing they import reaches those
    used = imports("smtplan.app.validator")
    assert used and all(m.startswith(("smtplan.core.", "smtplan.ddl")) for m in used), used


@pytest.mark.parametrize("norms", ["hard", "soft"])
def test_a_generated_hospitals_one_shot_plan_is_valid(tmp_path: Path, norms: str) -> None:
    snap = hg.snapshot(hg.spec_for(3, 1, seed=2), norms=norms)
    _, path = snap.write(tmp_path)
    sc = load_scenario(path)
    p = plan(problem_at(sc, 1000))
    data = vp.plan_json(p)
    assert data["horizon"] == p.horizon and data["new"]
    assert vp.validate(data, sc.domain) == []


@pytest.fixture(scope="module")
def trial2_norms() -> tuple[dict[str, Any], Any]:
    """Trial 2 at 2 s on the first-class-norms domain: a real plan and its domain."""
    sc = load_scenario(TRIAL2, domain=NORMS_DDL)
    p = plan(problem_at(sc, 2000))
    data = vp.plan_json(p)
    assert vp.validate(data, sc.domain) == []
    return data, sc.domain


def _find(data: dict[str, Any], value: str) -> dict[str, Any]:
    return next(a for a in data["activities"] if a["value"] == value)


def test_an_overlap_on_a_timeline_is_caught() -> None:
    dom = load_domain(NORMS_DDL)
    data = {
        "status": "plan",
        "now": 0,
        "norms": "off",
        "horizon": 100,
        "activities": [
            _act(1, "RobotInteraction", "FollowMe", "actuator", (0, 0), (10, 10)),
            _act(2, "RobotInteraction", "DisplayFollowMe", "actuator", (5, 5), (20, 20)),
            _act(3, "RobotInteraction", "Welcome", "actuator", (20, 20), (30, 30)),
        ],
        "constraints": [
            {"type": "At", "from": 1, "to": None, "bounds": [[0, 0], [10, 10]]},
            {"type": "At", "from": 2, "to": None, "bounds": [[5, 5], [20, 20]]},
            {"type": "At", "from": 3, "to": None, "bounds": [[20, 20], [30, 30]]},
        ],
        "violations": [],
    }
    assert vp.validate(data, dom) == [
        "timeline RobotInteraction: #1 FollowMe and #2 DisplayFollowMe can overlap "
        "(neither must end before the other starts)"
    ]
    # the flexible case: nothing forces an order, although the earliest schedule is fine
    data["constraints"] = [
        {"type": "Duration", "from": 1, "to": None, "bounds": [[10, 10]]},
        {"type": "Duration", "from": 2, "to": None, "bounds": [[15, 15]]},
        {"type": "Release", "from": 2, "to": None, "bounds": [[10, 90]]},
        {"type": "At", "from": 3, "to": None, "bounds": [[20, 20], [30, 30]]},
    ]
    data["activities"][0].update(start=[0, 90], end=[10, 100])
    data["activities"][1].update(start=[10, 85], end=[25, 100])
    msg = (
        "timeline RobotInteraction: #{} {} and #{} {} can overlap "
        "(neither must end before the other starts)"
    )
    assert vp.validate(data, dom) == [
        msg.format(1, "FollowMe", 2, "DisplayFollowMe"),
        msg.format(1, "FollowMe", 3, "Welcome"),
        msg.format(2, "DisplayFollowMe", 3, "Welcome"),
    ]
    # ordering two of them the way the scheduler does fixes that pair
    data["constraints"].append({"type": "BeforeOrMeets", "from": 1, "to": 2, "bounds": [[0, None]]})
    data["activities"][0].update(start=[0, 75], end=[10, 85])
    assert vp.validate(data, dom) == [
        msg.format(1, "FollowMe", 3, "Welcome"),
        msg.format(2, "DisplayFollowMe", 3, "Welcome"),
    ]


def _act(
    aid: int, var: str, value: str, role: str, start: tuple[int, int], end: tuple[int, int]
) -> dict[str, Any]:
    return {
        "id": aid,
        "variable": var,
        "value": value,
        "role": role,
        "origin": "planned",
        "start": list(start),
        "end": list(end),
    }


def test_a_bound_that_is_not_the_minimal_networks_is_caught(trial2_norms) -> None:
    data, dom = copy.deepcopy(trial2_norms[0]), trial2_norms[1]
    display = _find(data, "DisplayFollowMe")
    est, lst = display["start"]
    display["start"] = [est - 1, lst]
    assert vp.validate(data, dom) == [
        f"#{display['id']} RobotInteraction::DisplayFollowMe: start [{est - 1},{lst}] reported, "
        f"the minimal network gives [{est},{lst}]"
    ]
    display["start"] = [est, None]
    assert vp.validate(data, dom) == [
        f"#{display['id']} RobotInteraction::DisplayFollowMe: start [{est},INF] reported, "
        f"the minimal network gives [{est},{lst}]"
    ]


def test_a_forbidden_sound_next_to_a_sleeping_roommate_is_caught(trial2_norms) -> None:
    data, dom = copy.deepcopy(trial2_norms[0]), trial2_norms[1]
    display = _find(data, "DisplayFollowMe")
    silent, bedroom = _find(data, "Silent"), _find(data, "Bedroom")
    display["value"] = "FollowMe"
    what = (
        f"#{display['id']} RobotInteraction::FollowMe can overlap #{silent['id']} "
        f"SocialContext::Silent and #{bedroom['id']} ChildLocation::Bedroom"
    )
    assert vp.validate(data, dom) == [f"hard norm QuietNearSleepers: {what}"]
    data["norms"] = "soft"
    assert vp.validate(data, dom) == [
        f"soft norm QuietNearSleepers: {what}, and the plan reports no violation"
    ]
    data["violations"] = [
        {
            "norm": "QuietNearSleepers",
            "weight": 10,
            "activities": [display["id"], silent["id"], bedroom["id"]],
            "duration_ms": 2000,
        }
    ]
    assert vp.validate(data, dom) == []
    data["norms"] = "off"
    data["violations"] = []
    assert vp.validate(data, dom) == []
    # an old behaviour (not new in this plan) is not the plan's to keep apart
    data["norms"] = "hard"
    assert vp.validate(data, dom, new=[]) == []


def test_the_norm_is_about_the_context_and_the_scope_together() -> None:
    dom = load_domain(NORMS_DDL)
    data = {
        "status": "plan",
        "now": 0,
        "norms": "hard",
        "horizon": 100,
        "activities": [
            _act(0, "ChildLocation", "Bedroom", "sensor", (0, 0), (50, 50)),
            _act(1, "SocialContext", "Silent", "context", (0, 0), (10, 10)),
            _act(2, "RobotInteraction", "FollowMe", "actuator", (5, 40), (7, 42)),
        ],
        "constraints": [
            {"type": "At", "from": 0, "to": None, "bounds": [[0, 0], [50, 50]]},
            {"type": "At", "from": 1, "to": None, "bounds": [[0, 0], [10, 10]]},
            {"type": "Release", "from": 2, "to": None, "bounds": [[5, 40]]},
            {"type": "Duration", "from": 2, "to": None, "bounds": [[2, 2]]},
        ],
        "violations": [],
    }
    assert vp.validate(data, dom) == [
        "hard norm QuietNearSleepers: #2 RobotInteraction::FollowMe can overlap "
        "#1 SocialContext::Silent and #0 ChildLocation::Bedroom"
    ]
    # kept after the context, as the planner posts it: accepted
    data["constraints"].append({"type": "BeforeOrMeets", "from": 1, "to": 2, "bounds": []})
    data["activities"][2].update(start=[10, 40], end=[12, 42])
    assert vp.validate(data, dom) == []
    # overlapping the context and the scope, but never both at once: no moment of the norm
    data["activities"] = [
        _act(0, "ChildLocation", "Bedroom", "sensor", (12, 12), (50, 50)),
        _act(1, "SocialContext", "Silent", "context", (0, 0), (10, 10)),
        _act(2, "RobotInteraction", "FollowMe", "actuator", (5, 5), (20, 20)),
    ]
    data["constraints"] = [
        {"type": "At", "from": 0, "to": None, "bounds": [[12, 12], [50, 50]]},
        {"type": "At", "from": 1, "to": None, "bounds": [[0, 0], [10, 10]]},
        {"type": "At", "from": 2, "to": None, "bounds": [[5, 5], [20, 20]]},
    ]
    assert vp.validate(data, dom) == []


def test_an_inconsistent_network_is_reported_alone(trial2_norms) -> None:
    data, dom = copy.deepcopy(trial2_norms[0]), trial2_norms[1]
    display = _find(data, "DisplayFollowMe")
    move = next(a for a in data["activities"] if a["variable"] == "RobotMoveTo")
    # the display comes after the move (the operator) and now also before it
    data["constraints"].append(
        {"type": "Before", "from": display["id"], "to": move["id"], "bounds": []}
    )
    found = vp.validate(data, dom)
    assert len(found) == 1
    assert found[0].startswith("the network is inconsistent: negative cycle through ")
    assert f"#{display['id']}." in found[0] and f"#{move['id']}." in found[0]


def test_an_unknown_relation_type_and_malformed_constraints_are_caught(trial2_norms) -> None:
    data, dom = copy.deepcopy(trial2_norms[0]), trial2_norms[1]
    i, c = next((i, c) for i, c in enumerate(data["constraints"]) if c["type"] == "After")
    c["type"] = "Aftr"
    assert vp.validate(data, dom) == [
        f"constraint {i} (Aftr from {c['from']} to {c['to']}): unknown relation type 'Aftr'"
    ]
    c["type"] = "After"
    c["bounds"] = [[1, None], [1, None]]
    assert vp.validate(data, dom) == [
        f"constraint {i} (After from {c['from']} to {c['to']}): 2 bound group(s) where the "
        "relation takes 1"
    ]
    c["bounds"] = []
    c["to"] = 999
    assert vp.validate(data, dom) == [
        f"constraint {i} (After from {c['from']} to 999): no activity 999"
    ]


def test_a_role_or_value_the_domain_does_not_have_is_caught(trial2_norms) -> None:
    data, dom = copy.deepcopy(trial2_norms[0]), trial2_norms[1]
    move = next(a for a in data["activities"] if a["variable"] == "RobotMoveTo")
    move["role"] = "sensor"
    move["value"] = "Kitchen"
    assert vp.validate(data, dom)[:2] == [
        f"#{move['id']} RobotMoveTo::Kitchen: role sensor, the domain says actuator",
        f"#{move['id']} RobotMoveTo::Kitchen: Kitchen is not a value of RobotMoveTo",
    ]


def test_the_cli_reports_and_sets_the_exit_status(tmp_path: Path, trial2_norms, capsys) -> None:
    data = copy.deepcopy(trial2_norms[0])
    good = tmp_path / "good.json"
    good.write_text(json.dumps(data))
    assert vp.main([str(good), str(NORMS_DDL)]) == 0
    assert "valid (" in capsys.readouterr().out
    _find(data, "DisplayFollowMe")["value"] = "FollowMe"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    assert vp.main([str(bad), str(NORMS_DDL)]) == 1
    out = capsys.readouterr().out
    assert out.startswith("hard norm QuietNearSleepers: ")
    assert "1 problem(s)" in out


def test_the_horizon_is_taken_from_the_json_or_inferred(trial2_norms) -> None:
    data, dom = copy.deepcopy(trial2_norms[0]), trial2_norms[1]
    h = data.pop("horizon")
    assert vp.validate(data, dom) == []  # ongoing readings reach the horizon
    assert vp.validate(data, dom, horizon=h) == []
    found = vp.validate(data, dom, horizon=h + 1000)
    assert found and all("reported, the minimal network gives" in m for m in found)


def test_the_relation_table_agrees_with_smtplans_on_random_intervals() -> None:
    """Both tables must accept exactly the same interval pairs (default bounds)."""
    assert set(vp.RELATIONS) == set(SMTPLAN_RELATIONS)
    rng = random.Random(9)
    h = 12
    for name, theirs in SMTPLAN_RELATIONS.items():
        mine = vp.RELATIONS[name]
        assert mine.unary == theirs.unary, name
        assert mine.defaults == theirs.defaults, name
        for _ in range(300):
            a_s, b_s = rng.randint(0, h), rng.randint(0, h)
            pts = {
                "AS": a_s,
                "AE": rng.randint(a_s, h),
                "BS": b_s,
                "BE": rng.randint(b_s, h),
                "O": 0,
                "H": h,
            }
            ok_theirs = all(
                _holds(
                    pts, d.x, d.y, theirs.defaults[d.param] if d.param is not None else (d.lo, d.hi)
                )
                for d in theirs.diffs
            )
            ok_mine = all(
                _holds(pts, x, y, mine.defaults[b] if isinstance(b, int) else b)
                for x, y, b in mine.diffs
            )
            assert ok_mine == ok_theirs, (name, pts)


def _holds(pts: dict[str, int], x: str, y: str, bound: tuple[int | None, int | None]) -> bool:
    lo, hi = bound
    diff = pts[y] - pts[x]
    return (lo is None or diff >= lo) and (hi is None or diff <= hi)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("children", "robots", "norms", "seed"),
    [(1, 1, "hard", 1), (2, 1, "soft", 2), (2, 2, "hard", 3), (3, 2, "soft", 1), (4, 2, "hard", 5)],
)
def test_validator_passes_the_closed_loop_and_one_shot_plans(
    tmp_path: Path, children: int, robots: int, norms: str, seed: int
) -> None:
    gen = hg.generate(hg.spec_for(children, robots, seed=seed), episodes=2, norms=norms)
    _, path = gen.write(tmp_path)
    sc = load_scenario(path)
    ex = Executive(
        ExecutiveConfig.from_scenario(sc),
        ScriptedSensors(sc.readings()),
        BuiltinExecutor(),
        planner=plan,
    )
    checked, problems = 0, []
    t = 0
    while t <= gen.end:
        n = ex.solves
        ex.step(t)
        if ex.solves > n:
            assert ex.plan is not None
            problems += vp.validate(vp.plan_json(ex.plan), sc.domain)
            checked += 1
        t += sc.tick
    assert problems == []
    assert checked > 10
    # every skipping child was told, on the screen exactly when its roommate sleeps (the norm
    # forbids the sound; otherwise speaking costs less), then escorted and welcomed
    desc = gen.description
    for ep in gen.episodes:
        k = ep.child
        told = {d.split("::")[1] for d in ex.dispatched if d.endswith(f"FollowMe_{k}")}
        sleeps = desc.bedroom(k) in desc.sleeping
        assert told == {f"{'DisplayFollowMe' if sleeps else 'FollowMe'}_{k}"}, ex.dispatched
        assert any(d.endswith(f"::Child_{k}") for d in ex.dispatched)
        assert any(d.endswith(f"::Welcome_{k}") for d in ex.dispatched)
    # one-shot plans at moments of each episode, and of the snapshot
    for ep in gen.episodes:
        for at in (ep.start + 1000, ep.corridor + 1000, ep.school + 1000):
            p = plan(problem_at(sc, at))
            assert p.status is PlanStatus.PLAN
            assert vp.validate(vp.plan_json(p), sc.domain) == []
    snap = hg.snapshot(hg.spec_for(children, robots, seed=seed), norms=norms)
    _, snap_path = snap.write(tmp_path)
    ssc = load_scenario(snap_path)
    p = plan(problem_at(ssc, 1000))
    assert p.status is PlanStatus.PLAN
    assert vp.validate(vp.plan_json(p), ssc.domain) == []
