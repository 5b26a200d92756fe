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

import ast
import bisect
import itertools
import re
import tomllib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, Final

from smtplan.core.errors import SmtPlanError, SourcePos
from smtplan.core.files import read_text
from smtplan.core.numbers import LIMIT, ErrorFactory, range_problem, spell
from smtplan.core.words import echo, suggest, word

__all__ = [
    "MAX_DEPTH",
    "MISSING",
    "ErrorFactory",
    "TomlPath",
    "TomlReader",
    "TomlSource",
    "TomlTable",
    "load_toml",
    "parse_toml",
]

#: a path into a TOML document: table names, array indices, keys
TomlPath = Sequence[str | int]

#: the deepest nesting of arrays and inline tables accepted (real files use three levels);
#: ``tomllib`` is recursive, so a deeper value would exhaust Python's recursion limit
MAX_DEPTH: Final = 64

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*(\"[^\"]*\"|'[^']*'|[A-Za-z0-9_.-]+)\s*=")
_TOMLERR = re.compile(r"\s*\((?:at line (\d+), column (\d+)|at end of document)\)")

# The tokens of TOML text, enough to follow strings, comments and brackets (the values
# themselves are tomllib's to read).  An unterminated string leaves its opening quotes as a
# "quote" or "quote1" token.
_TOKEN = re.compile(
    r"""
    (?P<string>\"\"\"(?:[^\"\\]|\\[\s\S]|\"(?!\"\"))*\"{3,5}
       | '''[\s\S]*?'{3,5})
    | (?P<quote>\"\"\"|''')
    | (?P<string1>"(?:[^"\\\n]|\\.)*"
       | '[^'\n]*')
    | (?P<quote1>["'])
    | (?P<comment>\#[^\n]*)
    | (?P<nl>\n)
    | (?P<open>[\[{])
    | (?P<close>[\]}])
    | (?P<punct>[=,])
    | (?P<word>[^\s\[\]{}=,\#"']+)
    | (?P<blank>[^\S\n]+)
    """,
    re.VERBOSE,
)
# strings and comments, blanked out when brackets are counted
_STRINGS_AND_COMMENTS = re.compile(
    r"\"\"\"[\s\S]*?\"\"\"|'''[\s\S]*?'''|\"(?:[^\"\\\n]|\\.)*\"|'[^'\n]*'|\#[^\n]*"
)
_MULTILINE = re.compile(r"\"\"\"(?:[^\"\\]|\\[\s\S]|\"(?!\"\"))*\"{3,5}|'''[\s\S]*?'{3,5}")
# a decimal integer too long for Python to convert (it refuses more than 4300 digits)
_HUGE_INTEGER = re.compile(r"(?<![\w.])[+-]?[0-9][0-9_]{4299,}")
_NOT_BRACKETS = re.compile(r"[^\[\]{}]+")
_STEP = {"[": 1, "{": 1, "]": -1, "}": -1}


class _Lines:
    """Offsets of a text as lines and columns, counted as ``tomllib`` counts them.

    Only ``\\n`` ends a line (``str.splitlines`` also breaks at ``\\r``, U+2028 and more, which
    would shift every later position); a column is a character count, 1-based.
    """

    def __init__(self, text: str) -> None:
        self.text = text
        self._starts = [0, *(m.end() for m in re.finditer("\n", text))]

    def pos(self, file: str, offset: int) -> SourcePos:
        """The line and column of the character at ``offset``."""
        line = bisect.bisect_right(self._starts, offset)
        return SourcePos(file, line, offset - self._starts[line - 1] + 1)

    def offset(self, line: int, col: int) -> int:
        """The offset of ``line``:``col`` (clamped to the text)."""
        line = min(max(line, 1), len(self._starts))
        return min(self._starts[line - 1] + max(col, 1) - 1, len(self.text))

    def end(self) -> int:
        """The offset of the last character that is not blank (0 for a blank text)."""
        return max(len(self.text.rstrip()) - 1, 0)


def _tokens(text: str, start: int = 0) -> Iterator[re.Match[str]]:
    """The tokens of ``text`` from ``start`` on, blanks and comments left out."""
    for m in _TOKEN.finditer(text, start):
        if m.lastgroup not in ("blank", "comment"):
            yield m


def _open_values(text: str, stop: int | None = None) -> Iterator[list[re.Match[str]]]:
    """Follow the brackets of values up to ``stop``; yield the open ones after each opening.

    Table headers (``[a]``, ``[[a]]`` first on a line, outside any value) are not values and
    are skipped.  After the walk, the last list yielded is what is still open at ``stop``.
    """
    stack: list[re.Match[str]] = []
    line_start, header = True, False
    for m in _tokens(text):
        if stop is not None and m.start() >= stop:
            break
        kind = m.lastgroup
        if kind == "nl":
            line_start, header = True, False
            continue
        if kind == "open" and not stack and (line_start or header) and m.group() == "[":
            header = True
        elif kind == "open" and not header:
            stack.append(m)
            yield stack
        elif kind == "close" and stack and not header:
            stack.pop()
        line_start = False
    yield stack


def _last_quote(text: str, stop: int) -> re.Match[str] | None:
    """The opening quotes of a string left unterminated before ``stop``, if any."""
    quote = None
    for m in _tokens(text):
        if m.start() >= stop:
            break
        if m.lastgroup in ("quote", "quote1"):
            quote = m
    return quote


def _too_deep(text: str) -> int | None:
    """The offset of the first bracket that opens a value nested deeper than :data:`MAX_DEPTH`.

    A quick count first (strings and comments taken out, brackets summed), the exact walk
    only when the count says the limit may be passed.
    """
    brackets = _NOT_BRACKETS.sub("", _STRINGS_AND_COMMENTS.sub("", text))
    if (
        len(brackets) <= MAX_DEPTH
        or max(itertools.accumulate(map(_STEP.__getitem__, brackets))) <= MAX_DEPTH
    ):
        return None
    for stack in _open_values(text):
        if len(stack) > MAX_DEPTH:
            return stack[-1].start()
    return None


def _syntax_error(text: str, file: str, exc: tomllib.TOMLDecodeError) -> tuple[str, SourcePos]:
    """Turn a ``tomllib`` error into a message placed where the problem starts.

    ``tomllib`` places an unclosed array at the first token that cannot continue it (or at
    the end of the document), an unterminated string at the end of the document or of its
    line: the place to fix is the ``[``, ``{`` or quote that opens them.
    """
    lines = _Lines(text)
    msg = str(exc)
    m = _TOMLERR.search(msg)
    what = _TOMLERR.sub("", msg).strip()
    place = (int(m.group(1)), int(m.group(2))) if m is not None and m.group(1) else None
    at_end = place is None
    stop = len(text) if place is None else lines.offset(*place)
    stuck = "the end of the file" if place is None else f"line {place[0]}, column {place[1]}"
    if at_end or what == "Illegal character '\\n'" or what.startswith("Expected"):
        quote = _last_quote(text, stop)
        same_line = quote is not None and (
            at_end or lines.pos(file, quote.start()).line == lines.pos(file, stop).line
        )
        if quote is not None and same_line:
            where = "before the end of the file" if at_end else "on its line"
            return (
                f"invalid TOML: unterminated string: no closing {quote.group()} {where}",
                lines.pos(file, quote.start()),
            )
    again = _twice(text, stop, what)
    if again is not None:
        inner = _inline_entry_start(text, stop)
        return again, lines.pos(file, _statement_start(text, stop) if inner is None else inner)
    dup = _DUPLICATE_INLINE.fullmatch(what)
    if dup is not None:
        inner = _inline_entry_start(text, stop)
        return (
            f"invalid TOML: key {word(dup.group(1))} is given twice in an inline table",
            lines.pos(file, stop if inner is None else inner),
        )
    if what in ("Unclosed array", "Unclosed inline table") or at_end:
        *_, stack = _open_values(text, stop)
        kind = {"Unclosed array": "[", "Unclosed inline table": "{"}.get(what)
        openers = [o for o in stack if kind is None or o.group() == kind]
        if openers:
            opener = openers[-1]
            noun = "array" if opener.group() == "[" else "inline table"
            close = "]" if opener.group() == "[" else "}"
            return (
                f"invalid TOML: unclosed {noun}: expected ',' or '{close}' at {stuck}",
                lines.pos(file, opener.start()),
            )
    if at_end:
        return f"invalid TOML: {what} at the end of the file", lines.pos(file, lines.end())
    return f"invalid TOML: {what}", lines.pos(file, stop)


_DECLARED_TWICE = re.compile(r"Cannot declare (\(.*\)) twice")
_IMMUTABLE = re.compile(r"Cannot mutate immutable namespace (\(.*\))")


def _twice(text: str, stop: int, what: str) -> str | None:
    """The message of a key or table given twice, or None for another error.

    ``tomllib`` places these after the value or the header; the place to fix is the key or
    the header that repeats, where the statement starts.
    """
    if what == "Cannot overwrite a value":
        written = text[_statement_start(text, stop) :].split("=", 1)[0].strip()
        keys = _written_path(written)
        if len(keys) == 1:
            return f"invalid TOML: {_quoted(keys[0])} is given a value twice"
        return (
            f"invalid TOML: cannot set {_dotted(keys)}: it, or a key it is under, already has "
            "a value"
        )
    m = _DECLARED_TWICE.fullmatch(what)
    if m is not None:
        return f"invalid TOML: table {_dotted(_tuple(m.group(1)))} is declared twice"
    m = _IMMUTABLE.fullmatch(what)
    if m is not None:
        return (
            f"invalid TOML: {_dotted(_tuple(m.group(1)))} is complete as written (an inline "
            "table or an array): a key cannot be added to it"
        )
    return None


def _tuple(written: str) -> tuple[str, ...]:
    """The keys of a tuple as ``tomllib`` writes it in a message: ``('a', 'b')``."""
    try:
        keys = ast.literal_eval(written)
    except (ValueError, SyntaxError):
        return (written,)
    return tuple(str(k) for k in keys) if isinstance(keys, tuple) else (written,)


def _written_path(written: str) -> tuple[str, ...]:
    """The keys of a dotted key as written (``a."b c"``), with their escapes read."""
    try:
        data: Any = tomllib.loads(f"{written} = 0")
    except tomllib.TOMLDecodeError:
        return (written,)
    keys: list[str] = []
    while isinstance(data, dict) and len(data) == 1:
        key, data = next(iter(data.items()))
        keys.append(key)
    return tuple(keys) or (written,)


_DUPLICATE_INLINE = re.compile(r"Duplicate inline table key '(.*)'")


def _inline_entry_start(text: str, stop: int) -> int | None:
    """The offset of the entry of an inline table or array that ``stop`` is in, if any.

    An entry starts after the ``{``, ``[`` or ``,`` before it.
    """
    starts: list[int] = []  # the start of the current entry of each open bracket
    expect, line_start, header = False, True, False
    for m in _tokens(text):
        if m.start() >= stop:
            break
        kind = m.lastgroup
        if kind == "nl":
            line_start, header = True, False
            continue
        if kind == "open" and not starts and (line_start or header) and m.group() == "[":
            header = True  # a table header, not a value
        line_start = False
        if header:
            continue
        if expect:
            starts[-1], expect = m.start(), False
        if kind == "open":
            starts.append(m.end())
            expect = True
        elif kind == "close" and starts:
            starts.pop()
        elif m.group() == "," and starts:
            expect = True
    return starts[-1] if starts else None


def _statement_start(text: str, stop: int) -> int:
    """The offset of the statement (a key or a header) that ``stop`` is in.

    The statement starts at the first token of the last line, before ``stop``, that begins
    outside every array and inline table.
    """
    start, depth, line_start = 0, 0, True
    for m in _tokens(text):
        if m.start() >= stop:
            break
        kind = m.lastgroup
        if kind == "nl":
            line_start = True
            continue
        if line_start and depth == 0:
            start = m.start()
        line_start = False
        if kind == "open":
            depth += 1
        elif kind == "close" and depth:
            depth -= 1
    return start


def _masked(text: str) -> str:
    """``text`` with the insides of multi-line strings blanked (lines kept), for the locator."""
    if '"""' not in text and "'''" not in text:
        return text
    return _MULTILINE.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), text)


class TomlSource:
    """The parsed data of a TOML file plus a way to place keys and values in its text.

    ``text`` is None for data that was not read from a file (a table built in code): nothing
    in it has a position.
    """

    def __init__(self, path: str, text: str | None, data: dict[str, Any]) -> None:
        self.path = path
        self.text = text
        self.data = data
        self._offsets = _Lines(text) if text is not None else None
        # where the entries of an array value start, by the offset of its key (one walk each)
        self._entries: dict[int, list[int]] = {}
        # lines as tomllib counts them, multi-line strings blanked: a "[x]" or "k =" inside
        # one is no header and no key
        self._lines = _masked(text).split("\n") if text is not None else []

    def locate(self, path: Sequence[str | int]) -> SourcePos:
        """Position of the key or value at ``path`` (table names, array indices, keys).

        ``["sensor", 1, "name"]`` is the ``name`` key of the second ``[[sensor]]`` table,
        ``["norms", "weights", "Quiet"]`` a key of an inline table, ``["norms", "schedule", 0]``
        the header of an array-of-tables entry, ``["sensor", 0, "readings", 2]`` the third
        entry of an array value.  Falls back to the nearest enclosing place found, then to the
        top of the file.
        """
        parts = list(path)
        # where does the table part end?  try the longest table prefix first
        for split in range(len(parts), -1, -1):
            table = [p for p in parts[:split] if isinstance(p, str)]
            index = next((p for p in reversed(parts[:split]) if isinstance(p, int)), None)
            if split < len(parts) and isinstance(parts[split], int):
                continue  # an index belongs to the table before it
            keys = parts[split:]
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

    def _section(self, table: str, index: int | None) -> tuple[int, int] | None:
        """(header line, line after the section) of table ``table`` (entry ``index``)."""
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
            if header == table and (index is None or index == idx):
                found = n
        return (found, len(self._lines) + 1) if found is not None else None

    def _find_keys(self, start: int, stop: int, keys: Sequence[str | int]) -> SourcePos | None:
        """Place ``keys``: a key of the section, then keys and entries inside its value."""
        first = keys[0]
        if not isinstance(first, str):
            return None
        for n in range(start, stop):
            line = self._lines[n - 1]
            km = _KEY.match(line)
            if not km or _key_text(km.group(1)) != first:
                continue
            col = line.index(km.group(1)) + 1
            assert self._offsets is not None
            return self._inside(self._offsets.offset(n, col), keys[1:])
        return None

    def _inside(self, offset: int, keys: Sequence[str | int]) -> SourcePos:
        """Follow ``keys`` into the value of the key written at ``offset``.

        An integer is an entry of an array, a string a key of an inline table; the walk stops
        at the last part it can place (the key itself when the value is not what the path
        says).
        """
        assert self.text is not None and self._offsets is not None
        place = offset
        tokens = (m for m in _tokens(self.text, offset) if m.lastgroup != "nl")
        for m in tokens:  # the value starts after the key's "="
            if m.lastgroup == "punct" and m.group() == "=":
                break
        value = next(tokens, None)
        if keys and isinstance(keys[0], int) and value is not None and value.group() == "[":
            # an entry of an array: every entry placed in one walk, kept for the next ones
            if offset not in self._entries:
                self._entries[offset] = _entry_starts(tokens)
            starts = self._entries[offset]
            if keys[0] >= len(starts):
                return self._offsets.pos(self.path, place)
            place = starts[keys[0]]
            tokens = (m for m in _tokens(self.text, place) if m.lastgroup != "nl")
            value = next(tokens, None)
            keys = keys[1:]
        for part in keys:
            if value is None or value.lastgroup != "open":
                break
            found, value = _entry(tokens, value.group(), part)
            if found is None:
                break
            place = found.start()
        return self._offsets.pos(self.path, place)


def _entry_starts(tokens: Iterator[re.Match[str]]) -> list[int]:
    """The offsets where the entries of an array start (``tokens`` just after its ``[``)."""
    starts: list[int] = []
    depth = 0
    fresh = True
    for m in tokens:
        kind = m.lastgroup
        if depth == 0:
            if kind == "close":
                break
            if kind == "punct" and m.group() == ",":
                fresh = True
                continue
            if fresh:
                starts.append(m.start())
                fresh = False
        if kind == "open":
            depth += 1
        elif kind == "close":
            depth -= 1
    return starts


def _key_text(written: str) -> str:
    """The key a key token spells: a bare key as is, a quoted one with its escapes read."""
    if not written.startswith(('"', "'")):
        return written
    try:
        keys = list(tomllib.loads(f"{written} = 0"))
    except tomllib.TOMLDecodeError:
        return written.strip("\"'")
    return keys[0] if len(keys) == 1 else written


def _entry(
    tokens: Iterator[re.Match[str]], bracket: str, part: str | int
) -> tuple[re.Match[str] | None, re.Match[str] | None]:
    """Advance ``tokens`` (just after an opening ``bracket``) to the entry or key ``part``.

    Returns the token that places the part (an array entry's first token, an inline table's
    key) and the first token of its value.
    """
    depth = 0
    index = 0
    fresh = True  # the next token at depth 0 starts an entry (or a key)
    for m in tokens:
        kind = m.lastgroup
        if depth == 0:
            if kind == "close":
                return None, None
            if kind == "punct" and m.group() == ",":
                index, fresh = index + 1, True
                continue
            if fresh:
                fresh = False
                if bracket == "[" and part == index:
                    return m, m
                if bracket == "{" and _key_text(m.group()) == part:
                    for rest in tokens:
                        if rest.lastgroup == "punct" and rest.group() == "=":
                            break
                    return m, next(tokens, None)
        if kind == "open":
            depth += 1
        elif kind == "close":
            depth -= 1
    return None, None


def load_toml(
    path: str | Path,
    error: ErrorFactory,
    *,
    what: str = "file",
    pos: SourcePos | None = None,
    shown: str | None = None,
    refused: ErrorFactory | None = None,
) -> TomlSource:
    """Read and parse a TOML file, turning every failure into ``error(message, pos)``.

    ``what``, ``pos``, ``shown`` and ``refused`` name the file when it cannot be read (see
    :func:`~smtplan.core.files.read_text`).
    """
    text = read_text(path, error, what=what, pos=pos, shown=shown, refused=refused)
    return parse_toml(text, str(path), error)


def parse_toml(text: str, path: str, error: ErrorFactory) -> TomlSource:
    """Parse the TOML ``text`` of the file ``path``; every failure is ``error(message, pos)``.

    Syntax errors are placed where the problem starts (an unclosed array at its ``[``);
    values nested deeper than :data:`MAX_DEPTH` and integers of more digits than Python
    converts are refused at their first character.
    """
    lines = _Lines(text)
    deep = _too_deep(text)
    if deep is not None:
        raise error(
            f"invalid TOML: arrays and inline tables nested deeper than {MAX_DEPTH} levels",
            lines.pos(path, deep),
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message, where = _syntax_error(text, path, exc)
        raise error(message, where) from None
    except ValueError:
        # Python refuses to convert integers of more than 4300 digits
        bare = _STRINGS_AND_COMMENTS.sub(lambda s: " " * len(s.group()), text)
        m = _HUGE_INTEGER.search(bare)
        where = lines.pos(path, m.start() if m else lines.end())
        shown = spell(m.group()) if m else "an integer"
        raise error(
            f"{shown} is out of range (numbers are at most {LIMIT} in magnitude)", where
        ) from None
    return TomlSource(path, text, data)


class _Missing:
    """The type of :data:`MISSING`."""

    def __repr__(self) -> str:
        return "MISSING"


#: the default of a key that must be given
MISSING: Final = _Missing()


def _quoted(key: str) -> str:
    """A key in quotes, with its escapes when it is not a plain word: ``'colour'``."""
    shown = word(key)
    return shown if shown.startswith(("'", '"')) else f"'{shown}'"


def _dotted(path: TomlPath) -> str:
    """The keys of a path joined by dots, each that is not a plain word escaped."""
    return ".".join(word(p) for p in path if isinstance(p, str))


def _is_number(value: object) -> bool:
    # bool is an int in Python, but ``speed = true`` is a mistake, not a number
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_integer(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_point(value: object) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 2
        and all(_is_number(v) and range_problem(v) is None for v in value)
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
            # not a key: a table ([robot], [[room]] number i) is placed at its header, a
            # key that cannot be found (a quoted one with escapes) at its table's
            for up in range(len(path) - 1, 0, -1):
                header = self.src.locate(list(path[:up]))
                if (header.line, header.col) != (1, 1):
                    return header
        return found

    def error(self, path: TomlPath, message: str) -> SmtPlanError:
        """Return the caller's error for ``message``, placed at ``path``."""
        return self._error(message, self.pos(path))

    @staticmethod
    def key_name(path: TomlPath) -> str:
        """Name a key in a message: ``'executor.fault.kind'`` (entry numbers left out).

        A key that is not a plain word is written with its escapes (``'sim."a\\nb"'``).
        """
        return "'" + _dotted(path) + "'"

    def table_name(self, path: TomlPath) -> str:
        """Name a table in a message: ``[planner]``, ``[[sensor]]`` or the top level."""
        names = _dotted(path)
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
                path, f"{self._name(path, name)} must be at least {minimum}, got {echo(value)}"
            )
        problem = range_problem(value)
        if problem is not None:
            raise self.error(path, f"{self._name(path, name)} must be {problem}, got {echo(value)}")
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
        problem = range_problem(value)
        if problem is not None:
            raise self.error(path, f"{shown} must be {problem}, got {echo(value)}")
        x = float(value)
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
            and all(_is_integer(v) and range_problem(v) is None for v in value)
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
            names = _dotted(path)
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
                    f"unknown key {_quoted(key)} in {where or self.name}{suggest(key, allowed)} "
                    f"(known: {', '.join(sorted(allowed))})",
                    key,
                )

    def require(self, key: str) -> Any:
        """The raw value of a key that must be given."""
        if key not in self.data:
            raise self.error(f"missing key {_quoted(key)} in {self.name}")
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
