"""Emulated hosts: Linux network namespaces joined by a bridge (multi-host runs on one machine).

:class:`NetnsLab` makes ``n`` namespaces ("hosts"), each with one veth interface plugged into
a bridge that lives in a further namespace of its own, and addresses from the TEST-NET-1
block 192.0.2.0/24 (RFC 5737: documentation only, never routed). Nothing is attached to
the machine's own network: traffic between the hosts stays inside the namespaces the lab
made, and :meth:`NetnsLab.close` deletes them all (which also deletes their interfaces).
Needs root and ``ip netns``; :func:`netns_unavailable` says why not.

Per-host commands of a two-host run (host A: router, world, coordinator; host B: router and
agents) are in docker/README.md; :func:`router_argv` and friends build them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from typing import Sequence

__all__ = ["netns_unavailable", "Host", "NetnsLab", "swarm_argv"]

SUBNET = "192.0.2"


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20)
    if check and p.returncode != 0:
        raise OSError(f"ip {' '.join(args)}: {p.stderr.strip()}")
    return p


def netns_unavailable() -> str:
    """Why network namespaces cannot be used here ("" when they can)."""
    if sys.platform != "linux":
        return "network namespaces need Linux"
    if os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "the ip command (iproute2) is not installed"
    probe = f"swarmprobe{os.getpid()}"
    p = _ip("netns", "add", probe, check=False)
    if p.returncode != 0:
        return f"ip netns add failed: {p.stderr.strip()}"
    _ip("netns", "del", probe, check=False)
    return ""


@dataclass
class Host:
    """One emulated host: its namespace, interface and address."""

    name: str
    netns: str
    dev: str
    addr: str

    def argv(self, argv: Sequence[str]) -> list[str]:
        """``argv`` run inside this host's namespace."""
        return ["ip", "netns", "exec", self.netns, *argv]


@dataclass
class NetnsLab:
    """``n`` hosts on one bridged segment, 192.0.2.1, 192.0.2.2, ...

    Parameters
    ----------
    n : int
        Number of hosts (1–200).
    tag : str
        Short unique tag in every namespace and interface name (default: the PID), so that
        two labs never collide and leftovers are easy to find.
    """

    n: int = 2
    tag: str = ""
    hosts: list[Host] = field(default_factory=list)
    _made: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not 1 <= self.n <= 200:
            raise ValueError(f"NetnsLab n={self.n}: use 1..200 hosts")
        self.tag = self.tag or str(os.getpid() % 100000)

    @property
    def switch(self) -> str:
        return f"sw{self.tag}"

    def open(self) -> "NetnsLab":
        try:
            _ip("netns", "add", self.switch)
            self._made.append(self.switch)
            sw = ["-n", self.switch]
            _ip(*sw, "link", "add", "br0", "type", "bridge")
            _ip(*sw, "link", "set", "br0", "up")
            for i in range(self.n):
                ns = f"h{i}x{self.tag}"
                _ip("netns", "add", ns)
                self._made.append(ns)
                dev, peer = f"eth{i}x{self.tag}"[:15], f"p{i}x{self.tag}"[:15]
                _ip("link", "add", dev, "netns", ns, "type", "veth", "peer", "name", peer, "netns", self.switch)
                _ip(*sw, "link", "set", peer, "master", "br0")
                _ip(*sw, "link", "set", peer, "up")
                addr = f"{SUBNET}.{i + 1}"
                _ip("-n", ns, "addr", "add", f"{addr}/24", "dev", dev)
                _ip("-n", ns, "link", "set", dev, "up")
                _ip("-n", ns, "link", "set", "lo", "up")
                self.hosts.append(Host(name=chr(ord("A") + i) if i < 26 else f"H{i}", netns=ns, dev=dev, addr=addr))
        except Exception:
            self.close()
            raise
        return self

    def cut(self, host: Host, on: bool = True) -> None:
        """Unplug (``on``) or re-plug ``host``'s cable: a partition that heals."""
        peer = f"p{self.hosts.index(host)}x{self.tag}"[:15]
        _ip("-n", self.switch, "link", "set", peer, "down" if on else "up")

    def close(self) -> None:
        for ns in reversed(self._made):
            _ip("netns", "del", ns, check=False)
        self._made.clear()

    def __enter__(self) -> "NetnsLab":
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()


def swarm_argv(host: Host, role: str, *args: str) -> list[str]:
    """``python -m swarm_runtime <role> ...`` inside ``host``'s namespace."""
    return host.argv([sys.executable, "-m", "swarm_runtime", role, *args])
