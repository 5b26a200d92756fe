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

from smtplan.errors import SmtPlanError, SourcePos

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
        """Position of the key at ``path`` (table names, array indices, final key).

        Falls back to the enclosing table's header, then to the top of the file.
        """
        want_tables: list[str] = []
        want_index: dict[str, int] = {}
        key: str | None = None
        for i, part in enumerate(path):
            if isinstance(part, int):
                if want_tables:
                    want_index[".".join(want_tables)] = part
                continue
            if i == len(path) - 1 or (i == len(path) - 2 and isinstance(path[-1], int)):
                key = part
            want_tables.append(part)
        table_path = ".".join(want_tables[:-1]) if key is not None else ".".join(want_tables)
        counts: dict[str, int] = {}
        current = ""
        header_pos: SourcePos | None = None
        in_target = table_path == ""
        for n, line in enumerate(self._lines, start=1):
            m = _HEADER.match(line)
            if m:
                name = m.group(2).strip()
                if m.group(1) == "[[":
                    counts[name] = counts.get(name, -1) + 1
                    idx = counts[name]
                else:
                    idx = 0
                current = name
                in_target = current == table_path and want_index.get(current, 0) == idx
                if in_target:
                    header_pos = SourcePos(self.path, n, line.index("[") + 1)
                continue
            if in_target and key is not None:
                km = _KEY.match(line)
                if km and km.group(1).strip("\"'") == key:
                    return SourcePos(self.path, n, line.index(km.group(1)) + 1)
        if key is not None and table_path == "":
            return SourcePos(self.path, 1, 1)
        return header_pos or SourcePos(self.path, 1, 1)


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
