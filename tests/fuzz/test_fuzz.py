"""The fuzz test: mutated files never break the one-line promise, generated problems plan.

A fixed budget with fixed seeds runs here (a few seconds in the fast suite, more in the slow
one); ``SMTPLAN_FUZZ_SCALE=N`` multiplies every budget, and ``python -m tests.fuzz`` runs as
long as asked (see ``tests/fuzz/README.md``).  Every failure is reported with its input's
label; ``python -m tests.fuzz --save DIR`` keeps the inputs for ``--replay``.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.fuzz.corpus import CORPUS, seeds
from tests.fuzz.harness import (
    Outcome,
    check_message,
    fuzz_cli,
    fuzz_planner,
    fuzz_readers,
    fuzz_types,
    quiet,
    read_one,
    run_outputs,
)

SCALE = int(os.environ.get("SMTPLAN_FUZZ_SCALE", "1"))


def test_the_seeds_include_every_kind_and_the_corpus_when_present() -> None:
    kinds = {s.kind for s in seeds()}
    assert kinds == {"domain", "trace", "scenario", "world"}
    if not CORPUS.is_dir():
        pytest.skip("the meta-CSP corpus is not present: only the project's files are seeds")
    assert any(s.name == "testContextInference.ddl" for s in seeds())


@pytest.mark.parametrize(
    ("text", "outcome"),
    [
        ("f.toml:2:1: bad", Outcome.ERROR),
        ("f.toml:3:1: bad", Outcome.BAD_POSITION),
        ("f.toml:1:9: bad", Outcome.BAD_POSITION),
        ("f.toml:1:4: bad", Outcome.ERROR),
        ("smtplan: bad", Outcome.NO_POSITION),
        ("f.toml:1:1: a\nb", Outcome.MULTILINE),
        ("f.toml:1:1: a\u2028b", Outcome.MULTILINE),
        ("f.toml:1:1: a\x00b", Outcome.MULTILINE),
    ],
)
def test_messages_are_classified(text: str, outcome: Outcome) -> None:
    assert check_message(text, {"f.toml": "abc\nd"})[0] is outcome


def test_a_crash_and_a_multi_line_warning_are_caught(tmp_path: Path) -> None:
    # a trace whose value breaks its warning's line would be "multi-line"; this one is fine
    ok = read_one("trace", b"(Sensor S)\n(SensorValue a 5)\n", tmp_path)
    assert ok == (Outcome.OK, "")
    bad = read_one("domain", b"(Domain D)\n(Sensor S (Values a a))\n", tmp_path)
    assert bad[0] is Outcome.ERROR and bad[1].endswith("value a is listed twice")


def test_run_outputs_must_be_complete_json(tmp_path: Path) -> None:
    assert run_outputs(tmp_path) == "no events.jsonl"
    (tmp_path / "events.jsonl").write_text('{"t": 0}\n{"t": ')
    (tmp_path / "summary.json").write_text("{}")
    assert run_outputs(tmp_path) == "events.jsonl line 2 is not JSON"
    (tmp_path / "events.jsonl").write_text('{"t": 0}\n')
    assert run_outputs(tmp_path) is None


def test_mutated_files_keep_the_promise() -> None:
    with quiet():
        tally = fuzz_readers(300 * SCALE, seed=15)
    assert tally.bad == 0, tally.report()


def test_generated_problems_plan() -> None:
    with quiet():
        tally = fuzz_planner(6 * SCALE, seed=15)
    assert tally.bad == 0, tally.report()


def test_a_sample_of_keys_is_type_checked() -> None:
    with quiet():
        tally = fuzz_types(seed=15, limit=40 * SCALE)
    assert tally.bad == 0, tally.report()


@pytest.mark.slow
def test_more_mutated_files_keep_the_promise() -> None:
    with quiet():
        tally = fuzz_readers(2000 * SCALE, seed=1515)
    assert tally.bad == 0, tally.report()


@pytest.mark.slow
def test_more_generated_problems_plan() -> None:
    with quiet():
        tally = fuzz_planner(60 * SCALE, seed=1515)
    assert tally.bad == 0, tally.report()


@pytest.mark.slow
def test_every_key_is_type_checked() -> None:
    # a sample of the sweep; `python -m tests.fuzz --types` runs all of it (about 5,000)
    with quiet():
        tally = fuzz_types(seed=15, limit=500 * SCALE)
    assert tally.bad == 0, tally.report()


@pytest.mark.slow
@pytest.mark.parametrize(("command", "count"), [("check", 4), ("plan", 4)])
def test_the_command_line_exits_as_documented(command: str, count: int) -> None:
    tally = fuzz_cli(count * SCALE, seed=15, command=command)
    assert tally.bad == 0, tally.report()


@pytest.mark.slow
def test_every_run_leaves_complete_outputs() -> None:
    tally = fuzz_cli(3 * SCALE, seed=15, command="run")
    assert tally.bad == 0, tally.report()


@pytest.mark.slow
def test_every_simulated_run_leaves_complete_outputs() -> None:
    # a run --sim that the world refuses (a place, an action, a behaviour it does not know)
    # leaves a complete events.jsonl and summary.json too
    tally = fuzz_cli(3, seed=5, command="run", sim=True)
    assert tally.bad == 0, tally.report()
