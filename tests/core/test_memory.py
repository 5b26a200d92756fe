"""The C heap's thresholds: which environments fix them, and a planning process setting them
once where they grow to."""

from __future__ import annotations

import pytest

from smtplan.core import memory


@pytest.mark.parametrize(
    ("environ", "fixed"),
    [
        ({}, False),
        ({"PATH": "/usr/bin", "OMP_NUM_THREADS": "1"}, False),
        ({"MALLOC_TRIM_THRESHOLD_": "65536"}, True),  # as Dask starts its workers
        ({"MALLOC_MMAP_THRESHOLD_": "131072"}, True),
        ({"MALLOC_TOP_PAD_": "0"}, True),
        ({"MALLOC_MMAP_MAX_": "0"}, True),
        ({"GLIBC_TUNABLES": "glibc.malloc.tcache_count=0"}, False),
        ({"GLIBC_TUNABLES": "glibc.malloc.tcache_count=0:glibc.malloc.trim_threshold=1"}, True),
    ],
)
def test_which_environments_fix_the_malloc_thresholds(environ: dict[str, str], fixed: bool) -> None:
    assert memory.fixed_malloc_thresholds(environ) is fixed


def test_a_planning_process_keeps_freed_memory_unless_told_otherwise(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import platform

    glibc = platform.libc_ver()[0] == "glibc"
    for name in (*memory.FIXING_VARIABLES, "GLIBC_TUNABLES"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(memory, "_kept", False)
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.malloc.mmap_threshold=65536")
    assert memory.keep_freed_memory() is False  # the environment's choice is kept
    monkeypatch.delenv("GLIBC_TUNABLES")
    assert memory.keep_freed_memory() is glibc
    assert memory.keep_freed_memory() is False  # once per process


#: a fresh process that solves one problem and prints whether the thresholds were set
_SOLVE_ONCE = """
from smtplan.core import memory
from smtplan.encode.smt import SmtProblem
from smtplan.encode.terms import IntVar, le
assert not memory._kept
p = SmtProblem()
p.add(le(3, IntVar("y")))
assert p.solve().sat
print(memory._kept)
"""


def test_the_first_solve_of_a_process_sets_the_thresholds() -> None:
    import os
    import subprocess
    import sys

    env = {
        k: v for k, v in os.environ.items() if k not in (*memory.FIXING_VARIABLES, "GLIBC_TUNABLES")
    }
    done = subprocess.run(
        [sys.executable, "-c", _SOLVE_ONCE], capture_output=True, text=True, env=env, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"
