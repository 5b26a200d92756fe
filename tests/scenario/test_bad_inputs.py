"""Inputs that broke the one-line promise: each now one positioned line and exit status 2.

Each case is a file (a scenario, a domain, a trace) that once made a reader raise a traceback,
print several lines, or say nothing about where the problem is.  The table pins the exact
line the command line prints (``smtplan plan`` for a scenario, ``smtplan check`` for a
domain) and its exit status.
"""

from __future__ import annotations

import errno
from pathlib import Path

import pytest

from smtplan.cli import main
from smtplan.core.errors import SourcePos, WorldError
from smtplan.sim.worldfile import load_world_config

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
HOSPITAL = DOMAINS / "hospital.ddl"
HEAD = 'domain = "{domain}"\nhorizon = 600000\n'
RANGE = "is out of range (numbers are at most 1000000000000000 in magnitude)"

# (name, the scenario after its head, the line after the file name)
SCENARIOS = [
    # TOML nested a few thousand levels deep: tomllib's RecursionError, now refused at the
    # bracket that opens level 65
    (
        "deep array",
        "x = " + "[" * 3000 + "]" * 3000 + "\n",
        "3:69: invalid TOML: arrays and inline tables nested deeper than 64 levels",
    ),
    (
        "deep inline table",
        "x = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n",
        "3:325: invalid TOML: arrays and inline tables nested deeper than 64 levels",
    ),
    # integers of more than 4,300 digits: Python's conversion limit raised a ValueError
    ("5000-digit integer", "tick = " + "9" * 5000 + "\n", f"3:8: a 5000-digit number {RANGE}"),
    (
        "integer beyond the range",
        "tick = 10000000000000000\n",
        "3:1: 'tick' must be at most 1000000000000000 in magnitude, got 10000000000000000",
    ),
    (
        "huge reading time",
        '[[sensor]]\nname = "OtherChild"\nreadings = [[' + "9" * 400 + ', "Sleeping"]]\n',
        "5:13: a reading's time must be at most 1000000000000000 in magnitude, "
        "got a 400-digit integer",
    ),
    (
        "huge expected end",
        '[[sensor]]\nname = "OtherChild"\nreadings = [[0, "Sleeping", ' + "9" * 30 + "]]\n",
        "5:13: an expected end must be at most 1000000000000000 in magnitude, "
        "got a 30-digit integer",
    ),
    (
        "huge integer where a number is read",
        "[sim]\nwake_probability = " + "9" * 400 + "\n",
        "4:1: 'sim.wake_probability' must be at most 1000000000000000 in magnitude, "
        "got a 400-digit integer",
    ),
    # a value of the wrong type was iterated
    (
        "fault not a table",
        "[executor]\nfault = 5\n",
        "4:1: 'executor.fault' must be an array of tables ([[executor.fault]]), got 5",
    ),
    # paths the system refuses: Path.is_file() raised "File name too long"
    (
        "domain name too long",
        None,
        "1:1: cannot read domain file '" + "a" * 200 + "'... (304 characters): the name is too "
        "long for the system",
    ),
    (
        "trace name too long",
        '[[sensor]]\ntrace = "' + "b" * 300 + '.st"\n',
        "4:1: cannot read trace file '" + "b" * 200 + "'... (303 characters): the name is too "
        "long for the system",
    ),
    (
        "trace is a folder",
        '[[sensor]]\ntrace = "."\n',
        "4:1: cannot read trace file .: it is a folder, not a file",
    ),
    ("missing trace", '[[sensor]]\ntrace = "nowhere.st"\n', "4:1: no such trace file: nowhere.st"),
    # names and values holding line breaks and NULs were echoed raw
    (
        "newline in a sensor name",
        '[[sensor]]\nname = "Other\\nChild"\nreadings = []\n',
        "4:1: 'Other\\nChild' is not a sensor of domain Hospital; did you mean 'OtherChild'? "
        "(sensors: ChildLocation, OtherChild)",
    ),
    (
        "U+2028 in a sensor name",
        '[[sensor]]\nname = "Other\\u2028Child"\nreadings = []\n',
        "4:1: 'Other\\u2028Child' is not a sensor of domain Hospital; did you mean "
        "'OtherChild'? (sensors: ChildLocation, OtherChild)",
    ),
    (
        "NUL in a goal's variable",
        '[[goal]]\nactivity = "Robot\\u0000::FollowMe"\n',
        "4:1: 'Robot\\x00' is not a variable of domain Hospital (variables: ChildLocation, "
        "OtherChild, ChildState, SocialContext, RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "NUL in a norm name",
        '[[norms.schedule]]\nat = 5\ndisable = "Quiet\\u0000"\n',
        "5:1: no norm 'Quiet\\x00' in domain Hospital (it has no norms)",
    ),
    (
        "CR in a trace path",
        '[[sensor]]\ntrace = "a\\rb.st"\n',
        "4:1: no such trace file: 'a\\rb.st'",
    ),
    (
        "CR in a key",
        '"a\\rb" = 1\n',
        "3:1: unknown key 'a\\rb' in the scenario (known: description, domain, end, executor, "
        "fact, goal, horizon, name, norms, planner, ros, seed, sensor, sim, tick)",
    ),
    # a U+2028 in a comment shifted every later line by one (str.splitlines)
    (
        "U+2028 in a comment",
        "# one\u2028comment\ntick = 0\n",
        "4:1: 'tick' must be at least 1, got 0",
    ),
    # TOML syntax errors where the problem starts, not at 1:1 or where tomllib gave up
    (
        "unclosed array at the end",
        '[[sensor]]\nname = "OtherChild"\nreadings = [[0, "None"]\n',
        "5:12: invalid TOML: unclosed array: expected ',' or ']' at the end of the file",
    ),
    (
        "unclosed array in the middle",
        "x = [1, 2\ntick = 5\n",
        "3:5: invalid TOML: unclosed array: expected ',' or ']' at line 4, column 1",
    ),
    (
        "unclosed inline table",
        "x = {a = 1\n",
        "3:5: invalid TOML: unclosed inline table: expected ',' or '}' at line 3, column 11",
    ),
    (
        "unterminated string",
        'name = "abc\n',
        '3:8: invalid TOML: unterminated string: no closing " on its line',
    ),
    (
        "unterminated multi-line string",
        'name = """abc\n',
        '3:8: invalid TOML: unterminated string: no closing """ before the end of the file',
    ),
    # not UTF-8: Python's own "'utf-8' codec can't decode byte ..." named no line
    (
        "Latin-1 in a scenario",
        b'name = "caf\xe9"\n',
        "3:12: not UTF-8 text: byte 0xe9 is not followed by the bytes of its character",
    ),
    ("a lone byte 0x80", b"# \x80\n", "3:3: not UTF-8 text: byte 0x80 cannot start a character"),
    (
        "a key given twice",
        "tick = 5\ntick = 6\n",
        "4:1: invalid TOML: 'tick' is given a value twice",
    ),
    (
        "a table declared twice",
        "[sim]\n[planner]\n[sim]\n",
        "5:1: invalid TOML: table sim is declared twice",
    ),
    # a scenario's goal or fact with a value its variable does not declare was planned
    (
        "goal value not declared",
        '[[goal]]\nactivity = "RobotInteraction::Dance"\n',
        "4:1: Dance is not a declared value of RobotInteraction (FollowMe, DisplayFollowMe, "
        "Welcome)",
    ),
    (
        "misspelt goal value",
        '[[goal]]\nactivity = "RobotInteraction::FolowMe"\n',
        "4:1: FolowMe is not a declared value of RobotInteraction (FollowMe, DisplayFollowMe, "
        "Welcome); did you mean 'FollowMe'?",
    ),
    (
        "fact value not declared",
        '[[fact]]\nactivity = "ChildLocation::Kitchen"\n',
        "4:1: Kitchen is not a declared value of ChildLocation (Bedroom, Corridor, School)",
    ),
    (
        "misspelt goal variable",
        '[[goal]]\nactivity = "RobotInteractoin::FollowMe"\n',
        "4:1: RobotInteractoin is not a variable of domain Hospital; did you mean "
        "'RobotInteraction'? (variables: ChildLocation, OtherChild, ChildState, SocialContext, "
        "RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "misspelt fact variable",
        '[[fact]]\nactivity = "ChildLocaton::School"\n',
        "4:1: ChildLocaton is not a variable of domain Hospital; did you mean 'ChildLocation'? "
        "(variables: ChildLocation, OtherChild, ChildState, SocialContext, RobotInteraction, "
        "RobotMoveTo, EscortTo)",
    ),
    (
        "misspelt shared timeline",
        '[planner]\nshared_timelines = ["RobotInteractoin"]\n',
        "4:21: RobotInteractoin is not a variable of domain Hospital; did you mean "
        "'RobotInteraction'? (variables: ChildLocation, OtherChild, ChildState, SocialContext, "
        "RobotInteraction, RobotMoveTo, EscortTo)",
    ),
    (
        "misspelt unavailable value",
        '[planner]\nunavailable = ["RobotInteraction::FolowMe"]\n',
        "4:16: FolowMe is not a declared value of RobotInteraction (FollowMe, DisplayFollowMe, "
        "Welcome); did you mean 'FollowMe'?",
    ),
    (
        "misspelt faulty behaviour",
        '[[executor.fault]]\nbehaviour = "RobotInteraction::FolowMe"\nkind = "fail"\n',
        "4:1: FolowMe is not a declared value of RobotInteraction (FollowMe, DisplayFollowMe, "
        "Welcome); did you mean 'FollowMe'?",
    ),
    (
        "misspelt reading value",
        '[[sensor]]\nname = "ChildLocation"\nreadings = [{at = 0, value = "Bedrom"}]\n',
        "5:13: Bedrom is not a declared value of sensor ChildLocation (Bedroom, Corridor, "
        "School); did you mean 'Bedroom'?",
    ),
    # constraint strings: -INF as an upper bound, an argument after the bounds
    (
        "-INF upper bound",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,-INF]"]\n',
        "5:28: an upper bound cannot be -INF",
    ),
    (
        "an argument in a constraint string",
        '[[goal]]\nactivity = "EscortTo::School"\nconstraints = ["Deadline[0,5](Head)"]\n',
        "5:30: unexpected '(Head ...)': a constraint on one activity is written Deadline[lb,ub] "
        "(its activity is named apart)",
    ),
]


@pytest.mark.parametrize(
    ("text", "line"), [c[1:] for c in SCENARIOS], ids=[c[0] for c in SCENARIOS]
)
def test_a_bad_scenario_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str | bytes | None, line: str
) -> None:
    path = tmp_path / "bad.toml"
    if text is None:  # the domain path itself is the problem
        path.write_text(f'domain = "{"a" * 300}.ddl"\nhorizon = 5\n')
    elif isinstance(text, bytes):
        path.write_bytes(HEAD.format(domain=HOSPITAL).encode() + text)
    else:
        path.write_text(HEAD.format(domain=HOSPITAL) + text, encoding="utf-8")
    assert main(["plan", str(path)]) == 2
    assert capsys.readouterr().err == f"{path}:{line}\n"


# (name, the domain's text, the line after the file name)
DOMAIN_CASES = [
    (
        "5000-digit bound",
        "(Domain D)\n(Actuator R)\n(SimpleOperator (Head R::a) (Constraint Duration["
        + "9" * 5000
        + ",INF](Head)))\n",
        f"3:50: a 5000-digit number {RANGE}",
    ),
    (
        "5000-digit capacity",
        "(Domain D)\n(Resource power " + "9" * 5000 + ")\n",
        f"2:17: a 5000-digit number {RANGE}",
    ),
    (
        "20-digit amount",
        "(Domain D)\n(Resource power 2)\n(SimpleOperator (Head R::a) (RequiredResource power("
        + "9" * 20
        + ")))\n",
        f"3:53: 99999999999999999999 {RANGE}",
    ),
    (
        "5000-digit cost",
        "(Domain D)\n(Actuator R)\n(Cost R::a " + "9" * 5000 + ")\n",
        f"3:12: a 5000-digit number {RANGE}",
    ),
    (
        "5000-digit weight",
        "(Domain D)\n(ContextVariable C)\n(Actuator R)\n(SimpleOperator (Head C::x))\n"
        "(SocialNorm N (Context C::x) (Forbidden R::a) (Weight " + "9" * 5000 + "))\n",
        f"5:55: a 5000-digit number {RANGE}",
    ),
    # not UTF-8: placed at the first bad byte
    (
        "Latin-1 in a domain",
        b"(Domain D)\n(Sensor S (Values caf\xe9))\n",
        "2:22: not UTF-8 text: byte 0xe9 is not followed by the bytes of its character",
    ),
    (
        "a lone byte 0x80",
        b"(Domain D)\n\x80\n",
        "2:1: not UTF-8 text: byte 0x80 cannot start a character",
    ),
    # a norm whose value is misspelt never applied
    (
        "misspelt value in a norm",
        "(Domain D)\n(Sensor S)\n(ContextVariable C)\n(Actuator R)\n"
        "(SimpleOperator (Head C::x) (RequiredState req1 S::Bedroom))\n"
        "(SocialNorm N (Context C::x) (Scope S::Bedrom) (Forbidden R::a))\n",
        "6:37: Bedrom is not a value the domain uses for S (Bedroom); did you mean 'Bedroom'? "
        "(to name a new one, declare S's values with (Values ...))",
    ),
    (
        "undeclared value in a norm",
        "(Domain D)\n(ContextVariable C (Values x))\n(Actuator R (Values a))\n"
        "(SimpleOperator (Head C::x))\n(SocialNorm N (Context C::y) (Forbidden R::a))\n",
        "5:24: y is not a declared value of C (x)",
    ),
    (
        "misspelt variable in a norm",
        "(Domain D)\n(ContextVariable Mood (Values x))\n(Actuator R (Values a))\n"
        "(SimpleOperator (Head Mood::x))\n(SocialNorm N (Context Mod::x) (Forbidden R::a))\n",
        "5:24: norm N names variable 'Mod', which is not declared; did you mean 'Mood'?",
    ),
]


@pytest.mark.parametrize(
    ("text", "line"), [c[1:] for c in DOMAIN_CASES], ids=[c[0] for c in DOMAIN_CASES]
)
def test_a_bad_domain_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str | bytes, line: str
) -> None:
    path = tmp_path / "bad.ddl"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err == f"{path}:{line}\n"


# (name, the trace's bytes, the line after the trace's name)
TRACE_CASES = [
    (
        "5000-digit time",
        b"(Sensor OtherChild)\n(SensorValue Sleeping " + b"9" * 5000 + b")\n",
        f"2:23: a 5000-digit number {RANGE}",
    ),
    (
        "Latin-1 in a trace",
        b"(Sensor OtherChild)\n(SensorValue Sl\xe9eping 5)\n",
        "2:16: not UTF-8 text: byte 0xe9 is not followed by the bytes of its character",
    ),
]


@pytest.mark.parametrize(
    ("data", "line"), [c[1:] for c in TRACE_CASES], ids=[c[0] for c in TRACE_CASES]
)
def test_a_bad_trace_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], data: bytes, line: str
) -> None:
    trace = tmp_path / "t.st"
    trace.write_bytes(data)
    path = tmp_path / "s.toml"
    path.write_text(HEAD.format(domain=HOSPITAL) + '[[sensor]]\ntrace = "t.st"\n')
    assert main(["plan", str(path)]) == 2
    assert capsys.readouterr().err == f"{trace}:{line}\n"


#: a domain whose sensor declares no values: those its operators use are the known ones
UNDECLARED = (
    "(Domain U)\n(Sensor Loc)\n(ContextVariable C)\n(Actuator R)\n"
    "(SimpleOperator (Head C::x) (RequiredState req1 Loc::Bedroom)\n"
    "  (Constraint During(Head,req1)))\n"
    "(SocialNorm N (Context C::x) (Forbidden R::a))\n"
)


@pytest.mark.parametrize(
    ("readings", "err"),
    [
        # close to a value the domain uses: a misspelling, which would never justify C::x
        (
            '[[0, "Bedrom"]]',
            "5:13: Bedrom is not a value the domain uses for Loc (Bedroom); did you mean "
            "'Bedroom'? (to name a new one, declare Loc's values with (Values ...))",
        ),
        # a value of its own (the sensor may report what no operator uses): a warning
        (
            '[[0, "Away"]]',
            "5:13: warning: Away is not a value domain U uses for Loc (Bedroom), so it "
            "justifies nothing",
        ),
    ],
)
def test_a_misspelt_reading_of_a_sensor_without_declared_values(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], readings: str, err: str
) -> None:
    (tmp_path / "u.ddl").write_text(UNDECLARED)
    path = tmp_path / "u.toml"
    path.write_text(
        f'domain = "u.ddl"\nhorizon = 60000\n[[sensor]]\nname = "Loc"\nreadings = {readings}\n'
    )
    code = main(["plan", str(path), "--at", "10"])
    assert (code, capsys.readouterr().err) == (0 if "warning" in err else 2, f"{path}:{err}\n")


def test_readings_out_of_order_are_warned_at_their_places(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        HEAD.format(domain=HOSPITAL)
        + '[[sensor]]\nname = "ChildLocation"\n'
        + 'readings = [[20000, "Corridor"], [0, "Bedroom"], [45000, "School"]]\n'
    )
    assert main(["plan", str(path), "--at", "1000"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"{path}:5:34: warning: the reading of ChildLocation at 0 ms comes after the reading at "
        "20000 ms (line 5, column 13) in the file; readings are sorted by time"
    ]


def test_a_folder_or_a_missing_file_named_on_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["check", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        f"smtplan: cannot read domain file {tmp_path}: it is a folder, not a file\n"
    )
    assert main(["plan", str(tmp_path / "none.toml")]) == 2
    assert capsys.readouterr().err == f"smtplan: no such file: {tmp_path / 'none.toml'}\n"


def test_a_file_without_permission(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "s.toml"
    path.write_text(HEAD.format(domain=tmp_path / "locked.ddl"))
    (tmp_path / "locked.ddl").write_text("(Domain D)\n")
    real = Path.read_bytes

    def refuse(self: Path) -> bytes:
        # chmod does not stop root: the system's refusal is what the reader must report
        if self.name == "locked.ddl":
            raise PermissionError(errno.EACCES, "Permission denied", str(self))
        return real(self)

    monkeypatch.setattr(Path, "read_bytes", refuse)
    assert main(["plan", str(path)]) == 2
    assert capsys.readouterr().err == (
        f"{path}:1:1: cannot read domain file {tmp_path / 'locked.ddl'}: permission denied\n"
    )


def test_a_world_file_name_too_long_is_placed_in_the_scenario(tmp_path: Path) -> None:
    where = SourcePos("s.toml", 7, 1)
    world = str(tmp_path / ("w" * 300 + ".toml"))
    with pytest.raises(WorldError) as info:
        load_world_config(world, path_pos=where)
    assert str(info.value) == (
        f"s.toml:7:1: cannot read world file {world[:200]!r}... ({len(world)} characters): "
        "the name is too long for the system"
    )
