"""Every corpus domain and trace reads without error and holds what the golden table says."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.errors import Severity
from smtplan.core.refs import Role
from smtplan.ddl import format_domain, load_domain, load_trace, parse_domain
from smtplan.ddl.model import Domain
from tests.ddl.cases import (
    CORPUS,
    CORPUS_DOMAINS,
    CORPUS_TRACES,
    DOMAINS,
    HOSPITAL_DOMAINS,
    DomainCounts,
)


def _corpus_file(*parts: str) -> Path:
    """Return the path of a corpus file, or skip when the corpus is absent."""
    path = CORPUS.joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"the meta-CSP corpus file {path} is not present")
    return path


def _counts(domain: Domain) -> tuple[int, int, int, int, int, int]:
    """Return the golden-table counts of a model."""
    ops = domain.operators
    return (
        len(ops),
        sum(len(op.requirements) for op in ops),
        sum(len(op.effects) for op in ops),
        sum(len(op.constraints) for op in ops),
        len(domain.resources),
        sum(len(op.resources) for op in ops),
    )


def _expected(case: DomainCounts) -> tuple[int, int, int, int, int, int]:
    """Return the counts a golden-table row pins."""
    return (
        case.operators,
        case.requirements,
        case.effects,
        case.constraints,
        case.resources,
        case.resource_uses,
    )


@pytest.mark.parametrize("case", CORPUS_DOMAINS, ids=lambda c: c.file)
def test_corpus_domain_counts(case: DomainCounts) -> None:
    domain = load_domain(_corpus_file("domains", case.file))
    assert domain.name == case.name
    assert _counts(domain) == _expected(case)
    assert not [d for d in domain.diagnostics if d.severity is Severity.ERROR]


@pytest.mark.parametrize("case", HOSPITAL_DOMAINS, ids=lambda c: c.file)
def test_hospital_domain_counts_and_no_warnings(case: DomainCounts) -> None:
    domain = load_domain(DOMAINS / case.file)
    assert domain.name == case.name
    assert _counts(domain) == _expected(case)
    assert [str(d) for d in domain.diagnostics] == []


def test_golden_table_covers_the_whole_corpus() -> None:
    directory = CORPUS / "domains"
    if not directory.is_dir():
        pytest.skip("the meta-CSP corpus is not present")
    assert sorted(p.name for p in directory.glob("*.ddl")) == sorted(c.file for c in CORPUS_DOMAINS)
    traces = CORPUS / "sensorTraces"
    assert sorted(p.name for p in traces.glob("*.st")) == sorted(t.file for t in CORPUS_TRACES)


def _all_domain_files() -> list[Path]:
    """Return every corpus and hospital domain file."""
    return [CORPUS / "domains" / c.file for c in CORPUS_DOMAINS] + [
        DOMAINS / c.file for c in HOSPITAL_DOMAINS
    ]


@pytest.mark.parametrize("path", _all_domain_files(), ids=lambda p: p.name)
def test_round_trip_gives_an_equal_model(path: Path) -> None:
    if not path.is_file():
        pytest.skip(f"{path} is not present")
    domain = load_domain(path)
    text = format_domain(domain)
    again = parse_domain(text, "formatted.ddl")
    assert again == domain
    # The formatter is canonical: formatting the re-read model gives the same text.
    assert format_domain(again) == text


def test_context_inference_operators_in_file_order_with_all_details() -> None:
    domain = load_domain(_corpus_file("domains", "testContextInference.ddl"))
    assert [v.name for v in domain.variables] == ["Location", "Stove", "Human"]
    assert [domain.role(v) for v in ("Location", "Stove", "Human", "Robot")] == [
        Role.SENSOR,
        Role.SENSOR,
        Role.CONTEXT,
        Role.UNDECLARED,
    ]
    cooking, eating = domain.operators
    assert (cooking.index, eating.index) == (0, 1)
    assert str(cooking.head) == "Human::Cooking()"
    assert [(r.key, str(r.ref)) for r in eating.requirements] == [
        ("req1", "Location::DiningRoom()"),
        ("req2", "Human::Cooking()"),
    ]
    # The trailing "#Eating Finishes DiningRoom" comments are dropped.
    assert [str(c) for c in eating.constraints] == ["Finishes(Head,req1)", "After(Head,req2)"]
    assert eating.constraints[0].pos is not None and eating.constraints[0].pos.line == 40
    assert domain.values_of("Location") == ("Kitchen()", "DiningRoom()")


def test_causal_planning_effects_and_parameterised_values() -> None:
    domain = load_domain(_corpus_file("domains", "testCausalPlanningDomain.ddl"))
    move = domain.operators[1]
    assert move.kind == "PlanningOperator"
    assert str(move.head) == "Robot::MoveTo(?from,?to)"
    assert [(r.key, r.effect) for r in move.requirements] == [
        ("req1", False),
        ("req2", False),
        ("ach1", True),
    ]
    assert [str(r.ref) for r in move.effects] == ["Robot::At(?to)"]
    # The commented-out OverlappedBy is not read; the other constraints keep their order.
    assert [str(c) for c in move.constraints] == [
        "During(Head,req1)",
        "Overlaps(req2,Head)",
        "Overlaps(Head,ach1)",
        "Duration[5000,INF](Head)",
    ]
    assert [(u.resource, u.amount) for u in domain.operators[4].resources] == [
        ("power", 5),
        ("usbport", 7),
    ]
    assert [(r.name, r.capacity) for r in domain.resources] == [
        ("power", 6),
        ("usbport", 6),
        ("serialport", 6),
    ]


def test_hybrid_domain_keeps_both_constraints_on_one_pair_and_ignores_controllable() -> None:
    domain = load_domain(_corpus_file("domains", "testSimpleHybridPlanningDomain.ddl"))
    first = domain.operators[0]
    # The original keeps only StartedBy here; smtplan keeps both.
    assert [c.type for c in first.constraints] == ["StartedBy", "OverlappedBy", "Duration"]
    assert [(kw, pos.line if pos else None) for kw, pos in domain.ignored] == [
        ("Controllable", 34),
        ("Controllable", 35),
    ]
    notes = [d for d in domain.diagnostics if d.severity is Severity.NOTE]
    assert [d.pos.line for d in notes if d.pos] == [34, 35]


def test_sensing_domain_requirement_to_requirement_constraints() -> None:
    domain = load_domain(_corpus_file("domains", "testSensingBeforePickAndPlaceDomain.ddl"))
    pairs = [c.args for op in domain.operators for c in op.constraints if "Head" not in c.args]
    assert pairs == [("req2", "req3")] * 7
    assert {c.bounds for op in domain.operators for c in op.constraints if c.type == "After"} == {
        ((1, 1),)
    }


@pytest.mark.parametrize("facts", CORPUS_TRACES, ids=lambda t: t.file)
def test_corpus_traces(facts) -> None:
    trace = load_trace(_corpus_file("sensorTraces", facts.file))
    assert trace.sensor == facts.sensor
    assert trace.controllable is facts.controllable
    assert tuple((r.time, r.value) for r in trace.readings) == facts.readings
    assert all(r.sensor == facts.sensor for r in trace.readings)
    if facts.controllable:
        assert [d.severity for d in trace.diagnostics] == [Severity.NOTE]
    else:
        assert trace.diagnostics == ()


def test_trace_reading_sources_name_file_and_line() -> None:
    path = _corpus_file("sensorTraces", "location.st")
    trace = load_trace(path)
    assert [r.source for r in trace.readings] == [f"{path}:3", f"{path}:4", f"{path}:5"]


def test_controllable_trace_with_unbalanced_bracket_is_ignored_with_a_note() -> None:
    trace = load_trace(_corpus_file("sensorTraces", "RobotProprioception.st"))
    assert trace.readings == ()
    (note,) = trace.diagnostics
    assert note.message == (
        "Controllable trace RobotProprioception: 1 value ignored (the original stores "
        "Controllable values and never plays them back)"
    )
    assert note.pos is not None and (note.pos.line, note.pos.col) == (1, 1)


def test_corpus_traces_against_their_domain() -> None:
    domain = load_domain(_corpus_file("domains", "testContextInference.ddl"))
    location = load_trace(_corpus_file("sensorTraces", "location.st"), domain=domain)
    stove = load_trace(_corpus_file("sensorTraces", "stove.st"), domain=domain)
    # LivingRoom() and Off() are read by the original's examples but no operator uses them:
    # a warning each, once per value, not an error.
    assert [d.message for d in location.diagnostics] == [
        "LivingRoom() is not a value domain TestContextInference uses for Location "
        "(Kitchen(), DiningRoom()), so it justifies nothing"
    ]
    assert [d.message for d in stove.diagnostics] == [
        "Off() is not a value domain TestContextInference uses for Stove (On()), so it "
        "justifies nothing"
    ]
    assert stove.diagnostics[0].pos is not None
    assert (stove.diagnostics[0].pos.line, stove.diagnostics[0].pos.col) == (3, 14)
