"""Did-you-mean suggestions and the echo of input values in messages."""

from __future__ import annotations

import pytest

from smtplan.core.words import echo, suggest


@pytest.mark.parametrize(
    ("word", "candidates", "hint"),
    [
        ("duration", ["Duration", "Deadline"], "; did you mean 'Duration'?"),
        ("Deadlin", ["Duration", "Deadline"], "; did you mean 'Deadline'?"),
        ("wake_prob", ["wake_probability", "seed"], "; did you mean 'wake_probability'?"),
        ("xyz", ["Duration", "Deadline"], ""),
        ("a", [], ""),
    ],
)
def test_suggest(word: str, candidates: list[str], hint: str) -> None:
    assert suggest(word, candidates) == hint


@pytest.mark.parametrize(
    ("value", "text"),
    [
        ("x", "'x'"),
        ("a\nb\u2028\x00", "'a\\nb\\u2028\\x00'"),
        (True, "true"),
        (False, "false"),
        (3, "3"),
        (1.5, "1.5"),
        (float("nan"), "nan"),
        ([1, "a", [True]], "[1, 'a', [true]]"),
        ((1, 2), "[1, 2]"),
        ({"k": 3, "s": "v"}, "{k = 3, s = 'v'}"),
    ],
)
def test_echo_writes_a_value_on_one_line(value: object, text: str) -> None:
    assert echo(value) == text
    assert "\n" not in echo(value)
