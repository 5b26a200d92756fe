"""Every module imports on its own, whichever is imported first (no import cycles).

One fresh interpreter imports the libraries the package's modules import at load time, then
forks one child per module of the package, as many at a time as there are cores; each child
starts with no smtplan module loaded and imports only its own, so a module that works only once
another has been imported fails here.  (The forks spare every child the interpreter's start and
the libraries' import.)  Every package and the command line are checked in the fast suite, every
module (about 10 s of imports) in the full one.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

_SCRIPT = """
import gc, importlib, os, sys

# the libraries the package's modules import at load time (argv[1], comma-separated)
for lib in sys.argv[1].split(","):
    importlib.import_module(lib)
assert not [m for m in sys.modules if m == "smtplan" or m.startswith("smtplan.")]
gc.collect()
gc.freeze()  # the children's collections leave the shared libraries' pages alone


def first(name, fd):
    try:
        importlib.import_module(name)
    except Exception as exc:
        os.write(fd, f"{name}: {type(exc).__name__}: {exc}\\n".encode())


running, failed = {}, []
names = list(sys.argv[2:])
while names or running:
    while names and len(running) < max(2, os.cpu_count() or 1):
        name = names.pop(0)
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(r)
            first(name, w)
            os._exit(0)
        os.close(w)
        running[pid] = r
    pid, _ = os.wait()
    r = running.pop(pid)
    with os.fdopen(r, "rb") as f:
        failed.append(f.read().decode())
print("".join(failed).strip())
"""


def _modules(packages_only: bool = False) -> list[str]:
    names = []
    for path in sorted((ROOT / "smtplan").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__main__" or (packages_only and parts[-1] != "__init__"):
            continue
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def _libraries() -> list[str]:
    """The modules outside the package that its modules import at load time."""
    out: set[str] = set()
    for path in (ROOT / "smtplan").rglob("*.py"):
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.Import):
                out.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                out.add(node.module)
    return sorted(m for m in out if m.split(".")[0] not in ("smtplan", "__future__"))


def _failures(names: list[str]) -> str:
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT, ",".join(_libraries()), *names],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=True,
    )
    return out.stdout.strip()


def test_every_package_imports_first() -> None:
    # a package's __init__ is where a cycle through the package shows first (fast; the whole
    # package is checked below)
    names = _modules(packages_only=True)
    assert {"smtplan", "smtplan.app.bench", "smtplan.execution"} <= set(names)
    assert _failures([*names, "smtplan.cli"]) == ""


@pytest.mark.slow
def test_every_module_imports_first() -> None:
    names = _modules()
    assert "smtplan.execution.interfaces" in names and "smtplan.app.bench.driver" in names
    assert _failures(names) == ""


def test_a_module_that_needs_another_imported_first_is_caught(tmp_path: Path) -> None:
    # the check itself: `b` works only after `a.sub` has been imported by someone else
    pkg = tmp_path / "smtplan_probe"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "sub.py").write_text("VALUE = 1\n")
    (pkg / "b.py").write_text("import smtplan_probe\nX = smtplan_probe.sub.VALUE\n")
    script = _SCRIPT.replace('"smtplan', '"smtplan_probe')
    out = subprocess.run(
        [sys.executable, "-c", script, "json", "smtplan_probe.sub", "smtplan_probe.b"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=True,
    )
    assert out.stdout.strip() == (
        "smtplan_probe.b: AttributeError: module 'smtplan_probe' has no attribute 'sub'"
    )
