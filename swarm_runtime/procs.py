"""Process supervision: parent-death signals, a pre-imported fork server, clean teardown.

No process of a run outlives the launcher:

* every child asks the kernel for ``SIGKILL`` when its parent dies
  (``prctl(PR_SET_PDEATHSIG)``), so a SIGKILLed launcher takes its children along;
* agent processes come from a ``multiprocessing`` fork server that has already imported
  numpy, zenoh and the agent code (a fresh interpreter costs ~0.15 CPU-s, a fork a few
  ms). The fork server exits when the launcher's end of its pipe closes, and its children
  follow through the same parent-death signal;
* :func:`terminate_all` sends SIGTERM, waits, then SIGKILLs what is left.
"""

from __future__ import annotations

import ctypes
import logging
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Sequence

__all__ = ["set_pdeathsig", "Child", "spawn_subprocess", "AgentForkServer", "terminate_all"]

log = logging.getLogger(__name__)
PR_SET_PDEATHSIG = 1


def set_pdeathsig(sig: int = signal.SIGKILL) -> None:
    """Ask the kernel to send ``sig`` to this process when its parent exits (Linux)."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
    except OSError:  # pragma: no cover - not Linux
        pass


class Child:
    """A supervised child: a ``subprocess.Popen`` or a ``multiprocessing.Process``."""

    def __init__(self, name: str, handle: Any) -> None:
        self.name = name
        self.handle = handle

    @property
    def pid(self) -> int | None:
        return self.handle.pid

    def poll(self) -> int | None:
        if isinstance(self.handle, subprocess.Popen):
            return self.handle.poll()
        return self.handle.exitcode

    def signal(self, sig: int) -> None:
        try:
            if self.pid:
                os.kill(self.pid, sig)
        except ProcessLookupError:
            pass

    def wait(self, timeout: float) -> int | None:
        if isinstance(self.handle, subprocess.Popen):
            try:
                return self.handle.wait(timeout)
            except subprocess.TimeoutExpired:
                return None
        self.handle.join(timeout)
        return self.handle.exitcode


def _preexec() -> None:
    set_pdeathsig(signal.SIGKILL)


def spawn_subprocess(name: str, argv: Sequence[str], env: dict[str, str] | None = None,
                     log_path: str | None = None) -> Child:
    """Start ``python -m ...`` style children with a parent-death signal."""
    out = open(log_path, "ab") if log_path else subprocess.DEVNULL
    try:
        p = subprocess.Popen(list(argv), preexec_fn=_preexec, env=env, stdout=out, stderr=out,
                             stdin=subprocess.DEVNULL)
    finally:
        if log_path:
            out.close()  # type: ignore[union-attr]
    return Child(name, p)


def _agent_entry(target: str, argv: list[str], log_path: str | None) -> None:
    set_pdeathsig(signal.SIGKILL)
    if log_path:
        fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the launcher handles Ctrl-C and sends SIGTERM
    mod_name, fn_name = target.split(":")
    mod = __import__(mod_name, fromlist=[fn_name])
    fn: Callable[[list[str]], int] = getattr(mod, fn_name)
    code = fn(argv)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(code or 0))


class AgentForkServer:
    """Start many agent processes quickly from a pre-imported fork server.

    Parameters
    ----------
    preload : list of str
        Modules the fork server imports once (e.g. ``["swarm_agents.node"]``).
    """

    def __init__(self, preload: Sequence[str]) -> None:
        self.ctx = mp.get_context("forkserver")
        self.ctx.set_forkserver_preload(["swarm_runtime.forkserver_guard", *preload,
                                         "swarm_runtime.forkserver_freeze"])

    def start(self, name: str, target: str, argv: list[str], log_path: str | None = None) -> Child:
        p = self.ctx.Process(target=_agent_entry, args=(target, argv, log_path), name=name, daemon=False)
        p.start()
        return Child(name, p)


    def stop(self) -> None:
        """Stop the fork server and the resource tracker and reap them (private CPython
        hooks, the ones CPython's own tests use; harmless if they are missing)."""
        import multiprocessing.forkserver as fs
        import multiprocessing.resource_tracker as rt

        for obj in (getattr(fs, "_forkserver", None), getattr(rt, "_resource_tracker", None)):
            stop = getattr(obj, "_stop", None)
            if stop is not None:
                try:
                    stop()
                except Exception:  # pragma: no cover
                    log.debug("could not stop %r", obj, exc_info=True)


def terminate_all(children: Sequence[Child], grace: float = 5.0) -> dict[str, int | None]:
    """SIGTERM every live child, wait up to ``grace`` s, SIGKILL the rest; return exit codes."""
    for c in children:
        if c.poll() is None:
            c.signal(signal.SIGTERM)
    deadline = time.monotonic() + grace
    for c in children:
        c.wait(max(0.0, deadline - time.monotonic()))
    for c in children:
        if c.poll() is None:
            log.warning("%s did not stop after SIGTERM; killing it", c.name)
            c.signal(signal.SIGKILL)
            c.wait(2.0)
    return {c.name: c.poll() for c in children}
