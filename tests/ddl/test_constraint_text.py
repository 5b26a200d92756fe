"""A constraint on one activity written as text (``Deadline[0,60000]``), read as a domain reads "
"it."""

from __future__ import annotations

import pytest

from smtplan.core.errors import DDLSemanticError, DDLSyntaxError, SmtPlanError, SourcePos
from smtplan.ddl import parse_domain, parse_unary_constraint

GOOD = [
    ("Deadline[0,60000]", "Deadline", ((0, 60000),)),
    ("Duration[ 1500 , INF ]", "Duration", ((1500, None),)),
    ("Release[-INF,5]", "Release", ((None, 5),)),
    ("At[0,5][10,20]", "At", ((0, 5), (10, 20))),
    ("Deadline", "Deadline", ()),
    ("Forever", "Forever", ()),
]

# (text, error class, column in the text, message)
BAD = [
    (
        "",
        DDLSyntaxError,
        1,
        "a constraint on one activity is written TYPE[lb,ub], e.g. Deadline[0,60000]",
    ),
    (
        "[0,5]",
        DDLSyntaxError,
        1,
        "a constraint on one activity is written TYPE[lb,ub], e.g. Deadline[0,60000]",
    ),
    (
        "Deadlin[0,5]",
        DDLSemanticError,
        1,
        "unknown relation type 'Deadlin'; did you mean 'Deadline'?",
    ),
    (
        "duration[1,2]",
        DDLSemanticError,
        1,
        "unknown relation type 'duration'; did you mean 'Duration'?",
    ),
    (
        "Before[1,5]",
        DDLSemanticError,
        1,
        "Before relates two activities; a constraint on one activity is one of At, Deadline, "
        "Duration, Forever, Release",
    ),
    ("Deadline[9,5]", DDLSemanticError, 9, "lower bound 9 is above upper bound 5"),
    ("Deadline[0,soon]", DDLSemanticError, 12, "bound 'soon' is not an integer, INF or -INF"),
    ("Deadline[INF,5]", DDLSemanticError, 10, "a lower bound cannot be INF"),
    ("Deadline[0,]", DDLSyntaxError, 9, "a bound group is written [lb,ub]"),
    ("Deadline[0,5", DDLSyntaxError, 9, "unclosed '[' in a bound group: expected [lb,ub]"),
    (
        "At[0,5]",
        DDLSemanticError,
        1,
        "At takes 2 bound groups [lb,ub] (or none for the defaults), got 1",
    ),
    ("Forever[1,2]", DDLSemanticError, 1, "Forever takes no bound groups, got 1"),
    (
        "Deadline[0,5] x",
        DDLSyntaxError,
        15,
        "unexpected 'x': a constraint on one activity is written Deadline[lb,ub] (its activity "
        "is named apart)",
    ),
    (
        "Deadline[0,5](Head)",
        DDLSyntaxError,
        14,
        "unexpected '(Head ...)': a constraint on one activity is written Deadline[lb,ub] (its "
        "activity is named apart)",
    ),
    ("Deadline(0", DDLSyntaxError, 9, "unclosed '(': this parenthesis is never closed"),
]


@pytest.mark.parametrize(("text", "name", "bounds"), GOOD)
def test_good_constraints(text: str, name: str, bounds: tuple) -> None:
    spec = parse_unary_constraint(text)
    assert (spec.type, spec.bounds, spec.args) == (name, bounds, ())


def test_the_position_of_the_text_is_kept() -> None:
    where = SourcePos("s.toml", 4, 1)
    assert parse_unary_constraint("Deadline[0,5]", where).pos == where


@pytest.mark.parametrize(("text", "error", "col", "message"), BAD)
def test_bad_constraints_are_placed_in_the_text(
    text: str, error: type[SmtPlanError], col: int, message: str
) -> None:
    with pytest.raises(error) as info:
        parse_unary_constraint(text)
    assert info.value.message == message
    assert info.value.pos == SourcePos("<constraint>", 1, col)


@pytest.mark.parametrize(("text", "error", "col", "message"), BAD)
def test_or_at_the_place_of_the_text(
    text: str, error: type[SmtPlanError], col: int, message: str
) -> None:
    where = SourcePos("s.toml", 4, 1)
    with pytest.raises(error) as info:
        parse_unary_constraint(text, where)
    assert str(info.value) == f"s.toml:4:1: {message}"


BOUND_MISTAKES = [
    "Deadline[9,5]",
    "Deadline[0,soon]",
    "Deadline[INF,5]",
    "Deadline[0,]",
    "Deadline[0,5",
    "At[0,5]",
    "Forever[1,2]",
    "Duration[0,5][1,2]",
    "Deadlin[0,5]",
]


@pytest.mark.parametrize("text", BOUND_MISTAKES)
def test_the_same_mistake_in_a_domain_gives_the_same_message(text: str) -> None:
    domain = f"(Domain D)\n(Actuator A)\n(SimpleOperator (Head A::a) (Constraint {text}(Head)))\n"
    with pytest.raises(SmtPlanError) as in_domain:
        parse_domain(domain)
    with pytest.raises(SmtPlanError) as as_text:
        parse_unary_constraint(text)
    assert in_domain.value.message == as_text.value.message
    assert type(in_domain.value) is type(as_text.value)
