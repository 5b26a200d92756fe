"""Reader for the original's sensor-trace files (``.st``) and checks of readings against a domain.

A trace file names one sensor, then lists its readings (the meta-CSP framework's format)::

    (Sensor Location)
    (SensorValue LivingRoom() 1000)
    (SensorValue Kitchen() 3000)

A ``(Controllable NAME)`` file with ``(ControllableValue ...)`` lines is read too, but its
values are ignored with a note: the original stores them and never plays them back (its own
``RobotProprioception.st`` even has an unbalanced ``[`` in its only value, which is therefore
never interpreted).

The file goes through the same tokenizer as domains, so ``#`` and ``;`` comments work anywhere
on a line (the original drops only lines with ``#`` in column 0) and every error names its
``file:line:col``.  Unlike the original, which keeps readings in a map from time to value, two
readings at the same time are an error instead of one silently replacing the other; readings
out of order are sorted, with a warning.
"""

from __future__ import annotations

import contextlib
import gc
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from smtplan.core.errors import DDLSyntaxError, Diagnostic, Severity, SourcePos, TraceError
from smtplan.core.numbers import ErrorFactory, integer_text
from smtplan.core.refs import Reading, Role
from smtplan.core.words import echo, suggest, word
from smtplan.ddl.builder import take_value
from smtplan.ddl.model import Domain
from smtplan.ddl.sexpr import Atom, Node, SList, parse, read_source

__all__ = ["TRACE_KEYWORDS", "Trace", "load_trace", "parse_trace", "validate_reading"]

#: Header keyword -> the keyword of its value lines.
TRACE_KEYWORDS: dict[str, str] = {"Sensor": "SensorValue", "Controllable": "ControllableValue"}


@dataclass(frozen=True)
class Trace:
    """The readings of one sensor, from one ``.st`` file.

    Attributes
    ----------
    sensor:
        The sensor (or controllable) named by the header line.
    readings:
        The readings sorted by time; ``Reading.source`` is ``file:line``.  Empty for a
        ``Controllable`` file.
    controllable:
        True for a ``(Controllable NAME)`` file, whose values are ignored.
    diagnostics:
        Warnings and notes found while reading (and while checking against a domain).
    pos:
        The header line.
    source:
        The file name as given.
    """

    sensor: str
    readings: tuple[Reading, ...] = ()
    controllable: bool = False
    diagnostics: tuple[Diagnostic, ...] = ()
    pos: SourcePos | None = None
    source: str = ""

    @property
    def times(self) -> tuple[int, ...]:
        """The reading times, in order."""
        return tuple(r.time for r in self.readings)

    @property
    def values(self) -> tuple[str, ...]:
        """The reading values, in time order."""
        return tuple(r.value for r in self.readings)


class _Entry:
    """A reading with the places of its value and its time, for messages.

    Positions are made only when a message needs them (a large trace has many readings and
    few messages).
    """

    __slots__ = ("file", "line", "reading", "time_col", "value_col")

    def __init__(
        self, reading: Reading, file: str, line: int, value_col: int, time_col: int
    ) -> None:
        self.reading = reading
        self.file = file
        self.line = line
        self.value_col = value_col
        self.time_col = time_col

    @property
    def value_pos(self) -> SourcePos:
        return SourcePos(self.file, self.line, self.value_col)

    @property
    def time_pos(self) -> SourcePos:
        return SourcePos(self.file, self.line, self.time_col)


def _time(text: str, pos: SourcePos) -> int:
    """Read the time of a reading: a non-negative integer of ms, within the range of numbers."""
    value = integer_text(text, pos, TraceError)
    if value is None or value < 0 or text.startswith("-"):
        raise TraceError(
            f"the time of a reading is a non-negative integer (ms), got {echo(text)}", pos
        )
    return value


def _reading(node: SList, sensor: str, filename: str) -> _Entry:
    """Read ``(SensorValue VALUE TIME)``."""
    shape = "(SensorValue VALUE TIME)"
    try:
        value, j = take_value(node.items, 1, "a value", node.pos)
    except DDLSyntaxError as exc:
        raise TraceError(f"{exc.message}: the line is written {shape}", exc.pos) from None
    if j != len(node.items) - 1 or not isinstance(node.items[j], Atom):
        raise TraceError(f"the line is written {shape}", node.pos)
    time_atom = node.items[j]
    assert isinstance(time_atom, Atom)
    time = _time(time_atom.text, time_atom.pos)
    reading = Reading(time, sensor, value, source=f"{filename}:{node.pos.line}")
    return _Entry(reading, filename, node.pos.line, node.items[1].pos.col, time_atom.pos.col)


# The common shape of a trace, one form a line: read without building a tree (a trace may
# hold a hundred thousand readings).  A file with any other line is read by the parser, so
# both ways give the same readings and the same messages.
_ATOM = r"[^\s()\[\],#;\x00-\x1f\x7f]+"
_FAST_LINE = re.compile(
    r"[ \t\r]*(?:(\((?:[ \t]*)SensorValue[ \t]+)"
    rf"({_ATOM}(?:\([^\s()\[\],#;\x00-\x1f\x7f]*\))?)([ \t]+)([0-9]+)[ \t\r]*\)"
    r")?[ \t\r]*(?:[#;][^\n]*)?"
)
_FAST_HEADER = re.compile(rf"[ \t\r]*\([ \t]*Sensor[ \t]+({_ATOM})[ \t]*\)[ \t\r]*(?:[#;][^\n]*)?")


def _fast(text: str, filename: str) -> tuple[str, SourcePos, list[_Entry]] | None:
    """Read a trace written one form a line, or return None when it is written otherwise."""
    lines = text.split("\n")
    header: tuple[str, SourcePos] | None = None
    entries: list[_Entry] = []
    line_match = _FAST_LINE.fullmatch
    for lineno, line in enumerate(lines, start=1):
        m = line_match(line)
        if m is None:
            if header is not None:
                return None
            h = _FAST_HEADER.fullmatch(line)
            if h is None:
                return None
            header = (h.group(1), SourcePos(filename, lineno, line.index("(") + 1))
            sensor = header[0]
            continue
        if m.group(1) is None:
            continue  # a blank or comment line
        if header is None:
            return None
        digits = m.group(4)
        time_col = m.start(4) + 1
        # up to 15 digits is within the range of numbers: no check needed
        time = (
            int(digits)
            if len(digits) <= 15
            else _time(digits, SourcePos(filename, lineno, time_col))
        )
        reading = Reading(time, sensor, m.group(2), source=f"{filename}:{lineno}")
        entries.append(_Entry(reading, filename, lineno, m.end(1) + 1, time_col))
    if header is None:
        return None
    return header[0], header[1], entries


def _count(n: int, word: str) -> str:
    """Return ``"1 word"`` or ``"n words"``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _forms(nodes: tuple[Node, ...]) -> list[SList]:
    """Check that every top-level node is a trace form; return them."""
    known = (*TRACE_KEYWORDS, *TRACE_KEYWORDS.values())
    forms: list[SList] = []
    for node in nodes:
        if not isinstance(node, SList) or node.head is None:
            raise TraceError(
                "expected (Sensor NAME) or (SensorValue VALUE TIME) in a trace", node.pos
            )
        if node.head not in known:
            hint = suggest(node.head, known)
            raise TraceError(f"unknown trace keyword '{node.head}'{hint}", node.items[0].pos)
        forms.append(node)
    return forms


def _parsed(
    text: str, filename: str
) -> tuple[str, SourcePos, bool, list[_Entry], list[Diagnostic]]:
    """Read a trace through the parser: the sensor, the header, the entries and notes."""
    header: SList | None = None
    sensor = ""
    controllable = False
    diagnostics: list[Diagnostic] = []
    entries: list[_Entry] = []
    ignored_values = 0
    for form in _forms(parse(text, filename, error=TraceError)):
        keyword = form.head
        if keyword in TRACE_KEYWORDS:
            if header is not None:
                raise TraceError(
                    f"a second header ({keyword} ...); the first is at line {header.pos.line}",
                    form.pos,
                )
            if len(form.items) != 2 or not isinstance(form.items[1], Atom):
                raise TraceError(f"the header is written ({keyword} NAME)", form.pos)
            header, sensor, controllable = form, form.items[1].text, keyword == "Controllable"
            continue
        if header is None:
            raise TraceError(f"({keyword} ...) before the (Sensor NAME) header", form.pos)
        expected = TRACE_KEYWORDS[str(header.head)]
        if keyword != expected:
            raise TraceError(
                f"({keyword} ...) in a ({header.head} ...) trace; expected ({expected} ...)",
                form.pos,
            )
        if controllable:
            # Never interpreted, as in the original: RobotProprioception.st has "[holding_cup1()".
            ignored_values += 1
            continue
        entries.append(_reading(form, sensor, filename))
    if header is None:
        raise TraceError("the file has no (Sensor NAME) header", SourcePos(filename, 1, 1))
    assert header.pos is not None
    if controllable:
        diagnostics.append(
            Diagnostic(
                Severity.NOTE,
                f"Controllable trace {sensor}: {_count(ignored_values, 'value')} ignored "
                "(the original stores Controllable values and never plays them back)",
                header.pos,
            )
        )

    return sensor, header.pos, controllable, entries, diagnostics


@contextlib.contextmanager
def _no_collection() -> Iterator[None]:
    """Pause the cyclic garbage collector while a trace is read.

    A large trace makes hundreds of thousands of small objects and no cycles; the collector's
    passes over them took more than half the time of reading 100,000 readings.
    """
    was_on = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_on:
            gc.enable()


def parse_trace(text: str, filename: str = "<string>", domain: Domain | None = None) -> Trace:
    """Read a sensor trace from the text of a ``.st`` file.

    Parameters
    ----------
    text:
        The whole file.
    filename:
        The name used in positions and in each reading's ``source``.
    domain:
        If given, every reading is checked with :func:`validate_reading`.

    Returns
    -------
    Trace
        The readings sorted by time, with the warnings and notes.

    Raises
    ------
    TraceError
        For malformed text, a missing or repeated header, a bad time, two readings at one
        time, or (with ``domain``) a value the domain's sensor does not declare.
    """
    with _no_collection():
        return _read_trace(text, filename, domain)


def _read_trace(text: str, filename: str, domain: Domain | None) -> Trace:
    """Read a trace (see :func:`parse_trace`)."""
    fast = _fast(text, filename)
    if fast is not None:
        sensor, header_pos, entries = fast
        controllable = False
        diagnostics: list[Diagnostic] = []
    else:
        sensor, header_pos, controllable, entries, diagnostics = _parsed(text, filename)

    first_at: dict[int, _Entry] = {}
    latest: _Entry | None = None  # the reading with the latest time so far in the file
    for entry in entries:
        time = entry.reading.time
        if time in first_at:
            raise TraceError(
                f"a second reading at time {time} (the first is at line {first_at[time].line})",
                entry.time_pos,
            )
        first_at[time] = entry
        if latest is not None and time < latest.reading.time:
            diagnostics.append(
                Diagnostic(
                    Severity.WARNING,
                    f"the reading at time {time} comes after the reading at time "
                    f"{latest.reading.time} (line {latest.time_pos.line}) in the file; "
                    "readings are sorted by time",
                    entry.time_pos,
                )
            )
        else:
            latest = entry
    readings = tuple(sorted((e.reading for e in entries), key=lambda r: r.time))

    if domain is not None:
        diagnostics.extend(_check_against(domain, sensor, header_pos, entries, controllable))
    return Trace(sensor, readings, controllable, tuple(diagnostics), header_pos, filename)


def _check_against(
    domain: Domain, sensor: str, header: SourcePos, entries: list[_Entry], controllable: bool
) -> list[Diagnostic]:
    """Validate a trace's readings against ``domain``; warn once per unknown value."""
    out: list[Diagnostic] = []
    role = domain.role(sensor)
    if not controllable and role is not Role.SENSOR:
        what = "does not declare it" if role is Role.UNDECLARED else f"declares it a {role.value}"
        out.append(
            Diagnostic(
                Severity.WARNING,
                f"{sensor} is not a Sensor of domain {domain.name} (the domain {what})",
                header,
            )
        )
    checked: set[str] = set()  # a value's verdict is the same wherever it is read
    for entry in entries:
        value = entry.reading.value
        if value in checked:
            continue
        checked.add(value)
        diag = validate_reading(domain, sensor, value, entry.value_pos)
        if diag is not None:
            out.append(diag)
    return out


def validate_reading(
    domain: Domain, sensor: str, value: str, pos_or_source: SourcePos | str | None = None
) -> Diagnostic | None:
    """Check one reading against what ``domain`` says about ``sensor``.

    Parameters
    ----------
    domain:
        The domain the reading is for.
    sensor:
        The sensor's name.
    value:
        The value read.
    pos_or_source:
        Where the reading comes from: a position in a trace file, or a source such as
        ``"keyboard"`` (then named at the start of the message).

    Returns
    -------
    Diagnostic or None
        None when the value is fine; a warning when the domain declares no values for the
        sensor and uses other values than this one (the original's own traces carry values no
        operator mentions, so this is not an error).

    Raises
    ------
    TraceError
        When the domain declares the sensor's values (``(Sensor X (Values a b))``) and
        ``value`` is not one of them.
    """
    pos = pos_or_source if isinstance(pos_or_source, SourcePos) else None
    prefix = f"{pos_or_source}: " if isinstance(pos_or_source, str) and pos_or_source else ""
    var = domain.variable(sensor)
    if var is not None and var.values is not None:
        if value in var.values:
            return None
        raise TraceError(
            f"{prefix}{word(value)} is not a declared value of sensor {sensor} "
            f"({', '.join(var.values)}){suggest(value, var.values)}",
            pos,
        )
    used = domain.values_of(sensor)
    if value in used:
        return None
    if not used:
        message = (
            f"{prefix}domain {domain.name} uses no value of {sensor}, "
            f"so {word(value)} justifies nothing"
        )
    else:
        message = (
            f"{prefix}{word(value)} is not a value domain {domain.name} uses for {sensor} "
            f"({', '.join(used)}), so it justifies nothing"
        )
    return Diagnostic(Severity.WARNING, message, pos)


def load_trace(
    path: str | Path,
    domain: Domain | None = None,
    *,
    pos: SourcePos | None = None,
    shown: str | None = None,
    refused: ErrorFactory | None = None,
) -> Trace:
    """Read the sensor trace in the ``.st`` file at ``path`` (see :func:`parse_trace`).

    ``pos`` is where the path is written (a scenario's ``trace = ...``), ``shown`` the path as
    written there and ``refused`` the error class of that file, to place a file that cannot
    be read.

    Raises
    ------
    TraceError
        If the file cannot be read or the trace is wrong.
    """
    text = read_source(path, TraceError, what="trace file", pos=pos, shown=shown, refused=refused)
    return parse_trace(text, str(path), domain)
