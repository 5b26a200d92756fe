"""The results of a study's runs, cached by a hash of each run's inputs.

A run's key is the SHA-256 of everything its result depends on: the code of the package (every
file of it, so a changed planner never reuses an old result), the bytes of the base scenario's
files (the scenario, its domain, its traces, its world file), what the study sets for every
run, and the run's own settings.  Each finished run is written at once as ``KEY.json`` in the
cache folder (atomically), so a study that is interrupted resumes where it stopped: the runs
whose key is there are not run again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from smtplan.scenario.model import Scenario

__all__ = ["ResultCache", "code_digest", "inputs_digest", "task_key"]

_PACKAGE = Path(__file__).resolve().parents[2]


@functools.cache
def code_digest() -> str:
    """The hash of every file of the installed package (its code and data)."""
    h = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*")):
        if path.is_file() and path.suffix in (".py", ".toml", ".ddl"):
            h.update(path.relative_to(_PACKAGE).as_posix().encode())
            h.update(b"\0")
            h.update(path.read_bytes())
    return h.hexdigest()


def _files(sc: Scenario) -> Iterable[Path]:
    folder = Path(sc.path).parent
    yield Path(sc.path)
    if sc.domain.source:
        yield Path(sc.domain.source)
    for spec in sc.sensors:
        if spec.trace is not None:
            yield folder / spec.trace
    if sc.sim is not None and sc.sim.world is not None:
        yield Path(sc.sim.world)


def inputs_digest(sc: Scenario) -> str:
    """The hash of the files a scenario was read from (those that exist)."""
    h = hashlib.sha256()
    for path in _files(sc):
        h.update(path.name.encode())
        h.update(b"\0")
        try:
            h.update(path.read_bytes())
        except OSError:
            h.update(b"<unread>")
    return h.hexdigest()


def task_key(shared: dict[str, Any], values: Iterable[tuple[str, Any]]) -> str:
    """The key of one run: ``shared`` (code, inputs, the study's common settings) and the
    run's own settings."""
    text = json.dumps({"shared": shared, "values": list(values)}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


class ResultCache:
    """Finished runs' records in a folder, one ``KEY.json`` each (None: no cache)."""

    def __init__(self, folder: Path | None) -> None:
        self.folder = folder
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)

    def get(self, key: str) -> dict[str, Any] | None:
        if self.folder is None:
            return None
        path = self.folder / f"{key}.json"
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def put(self, key: str, record: dict[str, Any]) -> None:
        if self.folder is None:
            return
        tmp = self.folder / f".{key}.tmp"
        tmp.write_text(json.dumps(record, sort_keys=True) + "\n", encoding="utf-8")
        os.replace(tmp, self.folder / f"{key}.json")

    def clear(self) -> None:
        if self.folder is None:
            return
        for path in self.folder.glob("*.json"):
            path.unlink()
