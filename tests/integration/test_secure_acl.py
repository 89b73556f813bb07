"""The generated ACL and credentials, enforced by a real router over real Zenoh connections.

A Python router runs with the run's ``router.json`` (usrpwd dictionary + default-deny ACL,
optionally mTLS); the test opens the connections a world and two robots would, and checks
what the router lets through: nothing a robot must not send or see arrives anywhere.
"""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from swarm_msgs import Blob, Command, Keys, SensorFrame
from swarm_runtime.bus import Bus, BusConfig
from swarm_runtime.security import RunSecrets, generate_secrets

pytestmark = pytest.mark.timeout(120)

RUN = "acl"


class Inbox:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.got: dict[str, list[tuple[str, Any]]] = {}

    def on(self, name: str):
        def h(key: str, msg: Any) -> None:
            with self.lock:
                self.got.setdefault(name, []).append((key, msg))

        return h

    def __getitem__(self, name: str) -> list[tuple[str, Any]]:
        with self.lock:
            return list(self.got.get(name, []))


def start_router(procs, sec: RunSecrets, port: int) -> str:
    ep = sec.endpoint("127.0.0.1", port)
    procs.swarm("router", "--listen", ep, "--zenoh-config", str(sec.config_for("router")), "--log-level", "ERROR")
    return ep


def client(ep: str, sec: RunSecrets, ident: str, **kw: Any) -> Bus:
    return Bus(BusConfig(connect=[ep], config_file=str(sec.config_for(ident)), **kw), RUN)


def refused(cfg: BusConfig) -> bool:
    cfg.extra.update({"connect/timeout_ms": 1500, "connect/exit_on_failure": True})
    try:
        b = Bus(cfg, RUN)
    except Exception:
        return True
    b.close()
    return False


def cmd(rid: int, tick: int) -> Command:
    return Command(robot_id=rid, tick=tick, vx=0.1, vy=0.0)


def frame(rid: int, tick: int) -> SensorFrame:
    return SensorFrame(robot_id=rid, tick=tick, time=0.1 * tick)


@pytest.fixture(params=["tcp", "tls"])
def secured(request, procs, tmp_path, free_port):
    tls = request.param == "tls"
    sec = generate_secrets(tmp_path / "secrets", RUN, [0, 1], tls=tls)
    ep = start_router(procs, sec, free_port)
    return sec, ep


def test_robot_cannot_impersonate_or_read_truth(secured):
    sec, ep = secured
    k = Keys(RUN)
    box = Inbox()
    world = client(ep, sec, "world")
    r0 = client(ep, sec, "robot-0")
    r1 = client(ep, sec, "robot-1")
    coord = client(ep, sec, "coordinator")
    try:
        world.subscribe(k.all_cmd(), Command, box.on("world-cmd"))
        world.subscribe(k.all_obs(), Command, box.on("world-obs"))
        world.subscribe(k.truth_all(), Blob, box.on("world-truth"))
        alive: list[tuple[str, bool]] = []
        world.watch_alive(k.alive_all(), lambda key, a: alive.append((key, a)))
        world.queryable(k.register(), lambda payload: b"registered")
        r0.subscribe(k.truth_all(), Blob, box.on("r0-truth"))
        r0.subscribe(k.sense(1), SensorFrame, box.on("r0-sense1"))
        r0.subscribe(k.task(1), SensorFrame, box.on("r0-task1"))
        r0.subscribe(k.sense(0), SensorFrame, box.on("r0-sense0"))
        r0.subscribe(k.clock(), Blob, box.on("r0-clock"))
        r1.subscribe(k.sense(1), SensorFrame, box.on("r1-sense1"))
        coord.subscribe(k.truth_all(), Blob, box.on("coord-truth"))
        coord.subscribe(k.all_obs(), Command, box.on("coord-obs"))
        r0.token("agent", 0)
        r0.token("agent", 1)  # not its own: denied
        time.sleep(1.0)
        for t in range(3):
            r0.put(k.cmd(0), cmd(0, t))  # allowed
            r0.put(k.cmd(1), cmd(1, 100 + t))  # publish as robot 1: denied
            r0.put(k.obs(1), cmd(1, 100 + t))  # observation as robot 1: denied
            r0.put(k.truth("metrics"), Blob(kind="forged", tick=t, data={}))  # denied
            world.put(k.sense(0), frame(0, t))
            world.put(k.sense(1), frame(1, t))
            world.put(k.truth("metrics"), Blob(kind="metrics", tick=t, data={}))
            world.put(k.clock(), Blob(kind="clock", tick=t, data={}))
            time.sleep(0.05)
        time.sleep(1.0)
        # robot 0's own traffic flows
        assert [m.tick for _, m in box["world-cmd"]] == [0, 1, 2]
        assert {key for key, _ in box["world-cmd"]} == {k.cmd(0)}
        assert len(box["r0-sense0"]) == 3 and len(box["r0-clock"]) == 3
        assert len(box["r1-sense1"]) == 3
        # ... and nothing it forged or must not see
        assert box["world-obs"] == [] and box["coord-obs"] == []
        assert [m.kind for _, m in box["world-truth"]] == ["metrics"] * 3
        assert box["r0-sense1"] == [] and box["r0-task1"] == []
        assert {m.kind for _, m in box["r0-truth"]} <= {"forged"}  # only its own puts, delivered locally
        assert box["coord-truth"] == []
        assert [key for key, a in alive if a] == [k.alive("agent", 0)]
        # the register queryable answers robots
        assert r0.query(k.register(), b"", timeout=3.0) == [b"registered"]
    finally:
        for b in (world, r0, r1, coord):
            b.close()


def test_wrong_or_missing_credentials_cannot_join(secured, tmp_path):
    sec, ep = secured
    import json

    good = json.loads(sec.config_for("robot-0").read_text())
    tls_keys = {f"transport/link/tls/{k}": v for k, v in good["transport"].get("link", {}).get("tls", {}).items()}
    # wrong password for a known user
    assert refused(BusConfig(connect=[ep], user="robot-0", password="not-the-password", extra=dict(tls_keys)))
    # unknown user
    assert refused(BusConfig(connect=[ep], user="mallory", password="x", extra=dict(tls_keys)))
    # no credentials at all
    assert refused(BusConfig(connect=[ep], extra=dict(tls_keys)))
    # the right credentials join
    assert not refused(BusConfig(connect=[ep], config_file=str(sec.config_for("robot-0"))))
    if sec.tls:
        # right password but no client certificate: mTLS refuses the link
        no_cert = {k: v for k, v in tls_keys.items() if "connect_" not in k}
        assert refused(BusConfig(connect=[ep], user="robot-0", password=good["transport"]["auth"]["usrpwd"]["password"],
                                 extra=no_cert))
        # a certificate from another CA is refused too
        other = generate_secrets(tmp_path / "other", RUN, [0], tls=True)
        assert refused(BusConfig(connect=[ep], config_file=str(other.config_for("robot-0"))))


def test_tls_identity_is_bound_to_the_certificate(procs, tmp_path, free_port):
    """robot-0's password with robot-1's certificate matches no ACL subject: nothing passes."""
    import json

    sec = generate_secrets(tmp_path / "secrets", RUN, [0, 1], tls=True)
    ep = start_router(procs, sec, free_port)
    k = Keys(RUN)
    r0 = json.loads(sec.config_for("robot-0").read_text())
    r1 = json.loads(sec.config_for("robot-1").read_text())
    mixed = r0
    mixed["transport"]["link"] = r1["transport"]["link"]
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(mixed))
    box = Inbox()
    world = client(ep, sec, "world")
    try:
        world.subscribe(k.all_cmd(), Command, box.on("cmd"))
        spoof = Bus(BusConfig(connect=[ep], config_file=str(path)), RUN)
        try:
            time.sleep(0.8)
            for t in range(3):
                spoof.put(k.cmd(0), cmd(0, t))
                spoof.put(k.cmd(1), cmd(1, t))
            time.sleep(1.0)
        finally:
            spoof.close()
        assert box["cmd"] == []
    finally:
        world.close()
