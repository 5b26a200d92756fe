"""The package's layers: every import points down the pipeline and no module imports itself back.

Every ``import`` statement of every module is read from its source (function-local ones and
those under ``TYPE_CHECKING`` included), so an import that only runs on some path still counts.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "smtplan"

#: bottom to top: a module may import its own layer's modules and those of the layers below
LAYERS = (
    "smtplan.core",
    "smtplan.ddl",
    "smtplan.scenario",
    "smtplan.temporal",
    "smtplan.encode",
    "smtplan.planning",
    "smtplan.execution",
    "smtplan.sim",
    "smtplan.viz",
    "smtplan.app",
    "smtplan.ros",
    "smtplan.api",
)
#: modules above every layer: the package itself (whose names are loaded lazily), the
#: command line and its entry point
TOP = {"smtplan", "smtplan.__main__", "smtplan.cli"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _resolve(name: str) -> str | None:
    """The smtplan module that importing ``name`` loads (None: not ours)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _package_of(module: str, path: Path) -> str:
    return module if path.name == "__init__.py" else module.rpartition(".")[0]


def imports(module: str) -> set[str]:
    """The smtplan modules that ``module`` imports anywhere in its source."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = _package_of(module, path).split(".")
                pkg = pkg[: len(pkg) - node.level + 1]
                base = ".".join([*pkg, base] if base else pkg)
            # `from pkg import sub` loads pkg.sub when sub is a module
            names = [
                f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names
            ]
        else:
            continue
        for name in names:
            target = _resolve(name) if name.startswith("smtplan") else None
            if target is not None and target != module:
                out.add(target)
    return out


def layer(module: str) -> int:
    if module in TOP:
        return len(LAYERS)
    for i, prefix in enumerate(LAYERS):
        if module == prefix or module.startswith(prefix + "."):
            return i
    raise AssertionError(f"{module} is in no layer: add its package to LAYERS")


def test_every_module_is_in_a_layer() -> None:
    for module in MODULES:
        layer(module)


def test_no_import_points_up_the_pipeline() -> None:
    upward = []
    for module in MODULES:
        for target in sorted(imports(module)):
            if layer(target) > layer(module):
                upward.append(f"{module} imports {target} ({LAYERS[layer(target)]} is above)")
    assert upward == []


def test_the_package_root_imports_nothing_at_load_time() -> None:
    # importing any module runs smtplan/__init__.py first: an import there at module level
    # would make every module import (through the root) the modules the root needs
    tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
    eager = [
        node.lineno
        for node in tree.body
        if isinstance(node, ast.Import | ast.ImportFrom)
        and any(a.name.startswith("smtplan") for a in node.names)
        | ((getattr(node, "module", None) or "").startswith("smtplan"))
    ]
    assert eager == []


def _cycles() -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's algorithm)."""
    graph = {m: sorted(imports(m)) for m in MODULES}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for m in graph:
        if m not in index:
            visit(m)
    return out


def test_no_module_imports_another_that_imports_it_back() -> None:
    assert _cycles() == []


@pytest.mark.parametrize(
    ("module", "expected"),
    [
        ("smtplan.core.refs", set()),
        ("smtplan.temporal.stn", {"smtplan.core.errors", "smtplan.core.relations"}),
    ],
)
def test_the_import_reader_sees_what_a_module_imports(module: str, expected: set[str]) -> None:
    assert imports(module) == expected
