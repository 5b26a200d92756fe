"""Words of messages: a did-you-mean for a misspelt name and the echo of an input value.

Every reader of user files (the domain language, the TOML files) suggests names and repeats
values through these two functions, so that messages read alike wherever they come from.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["echo", "suggest"]


def suggest(word: str, candidates: Iterable[str]) -> str:
    """Return ``"; did you mean 'X'?"`` for the candidate closest to ``word``, or ``""``.

    A candidate equal to ``word`` up to case wins (relation types and keywords are
    case-sensitive, so ``duration`` is a typo for ``Duration``); otherwise
    :func:`difflib.get_close_matches` decides.
    """
    pool = sorted(set(candidates))
    for cand in pool:
        if cand.lower() == word.lower():
            return f"; did you mean '{cand}'?"
    close = difflib.get_close_matches(word, pool, n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def echo(value: object) -> str:
    """Write a value read from a file back as the file would spell it, on one line.

    Strings are quoted with their control characters escaped (``'a\\nb'``), booleans are
    ``true``/``false``, lists ``[1, 'x']`` and tables ``{key = value}``.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(echo(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {echo(v)}" for k, v in value.items()) + "}"
    return repr(value)
