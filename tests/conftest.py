"""Shared test options and fixtures.

``--slow`` runs the long scenario tests (marked ``slow``); the default suite stays fast.
Integration fixtures start real processes in their own session and kill the whole group
at teardown, also when the test fails.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--slow", action="store_true", default=False, help="also run slow scenario tests")


def pytest_configure(config: pytest.Config) -> None:
    os.environ.setdefault("ZENOH_RUNTIME", "(app: (worker_threads: 1), acc: (worker_threads: 1), tx: (worker_threads: 1), rx: (worker_threads: 1), net: (worker_threads: 1))")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow scenario run: use --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


def pids_with(token: str) -> list[int]:
    """PIDs of live processes whose command line contains ``token`` (zombies excluded)."""
    out = []
    me = os.getpid()
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == me:
            continue
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (d / "stat").read_text().split(") ", 1)[1].split()[0]
        except OSError:
            continue
        if token in cmd and state != "Z":
            out.append(int(d.name))
    return out


def pids_in_session(sid: int) -> list[int]:
    """PIDs of live processes of session ``sid`` (a test starts each run in its own session,
    so this is every process the run started: router, world, coordinator, fork server and
    forked agents, whatever their command lines)."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            fields = (d / "stat").read_text().rsplit(") ", 1)[1].split()
        except (OSError, IndexError):
            continue
        state, session = fields[0], int(fields[3])
        if session == sid and state != "Z":
            out.append(int(d.name))
    return out


def run_pids_alive(pids_json: Path) -> list[int]:
    """PIDs listed in a run's pids.json that still exist (and are not zombies)."""
    import json

    alive = []
    for pid in json.loads(pids_json.read_text()).values():
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].split()[0]
        except (OSError, IndexError):
            continue
        if state != "Z":
            alive.append(pid)
    return alive


class Procs:
    """Start processes in their own sessions; kill every group at teardown."""

    def __init__(self) -> None:
        self.procs: list[subprocess.Popen] = []

    def start(self, argv: list[str], **kw) -> subprocess.Popen:
        kw.setdefault("stdout", subprocess.PIPE)
        kw.setdefault("stderr", subprocess.PIPE)
        kw.setdefault("cwd", str(ROOT))
        p = subprocess.Popen(argv, start_new_session=True, **kw)
        self.procs.append(p)
        return p

    def swarm(self, *args: str, **kw) -> subprocess.Popen:
        return self.start([sys.executable, "-m", "swarm_runtime", *args], **kw)

    def cleanup(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + 5
        for p in self.procs:
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
        for p in self.procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass


@pytest.fixture
def procs():
    p = Procs()
    try:
        yield p
    finally:
        p.cleanup()


@pytest.fixture
def free_port() -> int:
    from swarm_runtime.launcher import free_port as fp

    return fp()
