"""Read TOML files with positions for error messages, and the values in them with their types.

``tomllib`` reports syntax errors with a line and column but gives no positions for values, so
semantic errors about a key are placed by finding the key in the text:
:meth:`TomlSource.locate` walks the table headers (``[a.b]``, ``[[a]]`` with their repeat
counts) and returns where ``key =`` is written under the given path.

On top of that, :class:`TomlReader` and its :class:`TomlTable` views read typed values (tables,
the allowed keys with a did-you-mean, integers, numbers, strings, booleans, points, ranges,
lists, arrays of tables), each mistake raised as the caller's error class at the key that
causes it, in one wording for every file format (the scenario, the world file):

- ``unknown key 'colour' in the scenario; did you mean 'color'? (known: ...)``
- ``missing key 'name' in [[room]]`` (placed at the table's header)
- ``'tick' must be an integer (ms), got 'fast'``, ``'tick' must be at least 1, got 0``
- ``'robot.max_speed' must be positive, got -0.5``

A key is named by its dotted path from the top of the file, without the entry numbers of
arrays of tables (the position says which entry); a value is echoed as the file spells it
(:func:`~smtplan.core.words.echo`).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, Final

from smtplan.core.errors import SmtPlanError, SourcePos
from smtplan.core.words import echo, suggest

__all__ = [
    "MISSING",
    "ErrorFactory",
    "TomlPath",
    "TomlReader",
    "TomlSource",
    "TomlTable",
    "load_toml",
]

#: a path into a TOML document: table names, array indices, keys
TomlPath = Sequence[str | int]
#: makes the caller's error class from a message and a position (``WorldError``, ...)
ErrorFactory = Callable[[str, SourcePos | None], SmtPlanError]

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*(\"[^\"]*\"|'[^']*'|[A-Za-z0-9_.-]+)\s*=")
_TOMLERR = re.compile(r"\(at line (\d+), column (\d+)\)")


class TomlSource:
    """The parsed data of a TOML file plus a way to place keys in its text.

    ``text`` is None for data that was not read from a file (a table built in code): nothing
    in it has a position.
    """

    def __init__(self, path: str, text: str | None, data: dict[str, Any]) -> None:
        self.path = path
        self.text = text
        self.data = data
        self._lines = text.splitlines() if text is not None else []

    def locate(self, path: Sequence[str | int]) -> SourcePos:
        """Position of the key at ``path`` (table names, array indices, keys).

        ``["sensor", 1, "name"]`` is the ``name`` key of the second ``[[sensor]]`` table,
        ``["norms", "weights", "Quiet"]`` a key of an inline table, ``["norms", "schedule", 0]``
        the header of an array-of-tables entry.  Falls back to the nearest enclosing place
        found, then to the top of the file.
        """
        parts = list(path)
        # where does the table part end?  try the longest table prefix first
        for split in range(len(parts), -1, -1):
            table = [p for p in parts[:split] if isinstance(p, str)]
            index = next((p for p in reversed(parts[:split]) if isinstance(p, int)), None)
            if split < len(parts) and isinstance(parts[split], int):
                continue  # an index belongs to the table before it
            keys = [p for p in parts[split:] if isinstance(p, str)]
            section = self._section(".".join(table), index) if table else (1, self._first_header())
            if section is None:
                continue
            start, stop = section
            if not keys:
                if table:
                    line = self._lines[start - 1]
                    return SourcePos(self.path, start, line.index("[") + 1)
                return SourcePos(self.path, 1, 1)
            found = self._find_keys(start + (1 if table else 0), stop, keys)
            if found is not None:
                return found
        return SourcePos(self.path, 1, 1)

    def _first_header(self) -> int:
        for n, line in enumerate(self._lines, start=1):
            if _HEADER.match(line):
                return n
        return len(self._lines) + 1

    def _section(self, name: str, index: int | None) -> tuple[int, int] | None:
        """(header line, line after the section) of table ``name`` (entry ``index``)."""
        counts: dict[str, int] = {}
        found: int | None = None
        for n, line in enumerate(self._lines, start=1):
            m = _HEADER.match(line)
            if not m:
                continue
            if found is not None:
                return (found, n)
            header = m.group(2).strip()
            if m.group(1) == "[[":
                counts[header] = counts.get(header, -1) + 1
                idx = counts[header]
            else:
                idx = 0
            if header == name and (index is None or index == idx):
                found = n
        return (found, len(self._lines) + 1) if found is not None else None

    def _find_keys(self, start: int, stop: int, keys: Sequence[str]) -> SourcePos | None:
        for n in range(start, stop):
            line = self._lines[n - 1]
            km = _KEY.match(line)
            if not km or km.group(1).strip("\"'") != keys[0]:
                continue
            col = line.index(km.group(1)) + 1
            # keys of an inline table on the same line
            for key in keys[1:]:
                m = re.search(r"[{,]\s*(\"?)" + re.escape(key) + r"\1\s*=", line[col:])
                if m is None:
                    break
                col = col + m.start() + len(m.group(0)) - len(m.group(0).lstrip("{, ")) + 1
            return SourcePos(self.path, n, col)
        return None


def load_toml(path: str | Path, error: ErrorFactory) -> TomlSource:
    """Read and parse a TOML file, turning every failure into ``error(message, pos)``."""
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"no such file: {name}", None) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"cannot read {name}: {exc}", None) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _TOMLERR.search(msg)
        pos = SourcePos(name, int(m.group(1)), int(m.group(2))) if m else SourcePos(name, 1, 1)
        raise error(f"invalid TOML: {_TOMLERR.sub('', msg).strip()}", pos) from None
    return TomlSource(name, text, data)


class _Missing:
    """The type of :data:`MISSING`."""

    def __repr__(self) -> str:
        return "MISSING"


#: the default of a key that must be given
MISSING: Final = _Missing()


def _is_number(value: object) -> bool:
    # bool is an int in Python, but ``speed = true`` is a mistake, not a number
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_integer(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_point(value: object) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 2
        and all(_is_number(v) and math.isfinite(v) for v in value)
    )


class TomlReader:
    """Typed values out of a :class:`TomlSource`, each mistake a positioned error.

    Parameters
    ----------
    src:
        The parsed file.
    error:
        Makes the error raised for a mistake (the caller's class, e.g. ``WorldError``).
    top:
        How messages name the top level of the file (``"the scenario"``).

    The value checks (:meth:`integer`, :meth:`number`, ...) take the value and the path it
    was read from; ``name`` replaces the key's name in the message for values that are not a
    key's (an entry of a list, say).  :class:`TomlTable` reads them out of a table by key.
    """

    def __init__(self, src: TomlSource, error: ErrorFactory, *, top: str = "the file") -> None:
        self.src = src
        self._error = error
        self.top = top

    @property
    def root(self) -> TomlTable:
        """The whole document as a table."""
        return TomlTable(self, (), self.src.data)

    # -- places and errors ---------------------------------------------------------------

    def pos(self, path: TomlPath) -> SourcePos | None:
        """Place ``path``: the key where it is written, else its table's header.

        None for data without a text (see :class:`TomlSource`).
        """
        if self.src.text is None:
            return None
        found = self.src.locate(list(path))
        if (found.line, found.col) == (1, 1):
            # not a key: a table ([robot], [[room]] number i) is placed at its header
            header = self.src.locate([*path, "\0"])
            if (header.line, header.col) != (1, 1):
                return header
        return found

    def error(self, path: TomlPath, message: str) -> SmtPlanError:
        """Return the caller's error for ``message``, placed at ``path``."""
        return self._error(message, self.pos(path))

    @staticmethod
    def key_name(path: TomlPath) -> str:
        """Name a key in a message: ``'executor.fault.kind'`` (entry numbers left out)."""
        return "'" + ".".join(p for p in path if isinstance(p, str)) + "'"

    def table_name(self, path: TomlPath) -> str:
        """Name a table in a message: ``[planner]``, ``[[sensor]]`` or the top level."""
        names = ".".join(p for p in path if isinstance(p, str))
        if not names:
            return self.top
        return f"[[{names}]]" if any(isinstance(p, int) for p in path) else f"[{names}]"

    def _name(self, path: TomlPath, name: str | None) -> str:
        return name if name is not None else self.key_name(path)

    # -- values --------------------------------------------------------------------------

    def integer(
        self,
        value: object,
        path: TomlPath,
        *,
        minimum: int = 0,
        unit: str | None = None,
        name: str | None = None,
    ) -> int:
        """Check an integer of at least ``minimum``; ``unit`` is named in the type error."""
        if not _is_integer(value):
            what = f"an integer ({unit})" if unit else "an integer"
            raise self.error(path, f"{self._name(path, name)} must be {what}, got {echo(value)}")
        assert isinstance(value, int)
        if value < minimum:
            raise self.error(
                path, f"{self._name(path, name)} must be at least {minimum}, got {value}"
            )
        return value

    def number(
        self,
        value: object,
        path: TomlPath,
        *,
        positive: bool = False,
        unit_interval: bool = False,
        name: str | None = None,
    ) -> float:
        """Check a finite number (integer or float), optionally > 0 or within [0, 1]."""
        shown = self._name(path, name)
        if not _is_number(value):
            raise self.error(path, f"{shown} must be a number, got {echo(value)}")
        assert isinstance(value, int | float)
        x = float(value)
        if not math.isfinite(x):
            raise self.error(path, f"{shown} must be finite, got {echo(value)}")
        if positive and x <= 0:
            raise self.error(path, f"{shown} must be positive, got {echo(value)}")
        if unit_interval and not 0.0 <= x <= 1.0:
            raise self.error(path, f"{shown} must be between 0 and 1, got {echo(value)}")
        return x

    def string(
        self, value: object, path: TomlPath, *, nonempty: bool = False, name: str | None = None
    ) -> str:
        """Check a string (``nonempty``: with at least one character)."""
        shown = self._name(path, name)
        if not isinstance(value, str):
            raise self.error(path, f"{shown} must be a string, got {echo(value)}")
        if nonempty and not value:
            raise self.error(path, f"{shown} must be a non-empty string, got {echo(value)}")
        return value

    def choice(
        self, value: object, path: TomlPath, choices: Sequence[str], *, name: str | None = None
    ) -> str:
        """Check one of the strings ``choices`` (a misspelt one gets a did-you-mean)."""
        if not isinstance(value, str) or value not in choices:
            hint = suggest(value, choices) if isinstance(value, str) else ""
            raise self.error(
                path,
                f"{self._name(path, name)} must be one of {', '.join(choices)}, "
                f"got {echo(value)}{hint}",
            )
        return value

    def boolean(self, value: object, path: TomlPath, *, name: str | None = None) -> bool:
        """Check ``true`` or ``false``."""
        if not isinstance(value, bool):
            raise self.error(
                path, f"{self._name(path, name)} must be true or false, got {echo(value)}"
            )
        return value

    def point(
        self, value: object, path: TomlPath, *, name: str | None = None
    ) -> tuple[float, float]:
        """Check a point ``[x, y]`` of two finite numbers."""
        if not _is_point(value):
            raise self.error(
                path, f"{self._name(path, name)} must be a point [x, y], got {echo(value)}"
            )
        assert isinstance(value, list)
        return (float(value[0]), float(value[1]))

    def points(
        self, value: object, path: TomlPath, *, name: str | None = None
    ) -> tuple[tuple[float, float], ...]:
        """Check a list of points ``[[x, y], ...]``."""
        if not (isinstance(value, list) and all(_is_point(v) for v in value)):
            raise self.error(
                path, f"{self._name(path, name)} must be a list of points [x, y], got {echo(value)}"
            )
        return tuple((float(v[0]), float(v[1])) for v in value)

    def ms_range(
        self, value: object, path: TomlPath, *, name: str | None = None
    ) -> tuple[int, int]:
        """Check a range ``[lo, hi]`` of milliseconds with ``0 <= lo <= hi``."""
        ok = (
            isinstance(value, list)
            and len(value) == 2
            and all(_is_integer(v) for v in value)
            and 0 <= value[0] <= value[1]
        )
        if not ok:
            raise self.error(
                path,
                f"{self._name(path, name)} must be [lo, hi] in ms with 0 <= lo <= hi, "
                f"got {echo(value)}",
            )
        assert isinstance(value, list)
        return (value[0], value[1])

    def array(self, value: object, path: TomlPath, *, name: str | None = None) -> list[Any]:
        """Check a list (of anything: the caller checks the entries)."""
        if not isinstance(value, list):
            raise self.error(path, f"{self._name(path, name)} must be a list, got {echo(value)}")
        return value

    def strings(self, value: object, path: TomlPath, *, name: str | None = None) -> tuple[str, ...]:
        """Check a list of strings."""
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(
                path, f"{self._name(path, name)} must be a list of strings, got {echo(value)}"
            )
        return tuple(value)

    def table(self, value: object, path: TomlPath, *, name: str | None = None) -> TomlTable:
        """Check a table (a ``[header]`` or an inline ``{...}``)."""
        if not isinstance(value, dict):
            raise self.error(path, f"{self._name(path, name)} must be a table, got {echo(value)}")
        return TomlTable(self, tuple(path), value)

    def tables(self, value: object, path: TomlPath) -> list[TomlTable]:
        """Check an array of tables (``[[key]]``); each entry's path ends with its index."""
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            names = ".".join(p for p in path if isinstance(p, str))
            raise self.error(
                path,
                f"{self.key_name(path)} must be an array of tables ([[{names}]]), "
                f"got {echo(value)}",
            )
        return [TomlTable(self, (*path, i), v) for i, v in enumerate(value)]


class TomlTable:
    """A table of a TOML document with the path it was read from, to read keys out of.

    Each reader method takes a key and a ``default``; without one (:data:`MISSING`) the key
    is required.  The checks are those of the :class:`TomlReader` method of the same name.
    """

    def __init__(self, reader: TomlReader, path: TomlPath, data: dict[str, Any]) -> None:
        self.reader = reader
        self.path: tuple[str | int, ...] = tuple(path)
        self.data = data

    def __contains__(self, key: object) -> bool:
        return key in self.data

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)

    def items(self) -> Iterator[tuple[str, Any]]:
        """The keys and raw values, in file order."""
        return iter(self.data.items())

    def get(self, key: str, default: Any = None) -> Any:
        """The raw value of ``key`` (``default`` when absent)."""
        return self.data.get(key, default)

    def at(self, key: str | int) -> tuple[str | int, ...]:
        """The path of ``key`` of this table."""
        return (*self.path, key)

    @property
    def name(self) -> str:
        """How messages name this table (``[planner]``, ``[[sensor]]``, the top level)."""
        return self.reader.table_name(self.path)

    def pos(self, key: str | None = None) -> SourcePos | None:
        """Where ``key`` is written (None: the table's header)."""
        return self.reader.pos(self.path if key is None else self.at(key))

    def error(self, message: str, key: str | None = None) -> SmtPlanError:
        """Return the caller's error for ``message``, at ``key`` (None: at the header)."""
        return self.reader.error(self.path if key is None else self.at(key), message)

    def keys(self, allowed: Sequence[str], *, where: str | None = None) -> None:
        """Refuse a key not in ``allowed``, with a did-you-mean and the known keys.

        ``where`` names the table in the message instead of its header.
        """
        for key in self.data:
            if key not in allowed:
                raise self.error(
                    f"unknown key '{key}' in {where or self.name}{suggest(key, allowed)} "
                    f"(known: {', '.join(sorted(allowed))})",
                    key,
                )

    def require(self, key: str) -> Any:
        """The raw value of a key that must be given."""
        if key not in self.data:
            raise self.error(f"missing key '{key}' in {self.name}")
        return self.data[key]

    def _value(self, key: str, default: object) -> Any:
        return self.require(key) if default is MISSING else self.data.get(key, default)

    def integer(
        self,
        key: str,
        default: int | _Missing = MISSING,
        *,
        minimum: int = 0,
        unit: str | None = None,
    ) -> int:
        """Read an integer of at least ``minimum``."""
        if key not in self.data and isinstance(default, int):
            return default
        return self.reader.integer(
            self._value(key, default), self.at(key), minimum=minimum, unit=unit
        )

    def number(
        self,
        key: str,
        default: float | _Missing = MISSING,
        *,
        positive: bool = False,
        unit_interval: bool = False,
    ) -> float:
        """Read a finite number, optionally > 0 or within [0, 1]."""
        if key not in self.data and not isinstance(default, _Missing):
            return float(default)
        return self.reader.number(
            self._value(key, default), self.at(key), positive=positive, unit_interval=unit_interval
        )

    def string(self, key: str, default: str | _Missing = MISSING, *, nonempty: bool = False) -> str:
        """Read a string."""
        if key not in self.data and isinstance(default, str):
            return default
        return self.reader.string(self._value(key, default), self.at(key), nonempty=nonempty)

    def choice(self, key: str, choices: Sequence[str], default: str | _Missing = MISSING) -> str:
        """Read one of the strings ``choices``."""
        if key not in self.data and isinstance(default, str):
            return default
        return self.reader.choice(self._value(key, default), self.at(key), choices)

    def boolean(self, key: str, default: bool | _Missing = MISSING) -> bool:
        """Read ``true`` or ``false``."""
        if key not in self.data and isinstance(default, bool):
            return default
        return self.reader.boolean(self._value(key, default), self.at(key))

    def point(self, key: str) -> tuple[float, float]:
        """Read a point ``[x, y]`` (required)."""
        return self.reader.point(self.require(key), self.at(key))

    def points(self, key: str) -> tuple[tuple[float, float], ...]:
        """Read a list of points (required)."""
        return self.reader.points(self.require(key), self.at(key))

    def ms_range(self, key: str) -> tuple[int, int]:
        """Read a range ``[lo, hi]`` of milliseconds (required)."""
        return self.reader.ms_range(self.require(key), self.at(key))

    def array(self, key: str, default: Sequence[Any] | _Missing = MISSING) -> list[Any]:
        """Read a list (absent: a copy of ``default``)."""
        if key not in self.data and not isinstance(default, _Missing):
            return [*default]
        return self.reader.array(self._value(key, default), self.at(key))

    def strings(self, key: str, default: Sequence[str] = ()) -> tuple[str, ...]:
        """Read a list of strings (absent: ``default``)."""
        if key not in self.data:
            return tuple(default)
        return self.reader.strings(self.data[key], self.at(key))

    def table(self, key: str) -> TomlTable:
        """Read a sub-table (absent: an empty one, placed at this table)."""
        if key not in self.data:
            return TomlTable(self.reader, self.at(key), {})
        return self.reader.table(self.data[key], self.at(key))

    def tables(self, key: str) -> list[TomlTable]:
        """Read an array of tables ``[[key]]`` (absent: none)."""
        if key not in self.data:
            return []
        return self.reader.tables(self.data[key], self.at(key))
