"""The examples of docs/api.md run: every ``python`` block, in order, as one program (the
blocks build on each other, as a notebook's cells do), from a folder that sees the checkout's
files and takes the outputs.  A block marked ``<!-- not run ... -->`` on the line before is
left out, with its reason; there is one such block (a study on a running Dask scheduler)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
API_MD = ROOT / "docs" / "api.md"

_BLOCK = re.compile(r"(?:^(<!-- not run[^\n]*-->)\n)?^```python\n(.*?)^```", re.M | re.S)


#: what the page's comments say of the values, checked after the examples ran
_CHECKS = """
assert summary.startswith("domain Office (message.ddl)") and data["norms"]
assert nap.horizon == 300_000 and dict(soft.norm_weights)["QuietNearSleepers"] == 2
assert p.now == 2000 and p.norms is smtplan.NormMode.SOFT
assert why.differs and why.added == ("RobotInteraction::FollowMe",)
assert why.removed == ("RobotInteraction::DisplayFollowMe",)
assert randomised.name == "randomised"
assert len(rows) == 18 and (result.ran, again.ran, again.cached) == (18, 0, 18)
print("checked")
"""


def blocks(text: str) -> tuple[list[str], list[str]]:
    """The ``python`` blocks of a Markdown text that run, and the reasons of those that do not."""
    run, left_out = [], []
    for m in _BLOCK.finditer(text):
        if m.group(1):
            left_out.append(m.group(1))
        else:
            run.append(m.group(2))
    return run, left_out


def test_blocks_are_found_and_marked_ones_left_out() -> None:
    text = "a\n```python\nx = 1\n```\n<!-- not run: why -->\n```python\ny\n```\n```toml\nz\n```\n"
    assert blocks(text) == (["x = 1\n"], ["<!-- not run: why -->"])


@pytest.mark.slow
def test_every_example_of_the_api_page_runs(tmp_path: Path) -> None:
    run, left_out = blocks(API_MD.read_text(encoding="utf-8"))
    assert left_out == ["<!-- not run by the tests: it needs a running scheduler -->"]
    assert len(run) >= 10
    for part in ("docs", "domains", "experiments"):
        (tmp_path / part).symlink_to(ROOT / part)
    # given with -c, as a notebook's cells are run: Dask's workers have no script to import
    program = "\n".join([*run, _CHECKS])
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", program],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.splitlines()[-1] == "checked"
    assert (tmp_path / "results" / "trial1" / "summary.json").is_file()
    assert (tmp_path / "results" / "message" / "runs.csv").is_file()
