"""Small random domains with a resource, norms of every kind and expected ends, each plan
checked exactly: no schedule exceeds the capacity, every goal is planned or explained, every
violation is reported once with its weight, and the same input gives the same JSON.

A domain has a sensor ``S`` (read at 0, with or without an expected end), a context ``C::c``
inferred from it (which may post a goal), actuators ``A0..An-1`` sharing ``power`` (some loud),
and norms whose context is observed (``S::s``), inferred (``C::c``) or planned (``Ai::a``): a
forbidding one and an obliging one.  The checks use the plan's JSON on an independent network
(:mod:`tests.planning.oracle`), and its earliest schedule for the violated periods.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smtplan.ddl import parse_domain
from smtplan.planning.plan import PlanStatus
from tests.planning.helpers import plan_text
from tests.planning.oracle import network, peaks

NOW = 1000
HORIZON = 6000
CONTEXTS = ["S::s", "C::c", "A0::a"]  # observed, inferred, planned


@st.composite
def cases(draw: Any) -> dict[str, Any]:
    n = draw(st.integers(2, 3))
    return {
        "durations": [100 * draw(st.integers(2, 8)) for _ in range(n)],
        "amounts": [draw(st.integers(1, 2)) for _ in range(n)],
        "loud": [draw(st.booleans()) for _ in range(n)],
        "capacity": draw(st.integers(1, 3)),
        "goals": draw(st.lists(st.integers(0, n - 1), unique=True, max_size=n)),
        "posts": draw(st.one_of(st.none(), st.integers(0, n - 1))),
        "expected": draw(st.one_of(st.none(), st.integers(1500, 5000))),
        "forbid": draw(st.one_of(st.none(), st.sampled_from(CONTEXTS))),
        "forbid_weight": draw(st.one_of(st.none(), st.sampled_from([1, 2.5]))),
        "oblige": draw(st.one_of(st.none(), st.sampled_from(CONTEXTS))),
        "obliged": draw(st.integers(1, n - 1)),
        "relation": draw(st.sampled_from(["Before", "During", "After"])),
        "oblige_weight": draw(st.one_of(st.none(), st.sampled_from([1, 3]))),
        "mode": draw(st.sampled_from(["hard", "soft", "off"])),
    }


def _domain(c: dict[str, Any]) -> str:
    lines = [
        "(Domain Random)",
        "(Sensor S (Values s t))",
        "(ContextVariable C (Values c))",
        f"(Resource power {c['capacity']})",
        "(Actuator Z (Values z))",  # a loud value that is never planned (so Sound is declared)
        "(Property Z::z (Modality Sound))",
    ]
    post = f" (RequiredState req2 A{c['posts']}::a)" if c["posts"] is not None else ""
    lines.append(
        f"(Operator (Head C::c) (RequiredState req1 S::s) (Constraint During(Head,req1)){post})"
    )
    for i, (d, a) in enumerate(zip(c["durations"], c["amounts"], strict=True)):
        lines.append(f"(Actuator A{i} (Values a))")
        lines.append(
            f"(Operator (Head A{i}::a) (RequiredResource power({a})) "
            f"(Constraint Duration[{d},{d}](Head)))"
        )
        lines.append(f"(Property A{i}::a (Modality {'Sound' if c['loud'][i] else 'Light'}))")
    if c["forbid"] is not None:
        weight = f" (Weight {c['forbid_weight']})" if c["forbid_weight"] is not None else ""
        lines.append(
            f"(SocialNorm Quiet (Context {c['forbid']}) (Forbidden (Modality Sound)){weight})"
        )
    if c["oblige"] is not None and not (c["oblige"] == "A0::a" and c["obliged"] == 0):
        weight = f" (Weight {c['oblige_weight']})" if c["oblige_weight"] is not None else ""
        lines.append(
            f"(SocialNorm Duty (Context {c['oblige']}) (Obliged A{c['obliged']}::a) "
            f"(Constraint {c['relation']}(Obliged, Context)){weight})"
        )
    return "\n".join(lines) + "\n"


def _scenario(c: dict[str, Any]) -> str:
    reading = '[0, "s"]' if c["expected"] is None else f'[0, "s", {c["expected"]}]'
    text = f'domain = "d.ddl"\nhorizon = {HORIZON}\n'
    text += f'[[sensor]]\nname = "S"\nreadings = [{reading}]\n'
    text += "".join(f'[[goal]]\nactivity = "A{i}::a"\n' for i in c["goals"])
    return text


def _loud(c: dict[str, Any], a: Any) -> bool:
    """Whether a plan activity is a new loud behaviour."""
    var = a.ref.variable
    return bool(a.new and var.startswith("A") and c["loud"][int(var[1:])])


def _overlap(a: tuple[int, int], b: tuple[int, int]) -> bool:
    return a[0] < b[1] and b[0] < a[1]


@pytest.mark.slow
@settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(c=cases())
def test_random_norm_domains_give_exact_plans(tmp_path: Path, c: dict[str, Any]) -> None:
    text = _domain(c)
    (tmp_path / "d.ddl").write_text(text, encoding="utf-8")
    dom = parse_domain(text)
    p = plan_text(tmp_path, _scenario(c), NOW, norms=c["mode"])
    assert p.status is not PlanStatus.NO_PLAN
    # the same input, the same JSON
    again = plan_text(tmp_path, _scenario(c), NOW, norms=c["mode"])
    assert again.to_json() == p.to_json()
    # capacities, in every schedule of the plan's network
    net = network(p)
    assert peaks(p, dom, net) == []
    # every goal planned or explained
    planned = {str(a.ref) for a in p.activities if a.new}
    unplanned = {u.goal for u in p.unplanned}
    for i in c["goals"]:
        assert f"A{i}::a" in planned | unplanned
    inferred = [a for a in p.activities if str(a.ref) == "C::c"]
    if c["posts"] is not None and inferred and not p.moot:
        assert f"A{c['posts']}::a" in planned | unplanned
    if p.status is PlanStatus.PLAN:
        assert p.unplanned == ()
    # an expected end is the end the plan assumes
    (reading,) = [a for a in p.activities if str(a.ref) == "S::s"]
    if c["expected"] is not None:
        assert reading.end == (c["expected"], c["expected"])
    # the violations: each exactly once, with its weight, where the earliest schedule has it
    est = {a.id: (a.start[0] or 0, a.end[0] or 0) for a in p.activities}
    keys = [(v.norm, v.kind, v.activities, v.start) for v in p.violations]
    assert len(keys) == len(set(keys))
    for v in p.violations:
        weight = c["forbid_weight"] if v.norm == "Quiet" else c["oblige_weight"]
        assert v.weight == weight and v.mode.value == c["mode"]
        assert v.cost == (weight if c["mode"] == "soft" and weight is not None else 0)
    assert p.cost_violations == sum(v.cost for v in p.violations)
    if c["forbid"] is not None:
        expected = set()
        for f in p.activities:
            if not _loud(c, f):
                continue
            for ctx in p.activities:
                # a loud behaviour that is the norm's context breaks it too
                if str(ctx.ref) == c["forbid"] and _overlap(est[f.id], est[ctx.id]):
                    expected.add((f.id, ctx.id))
        broken = {v.activities for v in p.violations if v.norm == "Quiet"}
        if c["mode"] == "hard" or (c["mode"] == "soft" and c["forbid_weight"] is None):
            # never broken, in any schedule
            assert broken == set()
            for f_id, ctx_id in expected:
                raise AssertionError(f"hard norm broken by {f_id} with {ctx_id}")
            for f in p.activities:
                if _loud(c, f):
                    for ctx in p.activities:
                        if str(ctx.ref) == c["forbid"]:
                            assert not net.can_overlap([f.id, ctx.id]), (f.id, ctx.id)
        else:
            assert broken == expected
    if c["oblige"] is not None and not (c["oblige"] == "A0::a" and c["obliged"] == 0):
        _check_obligations(c, p, est)


def _meets(relation: str, o: tuple[int, int], ctx: tuple[int, int]) -> bool:
    """Whether an obliged activity over ``o`` meets the norm's constraint with its context."""
    if relation == "Before":
        return o[1] < ctx[0]
    if relation == "After":
        return ctx[1] < o[0]
    return ctx[0] < o[0] and o[1] < ctx[1]  # During


def _check_obligations(c: dict[str, Any], p: Any, est: dict[int, tuple[int, int]]) -> None:
    """Each context of the obligation from now on is met, or is one violation (a hard norm on
    what the plan adds is always met; on what is observed or inferred it leaves a goal
    unplanned)."""
    obliged = f"A{c['obliged']}::a"
    hard = c["mode"] == "hard" or (c["mode"] == "soft" and c["oblige_weight"] is None)
    broken = [v for v in p.violations if v.norm == "Duty"]
    due = [a for a in p.activities if str(a.ref) == c["oblige"] and est[a.id][1] > NOW]
    assert {v.activities for v in broken} <= {(a.id,) for a in due}
    for ctx in due:
        met = any(
            str(o.ref) == obliged and _meets(c["relation"], est[o.id], est[ctx.id])
            for o in p.activities
        )
        mine = [v for v in broken if v.activities == (ctx.id,)]
        if met:
            assert mine == [], ctx
            continue
        assert len(mine) == 1, (ctx, p.violations)
        assert mine[0].kind.value == "obligation"
        if hard and c["mode"] != "off":
            assert not ctx.new or ctx.ref.variable == "C", "a hard obligation of a behaviour"
            assert obliged in {u.goal for u in p.unplanned}
