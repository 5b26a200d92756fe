"""The keyboard mode through a pseudo-terminal, and Ctrl-C during a run (real subprocesses)."""

from __future__ import annotations

import io
import json
import os
import pty
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from smtplan.app.run import run_scenario
from smtplan.ddl import load_domain
from smtplan.execution.sensors import keyboard_keys
from smtplan.scenario.loader import load_scenario
from tests.execution.helpers import DOMAINS, ROOT

SCENARIO = """domain = "{domain}"
horizon = 600000
tick = 200
end = 60000
"""


def test_keyboard_keys_follow_the_paper_experimenter() -> None:
    keys = keyboard_keys(load_domain(DOMAINS / "hospital.ddl"))
    assert keys == {
        "1": ("ChildLocation", "Bedroom"),
        "2": ("ChildLocation", "Corridor"),
        "3": ("ChildLocation", "School"),
        "s": ("OtherChild", "Sleeping"),
        "n": ("OtherChild", "None"),
    }


@pytest.mark.parametrize(
    ("keys", "value", "first"),
    [(b"12", "Corridor", "EscortTo::School"), (b"11", "Bedroom", "RobotMoveTo::Bedroom")],
)
def test_two_presses_for_one_sensor_in_one_tick_keep_the_last(
    tmp_path: Path, keys: bytes, value: str, first: str
) -> None:
    # regression: both presses became readings at the same time, an error that ended the run
    scenario = tmp_path / "kb.toml"
    scenario.write_text(SCENARIO.format(domain=DOMAINS / "hospital.ddl").replace("60000", "2000"))
    r, w = os.pipe()
    os.write(w, keys + b"n")
    os.close(w)
    with os.fdopen(r, "rb") as stream:
        status = io.StringIO()
        res = run_scenario(
            load_scenario(scenario),
            sensors="keyboard",
            keyboard_stream=stream,
            status_stream=status,
            timeline=False,
        )
    reads = [(e["t"], e["sensor"], e["value"]) for e in res.executive.log.of_type("reading")]
    assert reads == [(0, "ChildLocation", value), (0, "OtherChild", "None")]
    assert "last key" in status.getvalue()  # the legend says so
    assert res.summary["dispatched"][:1] == [first]  # the run reacts to the last key


def _wait_for(path: Path, pred, timeout: float = 30.0) -> list[dict]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists():
            evs = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
            if pred(evs):
                return evs
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting on {path}")


@pytest.mark.slow
def test_keyboard_presses_become_readings_and_the_run_reacts(tmp_path: Path) -> None:
    scenario = tmp_path / "kb.toml"
    scenario.write_text(SCENARIO.format(domain=DOMAINS / "hospital.ddl"))
    out = tmp_path / "out"
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "smtplan",
            "run",
            str(scenario),
            "--sensors",
            "keyboard",
            "--out",
            str(out),
        ],
        stdin=slave,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=ROOT,
    )
    os.close(slave)
    try:
        events = out / "events.jsonl"
        # the terminal is in cbreak mode once the run has started (the first plan is logged):
        # keys pressed before that are flushed when the mode is set (a fixed sleep raced it)
        _wait_for(events, lambda e: any(x["type"] == "plan" for x in e))
        os.write(master, b"1n")  # Tom in the bedroom, nobody sleeping
        evs = _wait_for(events, lambda e: any(x["type"] == "dispatch" for x in e))
        reads = [(e["sensor"], e["value"]) for e in evs if e["type"] == "reading"]
        assert reads == [("ChildLocation", "Bedroom"), ("OtherChild", "None")]
        assert next(e for e in evs if e["type"] == "dispatch")["activity"] == "RobotMoveTo::Bedroom"
        os.write(master, b"q")
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert proc.returncode == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dispatched"][0] == "RobotMoveTo::Bedroom"


@pytest.mark.slow
def test_ctrl_c_keeps_the_event_log_and_writes_the_summary(tmp_path: Path) -> None:
    scenario = tmp_path / "rt.toml"
    scenario.write_text(
        SCENARIO.format(domain=DOMAINS / "hospital.ddl")
        + (
            '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"]]\n'
            '[[sensor]]\nname = "OtherChild"\nreadings = [[0, "None"]]\n'
        )
    )
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "smtplan", "run", str(scenario), "--realtime", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=ROOT,
        # a job started in the background inherits SIGINT ignored (and Python keeps it so):
        # give the run the default disposition, as in a terminal
        preexec_fn=_default_sigint,
    )
    try:
        _wait_for(out / "events.jsonl", lambda e: any(x["type"] == "dispatch" for x in e))
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert b"Traceback" not in err
    lines = (out / "events.jsonl").read_text().splitlines()
    evs = [json.loads(x) for x in lines]  # every line is complete JSON
    assert evs[-1]["text"] == "interrupted"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["dispatched"][0] == "RobotMoveTo::Bedroom"


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
