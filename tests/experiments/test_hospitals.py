"""The generator of hospitals: its domains read cleanly, it is deterministic in its seed, and
the peers benchmark gets the same problem from it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from smtplan.app import hospitals as hg
from smtplan.app.bench import peers
from smtplan.core.refs import ActivityRef
from smtplan.ddl import load_domain, parse_domain
from smtplan.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[2]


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


def test_the_peer_encoding_gets_the_generators_durations_and_costs(tmp_path: Path) -> None:
    # every problem handed to unified-planning carries the durations smtplan's domain states
    for pr in peers.problems(ROOT, False, tmp_path, 1000):
        situation = pr["situation"]
        assert situation["durations"] == {
            "move": hg.MOVE_MS,
            "tell": hg.TELL_MS,
            "welcome": hg.WELCOME_MS,
        }
        assert situation["display_cost"] == hg.DISPLAY_COST
        assert json.loads(json.dumps(situation))["skipping"] == situation["skipping"]
    trial2 = load_domain(ROOT / "domains" / "hospital-norms.ddl")
    assert trial2.cost(ActivityRef("RobotInteraction", "DisplayFollowMe")) == hg.DISPLAY_COST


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


def test_the_command_line_writes_the_domain_and_the_scenario(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert hg.main(["--children", "3", "--robots", "2", "--seed", "4", "--out", str(tmp_path)]) == 0
    spec = hg.spec_for(3, 2, seed=4)
    ddl, scenario = tmp_path / f"{spec.name}.ddl", tmp_path / f"{spec.name}.toml"
    assert capsys.readouterr().out == f"wrote {ddl} and {scenario}\n"
    assert ddl.read_text() == hg.generate(spec).ddl
    assert load_scenario(scenario).domain.name == "Hospital_R2_K3_B2"
