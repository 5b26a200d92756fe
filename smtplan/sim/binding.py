"""The binding of a domain to a world: its behaviours as world actions, its sensors as readings.

A world file's ``[behaviours]`` table maps each behaviour of the domain (``Var::Value``) to one
of the world's :data:`ACTIONS` with its parameters, and its ``[sensors]`` table says what each
sensor reads (:data:`SENSOR_KINDS`: the room a body is in, whether the resident is asleep or
disturbed).  :func:`check_against_domain` checks the binding against a domain before a run, so
that a behaviour without an action or a sensor reading a value the domain does not know is
reported where it can be fixed, not as a failure in the middle of a run: at the world file's
entry when the world file is the user's, in the scenario when it is the built-in world.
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
    "knock": ("room", "loudness", "duration_ms", "reach"),
    "move_to": ("room", "place"),
    "say": ("message", "loudness", "duration_ms"),
    "wait": ("duration_ms",),
}

#: the kinds of sensor the world can read, with the keys each one accepts
SENSOR_KINDS: dict[str, tuple[str, ...]] = {
    "asleep": ("body", "asleep", "awake", "optional"),
    "disturbed": ("body", "calm", "disturbed", "optional"),
    "room_of": ("body", "optional"),
}

#: the values a resident's sensor reads by default, (resting, disturbed), by kind
RESIDENT_VALUES: dict[str, tuple[str, str]] = {
    "asleep": ("Sleeping", "None"),
    "disturbed": ("Calm", "Disturbed"),
}


@dataclass(frozen=True)
class ActionSpec:
    """The world action a domain behaviour maps to, with its parameters.

    ``room`` is where ``move_to`` and ``escort`` go (its robot spot) and whose door ``knock``
    knocks at; ``place`` a named place ``move_to`` goes to instead; ``reach`` how close to the
    door the robot must be to knock (metres).
    """

    action: str
    room: str | None = None
    message: str | None = None
    loudness: float = 0.0
    duration_ms: int | None = None
    child: str | None = None
    place: str | None = None
    reach: float = 1.0
    pos: SourcePos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class WorldSensor:
    """A sensor read from the world: the room a body is in, or the resident's state.

    For the kinds ``asleep`` and ``disturbed``, ``resting`` is the value read while the
    resident rests and ``disturbed`` the one read once he has been woken or disturbed.  An
    ``optional`` sensor is reported only when the domain declares it.
    """

    name: str
    kind: str
    body: str
    resting: str = "Sleeping"
    disturbed: str = "None"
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
    binding: Binding,
    domain: Domain,
    *,
    rooms: Sequence[str],
    builtin: SourcePos | None = None,
) -> tuple[WorldSensor, ...]:
    """Check that the world speaks the domain's values; return the sensors to report.

    Every actuator value of the domain needs a world action, and every world sensor that the
    domain declares must read only values the domain lists for it (``rooms`` are the values
    of a ``room_of`` sensor).  The sensors reported are those the domain declares as sensors
    (world sensors it does not declare, optional or not, stay silent).

    Parameters
    ----------
    binding:
        The world file's behaviours and sensors.
    domain:
        The domain of the run.
    rooms:
        The world's rooms.
    builtin:
        Where the scenario that runs the built-in world is (its ``[sim]`` table): the world
        file is then not the user's, so a mismatch is placed there and says to write one.

    Raises
    ------
    WorldError
        For a mismatch, saying what to add.
    """
    # a missing action would only show up as a FAILED dispatch mid-run: say it up front
    missing = [
        f"{var.name}::{value}"
        for var in domain.variables
        if var.role is Role.ACTUATOR
        for value in domain.values_of(var.name)
        if binding.action(ActivityRef(var.name, value)) is None
    ]
    if missing:
        some = "behaviour" if len(missing) == 1 else "behaviours"
        entry = f'"{missing[0]}" = {{action = "...", ...}}'
        actions = ", ".join(sorted(ACTIONS))
        if builtin is not None:
            raise WorldError(
                f"the built-in hospital world has no world action for the domain's {some} "
                f"{', '.join(missing)}: write a world file for this domain with an entry such "
                f"as {entry} in its [behaviours] (actions: {actions}; docs/world.md), and name "
                'it in this scenario\'s [sim] table: world = "my_world.toml"',
                builtin,
            )
        one = len(missing) == 1
        raise WorldError(
            f"the domain's {some} {', '.join(missing)} {'has' if one else 'have'} no world "
            f"action: add {'it' if one else 'each'} to [behaviours], such as {entry} "
            f"(actions: {actions})",
            binding.pos,
        )
    reported: list[WorldSensor] = []
    for spec in binding.sensors:
        if domain.role(spec.name) is not Role.SENSOR:
            continue
        produced = list(rooms) if spec.kind == "room_of" else [spec.resting, spec.disturbed]
        allowed = domain.values_of(spec.name)
        # a room the domain does not name would be a reading the planner cannot use
        for value in produced:
            if not allowed or value in allowed:
                continue
            if builtin is not None:
                raise WorldError(
                    f"the built-in hospital world's sensor {spec.name} reads {value!r}, which is "
                    f"not one of the domain's values ({', '.join(allowed)}): write a world file "
                    "for this domain (docs/world.md) and name it in this scenario's [sim] "
                    'table: world = "my_world.toml"',
                    builtin,
                )
            what = "name a room" if spec.kind == "room_of" else "set its values"
            raise WorldError(
                f"sensor {spec.name} can read {value!r}, which is not one of the domain's "
                f"values ({', '.join(allowed)}): {what} as the domain does, or add the value "
                "to the domain's declaration",
                spec.pos,
            )
        reported.append(spec)
    return tuple(reported)
