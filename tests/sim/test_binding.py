"""The binding of a domain to a world: every behaviour has an action, sensors read its values."""

from __future__ import annotations

import pytest

from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import ActivityRef, Role
from smtplan.ddl.model import Domain, Variable
from smtplan.sim.binding import ActionSpec, Binding, WorldSensor, check_against_domain
from smtplan.sim.layout import WorldConfig
from smtplan.sim.world import SimWorld
from smtplan.sim.worldfile import default_world_path

HERE = SourcePos("w.toml", 3, 1)
ROOMS = ("Bedroom", "Corridor", "School")


def domain(**extra: Variable) -> Domain:
    variables = (
        Variable("ChildLocation", Role.SENSOR, ("Bedroom", "Corridor", "School")),
        Variable("OtherChild", Role.SENSOR, ("Sleeping", "None")),
        Variable("RobotInteraction", Role.ACTUATOR, ("FollowMe", "DisplayFollowMe", "Welcome")),
        Variable("RobotMoveTo", Role.ACTUATOR, ("School", "Bedroom")),
        Variable("EscortTo", Role.ACTUATOR, ("School",)),
        *extra.values(),
    )
    return Domain("Hospital", variables=variables)


def small(**sensors: WorldSensor) -> Binding:
    """A binding of one behaviour, Go::Home, and the given sensors."""
    return Binding(
        (("Go::Home", ActionSpec("move_to", room="Bedroom")),), tuple(sensors.values()), HERE
    )


def test_the_action_of_a_behaviour_by_its_text_or_reference() -> None:
    b = small()
    assert b.action("Go::Home") == ActionSpec("move_to", room="Bedroom")
    assert b.action(ActivityRef("Go", "Home")) == b.action("Go::Home")
    assert b.action("Go::Away") is None


def test_every_behaviour_of_the_domain_needs_an_action() -> None:
    go = Domain("D", variables=(Variable("Go", Role.ACTUATOR, ("Home", "Away")),))
    with pytest.raises(WorldError) as info:
        check_against_domain(small(), go, rooms=ROOMS)
    assert str(info.value) == (
        "w.toml:3:1: the domain's behaviour Go::Away has no world action: add it to "
        '[behaviours], such as "Go::Away" = {action = "...", ...} (actions: display, escort, '
        "knock, move_to, say, wait)"
    )


def test_every_missing_behaviour_is_named_at_once() -> None:
    go = Domain("D", variables=(Variable("Go", Role.ACTUATOR, ("Home", "Away", "Out")),))
    with pytest.raises(WorldError, match=r"behaviours Go::Away, Go::Out have no world action: "):
        check_against_domain(small(), go, rooms=ROOMS)


def test_the_built_in_world_places_a_misfit_in_the_scenario(hospital: WorldConfig) -> None:
    dance = Variable("Dance", Role.ACTUATOR, ("Waltz",))
    scenario = SourcePos("shop.toml", 12, 1)
    with pytest.raises(WorldError) as info:
        SimWorld(hospital, seed=0, domain=domain(dance=dance), builtin=scenario)
    assert str(info.value) == (
        "shop.toml:12:1: the built-in hospital world has no world action for the domain's "
        "behaviour Dance::Waltz: write a world file for this domain with an entry such as "
        '"Dance::Waltz" = {action = "...", ...} in its [behaviours] (actions: display, escort, '
        "knock, move_to, say, wait; docs/world.md), and name it in this scenario's [sim] "
        'table: world = "my_world.toml"'
    )
    narrow = Domain("D", variables=(Variable("ChildLocation", Role.SENSOR, ("Shop", "Bedroom")),))
    with pytest.raises(WorldError) as info:
        SimWorld(hospital, seed=0, domain=narrow, builtin=scenario)
    assert str(info.value).startswith(
        "shop.toml:12:1: the built-in hospital world's sensor ChildLocation reads 'Corridor', "
        "which is not one of the domain's values (Shop, Bedroom): write a world file"
    )


def test_only_the_sensors_the_domain_declares_are_reported() -> None:
    where = WorldSensor("Where", "room_of", "Tom")
    robot = WorldSensor("RobotAt", "room_of", "robot", optional=True)
    d = Domain(
        "D",
        variables=(
            Variable("Go", Role.ACTUATOR, ("Home",)),
            Variable("Where", Role.SENSOR, ROOMS),
        ),
    )
    assert check_against_domain(small(where=where, robot=robot), d, rooms=ROOMS) == (where,)


def test_a_sensor_without_declared_values_reads_anything() -> None:
    where = WorldSensor("Where", "room_of", "Tom")
    d = Domain(
        "D", variables=(Variable("Go", Role.ACTUATOR, ("Home",)), Variable("Where", Role.SENSOR))
    )
    assert check_against_domain(small(where=where), d, rooms=ROOMS) == (where,)


def test_a_sleep_sensor_reads_its_two_values() -> None:
    sleep = WorldSensor("Sleep", "asleep", "John", "Zzz", "Up", pos=HERE)
    d = Domain(
        "D",
        variables=(
            Variable("Go", Role.ACTUATOR, ("Home",)),
            Variable("Sleep", Role.SENSOR, ("Zzz", "Awake")),
        ),
    )
    with pytest.raises(WorldError) as info:
        check_against_domain(small(sleep=sleep), d, rooms=ROOMS)
    assert str(info.value) == (
        "w.toml:3:1: sensor Sleep can read 'Up', which is not one of the domain's values "
        "(Zzz, Awake): set its values as the domain does, or add the value to the domain's "
        "declaration"
    )


def test_the_default_world_speaks_the_hospital_domain(hospital: WorldConfig) -> None:
    sensors = check_against_domain(hospital.binding, domain(), rooms=hospital.room_names)
    assert [s.name for s in sensors] == ["ChildLocation", "OtherChild"]


def line_of(text: str) -> int:
    """Return the line number of ``text`` at the start of a line of the default world."""
    lines = default_world_path().read_text(encoding="utf-8").splitlines()
    return next(n for n, line in enumerate(lines, start=1) if line.startswith(text))


def test_a_domain_behaviour_without_world_action_is_an_error(hospital: WorldConfig) -> None:
    dance = Variable("Dance", Role.ACTUATOR, ("Waltz",))
    with pytest.raises(WorldError) as info:
        check_against_domain(hospital.binding, domain(dance=dance), rooms=hospital.room_names)
    assert str(info.value).startswith(
        f"{default_world_path()}:{line_of('[behaviours]')}:1: the domain's behaviour "
        "Dance::Waltz has no world action: add it to [behaviours]"
    )


def test_a_sensor_value_outside_the_domain_is_an_error(hospital: WorldConfig) -> None:
    narrow = Domain("D", variables=(Variable("ChildLocation", Role.SENSOR, ("Bedroom", "School")),))
    with pytest.raises(WorldError) as info:
        SimWorld(hospital, seed=0, domain=narrow)
    assert str(info.value) == (
        f"{default_world_path()}:{line_of('ChildLocation =')}:1: sensor ChildLocation can read "
        "'Corridor', which is not one of the domain's values (Bedroom, School): name a room as "
        "the domain does, or add the value to the domain's declaration"
    )
