"""A domain of one's own in the simulated world: the office floor and its knocking norm.

The world (``domains/office_world.toml``) has one person, Anna, in the resident's part: the
robot coming into her room disturbs her unless it knocked at the door shortly before.  The
world's side is checked behaviour by behaviour, then whole runs with the planner in the loop
check what is dispatched and whether Anna is disturbed, as the norms say.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import pytest

from smtplan.app.run import run_scenario
from smtplan.cli import main
from smtplan.core.norms import NormMode
from smtplan.execution.interfaces import FeedbackStatus
from smtplan.scenario.loader import load_scenario
from smtplan.sim.layout import WorldConfig
from smtplan.sim.world import SimWorld
from smtplan.sim.worldfile import load_world_config
from tests.sim.helpers import run

ROOT = Path(__file__).resolve().parents[2]
WORLD = ROOT / "domains" / "office_world.toml"
SCENARIO = ROOT / "experiments" / "trials" / "office.toml"
KNOCK_REQUIRED = Path(__file__).parent / "data" / "office-knock-required.ddl"

KNOCKS = [
    "RobotMoveTo::Door",
    "RobotInteraction::Knock",
    "RobotMoveTo::MeetingRoom",
    "RobotInteraction::ServeCoffee",
]
BARGES_IN = ["RobotMoveTo::MeetingRoom", "RobotInteraction::ServeCoffee"]


@pytest.fixture(scope="module")
def office() -> WorldConfig:
    return load_world_config(WORLD)


def _world(office: WorldConfig) -> SimWorld:
    scenario = load_scenario(SCENARIO)
    return SimWorld(office, seed=1, domain=scenario.domain)


def _anna(world: SimWorld) -> list[str]:
    """What the world's AnnaState sensor read, in order."""
    return [r.value for r in world.sensors.poll(world.now) if r.sensor == "AnnaState"]


def _world_events(world: SimWorld, kind: str) -> list[dict[str, Any]]:
    return [e for e in world.events() if e["type"] == kind]


def test_the_office_has_one_person_and_the_domains_sensors(office: WorldConfig) -> None:
    assert office.tom is None and office.john is not None and office.john.name == "Anna"
    assert office.body_names == ("robot", "Anna")
    world = _world(office)
    assert world.sensor_names == ("AnnaLocation", "AnnaState")
    first = {r.sensor: r.value for r in world.sensors.poll(0)}
    assert first == {"AnnaLocation": "MeetingRoom", "AnnaState": "Focused"}
    assert set(world.summary()["bodies"]) == {"robot", "Anna"} and world.summary()["tom"] is None


def test_knocking_first_keeps_her_undisturbed(office: WorldConfig) -> None:
    world = _world(office)
    world.sensors.poll(0)
    assert run(world, 1, "RobotMoveTo::Door", min_ms=1500).status is FeedbackStatus.SUCCEEDED
    assert run(world, 2, "RobotInteraction::Knock", min_ms=1000).status is FeedbackStatus.SUCCEEDED
    assert run(world, 3, "RobotMoveTo::MeetingRoom").status is FeedbackStatus.SUCCEEDED
    assert world.room_of("robot") == "MeetingRoom"
    assert [e["room"] for e in _world_events(world, "knock")] == ["MeetingRoom"]
    assert _world_events(world, "entered_announced") and not _world_events(world, "disturbed")
    assert _anna(world) == [] and world.john is not None and world.john.asleep


def test_coming_in_unannounced_disturbs_her(office: WorldConfig) -> None:
    world = _world(office)
    world.sensors.poll(0)
    assert run(world, 1, "RobotMoveTo::MeetingRoom").status is FeedbackStatus.SUCCEEDED
    (event,) = _world_events(world, "disturbed")
    assert (event["body"], event["cause"]) == ("Anna", "entry")
    assert _anna(world) == ["Disturbed"]


def test_a_knock_long_before_does_not_announce_the_robot(office: WorldConfig) -> None:
    world = _world(office)
    run(world, 1, "RobotMoveTo::Door")
    run(world, 2, "RobotInteraction::Knock")
    world.advance_to(world.now + 20_000)  # longer than her knock_ms (15 s)
    run(world, 3, "RobotMoveTo::MeetingRoom")
    assert len(_world_events(world, "disturbed")) == 1


@pytest.mark.parametrize(
    ("where", "reason"),
    [
        ("kitchen", "not at a door of MeetingRoom: the nearest is 7.12 m away (reach 1 m)"),
        ("inside", "the robot is already inside MeetingRoom"),
    ],
)
def test_the_robot_knocks_only_at_the_door(office: WorldConfig, where: str, reason: str) -> None:
    world = _world(office)
    if where == "inside":
        world.teleport("robot", office.place("meeting_spot"))
    fb = run(world, 1, "RobotInteraction::Knock")
    assert (fb.status, fb.reason) == (FeedbackStatus.FAILED, reason)
    assert not _world_events(world, "knock")


def test_serving_shows_the_message_and_turns_to_her(office: WorldConfig) -> None:
    world = _world(office)
    world.teleport("robot", office.place("meeting_spot"), angle=3.14)
    fb = run(world, 1, "RobotInteraction::ServeCoffee", min_ms=2000)
    assert fb.status is FeedbackStatus.SUCCEEDED
    (shown,) = _world_events(world, "display")
    assert (shown["message"], shown["room"]) == ("Coffee", "MeetingRoom")
    assert abs(world.angle("robot")) < 1.0  # she sits to the right (+x) of the spot


def _run(norms: NormMode, domain: Path | None = None) -> dict[str, Any]:
    scenario = load_scenario(SCENARIO, domain=domain)
    result = run_scenario(
        scenario, None, sim=True, norms=norms, timeline=False, status_stream=io.StringIO()
    )
    assert result.world is not None
    anna = [r.ref.value for r in result.executive.records.values() if r.ref.variable == "AnnaState"]
    return {
        "dispatched": result.summary["dispatched"],
        "failed": result.summary["failed"],
        "disturbed": [e for e in result.world.events() if e["type"] == "disturbed"],
        "anna": anna,
    }


@pytest.mark.slow
def test_without_norms_the_robot_barges_in_and_disturbs_her() -> None:
    out = _run(NormMode.OFF)
    assert out["dispatched"] == BARGES_IN and out["failed"] == []
    assert [e["cause"] for e in out["disturbed"]] == ["entry"]
    assert out["anna"] == ["Focused", "Disturbed"]


@pytest.mark.slow
@pytest.mark.parametrize("norms", [NormMode.HARD, NormMode.SOFT])
def test_knock_before_entering_keeps_her_undisturbed(norms: NormMode) -> None:
    out = _run(norms)
    assert out["dispatched"] == KNOCKS and out["failed"] == []
    assert out["disturbed"] == [] and out["anna"] == ["Focused"]


@pytest.mark.slow
def test_a_knock_the_domain_requires_is_done_at_the_door_in_the_closed_loop() -> None:
    out = _run(NormMode.OFF, domain=KNOCK_REQUIRED)
    assert out["dispatched"] == KNOCKS and out["failed"] == []
    assert out["disturbed"] == [] and out["anna"] == ["Focused"]


@pytest.mark.slow
def test_run_sim_runs_the_office(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    args = ["run", str(SCENARIO), "--sim", "--norms", "off", "--out", str(tmp_path)]
    assert main(args) == 0
    assert "office: dispatched RobotMoveTo::MeetingRoom" in capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["world"]["events"]["disturbed"] == 1
    assert set(summary["world"]["bodies"]) == {"robot", "Anna"}


def test_run_sim_with_a_domain_the_built_in_world_does_not_know(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    scenario = tmp_path / "shop.toml"
    scenario.write_text(
        f'domain = "{ROOT / "domains" / "office.ddl"}"\nhorizon = 60000\n\n[sim]\nseed = 2\n'
    )
    assert main(["run", str(scenario), "--sim"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(
        f"{scenario}:4:1: the built-in hospital world has no world action for the domain's "
        "behaviours RobotMoveTo::Door, RobotMoveTo::MeetingRoom, RobotInteraction::Knock, "
        "RobotInteraction::ServeCoffee: write a world file for this domain"
    )
    assert "\n" not in err and 'world = "my_world.toml"' in err
    # without a [sim] table the error is at the scenario's first line
    scenario.write_text(f'domain = "{ROOT / "domains" / "office.ddl"}"\nhorizon = 60000\n')
    assert main(["run", str(scenario), "--sim"]) == 2
    assert capsys.readouterr().err.startswith(f"{scenario}:1:1: the built-in hospital world")
