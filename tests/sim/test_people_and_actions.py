"""The world file's people and the actions beyond the hospital's: ``[world] people``, ``move_to``
a place, ``knock``, ``wait``, the ``disturbed`` sensor, and their mistakes with their messages."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.core.errors import SourcePos, WorldError
from smtplan.core.refs import ActivityRef
from smtplan.execution.interfaces import FeedbackStatus
from smtplan.scenario.simtable import SimSetting
from smtplan.sim.binding import ActionSpec
from smtplan.sim.world import SimWorld
from smtplan.sim.worldfile import apply_settings, load_world_config
from tests.sim.helpers import run

# Two rooms and one resident, nobody to escort; the table below changes one line at a time.
BASE = """\
[world]
people = ["john"]

[[room]]
name = "Hall"
polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]
robot_spot = "hall_spot"

[[room]]
name = "Study"
polygon = [[4, 0], [8, 0], [8, 4], [4, 4]]
robot_spot = "study_spot"

[[door]]
between = ["Hall", "Study"]
at = [4.0, 2.0]

[places]
hall_spot = [2, 2]
study_spot = [6, 2]
robot_start = [1, 3]
door_spot = [3.3, 2]
desk = [7, 3]

[john]
name = "Ada"
bed = "desk"
entry_disturbs = true

[behaviours]
"Go::Door" = {action = "move_to", place = "door_spot"}
"Go::Study" = {action = "move_to", room = "Study"}
"Act::Knock" = {action = "knock", room = "Study"}
"Act::Think" = {action = "wait", duration_ms = 3000}

[sensors]
AdaState = {kind = "disturbed", body = "Ada"}
"""

BAD = [
    ('people = ["john"]', 'people = ["jon"]',
     "2:1: unknown person 'jon' in 'world.people'; did you mean 'john'? (people: tom, john)"),
    ('people = ["john"]', 'people = ["john", "john"]',
     "2:1: 'world.people' names a person twice: ['john', 'john']"),
    ('people = ["john"]', "people = []",
     "25:1: [john] describes a person this world does not have: add 'john' to [world] people, "
     "or remove the table"),
    ('{action = "move_to", place = "door_spot"}', '{action = "move_to"}',
     "31:1: action 'move_to' of Go::Door needs either 'room' or 'place'"),
    ('{action = "move_to", place = "door_spot"}',
     '{action = "move_to", place = "door_spot", room = "Hall"}',
     "31:1: action 'move_to' of Go::Door needs either 'room' or 'place'"),
    ('{action = "move_to", place = "door_spot"}', '{action = "move_to", place = "porch"}',
     "31:1: unknown place 'porch' for 'behaviours.Go::Door' (places: desk, door_spot, "
     "hall_spot, robot_start, study_spot)"),
    ("door_spot = [3.3, 2]", "door_spot = [3.9, 3.95]",
     "31:1: place 'door_spot' of Go::Door is closer to a wall of 'Hall' than the robot's radius"),
    ('{action = "knock", room = "Study"}', '{action = "knock", room = "Attic"}',
     "33:1: unknown room 'Attic' for Act::Knock (rooms: Hall, Study)"),
    ('{action = "knock", room = "Study"}', '{action = "knock", room = "Study", reach = 0}',
     "33:1: 'reach' of Act::Knock must be positive, got 0"),
    ('{action = "wait", duration_ms = 3000}', '{action = "wait", message = "hm"}',
     "34:34: unknown key 'message' in action 'wait' of Act::Think (known: action, duration_ms)"),
    ('"Act::Knock" = {action = "knock", room = "Study"}',
     '"Act::Knock" = {action = "escort", room = "Study"}',
     "33:1: Act::Knock escorts a follower, but this world has none (see [world] people)"),
    ('AdaState = {kind = "disturbed", body = "Ada"}',
     'AdaState = {kind = "disturbed", body = "robot"}',
     "37:1: sensor AdaState: only Ada can be disturbed, not robot"),
    ('AdaState = {kind = "disturbed", body = "Ada"}',
     'AdaState = {kind = "room_of", body = "Tom"}',
     "37:1: sensor AdaState reads unknown body 'Tom' (bodies: robot, Ada)"),
    ('AdaState = {kind = "disturbed", body = "Ada"}',
     'AdaState = {kind = "disturbed", body = "Ada", calm = "X", disturbed = "X"}',
     "37:1: sensor AdaState: 'calm' and 'disturbed' are both 'X'"),
    ("entry_disturbs = true", "entry_disturbs = 1",
     "28:1: 'john.entry_disturbs' must be true or false, got 1"),
]  # fmt: skip


def _load(tmp_path: Path, text: str = BASE):
    path = tmp_path / "w.toml"
    path.write_text(text)
    return load_world_config(path)


@pytest.mark.parametrize(("old", "new", "message"), BAD)
def test_bad_people_and_actions(tmp_path: Path, old: str, new: str, message: str) -> None:
    assert old in BASE
    with pytest.raises(WorldError) as info:
        _load(tmp_path, BASE.replace(old, new, 1))
    assert str(info.value) == f"{tmp_path / 'w.toml'}:{message}"


def test_a_world_with_only_a_resident(tmp_path: Path) -> None:
    config = _load(tmp_path)
    assert config.tom is None and config.john is not None and config.john.entry_disturbs
    assert config.body_names == ("robot", "Ada")
    assert config.binding.action("Go::Door") == ActionSpec("move_to", place="door_spot")
    knock = config.binding.action("Act::Knock")
    assert knock is not None and (knock.room, knock.loudness, knock.reach) == ("Study", 0.3, 1.0)
    (sensor,) = config.binding.sensors
    assert (sensor.resting, sensor.disturbed) == ("Calm", "Disturbed")
    world = SimWorld(config, seed=0)
    assert world.tom is None and world.sensor_names == ("AdaState",)
    assert world.target(ActivityRef.parse("Go::Door")) == (3.3, 2.0)


def test_settings_for_a_person_the_world_lacks_are_placed_in_the_scenario(
    tmp_path: Path,
) -> None:
    config = _load(tmp_path)
    where = SourcePos("s.toml", 9, 1)
    with pytest.raises(WorldError) as info:
        apply_settings(config, [SimSetting("tom_start", "desk", where)])
    assert str(info.value) == "s.toml:9:1: 'sim.tom_start': this world has no follower ([tom])"
    no_resident = _load(
        tmp_path, BASE.replace('people = ["john"]', "people = []").split("[john]")[0]
    )
    with pytest.raises(WorldError) as info:
        apply_settings(no_resident, [SimSetting("john_wakes_at", 100, where)])
    assert str(info.value) == "s.toml:9:1: 'sim.john_wakes_at': this world has no resident ([john])"


def test_wait_takes_its_time_and_does_nothing(tmp_path: Path) -> None:
    world = SimWorld(_load(tmp_path), seed=0)
    start = world.robot.position
    fb = run(world, 1, "Act::Think", min_ms=1000)
    assert fb.status is FeedbackStatus.SUCCEEDED and fb.time == 3000
    assert world.robot.position == pytest.approx(start)
    assert world.events() == []


def test_a_broken_knocker_fails_at_once(tmp_path: Path) -> None:
    config = _load(tmp_path)
    world = SimWorld(apply_settings(config, [SimSetting("broken", ("knock",))]), seed=0)
    run(world, 1, "Go::Door")
    fb = run(world, 2, "Act::Knock")
    assert (fb.status, fb.reason) == (FeedbackStatus.FAILED, "arm broken")


def test_a_world_with_only_a_follower_runs_the_trial(tmp_path: Path) -> None:
    from smtplan.sim.worldfile import default_world_path
    from tests.sim.helpers import tell_and_escort

    text = default_world_path().read_text(encoding="utf-8")
    head, rest = text.split("[john]", 1)
    text = head + "[escort]" + rest.split("[escort]", 1)[1]
    text = text.replace("[world]\n", '[world]\npeople = ["tom"]\n', 1)
    text = "\n".join(line for line in text.splitlines() if not line.startswith("OtherChild"))
    world = SimWorld(_load(tmp_path, text), seed=3)
    assert world.john is None and world.config.body_names == ("robot", "Tom")
    feedback = tell_and_escort(world)
    assert [f.status for f in feedback] == [FeedbackStatus.SUCCEEDED] * 4
    assert world.room_of("Tom") == "School" and world.summary()["john_asleep"] is None
