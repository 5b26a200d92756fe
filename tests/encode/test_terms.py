"""Typed terms: the printer's text, the simplifying constructors, the difference function
against brute force, the naming scheme and its refusals."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode.terms import (
    FALSE,
    TRUE,
    And,
    AtMost,
    BoolTerm,
    BoolVar,
    Cmp,
    Iff,
    Implies,
    IntTerm,
    IntVar,
    Not,
    Or,
    Printer,
    Rel,
    Sub,
    and_,
    at_most_one,
    difference,
    eq,
    ge,
    implies,
    le,
    lt,
    not_,
    or_,
    pb_le,
    var_name,
)

X, Y = IntVar("s", (7,)), IntVar("e", (7,))
A, B, C = BoolVar("p", (1,)), BoolVar("r", (1, 2)), BoolVar("makespan")


@pytest.mark.parametrize(
    ("term", "text"),
    [
        (A, "p1"),
        (B, "r1_2"),
        (TRUE, "true"),
        (FALSE, "false"),
        (le(0, X), "(<= 0 s7)"),
        (lt(X, -5), "(< s7 (- 5))"),
        (ge(Sub(X, Y), 1), "(>= (- s7 e7) 1)"),
        (eq(X, Y), "(and (<= s7 e7) (>= s7 e7))"),
        (Not(A), "(not p1)"),
        (And((A, B)), "(and p1 r1_2)"),
        (Or((A, Not(B))), "(or p1 (not r1_2))"),
        (Implies(A, le(X, 3)), "(=> p1 (<= s7 3))"),
        (Iff(A, And((B, C))), "(= p1 (and r1_2 makespan))"),
        (AtMost(1, (A, B, C)), "((_ at-most 1) p1 r1_2 makespan)"),
        (pb_le([(2, A), (3, B)], 4), "((_ pble 4 2 3) p1 r1_2)"),
    ],
)
def test_the_printer_writes_smt_lib(term: BoolTerm, text: str) -> None:
    assert Printer().text(term) == text


def test_the_printer_names_each_variable_once_in_order_of_first_use() -> None:
    seen: list[str] = []
    printer = Printer(lambda v, name: seen.append(name))
    printer.text(implies(A, and_(le(X, Y), ge(X, 0))))
    printer.text(or_(A, le(Y, 9)))
    assert seen == ["p1", "s7", "e7"]
    assert printer.names == {A: "p1", X: "s7", Y: "e7"}


@pytest.mark.parametrize(
    ("var", "message"),
    [
        (IntVar("S", (1,)), "lowercase letters, not 'S'"),
        (IntVar("s1", ()), "lowercase letters, not 's1'"),
        (BoolVar("p", (-1,)), "non-negative"),
        (BoolVar("and"), "'and' is an SMT-LIB keyword"),
    ],
)
def test_bad_variable_keys_are_refused(var: IntVar | BoolVar, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        var_name(var)


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["s", "e", "p", "r", "od", "o", "d"]),
            st.lists(st.integers(0, 30), max_size=3).map(tuple),
        ),
        min_size=2,
        max_size=12,
        unique=True,
    )
)
def test_names_are_injective(keys: list[tuple[str, tuple[int, ...]]]) -> None:
    names = [var_name(IntVar(kind, ids)) for kind, ids in keys]
    assert len(set(names)) == len(names)


def test_terms_compare_by_type_and_value() -> None:
    assert And((A, B)) != Or((A, B))
    assert IntVar("p", (1,)) != BoolVar("p", (1,))
    assert Implies(A, B) != Iff(A, B)
    assert IntVar("s", (7,)) == X and hash(IntVar("s", (7,))) == hash(X)
    assert {X: 1}[IntVar("s", (7,))] == 1


def test_the_constructors_fold_constants() -> None:
    assert and_() is TRUE and and_(TRUE, A) == A and and_(A, FALSE, B) is FALSE
    assert and_(A, TRUE, B) == And((A, B))
    assert or_() is FALSE and or_(FALSE, A) == A and or_(A, TRUE) is TRUE
    assert not_(TRUE) is FALSE and not_(FALSE) is TRUE and not_(A) == Not(A)
    assert implies(TRUE, A) == A and implies(FALSE, A) is TRUE and implies(A, TRUE) is TRUE
    assert implies(A, B) == Implies(A, B)
    assert at_most_one([A]) is TRUE and at_most_one([A, FALSE]) is TRUE
    assert at_most_one([A, B]) == Or((Not(A), Not(B)))
    assert at_most_one([A, B, C]) == AtMost(1, (A, B, C))


def test_difference_writes_the_planners_atoms() -> None:
    assert difference(X, Y, None, None) == []
    assert difference(X, Y, 0, 0) == [Cmp(Rel.EQ, Y, X)]
    assert difference(X, Y, 3, 3) == [Cmp(Rel.EQ, Sub(Y, X), 3)]
    assert difference(X, Y, -2, 5) == [Cmp(Rel.GE, Sub(Y, X), -2), Cmp(Rel.LE, Sub(Y, X), 5)]
    # a constant on one side is a bound on the other
    assert difference(10, Y, 1, 5) == [Cmp(Rel.GE, Y, 11), Cmp(Rel.LE, Y, 15)]
    assert difference(X, 10, 1, 5) == [Cmp(Rel.GE, X, 5), Cmp(Rel.LE, X, 9)]
    # nothing left to decide
    assert difference(3, 5, 2, 2) == [] and difference(3, 5, 3, None) == [FALSE]
    assert difference(X, X, -1, 1) == [] and difference(X, X, 1, None) == [FALSE]


def _value(t: IntTerm | Sub, env: dict[IntVar, int]) -> int:
    if isinstance(t, Sub):
        return _value(t.left, env) - _value(t.right, env)
    return env[t] if isinstance(t, IntVar) else t


def _holds(t: BoolTerm, env: dict[IntVar, int]) -> bool:
    if t is TRUE or t is FALSE:
        return t is TRUE
    assert isinstance(t, Cmp)
    a, b = _value(t.left, env), _value(t.right, env)
    return {Rel.LE: a <= b, Rel.LT: a < b, Rel.GE: a >= b, Rel.EQ: a == b}[t.rel]


bound = st.one_of(st.none(), st.integers(-6, 6))
point = st.one_of(st.sampled_from([X, Y]), st.integers(-4, 4))


@settings(max_examples=300, deadline=None)
@given(point, point, bound, bound, st.integers(-8, 8), st.integers(-8, 8))
def test_difference_holds_exactly_when_the_difference_is_in_range(
    x: IntTerm, y: IntTerm, lo: int | None, hi: int | None, vx: int, vy: int
) -> None:
    env = {X: vx, Y: vy}
    d = _value(y, env) - _value(x, env)
    expected = (lo is None or d >= lo) and (hi is None or d <= hi)
    assert all(_holds(a, env) for a in difference(x, y, lo, hi)) == expected
