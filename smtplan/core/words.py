"""Words of messages: a did-you-mean for a misspelt name and the echo of an input value.

Every reader of user files (the domain language, the TOML files) suggests names and repeats
values through these functions, so that messages read alike wherever they come from, and so
that a message is always one line: a name or a value read from a file may hold a line break
(``\\n``, ``\\r``, U+2028 ...), a NUL or thousands of characters, and is never printed raw.

- :func:`echo` writes a value as the file spells it (strings quoted, escapes shown).
- :func:`word` writes a name bare when it is a plain word (``Bedroom``), else as :func:`echo`.
- :func:`suggest` is the ``; did you mean 'X'?`` of a misspelt name.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["ECHO_DEPTH", "ECHO_ITEMS", "ECHO_LENGTH", "echo", "suggest", "word"]

#: the longest string echoed whole; a longer one is cut and its length given
ECHO_LENGTH = 60
#: the most entries of a list or table echoed; the rest are counted
ECHO_ITEMS = 8
#: the deepest nesting of lists and tables echoed; deeper ones are written ``[...]``
ECHO_DEPTH = 4
# the widest integer echoed in digits
_DIGITS = 24


def suggest(word: str, candidates: Iterable[str]) -> str:
    """Return ``"; did you mean 'X'?"`` for the candidate closest to ``word``, or ``""``.

    A candidate equal to ``word`` up to case wins (relation types and keywords are
    case-sensitive, so ``duration`` is a typo for ``Duration``); otherwise
    :func:`difflib.get_close_matches` decides.  Words longer than :data:`ECHO_LENGTH` get no
    suggestion (nobody misspells a name that long, and comparing costs quadratic time).
    """
    if len(word) > ECHO_LENGTH:
        return ""
    pool = sorted(c for c in set(candidates) if len(c) <= ECHO_LENGTH)
    for cand in pool:
        if cand.lower() == word.lower():
            return f"; did you mean '{_plain(cand)}'?"
    close = difflib.get_close_matches(word, pool, n=1, cutoff=0.6)
    return f"; did you mean '{_plain(close[0])}'?" if close else ""


def _plain(word: str) -> str:
    """A candidate inside the quotes of a did-you-mean: escaped, not quoted again."""
    return word if _is_plain(word) else echo(word)[1:-1]


def _is_plain(text: str) -> bool:
    """Tell whether ``text`` prints as itself on one line: printable, no blank, not too long."""
    return (
        0 < len(text) <= ECHO_LENGTH
        and text.isprintable()
        and not any(c.isspace() or c in "'\"" for c in text)
    )


def word(text: str) -> str:
    """Write a name read from a file in a message: bare when it is a plain word, else echoed.

    ``Bedroom`` stays ``Bedroom``; ``'Bed room'``, ``'a\\nb'`` and names longer than
    :data:`ECHO_LENGTH` are quoted (and cut) as :func:`echo` writes strings.
    """
    return text if _is_plain(text) else echo(text)


def echo(value: object) -> str:
    """Write a value read from a file back as the file would spell it, on one line.

    Strings are quoted with their control and line-break characters escaped (``'a\\nb'``),
    booleans are ``true``/``false``, lists ``[1, 'x']`` and tables ``{key = value}``.  Long
    strings and integers, long lists and deep nesting are shortened (``'aaaa...' (300
    characters)``, ``a 5000-digit integer``, ``[1, 2, ... (100 entries)]``), so the result is
    short whatever the input.
    """
    return _echo(value, 0)


def _echo(value: object, depth: int) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        if len(value) > ECHO_LENGTH:
            return f"{value[:ECHO_LENGTH]!r}... ({len(value)} characters)"
        return repr(value)
    if isinstance(value, int):
        # a magnitude test first: str() of a huge integer is slow (and refused beyond 4300 digits)
        if abs(value) >= 10**_DIGITS:
            return f"a {_digits(value)}-digit integer"
        return repr(value)
    if isinstance(value, list | tuple | dict):
        if depth >= ECHO_DEPTH:
            return "{...}" if isinstance(value, dict) else "[...]"
        if isinstance(value, dict):
            keys = _first(value)
            items = [f"{_key(k)} = {_echo(value[k], depth + 1)}" for k in keys]
            return "{" + _join(items, len(value)) + "}"
        return "[" + _join([_echo(v, depth + 1) for v in _first(value)], len(value)) + "]"
    return repr(value)


def _first(items: Iterable[object]) -> list[object]:
    out: list[object] = []
    for item in items:
        if len(out) == ECHO_ITEMS:
            break
        out.append(item)
    return out


def _join(items: list[str], total: int) -> str:
    text = ", ".join(items)
    return text + f", ... ({total} entries)" if total > len(items) else text


def _key(key: object) -> str:
    """A key of an echoed table: bare when TOML allows it, else quoted."""
    text = str(key)
    plain = all(c.isalnum() or c in "_-" for c in text) and text.isascii()
    return text if text and len(text) <= ECHO_LENGTH and plain else echo(text)


def _digits(value: int) -> int:
    """The number of decimal digits of ``value`` (without converting it to text)."""
    n = abs(value)
    digits = max(1, int(n.bit_length() * 0.30102999566398120))
    # the estimate is at most one short
    return digits + 1 if n >= 10**digits else digits
