"""Did-you-mean suggestions and the echo of input values in messages."""

from __future__ import annotations

import pytest

from smtplan.core.words import echo, suggest, word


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


@pytest.mark.parametrize(
    ("value", "text"),
    [
        ("a" * 61, f"{'a' * 60!r}... (61 characters)"),
        (10**30, "a 31-digit integer"),
        (-(10**400), "a 401-digit integer"),
        (list(range(10)), "[0, 1, 2, 3, 4, 5, 6, 7, ... (10 entries)]"),
        ([[[[[1]]]]], "[[[[[...]]]]]"),
        ({"a b": 1, "c": "\r"}, "{'a b' = 1, c = '\\r'}"),
    ],
)
def test_echo_shortens_what_is_long_or_deep(value: object, text: str) -> None:
    assert echo(value) == text


def test_echo_of_a_deep_value_does_not_recurse_without_end() -> None:
    value: object = 1
    for _ in range(100_000):
        value = [value]
    assert echo(value) == "[[[[[...]]]]]"


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("Bedroom", "Bedroom"),
        ("Kitchen()", "Kitchen()"),
        ("Bed room", "'Bed room'"),
        ("a\nb", "'a\\nb'"),
        ("x\u2028", "'x\\u2028'"),
        ("", "''"),
        ("it's", '"it\'s"'),
    ],
)
def test_word_is_bare_only_for_plain_names(text: str, shown: str) -> None:
    assert word(text) == shown


def test_suggest_escapes_its_candidate_and_skips_long_words() -> None:
    assert suggest("a\nc", ["a\nb"]) == "; did you mean 'a\\nb'?"
    assert suggest("x" * 100, ["x" * 99]) == ""
