"""What the paper reports for its two trials (section 4.1): the behaviours, in order.

In both trials Tom skips school in his bedroom; the robot moves to the bedroom, tells him to
follow, escorts him to the school once he is in the corridor and welcomes him there.  Trial 1
(nobody sleeps) tells him by voice, ``FollowMe``; trial 2 (John sleeps in the bedroom) on the
screen, ``DisplayFollowMe``, so as not to wake John.  The experiments' results table, the
benchmarks' scripted trials and the tests all compare against these sequences.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["EXPECTED", "INTERACTION", "INTERACTIONS", "STEPS", "Step", "procedure"]

FOLLOW_ME = "RobotInteraction::FollowMe"
DISPLAY_FOLLOW_ME = "RobotInteraction::DisplayFollowMe"

#: the behaviour that tells Tom to follow, by trial number
INTERACTION: Mapping[int, str] = MappingProxyType({1: FOLLOW_ME, 2: DISPLAY_FOLLOW_ME})
#: the two ways of telling him
INTERACTIONS: tuple[str, ...] = (FOLLOW_ME, DISPLAY_FOLLOW_ME)


@dataclass(frozen=True)
class Step:
    """One step of the procedure: a behaviour (None: the trial's interaction) and where Tom
    must be before it starts (``wait_for``, a value of ``ChildLocation``; empty: anywhere)."""

    behaviour: str | None
    wait_for: str = ""


#: the procedure of both trials; the interaction (``None``) is the trial's own
STEPS: tuple[Step, ...] = (
    Step("RobotMoveTo::Bedroom"),
    Step(None),
    Step("EscortTo::School", wait_for="Corridor"),
    Step("RobotInteraction::Welcome", wait_for="School"),
)


def procedure(interaction: str) -> tuple[str, ...]:
    """The behaviours of a trial that tells Tom with ``interaction``, in dispatch order."""
    return tuple(interaction if s.behaviour is None else s.behaviour for s in STEPS)


#: the behaviours dispatched in each trial, in order, by trial number
EXPECTED: Mapping[int, tuple[str, ...]] = MappingProxyType(
    {n: procedure(i) for n, i in INTERACTION.items()}
)
