"""Mutations of input files at three levels: bytes, tokens and (for TOML) values.

Each mutation takes a :class:`random.Random` and the text of a seed and returns the bytes of a
mutant, with a short label saying what was done (kept in reports, for reproductions).

- **bytes**: flip, insert, delete or duplicate bytes; insert the bytes that break readers
  (NUL, ``\\r``, a lone UTF-8 continuation byte, ``\\xff``, U+2028, a BOM); cut the file.
- **tokens**: delete, duplicate or swap tokens (words, brackets, quotes, blanks), insert
  brackets, and replace a word with another word of the file or with an *interesting* word
  (huge and negative numbers, ``INF``, misspelt keywords, names holding line breaks).
- **values** (TOML): parse the file, change one value (another type, a huge or negative
  number, a deep nesting, a string with control characters, a misspelt key, a key removed or
  added) and write it back.
"""

from __future__ import annotations

import random
import re
import tomllib
from collections.abc import Callable
from typing import Any

from tests.fuzz.corpus import dump_toml

__all__ = ["MUTATIONS", "mutate"]

_PIECE = re.compile(r"\s+|[()\[\]{},=\"']|[^\s()\[\]{},=\"']+")

#: words that readers have tripped on
INTERESTING_WORDS = (
    "0",
    "-1",
    "1",
    "-0",
    "+5",
    "1_000",
    "1.5",
    "1e3",
    "nan",
    "inf",
    "-inf",
    "INF",
    "-INF",
    "9" * 20,
    "9" * 400,
    "9" * 5000,
    "-" + "9" * 5000,
    "0x" + "f" * 3000,
    "true",
    "false",
    '""',
    "''",
    '"\\n"',
    '"\\u2028"',
    '"\\u0000"',
    '"a\\rb"',
    '"x::y"',
    '"::"',
    "::",
    "Robot::",
    "::Value",
    "a" * 300,
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    "[[",
    "]]",
    "#",
    ";",
    ",",
    "=",
    "Duration[0,INF]",
    "Deadline[INF,-INF]",
    "Before[1,5]",
    "During",
    "Contains",
    "Head",
    "Values",
    "SocialNorm",
    "Obliged",
    "Forbidden",
    "Context",
    "Scope",
    "Weight",
    "Constraint",
    "RequiredState",
    "RequiredResource",
    "Resource",
    "Sensor",
    "SensorValue",
    "Controllable",
    "\u2028",
    "\x85",
    "\x00",
    "\r",
    "\x0c",
    "\ufeff",
)

#: byte strings inserted by byte mutations
INTERESTING_BYTES = (
    b"\x00",
    b"\r",
    b"\n",
    b"\r\n",
    b"\x80",
    b"\xff",
    b"\xc3",
    b"\xe2\x80\xa8",
    b"\xef\xbb\xbf",
    b"\x0b",
    b"\x1c",
    b"\xc2\x85",
    b"[" * 200,
    b"(" * 200,
    b"{a=" * 150,
    b"9" * 4400,
    b'"""',
    b"'''",
    b"#",
    b"\\",
)


def _bytes(rng: random.Random, text: str) -> tuple[bytes, str]:
    data = bytearray(text.encode("utf-8"))
    steps = []
    for _ in range(rng.randint(1, 4)):
        if not data:
            data.extend(rng.choice(INTERESTING_BYTES))
            continue
        i = rng.randrange(len(data) + 1)
        op = rng.randrange(6)
        if op == 0 and i < len(data):
            data[i] ^= 1 << rng.randrange(8)
            steps.append(f"flip@{i}")
        elif op == 1:
            chunk = rng.choice(INTERESTING_BYTES)
            data[i:i] = chunk
            steps.append(f"insert{chunk[:4]!r}@{i}")
        elif op == 2:
            n = rng.randint(1, 16)
            del data[i : i + n]
            steps.append(f"delete{n}@{i}")
        elif op == 3:
            n = rng.randint(1, 64)
            data[i:i] = data[i : i + n]
            steps.append(f"dup{n}@{i}")
        elif op == 4:
            data[i:i] = bytes([rng.randrange(256)])
            steps.append(f"byte@{i}")
        else:
            del data[i:]
            steps.append(f"cut@{i}")
    return bytes(data), "bytes:" + ",".join(steps)


def _tokens(rng: random.Random, text: str) -> tuple[bytes, str]:
    pieces = _PIECE.findall(text)
    words = [p for p in pieces if p.strip() and p not in "()[]{},=\"'"]
    steps = []
    for _ in range(rng.randint(1, 4)):
        if not pieces:
            pieces.append(rng.choice(INTERESTING_WORDS))
            continue
        i = rng.randrange(len(pieces))
        op = rng.randrange(7)
        if op == 0:
            del pieces[i]
            steps.append(f"del@{i}")
        elif op == 1:
            pieces.insert(i, pieces[i])
            steps.append(f"dup@{i}")
        elif op == 2:
            j = rng.randrange(len(pieces))
            pieces[i], pieces[j] = pieces[j], pieces[i]
            steps.append(f"swap@{i},{j}")
        elif op == 3:
            p = rng.choice("()[]{}\"'")
            pieces.insert(i, p)
            steps.append(f"insert{p}@{i}")
        elif op == 4 and words:
            w = rng.choice(words)
            pieces[i] = w
            steps.append(f"word@{i}")
        elif op == 5:
            w = rng.choice(INTERESTING_WORDS)
            pieces[i] = w if pieces[i].strip() else f" {w} "
            steps.append(f"interesting{w[:8]!r}@{i}")
        else:
            # misspell a word: drop, double or swap a letter
            k = rng.randrange(len(pieces))
            w = pieces[k]
            if len(w) > 2 and w.strip():
                j = rng.randrange(len(w) - 1)
                w = rng.choice(
                    [w[:j] + w[j + 1 :], w[:j] + w[j] + w[j:], w[:j] + w[j + 1] + w[j] + w[j + 2 :]]
                )
                pieces[k] = w
                steps.append(f"misspell@{k}")
    return "".join(pieces).encode("utf-8", errors="surrogatepass"), "tokens:" + ",".join(steps)


# --- values -----------------------------------------------------------------------------------


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value in ``data`` (tables and lists included), eight levels deep."""
    out = [prefix]
    if len(prefix) >= 8:
        return out
    if isinstance(data, dict):
        for k, v in data.items():
            out.extend(_paths(v, (*prefix, k)))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.extend(_paths(v, (*prefix, i)))
    return out


def _get(data: Any, path: tuple[Any, ...]) -> Any:
    for p in path:
        data = data[p]
    return data


def _odd_value(rng: random.Random, old: Any) -> Any:
    """A value of another type, out of range, or with characters that break lines."""
    options: list[Callable[[], Any]] = [
        lambda: rng.choice([0, -1, 1, 10**15, 10**15 + 1, 10**20, 10**400, -(10**400)]),
        lambda: rng.choice([1.5, -0.5, 1e308, float("inf"), float("nan"), 1e-300]),
        lambda: rng.choice([True, False]),
        lambda: rng.choice(["", " ", "x", "a\nb", "a\rb", "a\u2028b", "a\x00b", "\x85", "a" * 300]),
        lambda: rng.choice([[], [1], ["a", 1], [[0, "x"]], [[]], {}]),
        lambda: {"k": old},
        lambda: [old, old],
        lambda: _deep(rng.randint(20, 120)),
    ]
    if isinstance(old, str):
        options += [
            lambda: old + rng.choice(["x", "\n", "\u2028", "::", "()", " "]),
            lambda: old[:-1] if old else "x",
            lambda: old.upper(),
            lambda: old.replace("::", ":"),
        ]
    if isinstance(old, int) and not isinstance(old, bool):
        options += [lambda: -old, lambda: old * 10 ** rng.randint(1, 30), lambda: old + 1]
    return rng.choice(options)()


def _deep(n: int) -> Any:
    value: Any = 1
    for _ in range(n):
        value = [value]
    return value


def _values(rng: random.Random, text: str) -> tuple[bytes, str]:
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError, RecursionError):
        return _tokens(rng, text)
    steps = []
    for _ in range(rng.randint(1, 3)):
        paths = [p for p in _paths(data) if p]
        if not paths:
            break
        path = rng.choice(paths)
        parent = _get(data, path[:-1])
        key = path[-1]
        op = rng.randrange(4)
        if op == 0:
            parent[key] = _odd_value(rng, parent[key])
            steps.append(f"set{path}")
        elif op == 1 and isinstance(parent, dict):
            del parent[key]
            steps.append(f"del{path}")
        elif op == 2 and isinstance(parent, dict):
            new = str(key)
            if len(new) > 1:
                j = rng.randrange(len(new) - 1)
                new = new[:j] + new[j + 1 :]
            parent[new + rng.choice(["", "s", "_"])] = parent.pop(key)
            steps.append(f"rename{path}")
        elif isinstance(parent, dict):
            parent[rng.choice(["colour", "x", "a\nb", "Duration", str(key) + "2"])] = _odd_value(
                rng, None
            )
            steps.append(f"add{path[:-1]}")
        elif isinstance(parent, list):
            parent.insert(rng.randrange(len(parent) + 1), _odd_value(rng, parent[key]))
            steps.append(f"insert{path}")
    try:
        text = dump_toml(data)
    except RecursionError:  # values nested by several steps: write the tokens instead
        return _tokens(rng, text)
    return text.encode("utf-8", errors="surrogatepass"), "values:" + ",".join(steps)


#: every mutation, by name
MUTATIONS: dict[str, Callable[[random.Random, str], tuple[bytes, str]]] = {
    "bytes": _bytes,
    "tokens": _tokens,
    "values": _values,
}


def mutate(rng: random.Random, kind: str, text: str) -> tuple[bytes, str]:
    """A mutant of ``text`` (a seed of ``kind``): bytes, tokens, or values for TOML files."""
    levels = ["bytes", "tokens", "tokens"] + (
        ["values", "values"] if kind in ("scenario", "world") else []
    )
    return MUTATIONS[rng.choice(levels)](rng, text)
