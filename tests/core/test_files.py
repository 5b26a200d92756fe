"""Reading input files: every refusal of the system, and text that is not UTF-8, one line."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

from smtplan.core.errors import ScenarioError, SourcePos, TraceError
from smtplan.core.files import decode, path_text, read_text

AT = SourcePos("s.toml", 4, 1)


def test_a_file_is_read(tmp_path: Path) -> None:
    (tmp_path / "a.st").write_text("(Sensor S)\n", encoding="utf-8")
    assert read_text(tmp_path / "a.st", TraceError) == "(Sensor S)\n"


def test_refusals_are_placed_where_the_path_is_written(tmp_path: Path) -> None:
    cases = [
        (tmp_path / "none.st", f"no such trace file: {tmp_path / 'none.st'}"),
        (tmp_path, f"cannot read trace file {tmp_path}: it is a folder, not a file"),
        (
            tmp_path / "a.st" / "b.st",
            f"no such trace file: {tmp_path / 'a.st' / 'b.st'} "
            "(a part of the path is not a folder)",
        ),
    ]
    (tmp_path / "a.st").write_text("")
    for path, message in cases:
        with pytest.raises(ScenarioError) as info:
            read_text(path, TraceError, what="trace file", pos=AT, refused=ScenarioError)
        assert str(info.value) == f"s.toml:4:1: {message}"


def test_a_name_too_long_and_a_nul_in_the_name(tmp_path: Path) -> None:
    with pytest.raises(TraceError) as info:
        read_text("x" * 300, TraceError, pos=AT, shown="x" * 300)
    assert str(info.value) == (
        f"s.toml:4:1: cannot read file {'x' * 200!r}... (300 characters): the name is too long "
        "for the system"
    )
    with pytest.raises(TraceError) as info:
        read_text("a\x00b", TraceError, pos=AT)
    assert (
        str(info.value) == "s.toml:4:1: cannot read file 'a\\x00b': the name holds a NUL character"
    )


def test_a_pipe_is_not_read(tmp_path: Path) -> None:
    # reading a FIFO would block forever
    fifo = tmp_path / "pipe.st"
    os.mkfifo(fifo)
    with pytest.raises(TraceError) as info:
        read_text(fifo, TraceError, what="trace file", pos=AT)
    assert str(info.value) == f"s.toml:4:1: cannot read trace file {fifo}: it is not a regular file"


def test_permission_denied(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "locked.st"
    path.write_text("")

    def refuse(self: Path) -> bytes:
        raise PermissionError(errno.EACCES, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", refuse)
    with pytest.raises(TraceError) as info:
        read_text(path, TraceError, what="trace file")
    assert str(info.value) == f"cannot read trace file {path}: permission denied"


@pytest.mark.parametrize(
    ("data", "where", "why"),
    [
        (b"\x80", "1:1", "byte 0x80 cannot start a character"),
        (b"ab\ncd\xffe", "2:3", "byte 0xff cannot start a character"),
        (b"caf\xe9 x", "1:4", "byte 0xe9 is not followed by the bytes of its character"),
        (b"\xc3", "1:1", "byte 0xc3 starts a character that the file cuts off"),
        # columns count characters, lines only "\n" (a U+2028 before is one character)
        ("é\u2028x".encode() + b"\xff", "1:4", "byte 0xff cannot start a character"),
        (b"a\r\nb\x80", "2:2", "byte 0x80 cannot start a character"),
    ],
)
def test_not_utf8_is_placed_at_the_first_bad_byte(data: bytes, where: str, why: str) -> None:
    with pytest.raises(TraceError) as info:
        decode(data, "t.st", TraceError)
    assert str(info.value) == f"t.st:{where}: not UTF-8 text: {why}"


def test_path_text() -> None:
    assert path_text("a/b.st") == "a/b.st"
    assert path_text("a\nb") == "'a\\nb'"
    assert path_text("p" * 201) == f"{'p' * 200!r}... (201 characters)"
