"""Bad scenario files: each gives one line, ``file:line:col: message``, and exit status 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.cli import main
from smtplan.core.errors import ScenarioError, SmtPlanError
from smtplan.scenario.loader import load_scenario, parse_unary_constraint

DOMAINS = Path(__file__).resolve().parents[2] / "domains"

HEAD = 'domain = "{domain}"\nhorizon = 600000\n'
SENSOR = '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"]]\n'

# (name, scenario text after the head, line, col, message)
CASES = [
    (
        "unknown top key",
        "colour = 3\n",
        3,
        1,
        "unknown key 'colour' in the scenario (known: description, domain, end, executor, fact, "
        "goal, horizon, name, norms, planner, seed, sensor, sim, tick)",
    ),
    ("tick not an int", 'tick = "fast"\n', 3, 1, "tick must be an integer (ms), not 'fast'"),
    ("negative tick", "tick = 0\n", 3, 1, "tick must be at least 1, not 0"),
    ("end after horizon", "end = 700000\n", 3, 1, "end (700000) is after the horizon (600000)"),
    (
        "bad norm mode",
        'norms = "loose"\n',
        3,
        1,
        "norm mode must be hard, soft or off, not 'loose'",
    ),
    (
        "unknown norm weight",
        "[norms]\nweights = {Quiet = 2}\n",
        4,
        12,
        "no norm 'Quiet' in domain HospitalNorms",
    ),
    (
        "negative weight",
        "[norms]\nweights = {QuietNearSleepers = -1}\n",
        4,
        12,
        "the weight of QuietNearSleepers must be a non-negative integer",
    ),
    (
        "schedule without action",
        "[[norms.schedule]]\nat = 5\n",
        3,
        1,
        "a schedule entry needs exactly one of enable / disable",
    ),
    (
        "schedule unknown norm",
        '[[norms.schedule]]\nat = 5\ndisable = "Nope"\n',
        5,
        1,
        "no norm 'Nope' in domain HospitalNorms",
    ),
    (
        "not a sensor",
        '[[sensor]]\nname = "ChildState"\nreadings = []\n',
        4,
        1,
        "ChildState is not a sensor of domain HospitalNorms (sensors: ChildLocation, OtherChild)",
    ),
    ("sensor twice", SENSOR + SENSOR, 7, 1, "sensor ChildLocation is given twice"),
    (
        "reading not a pair",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0]]\n',
        5,
        1,
        'a reading is [ms, "Value"] or [ms, "Value", expected_end], not [0]',
    ),
    (
        "negative reading time",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[-5, "Bedroom"]]\n',
        5,
        1,
        "a reading's time must be a non-negative integer (ms), not -5",
    ),
    (
        "expected end before",
        '[[sensor]]\nname = "OtherChild"\nreadings = [[50, "Sleeping", 10]]\n',
        5,
        1,
        "an expected end must be an integer after the reading (50), not 10",
    ),
    (
        "two readings at once",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"], [0, "School"]]\n',
        3,
        1,
        "two readings of ChildLocation at 0 ms",
    ),
    (
        "reading after horizon",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[700000, "Bedroom"]]\n',
        3,
        1,
        "reading of ChildLocation at 700000 ms is after the horizon (600000)",
    ),
    (
        "readings and trace",
        '[[sensor]]\nname = "ChildLocation"\nreadings = []\ntrace = "x.st"\n',
        6,
        1,
        "give either readings or trace, not both",
    ),
    ("missing trace", '[[sensor]]\ntrace = "nowhere.st"\n', 4, 1, "no such trace file: nowhere.st"),
    (
        "goal not a ref",
        '[[goal]]\nactivity = "FollowMe"\n',
        4,
        1,
        "expected \"Variable::Value\", not 'FollowMe'",
    ),
    (
        "goal unknown variable",
        '[[goal]]\nactivity = "Robot::Go"\n',
        4,
        1,
        "Robot is not a variable of domain HospitalNorms (variables: ChildLocation, OtherChild, "
        "ChildState, SocialContext, RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "goal binary constraint",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Before[1,5]"]\n',
        5,
        1,
        "Before relates two activities; a goal or fact takes unary constraints (Duration, "
        "Release, Deadline, At, Forever)",
    ),
    (
        "goal unknown relation",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadlin[0,5]"]\n',
        5,
        1,
        "unknown relation type 'Deadlin' (did you mean Deadline?)",
    ),
    (
        "goal bounds reversed",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[9,5]"]\n',
        5,
        1,
        "lower bound 9 above upper bound 5 in Deadline",
    ),
    (
        "goal bad bound",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,soon]"]\n',
        5,
        1,
        "bound 'soon' of Deadline is not a number",
    ),
    (
        "goal wrong groups",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["At[0,5]"]\n',
        5,
        1,
        "At takes 2 bound group(s), got 1",
    ),
    (
        "unknown planner key",
        "[planner]\nspeed = 9\n",
        4,
        1,
        "unknown key 'speed' in [planner] (known: explain, infer, max_depth, shared_timelines, "
        "timeout_ms, unavailable)",
    ),
    (
        "unavailable unknown",
        '[planner]\nunavailable = ["Robot::Go"]\n',
        4,
        1,
        "Robot is not a variable of domain HospitalNorms (variables: ChildLocation, OtherChild, "
        "ChildState, SocialContext, RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "bad fault kind",
        '[[executor.fault]]\nbehaviour = "EscortTo::School"\nkind = "explode"\n',
        5,
        1,
        "a fault's kind is fail or timeout, not 'explode'",
    ),
    ("sim not a table", "sim = 3\n", 3, 1, "[sim] must be a table"),
    (
        "memory window not an int",
        '[executor]\nmemory_ms = "long"\n',
        4,
        1,
        "memory_ms must be an integer (ms), not 'long'",
    ),
    (
        "negative memory window",
        "[executor]\nmemory_ms = -1\n",
        4,
        1,
        "memory_ms must be at least 0, not -1",
    ),
    (
        "unknown executor key",
        "[executor]\nmemory = 5\n",
        4,
        1,
        "unknown key 'memory' in [executor] (known: default_timeout_ms, fault, memory_ms)",
    ),
]


@pytest.mark.parametrize(
    ("text", "line", "col", "message"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_scenario(tmp_path: Path, text: str, line: int, col: int, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(HEAD.format(domain=DOMAINS / "hospital-norms.ddl") + text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == f"{path}:{line}:{col}: {message}"


def test_invalid_toml_points_at_the_syntax_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('domain = "x.ddl"\nhorizon = = 5\n')
    with pytest.raises(ScenarioError, match=r"bad\.toml:2:11: invalid TOML"):
        load_scenario(path)


def test_missing_domain_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('domain = "nowhere.ddl"\nhorizon = 5\n')
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f"{path}:1:1: no such domain file: nowhere.ddl")


def test_a_declared_sensor_value_is_checked(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(
        HEAD.format(domain=DOMAINS / "hospital.ddl")
        + '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Kitchen"]]\n'
    )
    with pytest.raises(SmtPlanError, match=r"Kitchen.*Bedroom, Corridor, School"):
        load_scenario(path)


def test_cli_exits_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(HEAD.format(domain=DOMAINS / "hospital.ddl") + "tick = 0\n")
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"{path}:3:1: tick must be at least 1, not 0"]


def test_unary_constraint_reader() -> None:
    c = parse_unary_constraint("Duration[ 1500 , INF ]")
    assert (c.type, c.bounds) == ("Duration", ((1500, None),))
    assert parse_unary_constraint("Forever").bounds == ()


def test_the_memory_window_is_read(tmp_path: Path) -> None:
    path = tmp_path / "ok.toml"
    path.write_text(HEAD.format(domain=DOMAINS / "hospital.ddl") + "[executor]\nmemory_ms = 0\n")
    assert load_scenario(path).memory_ms == 0
    path.write_text(HEAD.format(domain=DOMAINS / "hospital.ddl"))
    assert load_scenario(path).memory_ms == 60_000
