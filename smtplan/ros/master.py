"""The ROS master: reached (one line and exit status 1 when it cannot be), or started here.

:func:`check_master` asks the master named by ``ROS_MASTER_URI`` for its pid over XML-RPC
(no ROS module needed, with a short time limit), so that a node facing no master says so in
one line instead of waiting for it forever as ``rospy`` does.  :class:`Roscore` runs
``roscore`` on a free loopback port (:func:`free_port`) for ``smtplan ros-trial`` and the
tests.  :func:`spawn` starts a child process in its own session (a Ctrl-C at the terminal
reaches only the parent, which stops the children in order) that is sent SIGTERM if the
parent dies; :func:`stop` ends one: SIGINT to its process group, then SIGTERM, then SIGKILL.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import time
import xmlrpc.client
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from smtplan.core.errors import SmtPlanError

__all__ = [
    "LOOPBACK",
    "MasterUnreachable",
    "Roscore",
    "check_master",
    "free_port",
    "master_uri",
    "node_env",
    "set_param",
    "spawn",
    "stop",
]

LOOPBACK = "127.0.0.1"


class MasterUnreachable(SmtPlanError):
    """No ROS master answers at the URI (exit status 1: the input may be fine)."""

    exit_status = 1


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        return int(s.getsockname()[1])


def master_uri(port: int) -> str:
    """The URI of a master on ``port`` of the loopback interface."""
    return f"http://{LOOPBACK}:{port}/"


def _uri(uri: str | None) -> str:
    return uri or os.environ.get("ROS_MASTER_URI") or "http://localhost:11311/"


class _TimeoutTransport(xmlrpc.client.Transport):
    """XML-RPC over HTTP with a time limit on its own connection (never the process's default:
    other threads, rospy's among them, open sockets meanwhile)."""

    def __init__(self, timeout_s: float) -> None:
        super().__init__()
        self._timeout_s = timeout_s

    def make_connection(self, host: Any) -> Any:
        conn = super().make_connection(host)
        conn.timeout = self._timeout_s
        return conn


def check_master(uri: str | None = None, timeout_s: float = 3.0) -> str:
    """Return the master's URI (``uri``, else ``ROS_MASTER_URI``) once it answers.

    Raises
    ------
    MasterUnreachable
        Nothing answers there within ``timeout_s``.
    """
    uri = _uri(uri)
    try:
        proxy = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(timeout_s))
        answer: Any = proxy.getPid("/smtplan")
        code = answer[0]
        if code != 1:
            raise OSError(f"getPid answered {code}")
    except (OSError, xmlrpc.client.Error, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise MasterUnreachable(
            f"cannot reach the ROS master at {uri} ({reason}): start roscore, or point "
            "ROS_MASTER_URI at a running master"
        ) from None
    return uri


def set_param(name: str, value: Any, uri: str | None = None) -> None:
    """Set a parameter on the master (before the nodes that read it start)."""
    answer: Any = xmlrpc.client.ServerProxy(_uri(uri)).setParam("/smtplan", name, value)
    code, msg = answer[0], answer[1]
    if code != 1:
        raise MasterUnreachable(f"the ROS master refused to set {name}: {msg}")


def node_env(uri: str, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment of a node of the master at ``uri``, reached over the loopback."""
    env = dict(os.environ if base is None else base)
    env["ROS_MASTER_URI"] = uri
    env["ROS_IP"] = LOOPBACK
    env.pop("ROS_HOSTNAME", None)
    return env


def _die_with_parent() -> None:
    """In the child: get SIGTERM when the parent dies (Linux; elsewhere nothing)."""
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def spawn(
    cmd: Sequence[str],
    env: Mapping[str, str],
    *,
    stdout: IO[Any] | int | None = None,
    stderr: IO[Any] | int | None = None,
) -> subprocess.Popen[bytes]:
    """Start ``cmd`` in its own session, to be sent SIGTERM if this process dies."""
    return subprocess.Popen(
        list(cmd),
        env=dict(env),
        stdin=subprocess.DEVNULL,
        stdout=stdout,
        stderr=stderr,
        start_new_session=True,
        preexec_fn=_die_with_parent,
    )


def stop(proc: subprocess.Popen[Any], timeout_s: float = 10.0) -> int:
    """End ``proc`` and its process group: SIGINT, then SIGTERM, then SIGKILL; its status."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            continue
    # what it started in its group (roscore's master and rosout) goes with it
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    return proc.wait()


class Roscore:
    """``roscore`` on a free loopback port, started by :meth:`start` and ended by :meth:`stop`.

    Its output goes to ``log`` (None: discarded); ``ROS_HOME`` of the environment decides
    where its logs are.
    """

    def __init__(self, port: int | None = None, log: Path | None = None) -> None:
        self.port = port if port is not None else free_port()
        self.uri = master_uri(self.port)
        self.log = log
        self.proc: subprocess.Popen[bytes] | None = None

    def env(self, base: Mapping[str, str] | None = None) -> dict[str, str]:
        """The environment of a node of this master."""
        return node_env(self.uri, base)

    def start(self, timeout_s: float = 30.0) -> Roscore:
        """Start it and wait until the master answers.

        Raises
        ------
        MasterUnreachable
            ``roscore`` is not installed, ended, or did not answer within ``timeout_s``.
        """
        out: IO[Any] | int = subprocess.DEVNULL
        if self.log is not None:
            self.log.parent.mkdir(parents=True, exist_ok=True)
            out = self.log.open("ab")
        try:
            self.proc = spawn(
                ["roscore", "-p", str(self.port)], self.env(), stdout=out, stderr=subprocess.STDOUT
            )
        except FileNotFoundError:
            raise MasterUnreachable("roscore is not installed (apt-get install ros-core)") from None
        finally:
            if not isinstance(out, int):
                out.close()
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                check_master(self.uri, timeout_s=1.0)
                return self
            except MasterUnreachable:
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    self.stop()
                    where = f" (its output: {self.log})" if self.log is not None else ""
                    raise MasterUnreachable(
                        f"roscore on port {self.port} did not start{where}"
                    ) from None
                time.sleep(0.1)

    def stop(self) -> None:
        """End roscore with its master and rosout (idempotent)."""
        if self.proc is not None:
            stop(self.proc)
            self.proc = None

    def __enter__(self) -> Roscore:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
