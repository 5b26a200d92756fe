"""Whether a value named for a variable is one the domain knows: one rule for norms and scenarios.

A norm's ``Context``, ``Scope`` and ``Obliged`` values, a scenario's goals, facts, faults and
readings all name values of the domain's variables.  A misspelt one would be accepted and never
match anything (a hard norm that never applies, a goal that is planned as a new primitive), so:

- a variable that declares its values (``(Values a b c)``) accepts only those;
- a variable that declares none accepts the values the domain uses for it (in operators,
  properties and costs), and any value that is not close to one of them (a sensor's value may
  come only from readings, an actuator's value may be a primitive behaviour); a value that is
  close to a used one and is not itself used is a misspelling.
"""

from __future__ import annotations

from collections.abc import Sequence

from smtplan.core.words import suggest, word

__all__ = ["value_problem"]


def value_problem(
    variable: str, value: str, declared: Sequence[str] | None, used: Sequence[str]
) -> str | None:
    """Say what is wrong with ``variable::value``, or return None when the value is known.

    Parameters
    ----------
    variable, value:
        The name as written.
    declared:
        The variable's ``(Values ...)``; None when it declares none.
    used:
        The values the domain uses for the variable (for one that declares none).

    Returns
    -------
    str or None
        ``"Dance is not a declared value of RobotInteraction (FollowMe, Welcome)"`` with a
        did-you-mean, or None.
    """
    if declared is not None:
        if value in declared:
            return None
        return (
            f"{word(value)} is not a declared value of {variable} "
            f"({', '.join(declared)}){suggest(value, declared)}"
        )
    if value in used:
        return None
    hint = suggest(value, used)
    if not hint:
        return None
    return (
        f"{word(value)} is not a value the domain uses for {variable} ({', '.join(used)}){hint} "
        f"(to name a new one, declare {variable}'s values with (Values ...))"
    )
