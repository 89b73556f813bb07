"""Network faults: loss, delay, jitter and partitions that heal.

Three ways to hurt a run's links, from the cheapest to the most real:

* :class:`FaultInjector` — an in-process switch in :class:`swarm_runtime.bus.Bus`
  (``--net-fault loss=0.1,delay=0.1,jitter=0.02,seed=1,partition=10:30``). Each outgoing put
  and each incoming sample of the process is dropped with probability ``loss`` and
  otherwise delivered after ``delay ± jitter`` seconds (uniform jitter). Drops are decided
  by a hash of (seed, key, n-th message on that key), so the same message sequence is hurt
  the same way whatever the thread interleaving. ``partition=START:DURATION`` drops
  everything between START and START+DURATION wall seconds after the process joined.
  This is *datagram* loss — harsher than TCP, where Zenoh's reliable channel never loses a
  message — and it exercises the lockstep retransmissions (:mod:`swarm_runtime.rto`).
* :class:`LinkProxy` — a TCP relay put between two hosts' routers (``python -m
  swarm_runtime.netem proxy``). It delays every chunk by ``delay ± jitter`` keeping the
  byte order, stalls a chunk and everything behind it by a retransmission timeout with
  probability ``loss`` (what a lost segment does to a TCP stream), and stops forwarding in
  both directions while partitioned (on a schedule, or on SIGUSR1 / SIGUSR2).
* :func:`apply_tc_netem` — the kernel's ``tc qdisc ... netem`` on a namespace's interface,
  where the kernel has the ``sch_netem`` module (:func:`tc_netem_available`).

A partition longer than the routers' lease closes the link and every process behind it
counts as failed; the namespace tests give the routers a lease longer than the partition so
that the run rides it out as missed ticks.
"""

from __future__ import annotations

import argparse
import asyncio
import hashlib
import heapq
import itertools
import logging
import signal
import subprocess
import threading
import time
from collections import defaultdict
from dataclasses import dataclass
from typing import Callable

__all__ = [
    "FaultSpec",
    "parse_fault",
    "FaultInjector",
    "LinkProxy",
    "tc_netem_available",
    "apply_tc_netem",
    "main",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FaultSpec:
    """What to do to a link.

    Attributes
    ----------
    loss : float
        Probability in [0, 1) that a message is lost (proxy: that a chunk is retransmitted).
    delay, jitter : float
        One-way delay and its uniform spread, seconds (delay ± jitter, never below 0).
    seed : int
        Seed of the loss and jitter draws.
    partition_at, partition_for : float
        Partition window in wall seconds after start (``partition_for`` 0: none).
    rto : float
        Proxy only: the stall of a lost TCP segment, seconds (Linux's minimum RTO is 0.2 s).
    """

    loss: float = 0.0
    delay: float = 0.0
    jitter: float = 0.0
    seed: int = 0
    partition_at: float = 0.0
    partition_for: float = 0.0
    rto: float = 0.2

    def to_spec(self) -> str:
        """The ``--net-fault`` string of this spec (round-trips through :func:`parse_fault`).

        >>> parse_fault(FaultSpec(loss=0.1, delay=0.1, seed=2).to_spec()) == FaultSpec(loss=0.1, delay=0.1, seed=2)
        True
        """
        parts = [f"loss={self.loss!r}", f"delay={self.delay!r}", f"jitter={self.jitter!r}", f"seed={self.seed}",
                 f"rto={self.rto!r}"]
        if self.partition_for > 0:
            parts.append(f"partition={self.partition_at!r}:{self.partition_for!r}")
        return ",".join(parts)


def parse_fault(spec: str) -> FaultSpec:
    """Parse ``loss=0.1,delay=0.1,jitter=0.02,seed=1,partition=10:30`` (raises ValueError).

    >>> parse_fault("loss=0.1,delay=0.05")
    FaultSpec(loss=0.1, delay=0.05, jitter=0.0, seed=0, partition_at=0.0, partition_for=0.0, rto=0.2)
    """
    vals: dict[str, float | int] = {}
    for item in [s for s in spec.split(",") if s.strip()]:
        if "=" not in item:
            raise ValueError(f"--net-fault {item!r}: expected name=value (loss, delay, jitter, seed, partition, rto)")
        k, v = (x.strip() for x in item.split("=", 1))
        try:
            if k == "partition":
                a, b = v.split(":", 1)
                vals["partition_at"], vals["partition_for"] = float(a), float(b)
            elif k == "seed":
                vals["seed"] = int(v)
            elif k in ("loss", "delay", "jitter", "rto"):
                vals[k] = float(v)
            else:
                raise ValueError(f"--net-fault {k}: unknown field (loss, delay, jitter, seed, partition, rto)")
        except ValueError as exc:
            if "unknown field" in str(exc):
                raise
            raise ValueError(f"--net-fault {k}={v!r}: not a number") from None
    f = FaultSpec(**vals)  # type: ignore[arg-type]
    if not 0.0 <= f.loss < 1.0:
        raise ValueError(f"--net-fault loss={f.loss}: must be in [0, 1)")
    for name in ("delay", "jitter", "partition_at", "partition_for", "rto"):
        if getattr(f, name) < 0:
            raise ValueError(f"--net-fault {name}={getattr(f, name)}: must be >= 0")
    return f


def _unit(seed: int, key: str, n: int, salt: str) -> float:
    """A uniform number in [0, 1) fixed by (seed, key, n, salt).

    >>> _unit(1, "a", 0, "loss") == _unit(1, "a", 0, "loss") != _unit(1, "a", 1, "loss")
    True
    """
    h = hashlib.blake2b(f"{seed}|{salt}|{key}|{n}".encode(), digest_size=8).digest()
    return int.from_bytes(h, "little") / 2.0**64


class FaultInjector:
    """Drop or delay one process's messages (the Bus calls it for every put and sample).

    Parameters
    ----------
    spec : FaultSpec
    clock : callable
        Monotonic clock (seconds), for tests.
    """

    def __init__(self, spec: FaultSpec, clock: Callable[[], float] = time.monotonic) -> None:
        self.spec = spec
        self._clock = clock
        self._t0 = clock()
        self._n: dict[str, int] = defaultdict(int)
        self._lock = threading.Lock()
        self._heap: list[tuple[float, int, Callable[[], None]]] = []
        self._cv = threading.Condition(self._lock)
        self._order = itertools.count()
        self._thread: threading.Thread | None = None
        self._closed = False
        self.stats = {"sent": 0, "dropped": 0, "partitioned": 0, "delayed": 0}

    def partitioned(self) -> bool:
        s = self.spec
        if s.partition_for <= 0:
            return False
        t = self._clock() - self._t0
        return s.partition_at <= t < s.partition_at + s.partition_for

    def decide(self, direction: str, key: str) -> float | None:
        """Delay in seconds for the next message on ``key`` (``None``: drop it)."""
        s = self.spec
        with self._lock:
            n = self._n[direction + key]
            self._n[direction + key] += 1
            if self.partitioned():
                self.stats["partitioned"] += 1
                return None
            if s.loss > 0 and _unit(s.seed, direction + key, n, "loss") < s.loss:
                self.stats["dropped"] += 1
                return None
            self.stats["sent"] += 1
        if s.jitter > 0:
            return max(0.0, s.delay + s.jitter * (2.0 * _unit(s.seed, direction + key, n, "jitter") - 1.0))
        return s.delay

    def outgoing(self, key: str, reliable: bool, send: Callable[[], None]) -> None:
        """Send, drop or schedule one outgoing message."""
        d = self.decide("out:", key)
        if d is None:
            return
        self._run(d, send)

    def incoming(self, key: str, deliver: Callable[[], None]) -> bool:
        """True: deliver now; False: dropped, or ``deliver`` runs later."""
        d = self.decide("in:", key)
        if d is None:
            return False
        if d <= 0:
            return True
        self._run(d, deliver)
        return False

    def _run(self, delay: float, fn: Callable[[], None]) -> None:
        if delay <= 0:
            fn()
            return
        with self._cv:
            if self._closed:
                return
            self.stats["delayed"] += 1
            heapq.heappush(self._heap, (self._clock() + delay, next(self._order), fn))
            if self._thread is None:
                self._thread = threading.Thread(target=self._loop, name="net-fault", daemon=True)
                self._thread.start()
            self._cv.notify()

    def _loop(self) -> None:
        while True:
            with self._cv:
                while not self._closed and (not self._heap or self._heap[0][0] > self._clock()):
                    self._cv.wait(None if not self._heap else max(0.0, self._heap[0][0] - self._clock()))
                if self._closed:
                    return
                _, _, fn = heapq.heappop(self._heap)
            try:
                fn()
            except Exception:  # pragma: no cover - the bus closed while a put was delayed
                log.debug("delayed message failed", exc_info=True)

    def close(self) -> None:
        with self._cv:
            self._closed = True
            self._heap.clear()
            self._cv.notify_all()


# ------------------------------------------------------------------------------ TCP relay
class LinkProxy:
    """A TCP relay from ``listen`` to ``target`` that delays, stalls and partitions.

    Parameters
    ----------
    listen, target : (host, port)
    spec : FaultSpec
        ``delay``/``jitter`` per chunk (order kept), ``loss``: probability that a chunk is
        held back by ``rto`` (and everything after it), partition window from the start.
    """

    def __init__(self, listen: tuple[str, int], target: tuple[str, int], spec: FaultSpec) -> None:
        self.listen, self.target, self.spec = listen, target, spec
        self._partition = False
        self._n = 0
        self.stats = {"connections": 0, "chunks": 0, "stalled": 0, "bytes": 0}
        self._t0 = time.monotonic()

    def set_partition(self, on: bool) -> None:
        self._partition = on
        log.warning("link %s -> %s: %s", self.listen, self.target, "PARTITIONED" if on else "healed")

    def _partitioned(self) -> bool:
        s = self.spec
        if self._partition:
            return True
        t = time.monotonic() - self._t0
        return s.partition_for > 0 and s.partition_at <= t < s.partition_at + s.partition_for

    def _release_delay(self) -> float:
        s = self.spec
        n = self._n
        self._n += 1
        d = s.delay
        if s.jitter > 0:
            d = max(0.0, d + s.jitter * (2.0 * _unit(s.seed, "proxy", n, "jitter") - 1.0))
        if s.loss > 0 and _unit(s.seed, "proxy", n, "loss") < s.loss:
            self.stats["stalled"] += 1
            d += s.rto
        return d

    async def _pump(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        q: asyncio.Queue[tuple[float, bytes]] = asyncio.Queue()

        async def read() -> None:
            last = 0.0
            while True:
                data = await reader.read(65536)
                if not data:
                    await q.put((0.0, b""))
                    return
                self.stats["chunks"] += 1
                self.stats["bytes"] += len(data)
                last = max(time.monotonic() + self._release_delay(), last)  # keep the byte order
                await q.put((last, data))

        async def write() -> None:
            while True:
                at, data = await q.get()
                if not data:
                    writer.close()
                    return
                while True:
                    wait = at - time.monotonic()
                    if wait > 0:
                        await asyncio.sleep(wait)
                    if not self._partitioned():
                        break
                    await asyncio.sleep(0.05)
                writer.write(data)
                await writer.drain()

        rt = asyncio.ensure_future(read())
        try:
            await write()
        finally:
            rt.cancel()

    async def _handle(self, r1: asyncio.StreamReader, w1: asyncio.StreamWriter) -> None:
        self.stats["connections"] += 1
        try:
            r2, w2 = await asyncio.open_connection(*self.target)
        except OSError:
            w1.close()
            return
        tasks = [asyncio.ensure_future(self._pump(r1, w2)), asyncio.ensure_future(self._pump(r2, w1))]
        try:
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        except (ConnectionError, OSError):
            pass
        finally:
            for t in tasks:
                t.cancel()
            for w in (w1, w2):
                w.close()

    async def serve(self, stop: asyncio.Event, stats_every: float = 0.0) -> None:
        """Relay until ``stop`` is set, logging :attr:`stats` every ``stats_every`` s (0: never)."""
        server = await asyncio.start_server(self._handle, *self.listen)
        async with server:
            while not stop.is_set():
                try:
                    await asyncio.wait_for(stop.wait(), timeout=stats_every or None)
                except asyncio.TimeoutError:
                    log.info("proxy stats: %s", self.stats)


# ------------------------------------------------------------------------------ kernel netem
def tc_netem_available(netns: str = "") -> bool:
    """True when ``tc qdisc ... netem`` works (the kernel has sch_netem)."""
    pre = ["ip", "netns", "exec", netns] if netns else []
    try:
        probe = subprocess.run(pre + ["tc", "qdisc", "add", "dev", "lo", "root", "netem", "delay", "1ms"],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return False
    if probe.returncode != 0:
        return False
    subprocess.run(pre + ["tc", "qdisc", "del", "dev", "lo", "root"], capture_output=True, timeout=10)
    return True


def apply_tc_netem(netns: str, dev: str, spec: FaultSpec) -> None:
    """Loss, delay and jitter on ``dev`` inside ``netns`` with tc netem (raises OSError)."""
    args = ["ip", "netns", "exec", netns, "tc", "qdisc", "replace", "dev", dev, "root", "netem"]
    if spec.delay > 0:
        args += ["delay", f"{spec.delay * 1000:.0f}ms"]
        if spec.jitter > 0:
            args += [f"{spec.jitter * 1000:.0f}ms"]
    if spec.loss > 0:
        args += ["loss", f"{spec.loss * 100:.3g}%"]
    p = subprocess.run(args, capture_output=True, text=True, timeout=10)
    if p.returncode != 0:
        raise OSError(f"tc netem on {netns}/{dev}: {p.stderr.strip()}")


# ------------------------------------------------------------------------------ CLI
def _hostport(s: str) -> tuple[str, int]:
    host, _, port = s.rpartition(":")
    if not host or not port.isdigit():
        raise argparse.ArgumentTypeError(f"{s!r}: expected HOST:PORT")
    return host, int(port)


def main(argv: list[str] | None = None) -> int:
    """``python -m swarm_runtime.netem proxy --listen H:P --target H:P --fault SPEC``."""
    p = argparse.ArgumentParser(prog="python -m swarm_runtime.netem",
                                description="TCP link emulator: delay, jitter, loss as retransmission stalls, partitions.")
    p.add_argument("command", choices=["proxy"])
    p.add_argument("--listen", type=_hostport, required=True)
    p.add_argument("--target", type=_hostport, required=True)
    p.add_argument("--fault", default="", help="loss=..,delay=..,jitter=..,seed=..,partition=AT:FOR,rto=..")
    p.add_argument("--stats-every", type=float, default=0.0, metavar="S", help="log the relay's counters every S seconds")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s netem %(levelname)s: %(message)s")
    try:
        spec = parse_fault(args.fault)
    except ValueError as exc:
        print(f"netem: {exc}", flush=True)
        return 2
    proxy = LinkProxy(args.listen, args.target, spec)

    async def run() -> None:
        stop = asyncio.Event()
        loop = asyncio.get_running_loop()
        loop.add_signal_handler(signal.SIGTERM, stop.set)
        loop.add_signal_handler(signal.SIGINT, stop.set)
        loop.add_signal_handler(signal.SIGUSR1, lambda: proxy.set_partition(True))
        loop.add_signal_handler(signal.SIGUSR2, lambda: proxy.set_partition(False))
        await proxy.serve(stop, args.stats_every)

    asyncio.run(run())
    log.info("proxy stats: %s", proxy.stats)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
