"""A scenario's [sim] table: read once with the scenario, typed, every value with its place."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.errors import ScenarioError
from smtplan.scenario.loader import load_scenario
from smtplan.scenario.simtable import SIM_KEYS, WORLD_SETTINGS, SimKind, SimTable, sim_table_from

DOMAINS = Path(__file__).resolve().parents[2] / "domains"

SIM = """\
[sim]
seed = 3
world = "worlds/office.toml"
broken = ["display"]
wake_probability = 1
john_wakes_at = 90000
predict_wake = false
tom_reaction_ms = [500, 600]
tom_start = "corridor_wait"
"""


def scenario_with(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(f'domain = "{DOMAINS / "hospital.ddl"}"\nhorizon = 600000\n' + text)
    return path


def test_every_key_is_read_with_its_type_and_place(tmp_path: Path) -> None:
    path = scenario_with(tmp_path, SIM)
    table = load_scenario(path).sim
    assert table is not None
    assert table.seed == 3
    assert table.world == str(tmp_path / "worlds" / "office.toml")
    assert (table.world_pos.line, table.pos.line) == (5, 3)
    values = {s.key: s.value for s in table.settings}
    assert values == {
        "broken": ("display",),
        "wake_probability": 1.0,
        "john_wakes_at": 90000,
        "predict_wake": False,
        "tom_reaction_ms": (500, 600),
        "tom_start": "corridor_wait",
    }
    assert type(values["wake_probability"]) is float
    # in file order, each placed at its key
    assert [s.key for s in table.settings] == list(values)
    assert [s.pos.line for s in table.settings] == list(range(6, 12))
    assert all(s.pos.file == str(path) for s in table.settings)
    assert table.setting("tom_start").kind is SimKind.NAME
    assert table.setting("nothing") is None


def test_the_schema_covers_every_key() -> None:
    assert set(SIM_KEYS) == {"seed", "world", *WORLD_SETTINGS}


def test_a_scenario_without_sim_has_none(tmp_path: Path) -> None:
    assert load_scenario(scenario_with(tmp_path, "")).sim is None
    empty = load_scenario(scenario_with(tmp_path, "[sim]\n")).sim
    assert empty == SimTable()


def test_a_table_merged_over_another_replaces_what_it_sets(tmp_path: Path) -> None:
    base = load_scenario(scenario_with(tmp_path, SIM)).sim
    assert base is not None
    over = sim_table_from({"seed": 9, "tom_start": "tom_start", "john_wakes_at": 0}, tmp_path)
    merged = base.merged(over)
    assert (merged.seed, merged.world) == (9, base.world)
    values = {s.key: s.value for s in merged.settings}
    assert (values["tom_start"], values["john_wakes_at"], values["broken"]) == (
        "tom_start",
        0,
        ("display",),
    )
    # what the run sets comes from code: it has no place in the scenario
    assert merged.setting("tom_start").pos is None
    assert merged.setting("broken").pos is not None
    assert SimTable().merged(SimTable()) == SimTable()


def test_a_world_path_given_in_code_is_relative_to_the_base(tmp_path: Path) -> None:
    assert sim_table_from({"world": "w.toml"}, tmp_path).world == str(tmp_path / "w.toml")


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"seed": -1}, "'sim.seed' must be at least 0, got -1"),
        ({"wake_probability": "high"}, "'sim.wake_probability' must be a number, got 'high'"),
        (
            {"colour": 1},
            "unknown key 'colour' in [sim] (known: broken, john_wakes_at, predict_wake, seed, "
            "tom_reaction_ms, tom_start, wake_probability, world)",
        ),
    ],
)
def test_a_table_given_in_code_is_checked_too(
    tmp_path: Path, values: dict[str, object], message: str
) -> None:
    with pytest.raises(ScenarioError) as info:
        sim_table_from(values, tmp_path)
    assert str(info.value) == message
