"""Bad scenario files: each gives one line, ``file:line:col: message``, and exit status 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from smtplan.cli import main
from smtplan.core.errors import ScenarioError, SmtPlanError
from smtplan.scenario.loader import load_scenario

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
        "goal, horizon, name, norms, planner, ros, seed, sensor, sim, tick)",
    ),
    (
        "tick not an int",
        'tick = "fast"\n',
        3,
        1,
        "'tick' must be an integer (ms), got 'fast'",
    ),
    (
        "negative tick",
        "tick = 0\n",
        3,
        1,
        "'tick' must be at least 1, got 0",
    ),
    (
        "end after horizon",
        "end = 700000\n",
        3,
        1,
        "end (700000) is after the horizon (600000)",
    ),
    (
        "bad norm mode",
        'norms = "loose"\n',
        3,
        1,
        "'norms' must be one of hard, soft, off, got 'loose'",
    ),
    (
        "unknown norm weight",
        "[norms]\nweights = {Quiet = 2}\n",
        4,
        12,
        "no norm 'Quiet' in domain HospitalNorms (norms: QuietNearSleepers, WelcomeAtSchool)",
    ),
    (
        "negative weight",
        "[norms]\nweights = {QuietNearSleepers = -1}\n",
        4,
        12,
        "'norms.weights.QuietNearSleepers' must be at least 0, got -1",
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
        "no norm 'Nope' in domain HospitalNorms (norms: QuietNearSleepers, WelcomeAtSchool)",
    ),
    (
        "not a sensor",
        '[[sensor]]\nname = "ChildState"\nreadings = []\n',
        4,
        1,
        "ChildState is not a sensor of domain HospitalNorms (it is a context variable) "
        "(sensors: ChildLocation, OtherChild)",
    ),
    (
        "sensor twice",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"]]\n[[sensor]]\nname = '
        '"ChildLocation"\nreadings = [[0, "Bedroom"]]\n',
        7,
        1,
        "sensor ChildLocation is given twice",
    ),
    (
        "reading not a pair",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0]]\n',
        5,
        13,
        'a reading is [ms, "Value"] or [ms, "Value", expected_end], got [0]',
    ),
    (
        "negative reading time",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[-5, "Bedroom"]]\n',
        5,
        13,
        "a reading's time must be at least 0, got -5",
    ),
    (
        "expected end before",
        '[[sensor]]\nname = "OtherChild"\nreadings = [[50, "Sleeping", 10]]\n',
        5,
        13,
        "an expected end must be an integer after the reading (50), got 10",
    ),
    (
        "two readings at once",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, "Bedroom"], [0, "School"]]\n',
        5,
        29,
        "two readings of ChildLocation at 0 ms (the first is at line 5, column 13)",
    ),
    (
        "reading after horizon",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[700000, "Bedroom"]]\n',
        5,
        13,
        "reading of ChildLocation at 700000 ms is after the horizon (600000)",
    ),
    (
        "readings and trace",
        '[[sensor]]\nname = "ChildLocation"\nreadings = []\ntrace = "x.st"\n',
        6,
        1,
        "give either readings or trace, not both",
    ),
    (
        "missing trace",
        '[[sensor]]\ntrace = "nowhere.st"\n',
        4,
        1,
        "no such trace file: nowhere.st",
    ),
    (
        "goal not a ref",
        '[[goal]]\nactivity = "FollowMe"\n',
        4,
        1,
        "'goal.activity' must be written \"Variable::Value\", got 'FollowMe'",
    ),
    (
        "goal unknown variable",
        '[[goal]]\nactivity = "Robot::Go"\n',
        4,
        1,
        "Robot is not a variable of domain HospitalNorms; did you mean 'RobotMoveTo'? "
        "(variables: ChildLocation, OtherChild, "
        "ChildState, SocialContext, RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "goal binary constraint",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Before[1,5]"]\n',
        5,
        17,
        "Before relates two activities; a constraint on one activity is one of At, Deadline, "
        "Duration, Forever, Release",
    ),
    (
        "goal unknown relation",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadlin[0,5]"]\n',
        5,
        17,
        "unknown relation type 'Deadlin'; did you mean 'Deadline'?",
    ),
    (
        "goal bounds reversed",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[9,5]"]\n',
        5,
        25,
        "lower bound 9 is above upper bound 5",
    ),
    (
        "goal bad bound",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,soon]"]\n',
        5,
        28,
        "bound 'soon' is not an integer, INF or -INF",
    ),
    (
        "goal wrong groups",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["At[0,5]"]\n',
        5,
        17,
        "At takes 2 bound groups [lb,ub] (or none for the defaults), got 1",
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
        16,
        "Robot is not a variable of domain HospitalNorms; did you mean 'RobotMoveTo'? "
        "(variables: ChildLocation, OtherChild, "
        "ChildState, SocialContext, RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "bad fault kind",
        '[[executor.fault]]\nbehaviour = "EscortTo::School"\nkind = "explode"\n',
        5,
        1,
        "'executor.fault.kind' must be one of fail, timeout, got 'explode'",
    ),
    (
        "sim not a table",
        "sim = 3\n",
        3,
        1,
        "'sim' must be a table, got 3",
    ),
    (
        "memory window not an int",
        '[executor]\nmemory_ms = "long"\n',
        4,
        1,
        "'executor.memory_ms' must be an integer (ms), got 'long'",
    ),
    (
        "negative memory window",
        "[executor]\nmemory_ms = -1\n",
        4,
        1,
        "'executor.memory_ms' must be at least 0, got -1",
    ),
    (
        "unknown executor key",
        "[executor]\nmemory = 5\n",
        4,
        1,
        "unknown key 'memory' in [executor]; did you mean 'memory_ms'? (known: "
        "default_timeout_ms, fault, memory_ms)",
    ),
    (
        "horizon2 = 5",
        "horizon2 = 5\n",
        3,
        1,
        "unknown key 'horizon2' in the scenario; did you mean 'horizon'? (known: description, "
        "domain, end, executor, fact, goal, horizon, name, norms, planner, ros, seed, sensor, "
        "sim, tick)",
    ),
    (
        "tick = true",
        "tick = true\n",
        3,
        1,
        "'tick' must be an integer (ms), got true",
    ),
    (
        "tick = 1.5",
        "tick = 1.5\n",
        3,
        1,
        "'tick' must be an integer (ms), got 1.5",
    ),
    (
        "name = 3",
        "name = 3\n",
        3,
        1,
        "'name' must be a string, got 3",
    ),
    (
        "[planner] timeout_ms = true",
        "[planner]\ntimeout_ms = true\n",
        4,
        1,
        "'planner.timeout_ms' must be an integer (ms), got true",
    ),
    (
        "[planner] explain = 1",
        "[planner]\nexplain = 1\n",
        4,
        1,
        "'planner.explain' must be true or false, got 1",
    ),
    (
        "[planner] shared_timelines = 3",
        "[planner]\nshared_timelines = 3\n",
        4,
        1,
        "'planner.shared_timelines' must be a list of strings, got 3",
    ),
    (
        '[planner] shared_timelines = ["Nope"]',
        '[planner]\nshared_timelines = ["Nope"]\n',
        4,
        21,
        "Nope is not a variable of domain HospitalNorms (variables: ChildLocation, OtherChild, "
        "ChildState, SocialContext, RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "[planner] max_depth = 0",
        "[planner]\nmax_depth = 0\n",
        4,
        1,
        "'planner.max_depth' must be at least 1, got 0",
    ),
    (
        "planner = 4",
        "planner = 4\n",
        3,
        1,
        "'planner' must be a table, got 4",
    ),
    (
        '[planner] unavailable = "x"',
        '[planner]\nunavailable = "x"\n',
        4,
        1,
        "'planner.unavailable' must be a list, got 'x'",
    ),
    (
        "executor = 1",
        "executor = 1\n",
        3,
        1,
        "'executor' must be a table, got 1",
    ),
    (
        "[executor] fault = 5",
        "[executor]\nfault = 5\n",
        4,
        1,
        "'executor.fault' must be an array of tables ([[executor.fault]]), got 5",
    ),
    (
        "[[executor.fault]] times = 0",
        '[[executor.fault]]\nbehaviour = "EscortTo::School"\ntimes = 0\n',
        5,
        1,
        "'executor.fault.times' must be at least 1, got 0",
    ),
    (
        "[[executor.fault]] when = 0",
        '[[executor.fault]]\nbehaviour = "EscortTo::School"\nwhen = 0\n',
        5,
        1,
        "unknown key 'when' in [[executor.fault]] (known: behaviour, kind, times)",
    ),
    (
        "norms = 5",
        "norms = 5\n",
        3,
        1,
        "'norms' must be one of hard, soft, off or a table, got 5",
    ),
    (
        '[norms] mode = "x"',
        '[norms]\nmode = "x"\n',
        4,
        1,
        "'norms.mode' must be one of hard, soft, off, got 'x'",
    ),
    (
        "[norms] weights = 3",
        "[norms]\nweights = 3\n",
        4,
        1,
        "'norms.weights' must be a table, got 3",
    ),
    (
        "[norms] schedule = 3",
        "[norms]\nschedule = 3\n",
        4,
        1,
        "'norms.schedule' must be an array of tables ([[norms.schedule]]), got 3",
    ),
    (
        "[norms] foo = 3",
        "[norms]\nfoo = 3\n",
        4,
        1,
        "unknown key 'foo' in [norms] (known: mode, schedule, weights)",
    ),
    (
        '[[norms.schedule]] enable = "QuietNearSleepers"',
        '[[norms.schedule]]\nat = "x"\nenable = "QuietNearSleepers"\n',
        4,
        1,
        "'norms.schedule.at' must be an integer (ms), got 'x'",
    ),
    (
        "[[norms.schedule]] enable = 5",
        "[[norms.schedule]]\nat = 1\nenable = 5\n",
        5,
        1,
        "'norms.schedule.enable' must be a string, got 5",
    ),
    (
        "[[norms.schedule]] when = 5",
        "[[norms.schedule]]\nat = 1\nwhen = 5\n",
        5,
        1,
        "unknown key 'when' in [[norms.schedule]] (known: at, disable, enable)",
    ),
    (
        "sensor = 5",
        "sensor = 5\n",
        3,
        1,
        "'sensor' must be an array of tables ([[sensor]]), got 5",
    ),
    (
        "fact = 5",
        "fact = 5\n",
        3,
        1,
        "'fact' must be an array of tables ([[fact]]), got 5",
    ),
    (
        "goal = [1]",
        "goal = [1]\n",
        3,
        1,
        "'goal' must be an array of tables ([[goal]]), got [1]",
    ),
    (
        "[[goal]] activity = 5",
        "[[goal]]\nactivity = 5\n",
        4,
        1,
        "'goal.activity' must be written \"Variable::Value\", got 5",
    ),
    (
        "[[goal]] at = -1",
        '[[goal]]\nactivity = "EscortTo::School"\nat = -1\n',
        5,
        1,
        "'goal.at' must be at least 0, got -1",
    ),
    (
        '[[goal]] constraints = "Deadline[0,5]"',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = "Deadline[0,5]"\n',
        5,
        1,
        "'goal.constraints' must be a list, got 'Deadline[0,5]'",
    ),
    (
        "[[goal]] constraints = [5]",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = [5]\n',
        5,
        16,
        "a constraint must be a string, got 5",
    ),
    (
        '[[goal]] constraints = ["Deadline[0,5] x"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,5] x"]\n',
        5,
        31,
        "unexpected 'x': a constraint on one activity is written Deadline[lb,ub] (its activity is "
        "named apart)",
    ),
    (
        '[[goal]] constraints = ["Deadline[0,5](A)"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,5](A)"]\n',
        5,
        30,
        "unexpected '(A ...)': a constraint on one activity is written Deadline[lb,ub] (its "
        "activity is named apart)",
    ),
    (
        '[[goal]] constraints = ["Duration[0,5][1,2]"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Duration[0,5][1,2]"]\n',
        5,
        17,
        "Duration takes 1 bound group [lb,ub] (or none for the defaults), got 2",
    ),
    (
        '[[goal]] constraints = ["Deadline[0,]"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,]"]\n',
        5,
        25,
        "a bound group is written [lb,ub]",
    ),
    (
        '[[goal]] constraints = ["Deadline[INF,5]"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[INF,5]"]\n',
        5,
        26,
        "a lower bound cannot be INF",
    ),
    (
        '[[goal]] constraints = ["[0,5]"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["[0,5]"]\n',
        5,
        17,
        "a constraint on one activity is written TYPE[lb,ub], e.g. Deadline[0,60000]",
    ),
    (
        '[[goal]] constraints = ["Forever[1,2]"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Forever[1,2]"]\n',
        5,
        17,
        "Forever takes no bound groups, got 1",
    ),
    (
        '[[goal]] constraints = ["duration[1,2]"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["duration[1,2]"]\n',
        5,
        17,
        "unknown relation type 'duration'; did you mean 'Duration'?",
    ),
    (
        '[[goal]] constraints = ["Deadline[0,5"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,5"]\n',
        5,
        25,
        "unclosed '[' in a bound group: expected [lb,ub]",
    ),
    (
        '[[goal]] constraints = ["Meets"]',
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Meets"]\n',
        5,
        17,
        "Meets relates two activities; a constraint on one activity is one of At, Deadline, "
        "Duration, Forever, Release",
    ),
    (
        "[[goal]] foo = 1",
        '[[goal]]\nactivity = "EscortTo::School"\nfoo = 1\n',
        5,
        1,
        "unknown key 'foo' in [[goal]] (known: activity, at, constraints)",
    ),
    (
        '[[fact]] start = "x"',
        '[[fact]]\nactivity = "EscortTo::School"\nstart = "x"\n',
        5,
        1,
        "'fact.start' must be an integer (ms), got 'x'",
    ),
    (
        "[[fact]] bar = 1",
        '[[fact]]\nactivity = "EscortTo::School"\nbar = 1\n',
        5,
        1,
        "unknown key 'bar' in [[fact]] (known: activity, constraints, end, start)",
    ),
    (
        "[[sensor]] readings = []",
        "[[sensor]]\nname = 5\nreadings = []\n",
        4,
        1,
        "'sensor.name' must be a string, got 5",
    ),
    (
        "[[sensor]] readings = [] (2)",
        "[[sensor]]\nreadings = []\n",
        3,
        1,
        "missing key 'name' in [[sensor]]",
    ),
    (
        "[[sensor]] readings = 5",
        '[[sensor]]\nname = "ChildLocation"\nreadings = 5\n',
        5,
        1,
        "'sensor.readings' must be a list, got 5",
    ),
    (
        "[[sensor]] colour = 5",
        '[[sensor]]\nname = "ChildLocation"\ncolour = 5\n',
        5,
        1,
        "unknown key 'colour' in [[sensor]] (known: name, readings, trace)",
    ),
    (
        "[[sensor]] trace = 5",
        '[[sensor]]\nname = "ChildLocation"\ntrace = 5\n',
        5,
        1,
        "'sensor.trace' must be a string, got 5",
    ),
    (
        '[[sensor]] readings = [{at = 0, valu = "Bedroom"}]',
        '[[sensor]]\nname = "ChildLocation"\nreadings = [{at = 0, valu = "Bedroom"}]\n',
        5,
        22,
        "unknown key 'valu' in a reading; did you mean 'value'? (known: at, expected_end, value)",
    ),
    (
        "[[sensor]] readings = [[0, 5]]",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [[0, 5]]\n',
        5,
        13,
        "a reading's value must be a string, got 5",
    ),
    (
        'seed = "x"',
        'seed = "x"\n',
        3,
        1,
        "'seed' must be an integer, got 'x'",
    ),
    (
        "seed = -1",
        "seed = -1\n",
        3,
        1,
        "'seed' must be at least 0, got -1",
    ),
    (
        "description = 5",
        "description = 5\n",
        3,
        1,
        "'description' must be a string, got 5",
    ),
    (
        '[sim] seed = "x"',
        '[sim]\nseed = "x"\n',
        4,
        1,
        "'sim.seed' must be an integer, got 'x'",
    ),
    (
        "[sim] world = 3",
        "[sim]\nworld = 3\n",
        4,
        1,
        "'sim.world' must be a string, got 3",
    ),
    (
        "[sim] wake_prob = 1",
        "[sim]\nwake_prob = 1\n",
        4,
        1,
        "unknown key 'wake_prob' in [sim]; did you mean 'wake_probability'? (known: broken, "
        "john_wakes_at, predict_wake, seed, tom_reaction_ms, tom_start, wake_probability, world)",
    ),
    (
        '[sim] broken = "display"',
        '[sim]\nbroken = "display"\n',
        4,
        1,
        "'sim.broken' must be a list of strings, got 'display'",
    ),
    (
        "[sim] wake_probability = 2",
        "[sim]\nwake_probability = 2\n",
        4,
        1,
        "'sim.wake_probability' must be between 0 and 1, got 2",
    ),
    (
        "[sim] wake_probability = true",
        "[sim]\nwake_probability = true\n",
        4,
        1,
        "'sim.wake_probability' must be a number, got true",
    ),
    (
        "[sim] john_wakes_at = -5",
        "[sim]\njohn_wakes_at = -5\n",
        4,
        1,
        "'sim.john_wakes_at' must be at least 0, got -5",
    ),
    (
        "[sim] john_wakes_at = 1.5",
        "[sim]\njohn_wakes_at = 1.5\n",
        4,
        1,
        "'sim.john_wakes_at' must be an integer (ms), got 1.5",
    ),
    (
        "[sim] predict_wake = 1",
        "[sim]\npredict_wake = 1\n",
        4,
        1,
        "'sim.predict_wake' must be true or false, got 1",
    ),
    (
        "[sim] tom_reaction_ms = [5, 1]",
        "[sim]\ntom_reaction_ms = [5, 1]\n",
        4,
        1,
        "'sim.tom_reaction_ms' must be [lo, hi] in ms with 0 <= lo <= hi, got [5, 1]",
    ),
    (
        "[sim] tom_reaction_ms = [5]",
        "[sim]\ntom_reaction_ms = [5]\n",
        4,
        1,
        "'sim.tom_reaction_ms' must be [lo, hi] in ms with 0 <= lo <= hi, got [5]",
    ),
    (
        "[sim] tom_start = 5",
        "[sim]\ntom_start = 5\n",
        4,
        1,
        "'sim.tom_start' must be a string, got 5",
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
    assert err == [f"{path}:3:1: 'tick' must be at least 1, got 0"]


def test_the_memory_window_is_read(tmp_path: Path) -> None:
    path = tmp_path / "ok.toml"
    path.write_text(HEAD.format(domain=DOMAINS / "hospital.ddl") + "[executor]\nmemory_ms = 0\n")
    assert load_scenario(path).memory_ms == 0
    path.write_text(HEAD.format(domain=DOMAINS / "hospital.ddl"))
    assert load_scenario(path).memory_ms == 60_000
