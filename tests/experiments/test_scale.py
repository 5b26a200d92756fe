"""The hospital generator and the independent plan validator (issue 9).

The generator's domains must read cleanly and be deterministic; the validator must accept the
planner's real plans on small generated hospitals (closed loop and one-shot) and reject crafted
bad plans with exact messages.
"""

from __future__ import annotations

import copy
import json
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "experiments"))

import bench_scaling  # noqa: E402
import hospital_gen as hg  # noqa: E402
import peers  # noqa: E402
import validate_plan as vp  # noqa: E402

from smtplan.core.relations import RELATIONS as SMTPLAN_RELATIONS  # noqa: E402
from smtplan.ddl import load_domain, parse_domain  # noqa: E402
from smtplan.execution.config import ExecutiveConfig  # noqa: E402
from smtplan.execution.executive import Executive  # noqa: E402
from smtplan.execution.executors import BuiltinExecutor  # noqa: E402
from smtplan.execution.sensors import ScriptedSensors  # noqa: E402
from smtplan.planning.snapshot import problem_at  # noqa: E402
from smtplan.planning.solve import plan  # noqa: E402
from smtplan.scenario.loader import load_scenario  # noqa: E402

NORMS_DDL = ROOT / "domains" / "hospital-norms.ddl"
TRIAL2 = ROOT / "experiments" / "trials" / "trial2.toml"


def _json(p: Any) -> dict[str, Any]:
    data = p.to_json()
    data["horizon"] = p.horizon
    data["new"] = [a.id for a in p.activities if a.new]
    return data


# -- the generator ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "spec",
    [
        hg.HospitalSpec(1, 1, 1, 1),
        hg.HospitalSpec(2, 3, 2, 7, sleeping=1.0),
        hg.spec_for(8, 4, seed=3),
        hg.spec_for(17, 3, seed=5, sleeping=0.0),
    ],
    ids=lambda s: s.name,
)
def test_generated_domains_read_without_diagnostics(spec: hg.HospitalSpec) -> None:
    gen = hg.generate(spec, episodes=2)
    dom = parse_domain(gen.ddl, f"{spec.name}.ddl")
    assert dom.diagnostics == ()
    k, b = spec.children, spec.robots
    assert len(dom.norms) == k
    # SkippingSchool per robot and behaviour, Engaged and InTheSchool per robot, three
    # interactions and an escort per robot and child, a move per robot and place, two
    # social contexts per bedroom
    assert len(dom.operators) == 2 * b * k + 2 * b * k + 4 * b * k + b * (spec.rooms + 1) + 2 * (
        spec.rooms
    )
    for child in gen.description.children:
        norm = dom.norm(f"QuietRoom_{child.bedroom}_Child_{child.index}")
        assert norm is not None and norm.weight == hg.NORM_WEIGHT
        assert str(norm.scope) == f"ChildLocation_{child.index}::Bedroom"


def test_check_command_accepts_a_written_domain(tmp_path: Path) -> None:
    ddl, scenario = hg.generate(hg.spec_for(4, 2), episodes=1).write(tmp_path)
    out = subprocess.run(
        [sys.executable, "-m", "smtplan", "check", str(ddl)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert out.stderr == ""
    sc = load_scenario(scenario)
    assert sc.diagnostics == ()
    assert [r for r in sc.readings()] == sorted(sc.readings(), key=lambda r: (r.time, r.sensor))


def test_same_seed_same_text_and_other_seeds_differ() -> None:
    spec = hg.spec_for(12, 3, seed=4)
    a, b = hg.generate(spec, episodes=5), hg.generate(spec, episodes=5)
    assert (a.ddl, a.scenario_toml, a.readings, a.description) == (
        b.ddl,
        b.scenario_toml,
        b.readings,
        b.description,
    )
    others = {hg.generate(hg.spec_for(12, 3, seed=s), episodes=5).scenario_toml for s in range(6)}
    assert len(others) == 6


def test_the_peer_encoding_states_the_generators_durations_and_costs() -> None:
    assert (peers.MOVE_MS, peers.TELL_MS, peers.WELCOME_MS, peers.DISPLAY_COST) == (
        hg.MOVE_MS,
        hg.TELL_MS,
        hg.WELCOME_MS,
        hg.DISPLAY_COST,
    )


def test_layout_spreads_children_and_episodes_cycle() -> None:
    spec = hg.HospitalSpec(3, 8, 1, seed=2)
    desc = hg.describe(spec)
    sizes = sorted(len(desc.children_in(r)) for r in range(1, 4))
    assert sizes == [2, 3, 3]
    assert hg.Description.from_dict(json.loads(json.dumps(desc.to_dict()))) == desc
    eps = hg.episodes_for(spec, 10, 90_000)
    assert sorted(e.child for e in eps[:8]) == list(range(1, 9))
    assert [e.child for e in eps[8:]] == [e.child for e in eps[:2]]
    assert hg.describe(hg.HospitalSpec(4, 4, 1, 1, sleeping=1.0)).sleeping == (1, 2, 3, 4)
    assert hg.describe(hg.HospitalSpec(4, 4, 1, 1, sleeping=0.0)).sleeping == ()
    with pytest.raises(ValueError, match="children must be at least 1"):
        hg.HospitalSpec(1, 0, 1, 1)


# -- the validator on real plans -----------------------------------------------------------------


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
            problems += vp.validate(_json(ex.plan), sc.domain)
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
            assert p.status == "plan"
            assert vp.validate(_json(p), sc.domain) == []
    snap = hg.snapshot(hg.spec_for(children, robots, seed=seed), norms=norms)
    _, snap_path = snap.write(tmp_path)
    ssc = load_scenario(snap_path)
    p = plan(problem_at(ssc, 1000))
    assert p.status == "plan"
    assert vp.validate(_json(p), ssc.domain) == []


@pytest.mark.parametrize(("children", "robots"), [(4, 2), (8, 2)])
def test_the_same_problem_gets_the_same_plan_every_time(
    tmp_path: Path, children: int, robots: int
) -> None:
    # these hospitals have many equally good plans (which robot, which order); planning one
    # repeatedly in one process must not let earlier solves pick among them
    snap = hg.snapshot(hg.spec_for(children, robots))
    _, path = snap.write(tmp_path)
    problem = problem_at(load_scenario(path), 1000)
    answers = {json.dumps(plan(problem).to_json(), sort_keys=True) for _ in range(6)}
    assert len(answers) == 1


def _plan_json(problem: Any) -> str:
    return json.dumps(plan(problem).to_json(), sort_keys=True)


def test_a_forked_worker_plans_like_its_parent(tmp_path: Path) -> None:
    # the next Z3 context is made on a background thread; a fork right after a solve (the
    # experiments' process pool) must neither hang nor change the answer
    import multiprocessing

    snap = hg.snapshot(hg.spec_for(4, 2))
    _, path = snap.write(tmp_path)
    problem = problem_at(load_scenario(path), 1000)
    mine = _plan_json(problem)
    with multiprocessing.get_context("fork").Pool(2) as pool:
        theirs = pool.map(_plan_json, [problem] * 4, chunksize=1)
    assert set(theirs) == {mine}


def test_the_plan_ends_as_early_as_the_critical_path_allows(tmp_path: Path) -> None:
    # one robot, one child skipping school, one in the school: the robot goes to the bedroom
    # (1.5 s) and says FollowMe (2 s), which cannot end before 4501; welcoming the other child
    # fits in while it travels, so the earliest plan ends there (welcoming first ends at 5501)
    snap = hg.snapshot(hg.spec_for(2, 1))
    _, path = snap.write(tmp_path)
    p = plan(problem_at(load_scenario(path), 1000))
    ends = {str(a.ref): a.end[0] for a in p.activities if a.new and a.role.name == "ACTUATOR"}
    assert max(ends.values()) == ends["Interaction_1::FollowMe_1"] == 4501
    assert ends["Interaction_1::Welcome_2"] <= 2501


# -- the validator on crafted bad plans ----------------------------------------------------------


@pytest.fixture(scope="module")
def trial2_norms() -> tuple[dict[str, Any], Any]:
    """Trial 2 at 2 s on the first-class-norms domain: a real plan and its domain."""
    sc = load_scenario(TRIAL2, domain=NORMS_DDL)
    p = plan(problem_at(sc, 2000))
    data = _json(p)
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


# -- the validator's relation table against smtplan's ------------------------------------------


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


def test_the_scaling_exponent_is_the_slope_in_log_log() -> None:
    rows = [
        {"children": k, "robots": 2, "activities": 4 * k + 7, "median_ms": 0.5 * (4 * k + 7) ** 1.5}
        for k in (1, 4, 8, 16, 32, 64)
    ]
    rows[0]["median_ms"] = rows[1]["median_ms"] = 1000.0  # outside K = 8..64: not fitted
    rows.append({"children": 16, "robots": 4, "activities": 71, "median_ms": 50.0})
    assert bench_scaling.fit_exponent(rows, 2) == pytest.approx(1.5)
    assert bench_scaling.fit_exponent(rows, 4) is None  # one point
    assert bench_scaling.fit_exponent(rows, 8) is None
