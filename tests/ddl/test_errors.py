"""Bad domain inputs: each gives one exact message at one exact place, and no traceback."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from smtplan.core.errors import DDLSemanticError, DDLSyntaxError, SmtPlanError
from smtplan.ddl import parse_domain

# Every case starts with this preamble (lines 1-5), so positions below are from line 6 on.
PRE = """\
(Domain Bad)
(Sensor Location (Values Kitchen Bedroom))
(ContextVariable Human)
(Actuator Robot)
(Resource power 5)
"""


@dataclass(frozen=True)
class Bad:
    """A bad input, the error class it raises, where (line, col) and the message."""

    id: str
    text: str
    error: type[SmtPlanError]
    line: int
    col: int
    message: str


SYN, SEM = DDLSyntaxError, DDLSemanticError

CASES: tuple[Bad, ...] = (
    # --- characters ------------------------------------------------------------------------
    Bad(
        "nul-in-a-name",
        PRE + "(Actuator Arm\x00x)\n",
        SYN,
        6,
        14,
        "control character U+0000 in 'Arm\\x00x'",
    ),
    Bad(
        "escape-in-a-value",
        PRE + "(SimpleOperator (Head Robot::Go\x1b()))\n",
        SYN,
        6,
        32,
        "control character U+001B in 'Robot::Go\\x1b'",
    ),
    # --- parentheses ---------------------------------------------------------------------
    Bad(
        "unclosed-at-end",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n",
        SYN,
        6,
        1,
        "unclosed '(': this parenthesis is never closed",
    ),
    Bad(
        "unclosed-head-by-indentation",
        PRE + "(SimpleOperator\n (Head Robot::Go\n (Constraint Duration[5,INF](Head))\n)\n",
        SYN,
        7,
        2,
        "unclosed '(': judging by the indentation, it should be closed before line 8",
    ),
    Bad(
        "unclosed-constraint-before-next-operator",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Duration[5,INF](Head)\n)\n"
        + "(SimpleOperator\n (Head Robot::Stop)\n)\n",
        SYN,
        8,
        2,
        "unclosed '(': judging by the indentation, it should be closed before line 9",
    ),
    Bad(
        "stray-close",
        PRE + "(Sensor Door))\n",
        SYN,
        6,
        14,
        "unexpected ')': no parenthesis is open",
    ),
    Bad(
        "too-deep",
        PRE + "(" * 65 + ")" * 65 + "\n",
        SYN,
        6,
        65,
        "parentheses nested deeper than 64 levels",
    ),
    # --- top-level forms -------------------------------------------------------------------
    Bad(
        "unknown-keyword-did-you-mean",
        PRE + "(SimpleOperater\n (Head Robot::Go))\n",
        SYN,
        6,
        2,
        "unknown keyword 'SimpleOperater'; did you mean 'SimpleOperator'?",
    ),
    Bad("unknown-keyword", PRE + "(Frobnicate x)\n", SYN, 6, 2, "unknown keyword 'Frobnicate'"),
    Bad(
        "bare-atom-at-top-level",
        PRE + "Sensor Door\n",
        SYN,
        6,
        1,
        "expected a form such as (Domain NAME), found 'Sensor'",
    ),
    Bad(
        "missing-domain",
        "(Sensor Door)\n(Actuator Robot)\n",
        SEM,
        1,
        1,
        "the file has no (Domain NAME) form",
    ),
    Bad(
        "duplicate-domain",
        PRE + "\n(Domain Again)\n",
        SEM,
        7,
        1,
        "a second (Domain ...) form; the first is at line 1",
    ),
    Bad(
        "variable-declared-twice",
        PRE + "(ContextVariable Location)\n",
        SEM,
        6,
        18,
        "variable Location is declared twice (first as sensor at line 2)",
    ),
    # --- constraints -----------------------------------------------------------------------
    Bad(
        "unknown-relation-did-you-mean",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Durration[5,INF](Head)))\n",
        SEM,
        8,
        14,
        "unknown relation type 'Durration'; did you mean 'Duration'?",
    ),
    Bad(
        "relation-case-sensitive",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint duration[5,INF](Head)))\n",
        SEM,
        8,
        14,
        "unknown relation type 'duration'; did you mean 'Duration'?",
    ),
    Bad(
        "wrong-number-of-bound-groups",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint During[1,5](Head,req1)))\n",
        SEM,
        9,
        14,
        "During takes 2 bound groups [lb,ub] (or none for the defaults), got 1",
    ),
    Bad(
        "bound-group-on-relation-without-bounds",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint Meets[0,0](Head,req1)))\n",
        SEM,
        9,
        14,
        "Meets takes no bound groups, got 1",
    ),
    Bad(
        "lower-above-upper",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Duration[10,5](Head)))\n",
        SEM,
        8,
        22,
        "lower bound 10 is above upper bound 5",
    ),
    Bad(
        "zero-lower-on-strict",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint Before[0,INF](Head,req1)))\n",
        SEM,
        9,
        21,
        "Before is strict: the lower bound of its bound group must be at least 1, got 0; "
        "for a gap of 0 use BeforeOrMeets",
    ),
    Bad(
        "zero-lower-on-strict-second-group",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint During[1,INF][0,INF](Head,req1)))\n",
        SEM,
        9,
        28,
        "During is strict: the lower bound of its bound group 2 must be at least 1, got 0; "
        "for a gap of 0 use DuringOrEquals",
    ),
    Bad(
        "minus-inf-lower-on-strict-without-alternative",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint Overlaps[1,INF][-INF,INF][1,INF](Head,req1)))\n",
        SEM,
        9,
        30,
        "Overlaps is strict: the lower bound of its bound group 2 must be at least 1, got -INF",
    ),
    Bad(
        "non-number-bound",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Duration[?x,INF](Head)))\n",
        SEM,
        8,
        23,
        "bound '?x' is not an integer, INF or -INF",
    ),
    Bad(
        "lower-bound-inf",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Release[INF,INF](Head)))\n",
        SEM,
        8,
        22,
        "a lower bound cannot be INF",
    ),
    Bad(
        "unclosed-bracket",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Duration[5,INF(Head)))\n",
        SYN,
        8,
        22,
        "unclosed '[' in a bound group: expected [lb,ub]",
    ),
    Bad(
        "bound-group-with-one-number",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Duration[5](Head)))\n",
        SYN,
        8,
        22,
        "a bound group is written [lb,ub]",
    ),
    Bad(
        "missing-arguments",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Duration[5,INF]))\n",
        SYN,
        8,
        2,
        "Duration needs its arguments in parentheses, e.g. Duration(Head)",
    ),
    Bad(
        "unary-with-two-arguments",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint Duration[5,INF](Head,req1)))\n",
        SEM,
        9,
        29,
        "Duration takes one argument, got 2",
    ),
    Bad(
        "binary-with-one-argument",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint During(Head)))\n",
        SEM,
        8,
        20,
        "During takes two arguments (A,B), got 1",
    ),
    Bad(
        "binary-relating-head-to-itself",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Constraint Meets(Head, Head)))\n",
        SEM,
        8,
        26,
        "Meets relates Head to itself",
    ),
    # --- operators -------------------------------------------------------------------------
    Bad(
        "undefined-requirement-key",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (Constraint During(Head, req9)))\n",
        SEM,
        9,
        27,
        "undefined requirement key 'req9'; this operator has Head, req1",
    ),
    Bad(
        "duplicate-requirement-key",
        PRE
        + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (RequiredState req1 Human::Idle))\n",
        SEM,
        9,
        17,
        "duplicate requirement key 'req1' (first at line 8)",
    ),
    Bad(
        "achieved-state-reusing-a-key",
        PRE
        + "(PlanningOperator\n (Head Robot::Go)\n (RequiredState req1 Human::Busy)\n"
        + " (AchievedState req1 Human::Idle))\n",
        SEM,
        9,
        17,
        "duplicate requirement key 'req1' (first at line 8)",
    ),
    Bad(
        "requirement-equal-to-head",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState req1 Robot::Go))\n",
        SEM,
        8,
        22,
        "requirement req1 is the operator's own head Robot::Go",
    ),
    Bad(
        "head-as-requirement-key",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (RequiredState Head Human::Busy))\n",
        SEM,
        8,
        17,
        "'Head' cannot be a requirement key",
    ),
    Bad(
        "operator-without-head",
        PRE + "(SimpleOperator\n (RequiredState req1 Human::Busy))\n",
        SEM,
        6,
        1,
        "the operator has no (Head Variable::Value)",
    ),
    Bad(
        "operator-with-two-heads",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (Head Robot::Stop))\n",
        SEM,
        8,
        2,
        "a second Head (the first is at line 7)",
    ),
    Bad(
        "unknown-operator-keyword",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (RequiredStat req1 Human::Busy))\n",
        SYN,
        8,
        3,
        "unknown operator keyword 'RequiredStat'; did you mean 'RequiredState'?",
    ),
    Bad(
        "value-without-variable",
        PRE + "(SimpleOperator\n (Head Go()))\n",
        SYN,
        7,
        8,
        "expected Variable::Value, found 'Go()'",
    ),
    Bad(
        "undeclared-value-of-a-declared-variable",
        PRE + "(SimpleOperator\n (Head Human::Cooking)\n (RequiredState req1 Location::Kitchn))\n",
        SEM,
        8,
        22,
        "Kitchn is not a declared value of Location (Kitchen, Bedroom); did you mean 'Kitchen'?",
    ),
    Bad(
        "unknown-resource",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (RequiredResource pwer(1)))\n",
        SEM,
        8,
        20,
        "unknown resource 'pwer' in RequiredResource; did you mean 'power'? (declared: power)",
    ),
    Bad(
        "negative-resource-amount",
        PRE + "(SimpleOperator\n (Head Robot::Go)\n (RequiredResource power(-1)))\n",
        SEM,
        8,
        26,
        "the amount of power must be a non-negative integer, got '-1'",
    ),
    # --- norms, properties and costs -----------------------------------------------------------
    Bad(
        "norm-names-undeclared-variable",
        PRE + "(SocialNorm Quiet\n (Context Humn::Sleeping)\n (Forbidden Robot::Go))\n",
        SEM,
        7,
        11,
        "norm Quiet names variable 'Humn', which is not declared; did you mean 'Human'?",
    ),
    Bad(
        "norm-forbids-undeclared-variable",
        PRE + "(SocialNorm Quiet\n (Context Human::Sleeping)\n (Forbidden Speaker::On))\n",
        SEM,
        8,
        13,
        "norm Quiet names variable 'Speaker', which is not declared",
    ),
    Bad(
        "norm-names-undeclared-property",
        PRE
        + "(Property Robot::Go (Modality Motion))\n"
        + "(SocialNorm Quiet\n (Context Human::Sleeping)\n (Forbidden (Modalty Sound)))\n",
        SEM,
        9,
        13,
        "norm Quiet names property Modalty, which no Property declares; did you mean 'Modality'?",
    ),
    Bad(
        "norm-names-undeclared-property-value",
        PRE
        + "(Property Robot::Go (Modality Motion))\n"
        + "(SocialNorm Quiet\n (Context Human::Sleeping)\n (Forbidden (Modality Sound)))\n",
        SEM,
        9,
        13,
        "norm Quiet names (Modality Sound), which no Property declares "
        "(declared values of Modality: Motion)",
    ),
    Bad(
        "negative-weight",
        PRE
        + "(SocialNorm Quiet\n (Context Human::Sleeping)\n (Forbidden Robot::Go)\n (Weight -1))\n",
        SEM,
        9,
        10,
        "the weight of norm Quiet must be a non-negative number (at most 12 digits and 6 "
        "decimals), got '-1'",
    ),
    Bad(
        "negative-cost",
        PRE + "(Cost Robot::Go -3)\n",
        SEM,
        6,
        17,
        "the cost of Robot::Go must be a non-negative number (at most 12 digits and 6 "
        "decimals), got '-3'",
    ),
    Bad(
        "norm-without-context",
        PRE + "(SocialNorm Quiet\n (Forbidden Robot::Go))\n",
        SEM,
        6,
        1,
        "norm Quiet has no (Context Variable::Value)",
    ),
    Bad(
        "norm-constraint-on-head",
        PRE
        + "(SocialNorm Hello\n (Context Human::Busy)\n (Obliged Robot::Go)\n"
        + " (Constraint During(Obliged, Head)))\n",
        SEM,
        9,
        30,
        "a norm constraint relates Obliged, Context or Scope, not 'Head'",
    ),
    Bad(
        "norm-constraint-on-missing-scope",
        PRE
        + "(SocialNorm Hello\n (Context Human::Busy)\n (Obliged Robot::Go)\n"
        + " (Constraint During(Obliged,Scope)))\n",
        SEM,
        9,
        29,
        "norm Hello has no (Scope ...) for its constraint to relate",
    ),
)


def test_the_table_is_big_enough_and_ids_are_unique() -> None:
    assert len(CASES) >= 25
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_bad_input(case: Bad) -> None:
    with pytest.raises(SmtPlanError) as info:
        parse_domain(case.text, "bad.ddl")
    assert type(info.value) is case.error
    assert str(info.value) == f"bad.ddl:{case.line}:{case.col}: {case.message}"
    assert info.value.pos is not None
    assert (info.value.pos.line, info.value.pos.col) == (case.line, case.col)
    assert "\n" not in str(info.value)


def test_preamble_alone_is_fine() -> None:
    domain = parse_domain(PRE, "bad.ddl")
    assert domain.name == "Bad"
