"""Read the text of an input file, each way of failing one positioned line.

Every reader of user files (domains, traces, scenarios, world files) gets its text here, so that
a path the system refuses is reported alike wherever it is named:

- a missing file, a folder, a file without read permission, a name too long for the system:
  ``no such trace file: 'stove.st'``, ``'rooms' is a folder, not a file``, ... placed where the
  path is written (a scenario's ``trace = ...``), or unplaced for a path given on the command
  line;
- text that is not UTF-8: placed in the file itself, at the line and column of the first bad
  byte, counted as the parsers count them (lines end at ``\\n`` only, columns are characters).
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from smtplan.core.errors import SourcePos
from smtplan.core.numbers import ErrorFactory
from smtplan.core.words import echo

__all__ = ["decode", "path_text", "read_text"]

#: the longest path written whole in a message
PATH_LENGTH = 200

# what each refusal of the system is called in a message
_REASONS = {
    errno.ENOENT: "no such file",
    errno.EISDIR: "it is a folder, not a file",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENAMETOOLONG: "the name is too long for the system",
    errno.ELOOP: "too many levels of symbolic links",
}


def path_text(path: str | Path) -> str:
    """Write a path in a message: as it is when printable and not too long, else escaped."""
    text = str(path)
    if len(text) <= PATH_LENGTH and text.isprintable():
        return text
    if len(text) <= PATH_LENGTH:
        return echo(text)
    return f"{text[:PATH_LENGTH]!r}... ({len(text)} characters)"


def read_text(
    path: str | Path,
    error: ErrorFactory,
    *,
    what: str = "file",
    pos: SourcePos | None = None,
    shown: str | None = None,
    refused: ErrorFactory | None = None,
) -> str:
    """Return the text of the UTF-8 file at ``path``.

    Parameters
    ----------
    path:
        The file.
    error:
        Makes the caller's error class from a message and a position.
    what:
        What the file is, for the message (``"domain file"``).
    pos:
        Where the path is written, if in a file (a scenario's ``domain = ...``).
    shown:
        The path as the user wrote it (default: ``path``).
    refused:
        Makes the error for a path the system refuses (default: ``error``): the error class
        of the file that names the path (a scenario's), where ``error`` is that of the file
        read (a trace's).

    Raises
    ------
    SmtPlanError
        ``error(...)``: ``no such domain file: 'x.ddl'`` (and the other refusals) at ``pos``;
        text that is not UTF-8 at the first bad byte in the file.
    """
    name = str(path)
    written = path_text(shown if shown is not None else name)
    fail = refused if refused is not None else error
    try:
        mode = os.stat(path).st_mode
        if stat.S_ISDIR(mode):
            raise IsADirectoryError(errno.EISDIR, "is a directory")
        if not stat.S_ISREG(mode):
            # a pipe or a device could block the read forever, or never end
            raise fail(f"cannot read {what} {written}: it is not a regular file", pos)
        data = Path(path).read_bytes()
    except OSError as exc:
        reason = _REASONS.get(exc.errno or 0)
        if reason == "no such file" or (reason is None and isinstance(exc, FileNotFoundError)):
            raise fail(f"no such {what}: {written}", pos) from None
        if exc.errno == errno.ENOTDIR:
            where = f"{written} (a part of the path is not a folder)"
            raise fail(f"no such {what}: {where}", pos) from None
        if reason is None:
            reason = (exc.strerror or type(exc).__name__).lower()
        raise fail(f"cannot read {what} {written}: {reason}", pos) from None
    except ValueError:
        # a NUL in the path: the system cannot even be asked
        raise fail(f"cannot read {what} {written}: the name holds a NUL character", pos) from None
    return decode(data, name, error)


def decode(data: bytes, name: str, error: ErrorFactory) -> str:
    """Decode UTF-8 bytes; refuse anything else at the first bad byte's line and column.

    Raises
    ------
    SmtPlanError
        ``error("not UTF-8 text: byte 0x80 ...", file:line:col)``.
    """
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        start = exc.start
        line_start = data.rfind(b"\n", 0, start) + 1
        line = data.count(b"\n", 0, start) + 1
        # the line's good prefix decodes: its length in characters is the column
        col = len(data[line_start:start].decode("utf-8", errors="replace")) + 1
        byte = data[start]
        why = {
            "invalid start byte": "cannot start a character",
            "invalid continuation byte": "is not followed by the bytes of its character",
            "unexpected end of data": "starts a character that the file cuts off",
        }.get(str(exc.reason), str(exc.reason))
        where = SourcePos(name, line, col)
        raise error(f"not UTF-8 text: byte 0x{byte:02x} {why}", where) from None
