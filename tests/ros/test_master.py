"""Asking the master whether it answers, and watching it go away and come back, against a
stand-in master (an XML-RPC server answering ``getPid``; no ROS needed)."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from xmlrpc.server import SimpleXMLRPCServer

import pytest

from smtplan.ros.master import LOOPBACK, MasterUnreachable, check_master, free_port, master_uri
from smtplan.ros.planner_node import MasterWatch


@contextmanager
def stand_in_master(port: int) -> Iterator[None]:
    server = SimpleXMLRPCServer((LOOPBACK, port), logRequests=False, allow_none=True)
    server.register_function(lambda caller: [1, "", 4242], "getPid")
    th = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.01})
    th.start()
    try:
        yield
    finally:
        server.shutdown()
        server.server_close()
        th.join()


def test_check_master() -> None:
    port = free_port()
    with stand_in_master(port):
        assert check_master(master_uri(port)) == master_uri(port)
    with pytest.raises(MasterUnreachable) as err:
        check_master(master_uri(port))
    assert str(err.value) == (
        f"cannot reach the ROS master at {master_uri(port)} (Connection refused): start "
        "roscore, or point ROS_MASTER_URI at a running master"
    )


def _wait(predicate: object) -> None:
    deadline = time.monotonic() + 10
    while not predicate():  # type: ignore[operator]
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.01)


def test_the_watch_sees_the_master_go_and_come_back() -> None:
    port = free_port()
    now = [0]
    watch = MasterWatch(master_uri(port), lambda: now[0], poll_s=0.02)
    with stand_in_master(port):
        watch.start()
        time.sleep(0.1)
        assert not watch.lost and watch.take_changes() == []
        now[0] = 700
    try:
        _wait(lambda: watch.lost)
        assert watch.lost_at == 700 and watch.take_changes() == [(700, True)]
        now[0] = 900
        with stand_in_master(port):
            _wait(lambda: not watch.lost)
            assert watch.take_changes() == [(900, False)]
            assert watch.lost_at == 700  # the first time it went away
    finally:
        watch.stop()
