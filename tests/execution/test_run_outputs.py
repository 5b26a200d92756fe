"""What a run writes as it goes: the world's events and trajectories streamed in time order."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import pytest

from smtplan.app.run import run_scenario
from smtplan.scenario.loader import load_scenario
from tests.execution.helpers import TRIALS

pytest.importorskip("pymunk")


def _jsonl(path: Path) -> list[dict[str, Any]]:
    return [json.loads(x) for x in path.read_text().splitlines()]


@pytest.mark.slow
def test_a_sim_run_streams_world_events_and_trajectories_in_time_order(tmp_path: Path) -> None:
    from smtplan.sim.recording import format_trajectory_csv

    out = tmp_path / "out"
    mid: dict[str, Any] = {}

    def peek(ex) -> bool:
        # what is on disk after the tick at 30 s: what a run killed then would leave
        if ex.now == 30000:
            mid["events"] = _jsonl(out / "events.jsonl")
            mid["rows"] = (out / "trajectory.csv").read_text().splitlines()
        return False

    r = run_scenario(
        load_scenario(TRIALS / "trial1.toml"),
        out,
        sim=True,
        timeline=False,
        status_stream=io.StringIO(),
        stop=peek,
    )
    evs = _jsonl(out / "events.jsonl")
    times = [e["t"] for e in evs]
    assert times == sorted(times)
    world = [i for i, e in enumerate(evs) if e["type"] == "world"]
    other = [i for i, e in enumerate(evs) if e["type"] != "world"]
    assert world and other[0] < world[0] < other[-1]  # interleaved, not appended at the end
    assert {evs[i]["what"] for i in world} >= {"sound", "tom_told"}
    # mid-run: the world's events and samples up to 30 s were already written
    early = mid["events"]
    assert early == evs[: len(early)]
    assert any(e["type"] == "world" for e in early) and max(e["t"] for e in early) <= 30000
    rows = mid["rows"]
    assert rows[0] == "t_ms,body,x,y,angle,room" and rows[-1].startswith("30000,")
    # the streamed file is the world's trajectory, byte for byte
    assert (out / "trajectory.csv").read_text() == format_trajectory_csv(r.world.trajectory())
