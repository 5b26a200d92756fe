"""Read TOML files with positions for error messages.

``tomllib`` reports syntax errors with a line and column but gives no positions for values, so
semantic errors about a key are placed by finding the key in the text: :func:`locate` walks the
table headers (``[a.b]``, ``[[a]]`` with their repeat counts) and returns where ``key =`` is
written under the given path.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from smtplan.core.errors import SmtPlanError, SourcePos

__all__ = ["TomlSource", "load_toml"]

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*(\"[^\"]*\"|'[^']*'|[A-Za-z0-9_.-]+)\s*=")
_TOMLERR = re.compile(r"\(at line (\d+), column (\d+)\)")


class TomlSource:
    """The parsed data of a TOML file plus a way to place keys in its text."""

    def __init__(self, path: str, text: str, data: dict[str, Any]) -> None:
        self.path = path
        self.text = text
        self.data = data
        self._lines = text.splitlines()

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


def load_toml(
    path: str | Path, error: Callable[[str, SourcePos | None], SmtPlanError]
) -> TomlSource:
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
