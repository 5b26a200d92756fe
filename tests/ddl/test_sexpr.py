"""The tokenizer and s-expression parser: positions, comments, balance, depth."""

from __future__ import annotations

import pytest

from smtplan.core.errors import DDLSyntaxError, SourcePos, TraceError
from smtplan.ddl.sexpr import MAX_DEPTH, Atom, Punct, SList, node_text, parse, tokenize


def _toks(text: str) -> list[tuple[str, str, int, int]]:
    """Return the tokens of a text as (kind, text, line, col)."""
    return [(t.kind, t.text, t.pos.line, t.pos.col) for t in tokenize(text, "t")]


def test_tokens_and_positions() -> None:
    assert _toks("(Head Robot::MoveTo(?from, ?to))\n [1,INF]") == [
        ("(", "(", 1, 1),
        ("atom", "Head", 1, 2),
        ("atom", "Robot::MoveTo", 1, 7),
        ("(", "(", 1, 20),
        ("atom", "?from", 1, 21),
        (",", ",", 1, 26),
        ("atom", "?to", 1, 28),
        (")", ")", 1, 31),
        (")", ")", 1, 32),
        ("[", "[", 2, 2),
        ("atom", "1", 2, 3),
        (",", ",", 2, 4),
        ("atom", "INF", 2, 5),
        ("]", "]", 2, 8),
    ]


def test_a_tab_counts_as_one_column_and_crlf_is_blank() -> None:
    assert _toks("\t(a\r\n\t\tb)") == [
        ("(", "(", 1, 2),
        ("atom", "a", 1, 3),
        ("atom", "b", 2, 3),
        (")", ")", 2, 4),
    ]


@pytest.mark.parametrize("comment", ["# note (Head X::Y)", "; note (Head X::Y)", "#", ";;"])
def test_comments_run_to_the_end_of_the_line_anywhere(comment: str) -> None:
    nodes = parse(f"(A b) {comment}\n(C)", "t")
    assert [node_text(n) for n in nodes] == ["(Ab)", "(C)"]
    # A comment character ends the atom it touches, too.
    assert [t.text for t in tokenize(f"word{comment}", "t")] == ["word"]


def test_first_token_on_a_line_is_marked() -> None:
    assert [t.first for t in tokenize("(a b\n  c)", "t")] == [True, False, False, True, False]


def test_parse_builds_lists_with_open_and_close_positions() -> None:
    (form,) = parse("(Constraint Duration[5,INF](Head))", "f.ddl")
    assert isinstance(form, SList)
    assert form.head == "Constraint"
    assert form.pos == SourcePos("f.ddl", 1, 1)
    assert form.close == SourcePos("f.ddl", 1, 34)
    kinds = [type(n).__name__ for n in form.items]
    assert kinds == ["Atom", "Atom", "Punct", "Atom", "Punct", "Atom", "Punct", "SList"]
    atom = form.items[1]
    assert isinstance(atom, Atom) and atom.end_col == 21
    assert isinstance(form.items[2], Punct)
    assert node_text(form) == "(ConstraintDuration[5,INF](Head))"


def test_brackets_need_not_balance_at_this_level() -> None:
    (form,) = parse("(ControllableValue [holding_cup1() 9000)", "t")
    assert isinstance(form, SList) and len(form.items) == 5


def test_unclosed_parenthesis_is_reported_where_it_opens() -> None:
    with pytest.raises(DDLSyntaxError) as info:
        parse("(A)\n(B\n  (C)\n", "f")
    assert str(info.value) == "f:2:1: unclosed '(': this parenthesis is never closed"


def test_stray_close_is_reported_at_itself() -> None:
    with pytest.raises(DDLSyntaxError) as info:
        parse("(A)\n  )", "f")
    assert str(info.value) == "f:2:3: unexpected ')': no parenthesis is open"


def test_the_error_class_can_be_chosen() -> None:
    with pytest.raises(TraceError):
        parse("(", "t.st", error=TraceError)


@pytest.mark.parametrize("text", ["(" * 100_000, "(" * 100_000 + ")" * 100_000])
def test_pathological_nesting_is_a_syntax_error_not_a_recursion_error(text: str) -> None:
    with pytest.raises(DDLSyntaxError) as info:
        parse(text, "f")
    assert str(info.value) == f"f:1:{MAX_DEPTH + 1}: parentheses nested deeper than 64 levels"


def test_nesting_up_to_the_limit_is_fine() -> None:
    (node,) = parse("(" * MAX_DEPTH + ")" * MAX_DEPTH, "f")
    assert node_text(node) == "(" * MAX_DEPTH + ")" * MAX_DEPTH


def test_empty_and_comment_only_texts_have_no_nodes() -> None:
    assert parse("", "f") == ()
    assert parse("# nothing\n; here\n\n", "f") == ()
