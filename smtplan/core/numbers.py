"""The one checked reader of numbers written in user files.

Times (ms), bounds, capacities, amounts, costs, weights, seeds: every number a domain, a trace,
a scenario or a world file spells goes through here, so that each is refused with its
position when it is out of a sensible range, long before anything is computed with it (and
before Python's own limit on converting 4,300-digit integers, which would raise a
``ValueError`` with no position).

- :func:`integer_text` reads the integer an atom of the domain language spells (``-?[0-9]+``).
- :func:`decimal_text` reads a decimal (``2.5``, ``-3``, ``1e3``): integers and, where a form
  allows them, fractions.
- :func:`range_problem` says why a number already read (a TOML value) is out of range.

Every number is at most :data:`LIMIT` in magnitude: ``10**15`` ms is about 31,700 years, far
beyond any horizon, and every sum of a few such numbers still fits a 64-bit integer.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from decimal import Decimal
from typing import Final

from smtplan.core.errors import SmtPlanError, SourcePos

__all__ = [
    "LIMIT",
    "ErrorFactory",
    "decimal_text",
    "integer_text",
    "range_problem",
    "spell",
]

#: makes the caller's error class from a message and a position (``WorldError``, ...)
ErrorFactory = Callable[[str, SourcePos | None], SmtPlanError]

#: the largest magnitude of any number in an input file
LIMIT: Final = 10**15
_LIMIT_TEXT = "1000000000000000"
# more digits than this can only spell a number above the limit (leading zeros aside)
_MAX_DIGITS = len(_LIMIT_TEXT)

_INTEGER = re.compile(r"-?[0-9]+")
_DECIMAL = re.compile(r"-?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")


def spell(text: str) -> str:
    """Write a number's text in a message: as written, or ``a 5000-digit number`` when long."""
    digits = sum(c.isdigit() for c in text)
    if len(text) > 24:
        return f"a {digits}-digit number"
    return text


def _too_large(text: str) -> str:
    return f"{spell(text)} is out of range (numbers are at most {_LIMIT_TEXT} in magnitude)"


def integer_text(text: str, pos: SourcePos | None, error: ErrorFactory) -> int | None:
    """Return the integer ``text`` spells (``-?[0-9]+``: no ``+``, ``_`` or blanks), else None.

    Raises
    ------
    SmtPlanError
        ``error(message, pos)`` when the integer is beyond :data:`LIMIT` in magnitude.
    """
    if not _INTEGER.fullmatch(text):
        return None
    significant = text.lstrip("-").lstrip("0")
    if len(significant) > _MAX_DIGITS:
        raise error(_too_large(text), pos)
    value = int(text)
    if abs(value) > LIMIT:
        raise error(_too_large(text), pos)
    return value


def decimal_text(text: str, pos: SourcePos | None, error: ErrorFactory) -> Decimal | None:
    """Return the decimal ``text`` spells (``2.5``, ``-3``, ``1e3``), else None.

    The value is exact (a :class:`~decimal.Decimal`: ``0.1`` is one tenth).

    Raises
    ------
    SmtPlanError
        ``error(message, pos)`` when the number is beyond :data:`LIMIT` in magnitude.
    """
    if len(text) > 100 or not _DECIMAL.fullmatch(text):
        # a hundred characters is more than any sensible decimal needs
        if len(text) > 100 and _DECIMAL.fullmatch(text):
            raise error(_too_large(text), pos)
        return None
    try:
        value = Decimal(text)
    except ArithmeticError:  # an exponent beyond what decimals hold
        raise error(_too_large(text), pos) from None
    # compare exponents first: arithmetic on 1e999999999 overflows the decimal context
    if not value.is_finite() or (value and value.adjusted() > _MAX_DIGITS) or abs(value) > LIMIT:
        raise error(_too_large(text), pos)
    return value


def range_problem(value: int | float) -> str | None:
    """Say why a number read by another parser (TOML) is out of range, or None when it is fine.

    The message completes ``'key' must be ...``: ``at most 1000000000000000 in magnitude``.
    """
    if isinstance(value, float):
        if not math.isfinite(value):
            return "finite"
        if abs(value) <= LIMIT:
            return None
    elif -LIMIT <= value <= LIMIT:
        return None
    return f"at most {_LIMIT_TEXT} in magnitude"
