"""The chain benchmark: a temporal network built one constraint at a time."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smtplan.app.bench import chain, targets


@pytest.mark.parametrize("mode", list(chain.Mode))
def test_every_way_of_building_the_chain_gives_the_recomputed_bounds(mode: chain.Mode) -> None:
    row = chain.measure(60, mode)
    assert row.agree and row.activities == 60
    stn = chain.build_chain(60, mode)
    assert stn.n_constraints == 60 + 59
    # 60 activities of 10 to 20 with gaps of at least 1: the last ends at 60 * 10 + 59 earliest
    last_end = max(range(stn.n_points), key=stn.earliest)
    assert stn.bounds(last_end) == (659, 6000)


def test_the_benchmark_prints_its_rows_and_writes_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "chain.json"
    assert chain.main(["--sizes", "30", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| forward | 30 |" in text and "| backward | 30 |" in text
    assert "5,000 activities built forward, one constraint at a time, <= 5 s: not measured" in text
    data = json.loads(out.read_text())
    assert [r["mode"] for r in data["rows"]] == [m.value for m in chain.Mode]
    assert data["targets"] == []
    assert chain.main(["--sizes", "5000", "--json", str(out)]) == 0
    (target,) = json.loads(out.read_text())["targets"]
    assert (target["key"], target["target"]) == ("chain", targets.CHAIN.label)
    assert isinstance(target["pass"], bool) and target["value"].endswith(" s")
    assert target["where"].startswith("of ") and "posting the 9,999 constraints" in target["where"]
