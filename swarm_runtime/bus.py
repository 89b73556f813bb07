"""Zenoh session configuration and the decode-and-count subscription layer (DESIGN §3–§4).

Every process of a run is a Zenoh **client** of one router (or of its host's router in a
multi-host run); multicast scouting is off and endpoints are explicit. The defaults here
are the ones measured to work on a 2-core machine with hundreds of processes:

* client mode (the default config runs in peer mode and meshes every process);
* connect retry forever, so a client started before the router waits for it;
* a 1 s lease, so a frozen or killed process is noticed in about a second;
* a small runtime thread pool (``ZENOH_RUNTIME``; an *empty* value panics, so we always
  set a complete one) and shared memory off;
* reliable, **blocking** congestion control for commands and tasks: the default
  ``DROP`` loses commands under load, which would break lockstep.

Samples are decoded in the subscription callback; anything malformed is dropped, counted
per key, and reported by one rate-limited log line — it never reaches the handler.
"""

from __future__ import annotations

import json
import logging
import os
import threading
import time
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any, Callable, TypeVar

from swarm_msgs import DecodeError, Keys, decode, encode

__all__ = [
    "BusConfig",
    "Bus",
    "BadSampleCounter",
    "zenoh_config",
    "DEFAULT_RUNTIME",
]

log = logging.getLogger(__name__)
T = TypeVar("T")

DEFAULT_RUNTIME = (
    "(app: (worker_threads: 1, max_blocking_threads: 1), "
    "acc: (worker_threads: 1, max_blocking_threads: 1), "
    "tx: (worker_threads: 1, max_blocking_threads: 1), "
    "rx: (worker_threads: 1, max_blocking_threads: 1), "
    "net: (worker_threads: 1, max_blocking_threads: 1))"
)


def _ensure_runtime_env() -> None:
    if not os.environ.get("ZENOH_RUNTIME"):
        os.environ["ZENOH_RUNTIME"] = DEFAULT_RUNTIME


@dataclass
class BusConfig:
    """How a process joins the Zenoh network.

    Parameters
    ----------
    mode : {"client", "router", "peer"}
        Zenoh mode; processes of a run are clients, the embedded router is a router.
    connect, listen : list of str
        Explicit endpoints such as ``tcp/127.0.0.1:7447`` (``tls/...`` with --secure).
    lease_ms : int
        Transport lease: a silent peer is dropped after this long (default 1000 ms).
    user, password : str
        Username/password authentication (``--secure``); empty for none.
    extra : dict
        Any other Zenoh config key → JSON value (e.g. TLS file paths, ACL).
    config_file : str
        A JSON Zenoh config fragment (``--zenoh-config``; nested like ``zenohd``'s file)
        applied over the defaults; endpoints and mode given here win over the file's.
        ``swarm run --secure`` writes one per process (credentials, TLS, ACL).
    fault : str
        In-process network fault switch (``--net-fault``), see
        :func:`swarm_runtime.netem.parse_fault`; empty for none.
    """

    mode: str = "client"
    connect: list[str] = field(default_factory=list)
    listen: list[str] = field(default_factory=list)
    lease_ms: int = 1000
    user: str = ""
    password: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    config_file: str = ""
    fault: str = ""

    def to_args(self) -> list[str]:
        """Command-line flags that reproduce this config in a child process."""
        args: list[str] = []
        for e in self.connect:
            args += ["--connect", e]
        for e in self.listen:
            args += ["--listen", e]
        if self.user:
            args += ["--zenoh-user", self.user, "--zenoh-password", self.password]
        for k, v in self.extra.items():
            args += ["--zenoh-cfg", f"{k}={json.dumps(v)}"]
        if self.config_file:
            args += ["--zenoh-config", self.config_file]
        if self.fault:
            args += ["--net-fault", self.fault]
        return args


def config_file_entries(path: str) -> list[tuple[str, Any]]:
    """Leaf ``(key/path, value)`` pairs of a JSON Zenoh config file (raises ValueError)."""
    try:
        data = json.loads(open(path).read())
    except OSError as exc:
        raise ValueError(f"--zenoh-config {path}: cannot read it ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"--zenoh-config {path}: not JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise ValueError(f"--zenoh-config {path}: expected a JSON object")
    out: list[tuple[str, Any]] = []

    def walk(prefix: str, node: Any) -> None:
        if isinstance(node, dict) and prefix != "access_control":
            for k, v in node.items():
                walk(f"{prefix}/{k}" if prefix else str(k), v)
        else:
            out.append((prefix, node))

    walk("", data)
    return out


def zenoh_config(cfg: BusConfig) -> Any:
    """Build a ``zenoh.Config`` from a :class:`BusConfig`."""
    import zenoh

    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(cfg.mode))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("scouting/gossip/enabled", "false" if cfg.mode == "client" else "true")
    c.insert_json5("transport/shared_memory/enabled", "false")
    c.insert_json5("transport/link/tx/lease", str(int(cfg.lease_ms)))
    c.insert_json5("transport/link/tx/keep_alive", "4")
    if cfg.mode == "client":
        # small batches and buffers: a robot's messages are a few hundred bytes, and the
        # 64 KiB defaults cost each of hundreds of agent processes memory it never uses
        c.insert_json5("transport/link/tx/batch_size", "8192")
        c.insert_json5("transport/link/rx/buffer_size", "16384")
    c.insert_json5("listen/endpoints", json.dumps(list(cfg.listen)))
    c.insert_json5("connect/endpoints", json.dumps(list(cfg.connect)))
    if cfg.connect:
        c.insert_json5("connect/timeout_ms", "-1")
        c.insert_json5("connect/exit_on_failure", "false")
        c.insert_json5(
            "connect/retry",
            '{"period_init_ms": 100, "period_max_ms": 1000, "period_increase_factor": 2}',
        )
    if cfg.config_file:
        cli = {"mode"} | ({"listen/endpoints"} if cfg.listen else set()) | ({"connect/endpoints"} if cfg.connect else set())
        for k, v in config_file_entries(cfg.config_file):
            if k not in cli:
                try:
                    c.insert_json5(k, json.dumps(v))
                except Exception as exc:  # zenoh rejects unknown keys and bad values
                    raise ValueError(f"--zenoh-config {cfg.config_file}: {k}: {exc}") from None
    if cfg.user:
        c.insert_json5(
            "transport/auth/usrpwd",
            json.dumps({"user": cfg.user, "password": cfg.password}),
        )
    for k, v in cfg.extra.items():
        c.insert_json5(k, json.dumps(v))
    return c


class BadSampleCounter:
    """Counts malformed samples per key and logs at most one line per key per period."""

    def __init__(self, period_s: float = 5.0) -> None:
        self.counts: dict[str, int] = defaultdict(int)
        self._last: dict[str, float] = {}
        self._period = period_s
        self._lock = threading.Lock()

    def bad(self, key: str, reason: str) -> None:
        with self._lock:
            self.counts[key] += 1
            now = time.monotonic()
            if now - self._last.get(key, -1e9) >= self._period:
                self._last[key] = now
                log.warning("dropped malformed sample on %s (%d so far): %s",
                            key, self.counts[key], reason[:200])

    @property
    def total(self) -> int:
        with self._lock:
            return sum(self.counts.values())

    def snapshot(self) -> dict[str, int]:
        with self._lock:
            return dict(self.counts)


class Bus:
    """One process's Zenoh session with the run's keys and decode-and-count subscriptions.

    Parameters
    ----------
    cfg : BusConfig
        How to join the network.
    run : str
        Run identifier (key prefix ``swarm/<run>``).
    """

    def __init__(self, cfg: BusConfig, run: str) -> None:
        _ensure_runtime_env()
        import zenoh

        self._zenoh = zenoh
        self.keys = Keys(run)
        self.bad = BadSampleCounter()
        self.session = zenoh.open(zenoh_config(cfg))
        self.faults: Any = None
        if cfg.fault:
            from swarm_runtime.netem import FaultInjector, parse_fault

            self.faults = FaultInjector(parse_fault(cfg.fault))
        self._pubs: dict[str, Any] = {}
        self._decls: list[Any] = []
        self._lock = threading.Lock()
        self.closed = False

    # ----------------------------------------------------------------- publishing
    def put(self, key: str, msg: Any, *, reliable: bool = True) -> None:
        """Publish ``msg`` (a wire dataclass) on ``key``.

        ``reliable`` messages (commands, tasks, acks, frames) use blocking congestion
        control so they are never dropped under load; best-effort ones (visualisation
        state) may be dropped.
        """
        with self._lock:
            pub = self._pubs.get(key)
            if pub is None:
                z = self._zenoh
                pub = self.session.declare_publisher(
                    key,
                    congestion_control=z.CongestionControl.BLOCK if reliable else z.CongestionControl.DROP,
                    # express (no batching) costs ~4x CPU per put here; batches flush
                    # as soon as the transmit queue is idle, so latency stays low
                    express=False,
                )
                if len(self._pubs) < 4096:
                    self._pubs[key] = pub
        payload = encode(msg)
        if self.faults is not None:
            self.faults.outgoing(key, reliable, lambda: pub.put(payload))
            return
        pub.put(payload)

    def put_raw(self, key: str, payload: bytes) -> None:
        """Publish raw bytes, reliably (tests of malformed input only)."""
        self.session.put(key, payload, congestion_control=self._zenoh.CongestionControl.BLOCK)

    # ----------------------------------------------------------------- subscribing
    def subscribe(self, key: str, cls: type[T], handler: Callable[[str, T], None]) -> Any:
        """Decode every sample on ``key`` as ``cls`` and call ``handler(key, msg)``.

        Malformed samples are counted in :attr:`bad` and never reach ``handler``; an
        exception inside ``handler`` is logged and swallowed (it must not kill the
        Zenoh callback thread).
        """

        def cb(sample: Any) -> None:
            k = str(sample.key_expr)
            if self.faults is not None and not self.faults.incoming(k, lambda: cb_now(sample)):
                return
            cb_now(sample)

        def cb_now(sample: Any) -> None:
            k = str(sample.key_expr)
            try:
                msg = decode(sample.payload.to_bytes(), cls)
            except DecodeError as exc:
                self.bad.bad(k, str(exc))
                return
            try:
                handler(k, msg)
            except Exception:  # pragma: no cover - handler bugs are logged, not fatal
                log.exception("handler for %s failed", k)

        sub = self.session.declare_subscriber(key, cb)
        self._decls.append(sub)
        return sub

    def token(self, role: str, ident: int | str) -> Any:
        """Declare this process's liveliness token ``alive/<role>/<id>``."""
        tok = self.session.liveliness().declare_token(self.keys.alive(role, ident))
        self._decls.append(tok)
        return tok

    def watch_alive(self, key: str, on_change: Callable[[str, bool], None]) -> Any:
        """Call ``on_change(key, alive)`` for liveliness tokens matching ``key`` (with history)."""
        z = self._zenoh

        def cb(sample: Any) -> None:
            try:
                on_change(str(sample.key_expr), sample.kind == z.SampleKind.PUT)
            except Exception:  # pragma: no cover
                log.exception("liveliness handler failed")

        sub = self.session.liveliness().declare_subscriber(key, cb, history=True)
        self._decls.append(sub)
        return sub

    def alive_now(self, key: str, timeout: float = 1.0) -> list[str]:
        """Keys of liveliness tokens currently matching ``key``."""
        out = []
        for reply in self.session.liveliness().get(key, timeout=timeout):
            try:
                out.append(str(reply.ok.key_expr))
            except Exception:
                pass
        return out

    def queryable(self, key: str, handler: Callable[[bytes], bytes | None]) -> Any:
        """Answer queries on ``key`` with ``handler(payload) -> reply bytes`` (None: no reply)."""

        def cb(query: Any) -> None:
            try:
                payload = query.payload.to_bytes() if query.payload is not None else b""
                out = handler(payload)
                if out is not None:
                    query.reply(key, out)
            except Exception:  # pragma: no cover
                log.exception("queryable %s failed", key)

        q = self.session.declare_queryable(key, cb)
        self._decls.append(q)
        return q

    def query(self, key: str, payload: bytes, timeout: float = 2.0) -> list[bytes]:
        out = []
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            try:
                out.append(reply.ok.payload.to_bytes())
            except Exception:
                pass
        return out

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self.faults is not None:
            self.faults.close()
        for d in reversed(self._decls):
            try:
                d.undeclare()
            except Exception:
                pass
        try:
            self.session.close()
        except Exception:  # pragma: no cover
            pass

    def __enter__(self) -> "Bus":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def add_bus_args(parser: Any) -> None:
    """The shared Zenoh flags of every role."""
    g = parser.add_argument_group("zenoh")
    g.add_argument("--connect", action="append", default=[], metavar="ENDPOINT",
                   help="router endpoint to connect to, e.g. tcp/127.0.0.1:7447 (repeatable)")
    g.add_argument("--listen", action="append", default=[], metavar="ENDPOINT",
                   help="endpoint to listen on (routers)")
    g.add_argument("--zenoh-user", default="", help="username for usrpwd authentication")
    g.add_argument("--zenoh-password", default="", help="password for usrpwd authentication")
    g.add_argument("--zenoh-cfg", action="append", default=[], metavar="KEY=JSON",
                   help="extra zenoh config entry, e.g. transport/link/tls/root_ca_certificate=\"ca.pem\"")
    g.add_argument("--zenoh-config", default="", metavar="FILE",
                   help="JSON zenoh config file applied over the defaults (credentials, TLS, ACL)")
    g.add_argument("--net-fault", default="", metavar="SPEC",
                   help="in-process network faults on this process's links, e.g. loss=0.1,delay=0.1,jitter=0.02,seed=1")


def bus_config_from_args(args: Any, mode: str = "client") -> BusConfig:
    extra: dict[str, Any] = {}
    for item in getattr(args, "zenoh_cfg", []) or []:
        if "=" not in item:
            raise ValueError(f"--zenoh-cfg {item!r}: expected KEY=JSON")
        k, v = item.split("=", 1)
        try:
            extra[k] = json.loads(v)
        except json.JSONDecodeError as exc:
            raise ValueError(f"--zenoh-cfg {k}: value is not JSON ({exc.msg})") from None
    connect = list(args.connect) or ([] if mode == "router" else ["tcp/127.0.0.1:7447"])
    fault = getattr(args, "net_fault", "") or ""
    if fault:
        from swarm_runtime.netem import parse_fault

        parse_fault(fault)  # raises ValueError naming the bad field
    return BusConfig(mode=mode, connect=connect, listen=list(getattr(args, "listen", []) or []),
                     user=args.zenoh_user, password=args.zenoh_password, extra=extra,
                     config_file=getattr(args, "zenoh_config", "") or "", fault=fault)

