"""Both paper trials end to end in the simulated world, with the planner in the loop."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from smtplan.app.paper import EXPECTED as PAPER
from smtplan.app.run import run_scenario
from smtplan.cli import main
from smtplan.core.norms import NormMode
from smtplan.scenario.loader import load_scenario
from smtplan.viz.live import LiveView

ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "experiments" / "trials"

EXPECTED = {n: list(seq) for n, seq in PAPER.items()}


@pytest.mark.slow
@pytest.mark.parametrize("domain", ["hospital.ddl", "hospital-norms.ddl"])
@pytest.mark.parametrize("n", [1, 2])
def test_paper_trials_in_the_simulated_world(n: int, domain: str) -> None:
    scenario = load_scenario(TRIALS / f"trial{n}.toml", domain=ROOT / "domains" / domain)
    r = run_scenario(
        scenario, None, sim=True, norms=NormMode.HARD, timeline=False, status_stream=io.StringIO()
    )
    assert r.summary["dispatched"] == EXPECTED[n]
    assert r.summary["failed"] == []
    assert r.world.room_of("Tom") == "School"
    if n == 2:
        assert r.world.john.asleep  # hard norms: nobody woke him
    # the readings came from the world, not from the scenario's script
    sources = {e.get("activity") for e in r.executive.log.of_type("reading")}
    assert "ChildLocation::Corridor" in sources


@pytest.mark.slow
def test_run_sim_writes_the_trajectories(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert (
        main(["run", str(TRIALS / "trial1.toml"), "--sim", "--seed", "3", "--out", str(tmp_path)])
        == 0
    )
    with (tmp_path / "trajectory.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert {r["body"] for r in rows} == {"robot", "Tom", "John"}
    assert {r["room"] for r in rows if r["body"] == "Tom"} >= {"Bedroom", "Corridor", "School"}
    assert "trial 1: dispatched RobotMoveTo::Bedroom" in capsys.readouterr().out
    for name in ("events.jsonl", "summary.json", "timeline.png"):
        assert (tmp_path / name).stat().st_size > 0


@pytest.mark.slow
def test_the_live_view_draws_world_and_timeline() -> None:
    scenario = load_scenario(TRIALS / "trial2.toml")
    views = []

    def make(world, title):
        v = LiveView(world, title, every=10, interactive=False)
        views.append(v)
        return v

    run_scenario(
        scenario, None, sim=True, timeline=False, end=30000, view=make, status_stream=io.StringIO()
    )
    (view,) = views
    assert view.frames == 4  # ticks 0, 10, 20 and 30 s
    assert view.ax_world.get_title().startswith("trial 2")
    assert view.ax_time.get_yticklabels()[0].get_text() == "Time"
    view.close()


@pytest.mark.parametrize(
    ("sim", "message"),
    [
        ('world = "nowhere.toml"', "no such world file: {dir}/nowhere.toml"),
        (
            'broken = ["screen"]',
            "unknown action 'screen' in 'sim.broken' (actions: display, escort, knock, move_to, "
            "say, wait)",
        ),
        ('seed = "one"', "'sim.seed' must be an integer, got 'one'"),
    ],
)
def test_a_sim_table_the_world_refuses_is_one_line_in_the_scenario(
    tmp_path: Path, capsys: pytest.CaptureFixture, sim: str, message: str
) -> None:
    text = (TRIALS / "trial1.toml").read_text().replace("../../domains", str(ROOT / "domains"))
    head = text.split("[sim]")[0]
    path = tmp_path / "s.toml"
    path.write_text(head + "[sim]\n" + sim + "\n")
    line = head.count("\n") + 2
    assert main(["run", str(path), "--sim", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"{path}:{line}:1: {message.format(dir=tmp_path)}"]


def test_the_sim_table_reaches_the_world(tmp_path: Path) -> None:
    text = (TRIALS / "trial2.toml").read_text().replace("../../domains", str(ROOT / "domains"))
    path = tmp_path / "s.toml"
    path.write_text(text.replace("seed = 1", 'seed = 4\nbroken = ["display"]\njohn_wakes_at = 0'))
    scenario = load_scenario(path)
    quiet = {"timeline": False, "status_stream": io.StringIO(), "end": 1000, "sim": True}
    world = run_scenario(scenario, None, **quiet).world
    assert (world.seed, world.config.broken, world.john.asleep) == (4, {"display"}, False)
    # the command line's seed wins; a run's own settings replace the scenario's
    world = run_scenario(
        scenario, None, seed=7, sim_overrides={"broken": [], "tom_start": "corridor_wait"}, **quiet
    ).world
    assert (world.seed, world.config.broken, world.config.tom.start) == (7, set(), "corridor_wait")
    assert world.config.john.wakes_at == 0
