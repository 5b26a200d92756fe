"""The ``.st`` reader: readings, order, duplicates, Controllable files, checks against a domain."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.core.errors import Severity, SourcePos, TraceError
from smtplan.core.refs import Reading
from smtplan.ddl import Trace, load_domain, load_trace, parse_trace, traces, validate_reading
from smtplan.ddl.model import Domain
from tests.ddl.cases import DOMAINS


@pytest.fixture(scope="module")
def hospital() -> Domain:
    """Return the paper's domain, which declares its sensors' values."""
    return load_domain(DOMAINS / "hospital.ddl")


@pytest.fixture(scope="module")
def undeclared_values() -> Domain:
    """Return a domain whose sensor declares no values."""
    from smtplan.ddl import parse_domain

    return parse_domain(
        "(Domain Home)\n(Sensor Stove)\n(ContextVariable Human)\n"
        "(SimpleOperator (Head Human::Cooking) (RequiredState req1 Stove::On()))\n",
        "home.ddl",
    )


def test_readings_with_values_times_and_sources() -> None:
    trace = parse_trace(
        "(Sensor Location)\n\n(SensorValue LivingRoom() 1000)\n(SensorValue Kitchen( ) 3000)\n",
        "loc.st",
    )
    assert trace == Trace(
        "Location",
        (
            Reading(1000, "Location", "LivingRoom()", source="loc.st:3"),
            Reading(3000, "Location", "Kitchen()", source="loc.st:4"),
        ),
        False,
        (),
        SourcePos("loc.st", 1, 1),
        "loc.st",
    )
    assert trace.times == (1000, 3000)
    assert trace.values == ("LivingRoom()", "Kitchen()")


def test_comments_anywhere_and_an_empty_trace() -> None:
    trace = parse_trace("; header\n(Sensor S) # the sensor\n#(SensorValue a 5)\n", "s.st")
    assert (trace.sensor, trace.readings, trace.diagnostics) == ("S", (), ())


def test_two_readings_at_one_time_is_an_error_at_the_second() -> None:
    with pytest.raises(TraceError) as info:
        parse_trace("(Sensor S)\n(SensorValue a 1000)\n(SensorValue b  1000)\n", "s.st")
    assert str(info.value) == "s.st:3:17: a second reading at time 1000 (the first is at line 2)"


def test_readings_out_of_order_are_sorted_with_a_warning() -> None:
    trace = parse_trace(
        "(Sensor S)\n(SensorValue a 5000)\n(SensorValue b 1000)\n(SensorValue c 7000)\n"
        "(SensorValue d 6000)\n",
        "s.st",
    )
    assert [(r.time, r.value, r.source) for r in trace.readings] == [
        (1000, "b", "s.st:3"),
        (5000, "a", "s.st:2"),
        (6000, "d", "s.st:5"),
        (7000, "c", "s.st:4"),
    ]
    assert [str(d) for d in trace.diagnostics] == [
        "s.st:3:16: warning: the reading at time 1000 comes after the reading at time 5000 "
        "(line 2) in the file; readings are sorted by time",
        "s.st:5:16: warning: the reading at time 6000 comes after the reading at time 7000 "
        "(line 4) in the file; readings are sorted by time",
    ]


def test_a_controllable_file_is_read_and_its_values_ignored_with_a_note() -> None:
    trace = parse_trace(
        "(Controllable Arm)\n(ControllableValue [holding() 9000)\n(ControllableValue x 1)\n",
        "arm.st",
    )
    assert (trace.sensor, trace.controllable, trace.readings) == ("Arm", True, ())
    assert [str(d) for d in trace.diagnostics] == [
        "arm.st:1:1: note: Controllable trace Arm: 2 values ignored (the original stores "
        "Controllable values and never plays them back)"
    ]


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ("", "1:1", "the file has no (Sensor NAME) header"),
        ("(SensorValue a 5)\n", "1:1", "(SensorValue ...) before the (Sensor NAME) header"),
        ("(Sensor S)\n(Sensor T)\n", "2:1", "a second header (Sensor ...); the first is at line 1"),
        ("(Sensor S T)\n", "1:1", "the header is written (Sensor NAME)"),
        (
            "(Sensor S)\n(SensorValue a -5)\n",
            "2:16",
            "the time of a reading is a non-negative integer (ms), got '-5'",
        ),
        (
            "(Sensor S)\n(SensorValue a 1.5)\n",
            "2:16",
            "the time of a reading is a non-negative integer (ms), got '1.5'",
        ),
        ("(Sensor S)\n(SensorValue a)\n", "2:1", "the line is written (SensorValue VALUE TIME)"),
        (
            "(Sensor S)\n(SensorValue a b 5)\n",
            "2:1",
            "the line is written (SensorValue VALUE TIME)",
        ),
        (
            "(Sensor S)\n(SensorValue [a 5)\n",
            "2:14",
            "expected a value, found '[': the line is written (SensorValue VALUE TIME)",
        ),
        (
            "(Sensor S)\n(SensorVal a 5)\n",
            "2:2",
            "unknown trace keyword 'SensorVal'; did you mean 'SensorValue'?",
        ),
        (
            "(Sensor S)\n(ControllableValue a 5)\n",
            "2:1",
            "(ControllableValue ...) in a (Sensor ...) trace; expected (SensorValue ...)",
        ),
        (
            "(Sensor S)\nSensorValue a 5\n",
            "2:1",
            "expected (Sensor NAME) or (SensorValue VALUE TIME) in a trace",
        ),
        ("(Sensor S)\n(SensorValue a 5\n", "2:1", "unclosed '(': this parenthesis is never closed"),
    ],
)
def test_bad_traces(text: str, where: str, message: str) -> None:
    with pytest.raises(TraceError) as info:
        parse_trace(text, "t.st")
    assert str(info.value) == f"t.st:{where}: {message}"


def test_declared_values_are_enforced(hospital: Domain) -> None:
    with pytest.raises(TraceError) as info:
        parse_trace("(Sensor ChildLocation)\n(SensorValue Bedrom 1000)\n", "c.st", hospital)
    assert str(info.value) == (
        "c.st:2:14: Bedrom is not a declared value of sensor ChildLocation "
        "(Bedroom, Corridor, School); did you mean 'Bedroom'?"
    )
    ok = parse_trace("(Sensor ChildLocation)\n(SensorValue Bedroom 1000)\n", "c.st", hospital)
    assert ok.diagnostics == ()


def test_undeclared_values_give_one_warning_per_value(undeclared_values: Domain) -> None:
    trace = parse_trace(
        "(Sensor Stove)\n(SensorValue Off() 1)\n(SensorValue On() 2)\n(SensorValue Off() 3)\n",
        "stove.st",
        undeclared_values,
    )
    assert [str(d) for d in trace.diagnostics] == [
        "stove.st:2:14: warning: Off() is not a value domain Home uses for Stove (On()), so it "
        "justifies nothing"
    ]


def test_a_trace_for_a_variable_that_is_not_a_sensor_is_warned(undeclared_values: Domain) -> None:
    trace = parse_trace("(Sensor Human)\n(SensorValue Cooking 1)\n", "h.st", undeclared_values)
    assert [str(d) for d in trace.diagnostics] == [
        "h.st:1:1: warning: Human is not a Sensor of domain Home (the domain declares it a context)"
    ]
    trace = parse_trace("(Sensor Door)\n(SensorValue Open 1)\n", "d.st", undeclared_values)
    assert [d.message for d in trace.diagnostics] == [
        "Door is not a Sensor of domain Home (the domain does not declare it)",
        "domain Home uses no value of Door, so Open justifies nothing",
    ]


def test_validate_reading_directly(hospital: Domain, undeclared_values: Domain) -> None:
    assert validate_reading(hospital, "OtherChild", "Sleeping", None) is None
    with pytest.raises(TraceError) as info:
        validate_reading(hospital, "OtherChild", "Awake", "keyboard")
    assert str(info.value) == (
        "keyboard: Awake is not a declared value of sensor OtherChild (Sleeping, None)"
    )
    assert info.value.pos is None
    assert validate_reading(undeclared_values, "Stove", "On()", "sim") is None
    diag = validate_reading(undeclared_values, "Stove", "Off()", SourcePos("x.st", 4, 2))
    assert diag is not None
    assert diag.severity is Severity.WARNING
    assert str(diag) == (
        "x.st:4:2: warning: Off() is not a value domain Home uses for Stove (On()), so it "
        "justifies nothing"
    )


def test_load_trace_with_a_domain_and_a_missing_file(tmp_path: Path, hospital: Domain) -> None:
    path = tmp_path / "child.st"
    path.write_text(
        "(Sensor ChildLocation)\n(SensorValue Corridor 2000)\n(SensorValue School 9000)\n"
    )
    trace = load_trace(path, domain=hospital)
    assert trace.values == ("Corridor", "School")
    assert trace.readings[0].source == f"{path}:2"
    with pytest.raises(TraceError) as info:
        load_trace(tmp_path / "none.st")
    assert str(info.value) == f"no such trace file: {tmp_path / 'none.st'}"


# --- the fast reader of traces written one form a line ----------------------------------------

_BLANK = st.sampled_from(["", " ", "  ", "\t", " \t"])
_VALUE = st.sampled_from(["a", "Kitchen", "On()", "LivingRoom()", "x(1)", "at(?x)", "v-2", "ü"])
_TIME = st.one_of(st.integers(0, 10**6).map(str), st.sampled_from(["007", "0", "9" * 16]))
_LINE = st.one_of(
    st.tuples(
        _BLANK, _BLANK, _VALUE, _BLANK, _TIME, _BLANK, st.sampled_from(["", " # c", ";x", "\r"])
    ).map(lambda p: f"{p[0]}({p[1]}SensorValue {p[2]} {p[3]}{p[4]}{p[5]}){p[6]}"),
    st.sampled_from(
        ["", "# note", "  ; x", "\r", "(SensorValue a)", "(SensorValue a 1)(SensorValue b 2)"]
    ),
)


def _read(read: Callable[[], object]) -> object:
    try:
        return read()
    except TraceError as exc:
        return str(exc)


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(
    before=st.lists(st.sampled_from(["", "# head", " "]), max_size=2),
    lines=st.lists(_LINE, max_size=8),
)
def test_the_fast_reader_and_the_parser_agree(before: list[str], lines: list[str]) -> None:
    text = "\n".join([*before, "(Sensor Loc) ; the sensor", *lines]) + "\n"
    fast = _read(lambda: traces._fast(text, "t.st"))
    parsed = _read(lambda: traces._parsed(text, "t.st"))
    if fast is None:
        return  # a line of another shape: the parser reads the file
    if isinstance(fast, str) or isinstance(parsed, str):
        assert fast == parsed  # the same error, at the same place
        return
    assert isinstance(fast, tuple) and isinstance(parsed, tuple)
    sensor, header, entries, _ = parsed[0], parsed[1], parsed[3], parsed[4]
    assert (fast[0], fast[1]) == (sensor, header)
    key = [(e.reading, e.line, e.value_col, e.time_col) for e in fast[2]]
    assert key == [(e.reading, e.line, e.value_col, e.time_col) for e in entries]


def test_a_trace_of_another_shape_is_read_by_the_parser() -> None:
    text = "(Sensor S)\n(SensorValue a 1) (SensorValue b 2)\n(SensorValue Kitchen( ) 3)\n"
    assert traces._fast(text, "t.st") is None
    assert parse_trace(text, "t.st").values == ("a", "b", "Kitchen()")


def test_reading_a_trace_leaves_the_garbage_collector_as_it_was() -> None:
    import gc

    assert gc.isenabled()
    parse_trace("(Sensor S)\n(SensorValue a 1)\n", "t.st")
    assert gc.isenabled()
    gc.disable()
    try:
        parse_trace("(Sensor S)\n(SensorValue a 1)\n", "t.st")
        assert not gc.isenabled()
    finally:
        gc.enable()
    with pytest.raises(TraceError):
        parse_trace("(Sensor S)\n(SensorValue a -1)\n", "t.st")
    assert gc.isenabled()


def test_the_readers_benchmark_reads_every_kind() -> None:
    from smtplan.app.bench import readers

    (row,) = readers.measure([300], repeat=1)
    assert row["readings"] == 300
    assert {"trace_s", "trace_with_domain_s", "scenario_s"} <= set(row)
    assert all(row[k] >= 0 for k in row)
