"""The binding of a domain to a world: its behaviours as world actions, its sensors as readings.

A world file's ``[behaviours]`` table maps each behaviour of the domain (``Var::Value``) to one
of the world's :data:`ACTIONS` with its parameters, and its ``[sensors]`` table says what each
sensor reads (:data:`SENSOR_KINDS`: the room a body is in, whether a child is asleep).
:func:`check_against_domain` checks the binding against a domain before a run, so that a
behaviour without an action or a sensor reading a value the domain does not know is reported
at the world-file entry, not as a failure in the middle of a run.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import ActivityRef, Role
from smtplan.ddl.model import Domain

__all__ = [
    "ACTIONS",
    "SENSOR_KINDS",
    "ActionSpec",
    "Binding",
    "WorldSensor",
    "check_against_domain",
]

#: the world actions a behaviour can map to, with the keys each one accepts
ACTIONS: dict[str, tuple[str, ...]] = {
    "display": ("message", "duration_ms"),
    "escort": ("room", "child"),
    "move_to": ("room",),
    "say": ("message", "loudness", "duration_ms"),
}

#: the kinds of sensor the world can read, with the keys each one accepts
SENSOR_KINDS: dict[str, tuple[str, ...]] = {
    "asleep": ("body", "asleep", "awake", "optional"),
    "room_of": ("body", "optional"),
}


@dataclass(frozen=True)
class ActionSpec:
    """The world action a domain behaviour maps to, with its parameters."""

    action: str
    room: str | None = None
    message: str | None = None
    loudness: float = 0.0
    duration_ms: int | None = None
    child: str | None = None
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class WorldSensor:
    """A sensor read from the world: the room a body is in, or whether a child is asleep.

    An ``optional`` sensor is reported only when the domain declares it.
    """

    name: str
    kind: str
    body: str
    asleep: str = "Sleeping"
    awake: str = "None"
    optional: bool = False
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Binding:
    """A world file's ``[behaviours]`` and ``[sensors]``; ``pos`` is the ``[behaviours]`` table."""

    behaviours: tuple[tuple[str, ActionSpec], ...] = ()
    sensors: tuple[WorldSensor, ...] = ()
    pos: SourcePos | None = field(default=None, compare=False, repr=False)

    @cached_property
    def _actions(self) -> dict[str, ActionSpec]:
        return dict(self.behaviours)

    def action(self, behaviour: ActivityRef | str) -> ActionSpec | None:
        """Return the world action of a domain behaviour (``Var::Value``), or None."""
        return self._actions.get(str(behaviour))


def check_against_domain(
    binding: Binding, domain: Domain, *, rooms: Sequence[str]
) -> tuple[WorldSensor, ...]:
    """Check that the world speaks the domain's values; return the sensors to report.

    Every actuator value of the domain needs a world action, and every world sensor that the
    domain declares must read only values the domain lists for it (``rooms`` are the values
    of a ``room_of`` sensor).  The sensors reported are those the domain declares as sensors
    (world sensors it does not declare, optional or not, stay silent).

    Raises
    ------
    WorldError
        Placed at the world-file entry that does not fit the domain.
    """
    # a missing action would only show up as a FAILED dispatch mid-run: say it up front
    for var in domain.variables:
        if var.role is not Role.ACTUATOR:
            continue
        for value in domain.values_of(var.name):
            if binding.action(ActivityRef(var.name, value)) is None:
                raise WorldError(
                    f"the domain's behaviour {var.name}::{value} has no world action in "
                    f"[behaviours]",
                    binding.pos,
                )
    reported: list[WorldSensor] = []
    for spec in binding.sensors:
        if domain.role(spec.name) is not Role.SENSOR:
            continue
        produced = list(rooms) if spec.kind == "room_of" else [spec.asleep, spec.awake]
        allowed = domain.values_of(spec.name)
        # a room the domain does not name would be a reading the planner cannot use
        for value in produced:
            if allowed and value not in allowed:
                raise WorldError(
                    f"sensor {spec.name} can read {value!r}, which is not one of the domain's "
                    f"values ({', '.join(allowed)})",
                    spec.pos,
                )
        reported.append(spec)
    return tuple(reported)
