"""Names shared by every stage: a value on a timeline, a variable's role, a sensor reading.

These are the smallest pieces of vocabulary that the domain model, scenarios, the planner, the
executive and the simulated world all speak; they live here, below all of them, so that none
has to import another stage to name an activity.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

__all__ = ["ActivityRef", "Reading", "Role"]


@dataclass(frozen=True, order=True)
class Reading:
    """A sensor reading: ``sensor`` took ``value`` at ``time`` (ms).

    ``expected_end`` is a prediction of when the value will end (the paper's "John will be at
    the entrance within two minutes"); ``None`` means the reading is assumed to persist.
    ``source`` says where it came from (``file:line``, ``keyboard``, ``sim``) for explanations.
    """

    time: int
    sensor: str
    value: str
    expected_end: int | None = None
    source: str = ""


class Role(StrEnum):
    """The role of a variable (a *component*, one timeline), which decides its resolvers."""

    SENSOR = "sensor"
    CONTEXT = "context"
    ACTUATOR = "actuator"
    UNDECLARED = "undeclared"


@dataclass(frozen=True, order=True)
class ActivityRef:
    """``variable::value``, a value on one timeline."""

    variable: str
    value: str

    def __str__(self) -> str:
        return f"{self.variable}::{self.value}"

    @classmethod
    def parse(cls, text: str) -> ActivityRef:
        """Split ``Var::Value`` at the first ``::`` (whitespace removed).

        Raises
        ------
        ValueError
            If there is no ``::`` or either side is empty.
        """
        text = "".join(text.split())
        var, sep, value = text.partition("::")
        if not sep or not var or not value:
            raise ValueError(f"expected Variable::Value, got {text!r}")
        return cls(var, value)
