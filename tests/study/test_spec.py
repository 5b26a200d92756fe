"""Study files: what they mean, and every mistake in them as one positioned line."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.app.study import expand, read_study
from smtplan.app.study.runner import cells, situations
from smtplan.cli import main
from tests.study import office

OK = 'scenario = "office.toml"\n'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            OK + "colour = 1\n",
            "2:1: unknown key 'colour' in the study (known: axes, name, random, sample, "
            "sample_seed, scenario, set, sim, stats, success)",
        ),
        (
            'scenario = "nowhere.toml"\n',
            "1:1: no such scenario file: 'nowhere.toml' (looked for {dir}/nowhere.toml)",
        ),
        ('[axes]\nnorms = ["hard"]\n', "1:1: missing key 'scenario' in the study"),
        (
            OK + '[axes]\nnorm = ["hard"]\n',
            "3:1: unknown setting 'norm'; did you mean 'norms'? (settings: norms, seed, end, "
            "weights.NAME, costs.NAME, sim.NAME, readings.NAME, planner.NAME)",
        ),
        (
            OK + '[axes]\nnorms = "hard"\n',
            "3:1: axis 'norms' must be a list of values or a table of named values, got 'hard'",
        ),
        (OK + "[axes]\nnorms = []\n", "3:1: axis 'norms' has no values"),
        (OK + '[axes]\nnorms = ["hard", "hard"]\n', "3:1: axis 'norms' gives a value twice"),
        (
            OK + '[axes]\nnorms = ["hard", "loud"]\n',
            "3:1: norms must be one of hard, soft, off, got 'loud'",
        ),
        (
            OK + '[axes]\n"weights.QuietDuringCall" = [1]\n',
            "3:1: no norm 'QuietDuringCall' in domain Office; did you mean 'QuietDuringCalls'?",
        ),
        (
            OK + '[axes]\n"sim.wake_prob" = [0.5]\n',
            "3:1: unknown [sim] key 'wake_prob'; did you mean 'wake_probability'? (known: world, "
            "broken, john_wakes_at, predict_wake, tom_reaction_ms, tom_start, wake_probability)",
        ),
        (
            OK + '[axes]\n"sim.wake_probability" = [2]\n',
            "3:1: sim.wake_probability = 2: 'sim.wake_probability' must be between 0 and 1, got 2",
        ),
        (OK + "[axes]\nseed = [1, -2]\n", "3:1: seed must be a non-negative integer, got -2"),
        (
            OK + '[axes]\n"readings.Door" = [[[0, "Open"]]]\n',
            "3:1: 'Door' is not a sensor of domain Office",
        ),
        (
            OK + '[axes]\n"readings.Desk" = [[[0]]]\n',
            '3:1: readings.Desk = [[0]]: a reading is [ms, "Value"] or [ms, "Value", '
            "expected_end], got [0]",
        ),
        (
            OK + '[axes]\n"costs.Robot::ShowNote" = [-1]\n',
            "3:1: costs.Robot::ShowNote = -1: a cost must be a non-negative integer, got -1",
        ),
        (
            OK + '[axes]\ncosts."Robo::ShowNote" = [1]\n',
            "2:1: Robo is not a variable of domain Office; did you mean 'Robot'?",
        ),
        (
            OK + "[axes]\nend = [90000]\n",
            "3:1: end = 90000: end must be between 0 and the horizon (60000 ms)",
        ),
        (
            OK + '[axes]\n"planner.timeout" = [5]\n',
            "3:1: unknown planner setting 'timeout'; did you mean 'timeout_ms'? (known: "
            "timeout_ms, max_depth)",
        ),
        (
            OK + 'sample = 9\n[axes]\nnorms = ["hard", "soft"]\n',
            "2:1: sample = 9 is more than the 2 cells of [axes]",
        ),
        (
            OK + "[axes]\nseed = [1]\n[set]\nseed = 2\n",
            "5:1: 'seed' is given in [axes] and in [set]: give it once",
        ),
        (
            OK + "[random]\nn = 2\nseed = { p = 0.5, integers = [1, 9] }\n",
            "4:1: 'seed' has p but no otherwise (the value when not drawn)",
        ),
        (
            OK + "[random]\nn = 2\nseed = { integers = [1, 9], choice = [1] }\n",
            "4:1: 'seed' in [random] needs exactly one of integers, uniform, choice, value",
        ),
        (
            OK + "[random]\nn = 2\nseed = { integers = [9, 1] }\n",
            "4:10: integers must be [low, high] with low <= high, got [9, 1]",
        ),
        (
            OK + "[random]\nn = 2\nseed = { integer = [1, 9] }\n",
            "4:1: unknown key 'integer' in 'seed'; did you mean 'integers'? (known: integers, "
            "uniform, choice, value, p, otherwise)",
        ),
        (OK + "[random]\nn = 2\n", "2:1: [random] draws nothing: give at least one setting"),
        (
            OK + "[stats]\nconfidence = 1.5\n",
            "3:1: 'stats.confidence' must be between 0 and 1, got 1.5",
        ),
        (
            OK + '[stats]\nreplicates = ["seeds"]\n',
            "3:1: replicates names 'seeds', which is not an axis",
        ),
        (
            OK + 'success = "Dsk::Occupied"\n',
            "2:1: Dsk is not a variable of domain Office; did you mean 'Desk'?",
        ),
    ],
)
def test_a_bad_study_file_is_one_positioned_line(
    text: str,
    message: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.chdir(tmp_path)
    office.write(tmp_path, text)
    assert main(["study", "study.toml", "--out", "out", "--quiet"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == "study.toml:" + message.format(dir=".").replace("./", "") + "\n"
    assert not (tmp_path / "out").exists()


def test_the_product_in_axis_order_and_the_replicates(tmp_path: Path) -> None:
    study = read_study(office.write(tmp_path))
    assert study.size == study.product_size == 30 and study.cell_axes == (
        "norms",
        "weights.QuietDuringCalls",
    )
    tasks = expand(study)
    assert [t.values for t in tasks[:2]] == [
        (("norms", "hard"), ("weights.QuietDuringCalls", 1), ("seed", 1)),
        (("norms", "hard"), ("weights.QuietDuringCalls", 1), ("seed", 2)),
    ]
    assert len({t.key for t in tasks}) == 30  # every run its own cache key
    assert [t.key for t in expand(read_study(tmp_path / "study.toml"))] == [t.key for t in tasks]


def test_a_seeded_sample_and_named_values(tmp_path: Path) -> None:
    text = (
        OK + "sample = 4\nsample_seed = 3\n[axes]\n"
        'norms = ["hard", "soft", "off"]\nseed = [1, 2, 3]\n'
        '"readings.Phone" = { ringing = [[0, "Ringing"]], silent = [[0, "Silent"]] }\n'
    )
    study = read_study(office.write(tmp_path, text))
    picked = cells(study)
    assert len(picked) == 4 and picked == cells(read_study(tmp_path / "study.toml"))
    assert picked == sorted(picked, key=lambda c: expand_index(study, c))
    assert study.axes[2].labels == ("ringing", "silent")


def expand_index(study, cell):  # type: ignore[no-untyped-def]
    import itertools

    product = list(
        itertools.product(*[list(zip(itertools.repeat(a.key), a.values)) for a in study.axes])
    )
    return product.index(cell)


def test_random_situations_draw_in_file_order(tmp_path: Path) -> None:
    text = (
        OK + "[random]\nn = 3\nrandom_seed = 7\n"
        '"sim.wake_probability" = { uniform = [0.2, 0.8] }\n'
        "seed = { p = 0.5, integers = [1, 100], otherwise = 0 }\n"
        '"weights.QuietDuringCalls" = { choice = [1, 5, 10] }\n'
        '[axes]\nnorms = ["hard", "off"]\n'
    )
    study = read_study(office.write(tmp_path, text))
    import numpy as np

    rng = np.random.default_rng(7)
    expected = []
    for _ in range(3):
        wake = float(rng.uniform(0.2, 0.8))
        u, k = float(rng.random()), int(rng.integers(1, 101))
        w = [1, 5, 10][int(rng.integers(0, 3))]
        expected.append(
            (
                ("sim.wake_probability", wake),
                ("seed", k if u < 0.5 else 0),
                ("weights.QuietDuringCalls", w),
            )
        )
    assert situations(study) == expected
    tasks = expand(study)
    assert len(tasks) == 6 and [t.situation for t in tasks] == [0, 0, 1, 1, 2, 2]
