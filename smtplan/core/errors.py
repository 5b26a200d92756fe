"""Positions, diagnostics and the exception hierarchy shared by every stage.

Every error a user can cause is an :class:`SmtPlanError`; its ``str`` is one line,
``file:line:col: message`` when a position is known.  Library code raises, it never exits:
the CLI turns these errors into exit status 2 (bad input) or 1 (a failed run).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

__all__ = [
    "DDLSemanticError",
    "DDLSyntaxError",
    "Diagnostic",
    "InfeasibleError",
    "PlanningError",
    "ScenarioError",
    "Severity",
    "SmtPlanError",
    "SourcePos",
    "TraceError",
    "WorldError",
]


@dataclass(frozen=True, order=True)
class SourcePos:
    """A place in a text file: ``file`` as given by the user, 1-based ``line`` and ``col``."""

    file: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    @property
    def short(self) -> str:
        """``file:line`` with the file's base name, for explanations in plain words."""
        name = self.file.replace("\\", "/").rsplit("/", 1)[-1]
        return f"{name}:{self.line}"


class Severity(StrEnum):
    """How bad a diagnostic is: errors stop a command, warnings and notes do not."""

    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True)
class Diagnostic:
    """A message tied to a source position (used for warnings collected while reading)."""

    severity: Severity
    message: str
    pos: SourcePos | None = None

    def __str__(self) -> str:
        where = f"{self.pos}: " if self.pos is not None else ""
        label = "" if self.severity is Severity.ERROR else f"{self.severity.value}: "
        return f"{where}{label}{self.message}"


class SmtPlanError(Exception):
    """Root of every error smtplan raises on purpose.

    Parameters
    ----------
    message:
        One line, in plain words, saying what is wrong and (where possible) what to do.
    pos:
        Where in the input the problem is, if it comes from a file.
    """

    #: exit status the CLI uses for this kind of error (2: bad input, 1: failed run)
    exit_status = 2

    def __init__(self, message: str, pos: SourcePos | None = None) -> None:
        self.message = message
        self.pos = pos
        super().__init__(str(self))

    def __str__(self) -> str:
        return f"{self.pos}: {self.message}" if self.pos is not None else self.message


class DDLSyntaxError(SmtPlanError):
    """The text of a domain or trace file is not well formed (tokens, parentheses)."""


class DDLSemanticError(SmtPlanError):
    """A well-formed domain says something that makes no sense (unknown relation, bad bound)."""


class TraceError(SmtPlanError):
    """A sensor trace (``.st``) file or a reading is wrong."""


class ScenarioError(SmtPlanError):
    """A scenario (``.toml``) file is wrong."""


class WorldError(SmtPlanError):
    """A simulated-world file is wrong."""


class PlanningError(SmtPlanError):
    """The planner was asked something it cannot do (e.g. an expansion bound reached)."""


class InfeasibleError(SmtPlanError):
    """A network or problem has no solution; ``explanation`` lists the conflicting parts."""

    exit_status = 1

    def __init__(
        self, message: str, explanation: tuple[str, ...] = (), pos: SourcePos | None = None
    ) -> None:
        self.explanation = explanation
        super().__init__(message, pos)
