"""Seeds: the same seed gives the same world, byte for byte; another seed another play."""

from __future__ import annotations

import time
from pathlib import Path

from smtplan.sim.layout import WorldConfig
from smtplan.sim.recording import CSV_HEADER, read_trajectory_csv
from smtplan.sim.world import SimWorld
from tests.sim.helpers import tell_and_escort


def trial_csv(config: WorldConfig, seed: int, path: Path) -> bytes:
    world = SimWorld(config, seed=seed)
    tell_and_escort(world)
    world.advance_to(world.now + 5000)
    world.write_trajectory_csv(path)
    return path.read_bytes()


def test_same_seed_same_trajectories(hospital: WorldConfig, tmp_path: Path) -> None:
    first = trial_csv(hospital, 21, tmp_path / "a.csv")
    second = trial_csv(hospital, 21, tmp_path / "b.csv")
    assert first == second
    assert first.startswith((",".join(CSV_HEADER) + "\n").encode())


def test_same_seed_same_events(hospital: WorldConfig) -> None:
    runs = []
    for _ in range(2):
        world = SimWorld(hospital, seed=8)
        feedback = tell_and_escort(world)
        runs.append((feedback, world.events(), world.sensors.poll(world.now)))
    assert runs[0] == runs[1]


def test_different_seeds_different_play_positions(hospital: WorldConfig) -> None:
    def play(seed: int) -> list[tuple[float, float]]:
        world = SimWorld(hospital, seed=seed)
        world.advance_to(30_000)
        return [(s.x, s.y) for s in world.trajectory() if s.body == "Tom"]

    plays = [play(seed) for seed in (1, 2, 3)]
    assert plays[0][0] == plays[1][0] == plays[2][0]  # the same start place
    assert plays[0] != plays[1] and plays[1] != plays[2] and plays[0] != plays[2]
    assert play(1) == plays[0]


def test_trajectory_csv_round_trip(hospital: WorldConfig, tmp_path: Path) -> None:
    world = SimWorld(hospital, seed=0)
    world.advance_to(2000)
    samples = read_trajectory_csv(world.write_trajectory_csv(tmp_path / "trajectory.csv"))
    # every 200 ms from 0 to 2000, three bodies each
    assert [s.t_ms for s in samples] == [t for t in range(0, 2001, 200) for _ in range(3)]
    assert [s.body for s in samples[:3]] == ["robot", "Tom", "John"]
    assert samples[0].room == "School" and samples[2].room == "Bedroom"
    assert abs(samples[0].x - world.trajectory()[0].x) < 1e-4


def test_advance_is_idempotent(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    world.advance_to(5010)
    assert (world.now, world.steps) == (5000, 250)  # 20 ms steps, never past the target
    world.advance_to(5010)
    world.advance_to(3000)
    assert (world.now, world.steps) == (5000, 250)


def test_faster_than_fifty_times_real_time(hospital: WorldConfig) -> None:
    world = SimWorld(hospital, seed=0)
    start = time.process_time()  # CPU time: other processes on the machine do not count
    tell_and_escort(world)
    cpu = time.process_time() - start
    assert world.now / 1000 / cpu > 50


def test_summary_is_json_ready(hospital: WorldConfig) -> None:
    import json

    world = SimWorld(hospital, seed=1)
    tell_and_escort(world)
    summary = json.loads(json.dumps(world.summary()))
    assert summary["seed"] == 1 and summary["time_ms"] == world.now
    assert summary["bodies"]["Tom"]["room"] == "School"
    assert summary["tom"] in ("seating", "seated")
    assert summary["events"]["sound"] == 2
