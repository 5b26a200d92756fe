"""The files the fuzzer starts from, and a small TOML writer for mutated values.

Seeds are the project's domains, scenarios and world files, the documentation's examples and,
when it is present, the meta-CSP corpus (domains and sensor traces).  A scenario names its
domain and traces relative to its own folder; its seed has those paths made absolute, so a
mutant can be written anywhere and still find them.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT.parent / "shared" / "reference" / "metacsp"

__all__ = ["CORPUS", "ROOT", "Seed", "dump_toml", "seeds"]

#: the kinds of input, each read by one reader (see :mod:`tests.fuzz.harness`)
KINDS = ("domain", "trace", "scenario", "world")


@dataclass(frozen=True)
class Seed:
    """A file to mutate: its kind, a short name and its text."""

    kind: str
    name: str
    text: str


_PATH_KEYS = re.compile(r'^(\s*(?:domain|trace|world)\s*=\s*)"([^"]+)"', re.MULTILINE)


def _absolute(text: str, folder: Path) -> str:
    """Make the ``domain``, ``trace`` and ``world`` paths of a TOML file absolute."""

    def fix(m: re.Match[str]) -> str:
        path = Path(m.group(2))
        full = path if path.is_absolute() else (folder / path).resolve()
        return f'{m.group(1)}"{full.as_posix()}"'

    return _PATH_KEYS.sub(fix, text)


def seeds() -> list[Seed]:
    """Every seed file that exists, in a fixed order."""
    out: list[Seed] = []

    def add(kind: str, paths: list[Path]) -> None:
        for path in sorted(paths):
            text = path.read_text(encoding="utf-8")
            if kind == "scenario" and "scenario" in tomllib.loads(text):
                continue  # a study's file (its base scenario and axes), not a scenario
            if kind in ("scenario", "world"):
                text = _absolute(text, path.parent)
            out.append(Seed(kind, path.name, text))

    add("domain", list((ROOT / "domains").glob("*.ddl")))
    add("domain", list((ROOT / "docs" / "examples").glob("*.ddl")))
    add("trace", list((ROOT / "docs" / "examples").glob("*.st")))
    add("scenario", list((ROOT / "experiments" / "trials").glob("*.toml")))
    add("scenario", list((ROOT / "docs" / "examples").glob("*.toml")))
    add("world", list((ROOT / "smtplan" / "data").glob("*.toml")))
    if CORPUS.is_dir():
        add("domain", list((CORPUS / "domains").glob("*.ddl")))
        add("trace", list((CORPUS / "sensorTraces").glob("*.st")))
        # the tests' scenarios of the corpus's domains (they name the corpus's files)
        add("scenario", list((ROOT / "tests").glob("*/scenarios/*.toml")))
    return out


# --- a TOML writer (enough for the values tomllib reads back) --------------------------------

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _key(key: str) -> str:
    return key if _BARE.fullmatch(key) else _string(key)


def _string(text: str) -> str:
    out = ['"']
    for c in text:
        if c == '"':
            out.append('\\"')
        elif c == "\\":
            out.append("\\\\")
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    out.append('"')
    return "".join(out)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value) if abs(value) < 10**4000 else hex(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + "}"
    return _string(str(value))


def _is_tables(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def dump_toml(data: dict[str, Any], prefix: str = "") -> str:
    """Write ``data`` as TOML: plain keys first, then tables and arrays of tables."""
    lines = []
    for k, v in data.items():
        if not isinstance(v, dict) and not _is_tables(v):
            lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in data.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        if isinstance(v, dict):
            lines.append(f"\n[{name}]")
            lines.append(dump_toml(v, name))
        elif _is_tables(v):
            for entry in v:
                lines.append(f"\n[[{name}]]")
                lines.append(dump_toml(entry, name))
    return "\n".join(line for line in lines if line)


def roundtrips(text: str) -> dict[str, Any] | None:
    """The data of a TOML text, or None when it does not parse."""
    try:
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError, RecursionError):
        return None
