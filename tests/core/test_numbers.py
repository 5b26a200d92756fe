"""The one checked reader of numbers: integers and decimals within one range, with positions."""

from __future__ import annotations

from decimal import Decimal

import pytest

from smtplan.core.errors import DDLSemanticError, SourcePos
from smtplan.core.numbers import LIMIT, decimal_text, integer_text, range_problem, spell

AT = SourcePos("d.ddl", 3, 7)
RANGE = "(numbers are at most 1000000000000000 in magnitude)"


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("0", 0),
        ("-5", -5),
        ("007", 7),
        (str(LIMIT), LIMIT),
        (f"-{LIMIT}", -LIMIT),
        ("0" * 50 + "1", 1),
    ],
)
def test_integers_in_range(text: str, value: int) -> None:
    assert integer_text(text, AT, DDLSemanticError) == value


@pytest.mark.parametrize("text", ["", "+5", "1_000", "1.5", "1e3", "INF", "-", "five", "٣"])
def test_what_is_not_an_integer(text: str) -> None:
    assert integer_text(text, AT, DDLSemanticError) is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (str(LIMIT + 1), f"1000000000000001 is out of range {RANGE}"),
        ("9" * 20, f"99999999999999999999 is out of range {RANGE}"),
        # refused before Python's int() would refuse it (4300 digits) or take its time
        ("9" * 5000, f"a 5000-digit number is out of range {RANGE}"),
        ("-" + "9" * 100000, f"a 100000-digit number is out of range {RANGE}"),
    ],
)
def test_integers_out_of_range_are_refused_at_their_position(text: str, message: str) -> None:
    with pytest.raises(DDLSemanticError) as info:
        integer_text(text, AT, DDLSemanticError)
    assert str(info.value) == f"d.ddl:3:7: {message}"


@pytest.mark.parametrize(
    ("text", "value"),
    [("2.5", Decimal("2.5")), ("-3", Decimal(-3)), ("1e3", Decimal(1000)), (".5", Decimal("0.5"))],
)
def test_decimals(text: str, value: Decimal) -> None:
    assert decimal_text(text, AT, DDLSemanticError) == value


@pytest.mark.parametrize("text", ["", "1.2.3", "e5", "nan", "inf", "1,5", "+1"])
def test_what_is_not_a_decimal(text: str) -> None:
    assert decimal_text(text, AT, DDLSemanticError) is None


@pytest.mark.parametrize("text", ["1e16", "1" + "0" * 16 + ".5", "9" * 200, "1e999999999"])
def test_decimals_out_of_range(text: str) -> None:
    with pytest.raises(DDLSemanticError, match=r"^d\.ddl:3:7: .* is out of range"):
        decimal_text(text, AT, DDLSemanticError)


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        (5, None),
        (-LIMIT, None),
        (LIMIT + 1, "at most 1000000000000000 in magnitude"),
        (10**400, "at most 1000000000000000 in magnitude"),
        (0.5, None),
        (1e16, "at most 1000000000000000 in magnitude"),
        (float("nan"), "finite"),
        (float("-inf"), "finite"),
    ],
)
def test_range_problem(value: float, problem: str | None) -> None:
    assert range_problem(value) == problem


def test_spell_shortens_long_numbers() -> None:
    assert spell("12345") == "12345"
    assert spell("9" * 30) == "a 30-digit number"
