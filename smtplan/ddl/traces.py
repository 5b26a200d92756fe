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

from dataclasses import dataclass
from pathlib import Path

from smtplan.core.errors import DDLSyntaxError, Diagnostic, Severity, SourcePos, TraceError
from smtplan.core.refs import Reading, Role
from smtplan.core.words import suggest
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


@dataclass(frozen=True)
class _Entry:
    """A reading with the places of its value and its time, for messages."""

    reading: Reading
    value_pos: SourcePos
    time_pos: SourcePos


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
    text = time_atom.text
    if not text.isascii() or not text.isdigit():
        raise TraceError(
            f"the time of a reading is a non-negative integer (ms), got '{text}'", time_atom.pos
        )
    reading = Reading(int(text), sensor, value, source=f"{filename}:{node.pos.line}")
    return _Entry(reading, node.items[1].pos, time_atom.pos)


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
    if controllable:
        diagnostics.append(
            Diagnostic(
                Severity.NOTE,
                f"Controllable trace {sensor}: {_count(ignored_values, 'value')} ignored "
                "(the original stores Controllable values and never plays them back)",
                header.pos,
            )
        )

    first_at: dict[int, SourcePos] = {}
    latest: _Entry | None = None  # the reading with the latest time so far in the file
    for entry in entries:
        time = entry.reading.time
        if time in first_at:
            raise TraceError(
                f"a second reading at time {time} (the first is at line {first_at[time].line})",
                entry.time_pos,
            )
        first_at[time] = entry.time_pos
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
        diagnostics.extend(_check_against(domain, sensor, header.pos, entries, controllable))
    return Trace(sensor, readings, controllable, tuple(diagnostics), header.pos, filename)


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
    warned: set[str] = set()
    for entry in entries:
        diag = validate_reading(domain, sensor, entry.reading.value, entry.value_pos)
        if diag is not None and entry.reading.value not in warned:
            warned.add(entry.reading.value)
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
            f"{prefix}{value} is not a declared value of sensor {sensor} "
            f"({', '.join(var.values)}){suggest(value, var.values)}",
            pos,
        )
    used = domain.values_of(sensor)
    if value in used:
        return None
    if not used:
        message = (
            f"{prefix}domain {domain.name} uses no value of {sensor}, so {value} justifies nothing"
        )
    else:
        message = (
            f"{prefix}{value} is not a value domain {domain.name} uses for {sensor} "
            f"({', '.join(used)}), so it justifies nothing"
        )
    return Diagnostic(Severity.WARNING, message, pos)


def load_trace(path: str | Path, domain: Domain | None = None) -> Trace:
    """Read the sensor trace in the ``.st`` file at ``path`` (see :func:`parse_trace`).

    Raises
    ------
    TraceError
        If the file cannot be read or the trace is wrong.
    """
    return parse_trace(read_source(path, TraceError), str(path), domain)
