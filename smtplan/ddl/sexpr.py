"""Tokenizer and s-expression parser for ``.ddl`` domains and ``.st`` sensor traces.

The original (meta-CSP's ``SimpleDomain``) has no grammar: it scans the text backwards for
keywords and counts parentheses, so a typo gives a Java exception or is silently ignored.  Here
the text is first turned into a tree of nodes, each carrying its ``file:line:col``, and the
builder (:mod:`smtplan.ddl.builder`) interprets the tree, so every error can name its place.

Lexical rules
-------------
* Tokens are ``(`` ``)`` ``[`` ``]`` ``,`` and *atoms*: maximal runs of other non-blank
  characters (``Robot::MoveTo``, ``?from``, ``INF``, ``-5``).
* ``#`` and ``;`` start a comment that runs to the end of the line, **anywhere** on a line.  The
  original drops a line only when its first non-blank character is ``#``; a ``#`` later in the
  line stays in its input (it does no harm there only because the shipped files put no keyword
  after it).
* Lines and columns are 1-based; a tab counts as one column.

Structure
---------
Parentheses build lists and must balance.  A stray ``)`` is reported at itself.  An unclosed
``(`` is reported at that parenthesis: a missing ``)`` makes its list swallow the rest of the
file, so the parser first asks the indentation which list that is (the first one holding a
``(`` that starts a line at the list's own column or left of it, or closed by a ``)`` that
starts a line left of its ``(``), and otherwise names the innermost list still open at the end
of the text.

Brackets and commas are plain tokens inside lists: bound groups such as ``[1500, INF]`` are
interpreted by the constraint reader, which reports odd bracket syntax with its own position.
The parser uses an explicit stack, and nesting deeper than :data:`MAX_DEPTH` is a syntax error,
so no input can exhaust Python's recursion limit here or in the recursive helpers working on
the tree.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from smtplan.core.errors import DDLSyntaxError, SmtPlanError, SourcePos
from smtplan.core.files import read_text
from smtplan.core.numbers import ErrorFactory

__all__ = [
    "MAX_DEPTH",
    "Atom",
    "Node",
    "Punct",
    "SList",
    "Token",
    "node_text",
    "parse",
    "read_source",
    "tokenize",
]

#: The deepest nesting of parentheses accepted (real domains use at most four levels).
MAX_DEPTH = 64

# One alternative per lexical class; the comment alternative swallows the rest of the line.
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")
_TOKEN_RE = re.compile(
    r"(?P<blank>\s+)|(?P<comment>[#;].*)|(?P<punct>[()\[\],])|(?P<atom>[^\s()\[\],#;]+)"
)


@dataclass(frozen=True, slots=True)
class Token:
    """One token: ``kind`` is the punctuation character itself or ``"atom"``.

    ``first`` is true when the token is the first one on its line (for the indentation hint
    of unclosed parentheses).
    """

    kind: str
    text: str
    pos: SourcePos
    first: bool = False


@dataclass(frozen=True, slots=True)
class Atom:
    """A word: a keyword, a name, a number or a piece of a value."""

    text: str
    pos: SourcePos

    @property
    def end_col(self) -> int:
        """The column just after the atom's last character (on the same line)."""
        return self.pos.col + len(self.text)


@dataclass(frozen=True, slots=True)
class Punct:
    """A bracket or a comma inside a list (``[``, ``]`` or ``,``)."""

    text: str
    pos: SourcePos


@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesised list; ``pos`` is its ``(`` and ``close`` its ``)``."""

    items: tuple[Node, ...]
    pos: SourcePos
    close: SourcePos

    @property
    def head(self) -> str | None:
        """The first item's text when it is an atom (the form's keyword), else None."""
        if self.items and isinstance(self.items[0], Atom):
            return self.items[0].text
        return None


Node = Atom | Punct | SList


def tokenize(text: str, filename: str = "<string>") -> Iterator[Token]:
    """Yield the tokens of ``text`` with their positions, skipping blanks and comments.

    Parameters
    ----------
    text:
        The whole file.
    filename:
        The name used in positions.
    """
    # Splitting on "\n" alone keeps a stray "\r" (Windows line ends) as blank text.
    for lineno, line in enumerate(text.split("\n"), start=1):
        first = True
        for match in _TOKEN_RE.finditer(line):
            kind = match.lastgroup
            if kind == "blank" or kind == "comment":
                continue
            pos = SourcePos(filename, lineno, match.start() + 1)
            text_ = match.group()
            yield Token(text_ if kind == "punct" else "atom", text_, pos, first)
            first = False


def parse(
    text: str,
    filename: str = "<string>",
    error: type[SmtPlanError] = DDLSyntaxError,
) -> tuple[Node, ...]:
    """Parse ``text`` into its top-level nodes.

    Parameters
    ----------
    text:
        The whole file.
    filename:
        The name used in positions.
    error:
        The exception class raised for malformed text (trace files use
        :class:`~smtplan.core.errors.TraceError`).

    Returns
    -------
    tuple of Node
        The top-level items in file order.

    Raises
    ------
    DDLSyntaxError
        (or ``error``) for an unclosed ``(``, a stray ``)`` or nesting deeper than
        :data:`MAX_DEPTH`.
    """
    # Each open list is (its "(" position, the items read so far); the bottom entry is the file.
    stack: list[tuple[SourcePos | None, list[Node]]] = [(None, [])]
    # Lists inside the current top-level form that the indentation says are missing their ")",
    # with the line it should come before: a list holding a "(" that starts a line at the
    # list's own column or left of it, or closed by a ")" that starts a line left of its "(".
    suspects: list[tuple[SourcePos, int]] = []
    for tok in tokenize(text, filename):
        if tok.kind == "(":
            if len(stack) > MAX_DEPTH:
                raise error(f"parentheses nested deeper than {MAX_DEPTH} levels", tok.pos)
            parent = stack[-1][0]
            if parent is not None and tok.first and tok.pos.col <= parent.col:
                suspects.append((parent, tok.pos.line))
            stack.append((tok.pos, []))
        elif tok.kind == ")":
            if len(stack) == 1:
                raise error("unexpected ')': no parenthesis is open", tok.pos)
            open_pos, items = stack.pop()
            assert open_pos is not None
            if tok.first and tok.pos.col < open_pos.col:
                # A ")" starting a line left of its "(" most likely belongs to an outer list.
                suspects.append((open_pos, tok.pos.line))
            stack[-1][1].append(SList(tuple(items), open_pos, tok.pos))
            if len(stack) == 1:
                suspects.clear()
        elif tok.kind == "atom":
            bad = _CONTROL.search(tok.text)
            if bad is not None:
                # a NUL or other control character would make a name that prints as another
                raise error(
                    f"control character U+{ord(bad.group()):04X} in {tok.text!r}",
                    SourcePos(tok.pos.file, tok.pos.line, tok.pos.col + bad.start()),
                )
            stack[-1][1].append(Atom(tok.text, tok.pos))
        else:
            stack[-1][1].append(Punct(tok.text, tok.pos))
    if len(stack) > 1:
        if suspects:
            # A missing ")" makes its list swallow what follows up to the end of the file; the
            # first list whose contents the indentation disagrees with is the likely culprit.
            open_pos, line = suspects[0]
            raise error(
                f"unclosed '(': judging by the indentation, it should be closed before line {line}",
                open_pos,
            )
        raise error("unclosed '(': this parenthesis is never closed", stack[-1][0])
    return tuple(stack[0][1])


def node_text(node: Node) -> str:
    """Return a node as text with all whitespace removed (``MoveTo(?from,?to)``).

    The recursion is bounded by :data:`MAX_DEPTH`, which the parser enforces.
    """
    if isinstance(node, SList):
        return "(" + "".join(node_text(item) for item in node.items) + ")"
    return node.text


def read_source(
    path: str | Path,
    error: ErrorFactory = SmtPlanError,
    *,
    what: str = "file",
    pos: SourcePos | None = None,
    shown: str | None = None,
    refused: ErrorFactory | None = None,
) -> str:
    """Return the text of the UTF-8 file at ``path``.

    ``what``, ``pos``, ``shown`` and ``refused`` name the file when it cannot be read: what it
    is (``"domain file"``), where its path is written, the path as written, the error class
    of the file that names it (see :func:`~smtplan.core.files.read_text`).

    Raises
    ------
    SmtPlanError
        (or ``error``) if the file cannot be read (one line naming the file, placed at
        ``pos``) or is not UTF-8 text (placed at the first bad byte).
    """
    return read_text(path, error, what=what, pos=pos, shown=shown, refused=refused)
