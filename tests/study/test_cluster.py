"""Studies on Dask: a LocalCluster and a real ``dask scheduler`` with two ``dask worker``
processes on loopback give the same files as a serial run; a study killed halfway resumes
without redoing its finished runs.  (Whole studies: slow.)"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import smtplan
from smtplan.app.study import read_study, run_study
from smtplan.app.study.pools import QUIET_CLUSTER, local_cluster
from tests.study import office

pytestmark = pytest.mark.slow

DETERMINISTIC = ("runs.csv", "summary.csv", "tests.csv", "table.md")
ROOT = Path(__file__).resolve().parents[2]


def _distributed() -> None:
    pytest.importorskip(
        "distributed",
        reason="dask[distributed] is not installed (pip install -e '.[cluster]'): the cluster "
        "tests need it",
    )


#: the office study with two seeds (12 runs): enough to spread over two workers
SMALL = office.STUDY.replace("seed = [1, 2, 3, 4, 5]", "seed = [1, 2]")


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("cluster")
    study = read_study(office.write(folder, SMALL))
    run_study(study, folder / "serial", pool="serial", figures=False)
    return folder


def _same(a: Path, b: Path) -> None:
    for name in DETERMINISTIC:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_a_local_cluster_writes_the_same_files(folder: Path) -> None:
    _distributed()
    result = smtplan.study(folder / "study.toml", out=folder / "local", pool="dask", workers=2)
    assert (result.ran, result.workers, result.pool) == (12, 2, "dask")
    _same(folder / "serial", folder / "local")


def _worker_settings() -> dict[str, object]:
    """The settings a worker of the local cluster runs with (called on the worker)."""
    import dask

    return {k: dask.config.get(k) for k in QUIET_CLUSTER}


def test_the_local_cluster_runs_its_workers_quiet() -> None:
    _distributed()
    from distributed import Client

    with local_cluster(1) as c, Client(c) as client:
        settings = list(client.run(_worker_settings).values())
    assert settings == [QUIET_CLUSTER]


def _wait(predicate, timeout: float, what: str) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A ``dask scheduler`` and two ``dask worker`` processes on loopback; its address."""
    _distributed()
    tmp_path = tmp_path_factory.mktemp("dask")
    dask = Path(sys.executable).parent / "dask"
    if not dask.exists():
        pytest.skip(f"no dask command next to {sys.executable}")
    info = tmp_path / "scheduler.json"
    common = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "cwd": tmp_path}
    procs = [
        subprocess.Popen(
            [
                str(dask),
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(info),
            ],
            **common,  # type: ignore[arg-type]
        )
    ]
    try:
        _wait(info.exists, 60, "the scheduler")
        for i in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        str(dask),
                        "worker",
                        "--scheduler-file",
                        str(info),
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--no-dashboard",
                        "--name",
                        f"w{i}",
                        "--local-directory",
                        str(tmp_path / f"w{i}"),
                    ],
                    **common,  # type: ignore[arg-type]
                )
            )
        address = json.loads(info.read_text())["address"]
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_the_command_runs_on_a_real_scheduler_with_two_workers(folder: Path, cluster: str) -> None:
    assert cluster.startswith("tcp://127.0.0.1:")
    out = folder / "remote"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "smtplan",
            "study",
            str(folder / "study.toml"),
            "--out",
            str(out),
            "--scheduler",
            cluster,
            "--quiet",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1].endswith(f"on dask, 2 workers; results in {out}")
    _same(folder / "serial", out)


_SCRIPT = """import smtplan
study = smtplan.load_study({study!r})
{guard}
    print(smtplan.study(study, out={out!r}, workers=2, progress=None).line())
"""


@pytest.mark.parametrize("guarded", [True, False])
def test_a_script_runs_its_study_on_local_workers_under_the_main_guard(
    folder: Path, guarded: bool
) -> None:
    # each local worker starts by importing the script: without the guard it must say so,
    # in the worker and in the script, rather than start clusters of its own
    _distributed()
    out = folder / f"script-{guarded}"
    script = folder / f"script_{guarded}.py"
    guard = 'if __name__ == "__main__":' if guarded else "if True:"
    script.write_text(_SCRIPT.format(study=str(folder / "study.toml"), out=str(out), guard=guard))
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, cwd=ROOT, timeout=300
    )
    if guarded:
        assert done.returncode == 0, done.stderr
        assert done.stdout.splitlines()[-1].endswith(f"on dask, 2 workers; results in {out}")
        _same(folder / "serial", out)
    else:
        assert done.returncode == 1
        last = done.stderr.splitlines()[-1]
        assert last.startswith("smtplan.core.errors.SmtPlanError: the local Dask workers did")
        assert last.endswith(
            'must call it under `if __name__ == "__main__":` (each worker starts by importing '
            "the script), or use pool='processes'"
        )
        assert not (out / "runs.csv").exists()


def test_an_unreachable_scheduler_is_one_line(folder: Path) -> None:
    _distributed()
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "smtplan",
            "study",
            str(folder / "study.toml"),
            "--out",
            str(folder / "nowhere"),
            "--scheduler",
            "tcp://127.0.0.1:9",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert done.returncode == 2
    (line,) = done.stderr.splitlines()
    assert line.startswith("smtplan: cannot reach the Dask scheduler at tcp://127.0.0.1:9: ")


def test_a_study_killed_halfway_resumes_where_it_stopped(tmp_path: Path) -> None:
    study = office.write(tmp_path)  # 30 runs
    run_study(read_study(study), tmp_path / "serial", pool="serial", figures=False)
    out = tmp_path / "out"
    cache = out / "cache"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "smtplan",
            "study",
            str(study),
            "--out",
            str(out),
            "--pool",
            "serial",
            "--quiet",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=ROOT,
    )
    try:
        _wait(lambda: cache.is_dir() and len(list(cache.glob("*.json"))) >= 5, 120, "5 runs")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    finished = len(list(cache.glob("*.json")))
    assert 5 <= finished < 30, "the study ended before it could be killed"
    assert not (out / "runs.csv").exists()
    result = run_study(read_study(study), out, pool="serial", figures=False)
    assert (result.cached, result.ran) == (finished, 30 - finished)
    _same(tmp_path / "serial", out)
