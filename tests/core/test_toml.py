"""The one positioned TOML reader: every value check, good and bad, with its message and place."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from smtplan.core.errors import ScenarioError, SmtPlanError, SourcePos, WorldError
from smtplan.core.toml import TomlReader, TomlSource, TomlTable, load_toml

DOC = """\
top = 1

[t]
n = 5
inline = {k = 3, other = "x"}

[[arr]]
x = 1

[[arr]]
x = "two"
"""


def reader(tmp_path: Path, text: str = DOC, top: str = "the file") -> TomlReader:
    path = tmp_path / "f.toml"
    path.write_text(text, encoding="utf-8")
    return TomlReader(load_toml(path, ScenarioError), ScenarioError, top=top)


def table_with(tmp_path: Path, value: str) -> TomlTable:
    """The table ``[t]`` of a file whose key ``key`` (line 2, column 1) holds ``value``."""
    return reader(tmp_path, f"[t]\nkey = {value}\n").root.table("t")


# (method, keyword arguments, the value as written, what it reads as)
GOOD = [
    ("integer", {}, "0", 0),
    ("integer", {"minimum": 1}, "60000", 60000),
    ("number", {}, "-2", -2.0),
    ("number", {"positive": True}, "0.25", 0.25),
    ("number", {"unit_interval": True}, "1", 1.0),
    ("string", {}, '""', ""),
    ("string", {"nonempty": True}, "'Bedroom'", "Bedroom"),
    ("boolean", {}, "false", False),
    ("choice", {"choices": ("hard", "soft")}, '"soft"', "soft"),
    ("point", {}, "[1, 2.5]", (1.0, 2.5)),
    ("points", {}, "[[0, 0], [1, 0]]", ((0.0, 0.0), (1.0, 0.0))),
    ("points", {}, "[]", ()),
    ("ms_range", {}, "[0, 0]", (0, 0)),
    ("ms_range", {}, "[10, 20]", (10, 20)),
    ("array", {}, '[1, "a"]', [1, "a"]),
    ("strings", {}, '["a", "b"]', ("a", "b")),
]

# (method, keyword arguments, the value as written, the message at 2:1)
BAD = [
    ("integer", {}, '"5"', "'t.key' must be an integer, got '5'"),
    ("integer", {"unit": "ms"}, "1.5", "'t.key' must be an integer (ms), got 1.5"),
    ("integer", {"unit": "ms"}, "true", "'t.key' must be an integer (ms), got true"),
    ("integer", {}, "-1", "'t.key' must be at least 0, got -1"),
    ("integer", {"minimum": 1}, "0", "'t.key' must be at least 1, got 0"),
    ("number", {}, '"x"', "'t.key' must be a number, got 'x'"),
    ("number", {}, "true", "'t.key' must be a number, got true"),
    ("number", {}, "nan", "'t.key' must be finite, got nan"),
    ("number", {}, "-inf", "'t.key' must be finite, got -inf"),
    ("number", {"positive": True}, "0", "'t.key' must be positive, got 0"),
    ("number", {"unit_interval": True}, "1.5", "'t.key' must be between 0 and 1, got 1.5"),
    ("number", {"unit_interval": True}, "-0.1", "'t.key' must be between 0 and 1, got -0.1"),
    ("string", {}, "3", "'t.key' must be a string, got 3"),
    ("string", {"nonempty": True}, "''", "'t.key' must be a non-empty string, got ''"),
    ("string", {}, '["a\\nb"]', "'t.key' must be a string, got ['a\\nb']"),
    ("boolean", {}, "1", "'t.key' must be true or false, got 1"),
    ("boolean", {}, '"yes"', "'t.key' must be true or false, got 'yes'"),
    (
        "choice",
        {"choices": ("hard", "soft")},
        '"sfot"',
        "'t.key' must be one of hard, soft, got 'sfot'; did you mean 'soft'?",
    ),
    ("choice", {"choices": ("hard", "soft")}, "2", "'t.key' must be one of hard, soft, got 2"),
    ("point", {}, "[1]", "'t.key' must be a point [x, y], got [1]"),
    ("point", {}, "[1, 2, 3]", "'t.key' must be a point [x, y], got [1, 2, 3]"),
    ("point", {}, '[1, "a"]', "'t.key' must be a point [x, y], got [1, 'a']"),
    ("point", {}, "[1, inf]", "'t.key' must be a point [x, y], got [1, inf]"),
    ("point", {}, "{x = 1}", "'t.key' must be a point [x, y], got {x = 1}"),
    ("points", {}, "[1, 2]", "'t.key' must be a list of points [x, y], got [1, 2]"),
    ("points", {}, "[[1, 2], [3]]", "'t.key' must be a list of points [x, y], got [[1, 2], [3]]"),
    ("ms_range", {}, "[5, 1]", "'t.key' must be [lo, hi] in ms with 0 <= lo <= hi, got [5, 1]"),
    ("ms_range", {}, "[-1, 1]", "'t.key' must be [lo, hi] in ms with 0 <= lo <= hi, got [-1, 1]"),
    ("ms_range", {}, "[1.0, 2]", "'t.key' must be [lo, hi] in ms with 0 <= lo <= hi, got [1.0, 2]"),
    ("ms_range", {}, "7", "'t.key' must be [lo, hi] in ms with 0 <= lo <= hi, got 7"),
    ("array", {}, "5", "'t.key' must be a list, got 5"),
    ("strings", {}, '"a"', "'t.key' must be a list of strings, got 'a'"),
    ("strings", {}, '["a", 1]', "'t.key' must be a list of strings, got ['a', 1]"),
    ("table", {}, "3", "'t.key' must be a table, got 3"),
    ("tables", {}, "[1]", "'t.key' must be an array of tables ([[t.key]]), got [1]"),
    ("tables", {}, "{a = 1}", "'t.key' must be an array of tables ([[t.key]]), got {a = 1}"),
]


@pytest.mark.parametrize(("method", "kwargs", "text", "expected"), GOOD)
def test_good_values(
    tmp_path: Path, method: str, kwargs: dict[str, Any], text: str, expected: object
) -> None:
    got = getattr(table_with(tmp_path, text), method)("key", **kwargs)
    assert got == expected
    assert type(got) is type(expected)


@pytest.mark.parametrize(("method", "kwargs", "text", "message"), BAD)
def test_bad_values_are_placed_at_their_key(
    tmp_path: Path, method: str, kwargs: dict[str, Any], text: str, message: str
) -> None:
    t = table_with(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        getattr(t, method)("key", **kwargs)
    assert str(info.value) == f"{tmp_path / 'f.toml'}:2:1: {message}"


@pytest.mark.parametrize(
    ("method", "default"),
    [
        ("integer", 7),
        ("number", 0.5),
        ("string", "x"),
        ("boolean", True),
        ("array", [1]),
        ("strings", ("a",)),
    ],
)
def test_an_absent_key_gives_its_default(tmp_path: Path, method: str, default: object) -> None:
    t = reader(tmp_path).root.table("t")
    assert getattr(t, method)("absent", default) == default


def test_a_choice_has_a_default(tmp_path: Path) -> None:
    t = reader(tmp_path).root.table("t")
    assert t.choice("absent", ("a", "b"), "b") == "b"


def test_a_default_is_not_checked_but_a_given_value_is(tmp_path: Path) -> None:
    t = reader(tmp_path).root.table("t")
    assert t.integer("absent", -5) == -5  # the caller's default is the caller's business
    with pytest.raises(ScenarioError, match=r"'t\.n' must be at least 6, got 5"):
        t.integer("n", 100, minimum=6)


@pytest.mark.parametrize(
    "method", ["integer", "number", "string", "boolean", "point", "points", "ms_range", "array"]
)
def test_a_missing_key_is_placed_at_its_table(tmp_path: Path, method: str) -> None:
    t = reader(tmp_path).root.table("t")
    with pytest.raises(ScenarioError) as info:
        getattr(t, method)("absent")
    assert str(info.value) == f"{tmp_path / 'f.toml'}:3:1: missing key 'absent' in [t]"


def test_a_missing_key_of_an_array_entry_and_of_the_top(tmp_path: Path) -> None:
    r = reader(tmp_path, top="the scenario")
    second = r.root.tables("arr")[1]
    with pytest.raises(ScenarioError) as info:
        second.require("y")
    assert str(info.value) == f"{tmp_path / 'f.toml'}:10:1: missing key 'y' in [[arr]]"
    with pytest.raises(ScenarioError) as info:
        r.root.require("domain")
    assert str(info.value) == f"{tmp_path / 'f.toml'}:1:1: missing key 'domain' in the scenario"


def test_absent_tables_are_empty_and_placed_where_they_would_be(tmp_path: Path) -> None:
    root = reader(tmp_path).root
    assert len(root.table("nowhere")) == 0 and root.tables("nowhere") == []
    assert root.table("nowhere").path == ("nowhere",)


def test_entries_of_an_array_of_tables_know_their_place(tmp_path: Path) -> None:
    first, second = reader(tmp_path).root.tables("arr")
    assert (first.path, second.path) == (("arr", 0), ("arr", 1))
    assert first.integer("x") == 1
    assert first.pos() == SourcePos(str(tmp_path / "f.toml"), 7, 1)
    assert second.pos("x") == SourcePos(str(tmp_path / "f.toml"), 11, 1)
    with pytest.raises(ScenarioError) as info:
        second.integer("x")
    assert str(info.value) == f"{tmp_path / 'f.toml'}:11:1: 'arr.x' must be an integer, got 'two'"


def test_keys_of_an_inline_table_are_placed_at_their_column(tmp_path: Path) -> None:
    inline = reader(tmp_path).root.table("t").table("inline")
    assert inline.path == ("t", "inline")
    assert inline.pos("k") == SourcePos(str(tmp_path / "f.toml"), 5, 11)
    assert inline.pos("other") == SourcePos(str(tmp_path / "f.toml"), 5, 18)
    with pytest.raises(ScenarioError) as info:
        inline.string("k")
    assert str(info.value) == f"{tmp_path / 'f.toml'}:5:11: 't.inline.k' must be a string, got 3"


@pytest.mark.parametrize(
    ("allowed", "where", "message"),
    [
        (
            ("n", "inlines"),
            None,
            "unknown key 'inline' in [t]; did you mean 'inlines'? (known: inlines, n)",
        ),
        (("zebra", "n"), None, "unknown key 'inline' in [t] (known: n, zebra)"),
        (("n",), "the test table", "unknown key 'inline' in the test table (known: n)"),
    ],
)
def test_unknown_keys(tmp_path: Path, allowed: tuple[str, ...], where: str | None, message: str):
    t = reader(tmp_path).root.table("t")
    with pytest.raises(ScenarioError) as info:
        t.keys(allowed, where=where)
    assert str(info.value) == f"{tmp_path / 'f.toml'}:5:1: {message}"


def test_known_keys_pass(tmp_path: Path) -> None:
    reader(tmp_path).root.table("t").keys(("n", "inline"))
    reader(tmp_path).root.keys(("top", "t", "arr"))


def test_names_in_messages() -> None:
    r = TomlReader(TomlSource("x.toml", "", {}), ScenarioError, top="the world file")
    assert r.key_name(["executor", "fault", 2, "kind"]) == "'executor.fault.kind'"
    assert r.table_name([]) == "the world file"
    assert r.table_name(["planner"]) == "[planner]"
    assert r.table_name(["norms", "schedule", 0]) == "[[norms.schedule]]"


def test_the_error_class_is_the_callers(tmp_path: Path) -> None:
    path = tmp_path / "w.toml"
    path.write_text("[robot]\nspeed = -1\n")
    r = TomlReader(load_toml(path, WorldError), WorldError)
    with pytest.raises(WorldError):
        r.root.table("robot").number("speed", positive=True)


def test_values_given_in_code_have_no_position() -> None:
    r = TomlReader(TomlSource("overrides", None, {"sim": {"seed": "x"}}), ScenarioError)
    t = r.root.table("sim")
    assert t.pos("seed") is None
    with pytest.raises(ScenarioError) as info:
        t.integer("seed")
    assert str(info.value) == "'sim.seed' must be an integer, got 'x'"
    assert info.value.pos is None


# --- the source -----------------------------------------------------------------------------


def test_load_toml_reports_a_missing_file_and_bad_text(tmp_path: Path) -> None:
    with pytest.raises(SmtPlanError, match=r"^no such file: .*nowhere\.toml$"):
        load_toml(tmp_path / "nowhere.toml", SmtPlanError)
    bad = tmp_path / "bad.toml"
    bad.write_text("a = 1\nb = = 2\n")
    with pytest.raises(SmtPlanError) as info:
        load_toml(bad, SmtPlanError)
    assert str(info.value).startswith(f"{bad}:2:5: invalid TOML")
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"a = '\xe9'\n")
    with pytest.raises(SmtPlanError) as info:
        load_toml(latin, SmtPlanError)
    assert str(info.value) == (
        f"{latin}:1:6: not UTF-8 text: byte 0xe9 is not followed by the bytes of its character"
    )


def test_locate_falls_back_to_the_enclosing_table_then_the_top(tmp_path: Path) -> None:
    path = tmp_path / "f.toml"
    path.write_text(DOC)
    src = load_toml(path, SmtPlanError)
    name = str(path)
    assert src.locate(["top"]) == SourcePos(name, 1, 1)
    assert src.locate(["t", "n"]) == SourcePos(name, 4, 1)
    assert src.locate(["t", "absent"]) == SourcePos(name, 1, 1)
    assert src.locate(["arr", 1]) == SourcePos(name, 10, 1)


# --- positions counted as tomllib counts them, entries of arrays, syntax errors ----------------


def src_of(tmp_path: Path, text: str) -> TomlSource:
    path = tmp_path / "f.toml"
    path.write_text(text, encoding="utf-8")
    return load_toml(path, SmtPlanError)


@pytest.mark.parametrize(
    ("text", "path", "where"),
    [
        # U+2028, U+0085 and U+2029 are no line ends for tomllib (str.splitlines says they are)
        ("# a\u2028b\nk = 1\n", ["k"], (2, 1)),
        ("s = 'x\x85\u2029'\nk = 1\n", ["k"], (2, 1)),
        ("k = 1\r\nj = 2\r\n", ["j"], (2, 1)),
        # a header or a key inside a multi-line string is neither
        ('d = """\n[t]\nk = 0\n"""\n[t]\nk = 1\n', ["t", "k"], (6, 1)),
        # entries of arrays, nested arrays and inline tables
        ('r = [[0, "a"], [5, "b"],\n     [9, "c"]]\n', ["r", 2], (2, 6)),
        ('r = [[0, "a"], [5, "b"]]\n', ["r", 1, 1], (1, 20)),
        ('r = [{at = 0, valu = "x"}]\n', ["r", 0, "valu"], (1, 15)),
        ('r = [1, [2, 3], "x,y", 4]\n', ["r", 3], (1, 24)),
        # a quoted key with an escape
        ('"a\\nb" = 1\n', ["a\nb"], (1, 1)),
    ],
)
def test_locate(tmp_path: Path, text: str, path: list[str | int], where: tuple[int, int]) -> None:
    pos = src_of(tmp_path, text).locate(path)
    assert (pos.line, pos.col) == where


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "a = [1, 2\nb = 3\n",
            "1:5: invalid TOML: unclosed array: expected ',' or ']' at line 2, column 1",
        ),
        (
            "a = [1 2]\n",
            "1:5: invalid TOML: unclosed array: expected ',' or ']' at line 1, column 8",
        ),
        (
            "a = [[1], [2\n",
            "1:11: invalid TOML: unclosed array: expected ',' or ']' at the end of the file",
        ),
        (
            "[s]\nx = [\n  1,\n",
            "2:5: invalid TOML: unclosed array: expected ',' or ']' at the end of the file",
        ),
        (
            "a = {x = 1\n",
            "1:5: invalid TOML: unclosed inline table: expected ',' or '}' at line 1, column 11",
        ),
        ('a = "abc\nb = 1\n', '1:5: invalid TOML: unterminated string: no closing " on its line'),
        (
            "a = 'abc\n",
            "1:5: invalid TOML: unterminated string: no closing ' before the end of the file",
        ),
        (
            'a = """x\n',
            '1:5: invalid TOML: unterminated string: no closing """ before the end of the file',
        ),
        ("a =", "1:3: invalid TOML: Invalid value at the end of the file"),
        ("a =\n", "1:4: invalid TOML: Invalid value"),
        ("a = 1\nb = = 2\n", "2:5: invalid TOML: Invalid value"),
        ("[a\nb = 1\n", "1:3: invalid TOML: Expected ']' at the end of a table declaration"),
        (
            "x = " + "[" * 65 + "]" * 65 + "\n",
            "1:69: invalid TOML: arrays and inline tables nested deeper than 64 levels",
        ),
        ("x = " + "[" * 64 + "]" * 64 + "\ny = '[[['\n", None),
        (
            "x = 1\ny = " + "9" * 4301 + "\n",
            "2:5: a 4301-digit number is out of range "
            "(numbers are at most 1000000000000000 in magnitude)",
        ),
        ("x = 0x" + "f" * 5000 + "\n", None),
        # a key or a table given twice: at the key or header that repeats, not after it
        ("a = 1\nb = 2\na = [1,\n 2]\n", "3:1: invalid TOML: 'a' is given a value twice"),
        ("x = 1 # c\n  x = [ # [\n 1]\n", "2:3: invalid TOML: 'x' is given a value twice"),
        (
            '"q r" = 1\n"q r" = 2\n',
            "2:1: invalid TOML: 'q r' is given a value twice",
        ),
        (
            "a = 1\na.b = 2\n",
            "2:1: invalid TOML: cannot set a.b: it, or a key it is under, already has a value",
        ),
        ("[sim]\nx = 1\n[sim]\n", "3:1: invalid TOML: table sim is declared twice"),
        ("[[s]]\n[s]\n", "2:1: invalid TOML: table s is declared twice"),
        (
            "[t]\na = {x = 1}\na.y = 2\n",
            "3:1: invalid TOML: t.a is complete as written (an inline table or an array): a "
            "key cannot be added to it",
        ),
        (
            'y = [1, [2]]\nx = { a = [1, 2], "a" = 3 }\n',
            "2:19: invalid TOML: a is complete as written (an inline table or an array): a key "
            "cannot be added to it",
        ),
        ("x = {a = 1, a = 2}\n", "1:13: invalid TOML: key a is given twice in an inline table"),
        (
            "x = {a = 1, b = {c = 1,\tc = 2}}\n",
            "1:25: invalid TOML: key c is given twice in an inline table",
        ),
    ],
)
def test_syntax_errors_are_placed_where_the_problem_starts(
    tmp_path: Path, text: str, message: str | None
) -> None:
    path = tmp_path / "f.toml"
    path.write_text(text, encoding="utf-8")
    if message is None:
        load_toml(path, SmtPlanError)
        return
    with pytest.raises(SmtPlanError) as info:
        load_toml(path, SmtPlanError)
    assert str(info.value) == f"{path}:{message}"


def test_a_key_with_a_line_break_is_echoed_on_one_line(tmp_path: Path) -> None:
    t = reader(tmp_path, '[t]\n"a\\nb" = 1\n').root.table("t")
    with pytest.raises(ScenarioError) as info:
        t.keys(("x",))
    assert str(info.value) == f"{tmp_path / 'f.toml'}:2:1: unknown key 'a\\nb' in [t] (known: x)"


@pytest.mark.parametrize(
    ("method", "value", "message"),
    [
        (
            "integer",
            "10000000000000001",
            "'t.key' must be at most 1000000000000000 in magnitude, got 10000000000000001",
        ),
        (
            "integer",
            "9" * 400,
            "'t.key' must be at most 1000000000000000 in magnitude, got a 400-digit integer",
        ),
        (
            "number",
            "9" * 400,
            "'t.key' must be at most 1000000000000000 in magnitude, got a 400-digit integer",
        ),
        ("number", "1e300", "'t.key' must be at most 1000000000000000 in magnitude, got 1e+300"),
        (
            "ms_range",
            "[0, " + "9" * 30 + "]",
            "'t.key' must be [lo, hi] in ms with 0 <= lo <= hi, got [0, a 30-digit integer]",
        ),
        ("point", "[0, 1e300]", "'t.key' must be a point [x, y], got [0, 1e+300]"),
    ],
)
def test_numbers_out_of_range(tmp_path: Path, method: str, value: str, message: str) -> None:
    t = table_with(tmp_path, value)
    with pytest.raises(ScenarioError) as info:
        getattr(t, method)("key")
    assert str(info.value) == f"{tmp_path / 'f.toml'}:2:1: {message}"
