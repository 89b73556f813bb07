"""Malformed messages on every subscribed key: dropped, counted, and the run unchanged."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import msgpack
import numpy as np
import pytest

from swarm_msgs import Keys
from swarm_runtime.bus import Bus, BusConfig

pytestmark = pytest.mark.timeout(300)

N = 6


def bad_payloads(rng: np.random.Generator) -> list[bytes]:
    return [
        rng.bytes(int(rng.integers(1, 64))),  # random bytes
        msgpack.packb({"v": 1, "t": "Command", "robot_id": "three", "tick": 0}),  # wrong types
        msgpack.packb({"v": 1, "t": "SensorFrame", "robot_id": 1, "tick": 10**6, "time": 0.0,
                       "neighbours": [[1, 0.5]] * 5000}),  # oversized list
        msgpack.packb({"v": 1, "t": "Command", "robot_id": 1, "tick": 10**6, "vx": math.nan, "vy": 0.0}),  # NaN
        msgpack.packb({"v": 7, "t": "Blob", "kind": "x", "tick": 0, "data": {}}),  # wrong schema version
        msgpack.packb([1, 2, 3]),  # not a map
    ]


def run(procs, tmp: Path, run_id: str, port: int, inject: bool) -> tuple[dict, dict[str, int]]:
    ep = f"tcp/127.0.0.1:{port}"
    procs.swarm("router", "--listen", ep)
    p = procs.swarm("run", "disperse", "--robots", str(N), "--max-ticks", "5000", "--router", ep, "--out", str(tmp),
                    "--run-id", run_id, "--quiet", "--no-record", "--set", "run.coordinator=true",
                    "--set", "run.seed=3")
    sent = {"world": 0, "coordinator": 0, "agents": 0}
    if inject:
        import threading

        from swarm_msgs import Clock

        k = Keys(run_id)
        rng = np.random.default_rng(0)
        ticking = threading.Event()
        with Bus(BusConfig(connect=[ep]), run_id) as bus:
            # inject once the run is ticking: every process has declared its subscriptions
            bus.subscribe(k.clock(), Clock, lambda key, c: ticking.set() if c.tick >= 20 else None)
            assert ticking.wait(120), "the run never started ticking"
            for rid in range(N):
                for payload in bad_payloads(rng):
                    bus.put_raw(k.cmd(rid), payload)
                    sent["world"] += 1
                    bus.put_raw(k.sense(rid), payload)
                    sent["agents"] += 1
                    bus.put_raw(k.task(rid), payload)  # the agent and the world both listen
                    sent["agents"] += 1
                    sent["world"] += 1
                    bus.put_raw(k.obs(rid), payload)
                    sent["coordinator"] += 1
            for payload in bad_payloads(rng):
                bus.put_raw(k.clock(), payload)  # agents do not subscribe to the clock
                sent["coordinator"] += 1
                bus.put_raw(k.coord_ack(), payload)
                sent["world"] += 1
                bus.put_raw(k.coord("complex"), payload)
                sent["world"] += 1
                bus.put_raw(k.control("stop"), payload)  # agents and the coordinator listen
                sent["agents"] += N
                sent["coordinator"] += 1
                bus.query(k.register(), payload, timeout=2.0)
                sent["world"] += 1
            time.sleep(0.5)
            assert p.poll() is None, "the run ended before all bad samples were sent: make it longer"
    _, err = p.communicate(timeout=240)
    assert p.returncode == 0, err.decode()
    return json.loads((tmp / run_id / "result.json").read_text()), sent


def test_malformed_samples_dropped_counted_and_harmless(procs, tmp_path):
    from swarm_runtime.launcher import free_port

    clean, _ = run(procs, tmp_path, "clean", free_port(), inject=False)
    dirty, sent = run(procs, tmp_path, "dirty", free_port(), inject=True)
    # nobody crashed, and the run is the same as without the garbage
    assert dirty["ok"] and clean["ok"]
    assert dirty["processes"]["errors"] == {} and dirty["processes"]["crashed"] == []
    assert dirty["state_digest"] == clean["state_digest"]
    assert dirty["metrics"] == clean["metrics"]
    # every bad sample was counted by the process that received it
    assert clean["runtime"]["bad_samples_total"] == 0
    assert dirty["runtime"]["bad_samples_total"] == sent["world"], dirty["runtime"]["bad_samples"]
    assert dirty["coordinator"]["bad_samples"] == sent["coordinator"]
    assert dirty["coordinator"]["agent_bad_samples"] == sent["agents"]
