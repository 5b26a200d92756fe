"""The domain language: s-expressions with positions, the Domain model, traces.

The public entry points are :func:`parse_domain` / :func:`load_domain` (a ``.ddl`` file to an
immutable :class:`~smtplan.ddl.model.Domain`), :func:`format_domain` (the model back to text),
:func:`parse_trace` / :func:`load_trace` (meta-CSP ``.st`` sensor traces),
:func:`validate_reading` and :func:`parse_unary_constraint` (a constraint on one activity written
as text, ``Deadline[0,60000]``, read as a domain reads it).
"""

from __future__ import annotations

from pathlib import Path

from smtplan.core.errors import SmtPlanError, SourcePos
from smtplan.core.numbers import ErrorFactory
from smtplan.ddl.builder import parse_domain, parse_unary_constraint
from smtplan.ddl.formatter import format_domain
from smtplan.ddl.model import Domain
from smtplan.ddl.sexpr import read_source
from smtplan.ddl.traces import Trace, load_trace, parse_trace, validate_reading

__all__ = [
    "Trace",
    "format_domain",
    "load_domain",
    "load_trace",
    "parse_domain",
    "parse_trace",
    "parse_unary_constraint",
    "validate_reading",
]


def load_domain(
    path: str | Path,
    *,
    pos: SourcePos | None = None,
    shown: str | None = None,
    refused: ErrorFactory | None = None,
) -> Domain:
    """Read the domain in the ``.ddl`` file at ``path``.

    The path is kept as written in positions and in ``Domain.source``; ``pos`` is where the
    path itself is written (a scenario's ``domain = ...``), ``shown`` the path as written there
    and ``refused`` the error class of that file, to place a file that cannot be read.

    Raises
    ------
    SmtPlanError
        If the file cannot be read (at ``pos``) or is not UTF-8 text (at the first bad byte).
    DDLSyntaxError, DDLSemanticError
        If the domain is wrong (see :func:`parse_domain`).
    """
    text = read_source(
        path, SmtPlanError, what="domain file", pos=pos, shown=shown, refused=refused
    )
    return parse_domain(text, str(path))
