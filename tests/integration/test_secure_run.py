"""``swarm run --secure``: a rogue process holding robot 0's credentials attacks a live run.

It listens to the clock and, every tick, publishes full-speed commands and forged
observations as robot 3, and subscribes to ground truth. With the run's ACL none of it
arrives: the run is identical (same state digest) to an unattacked secure run, the world
counts no bad sample, and the rogue receives no truth while it does receive the clock.
"""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest

from swarm_msgs import Blob, Clock, Command, Keys, Observation, SensorFrame
from swarm_runtime.bus import Bus, BusConfig

pytestmark = pytest.mark.timeout(300)

ARGS = ["--robots", "6", "--max-ticks", "150", "--seed", "4", "--quiet", "--no-record", "--secure", "--tls",
        "--set", "run.coordinator=true"]


def wait_for(path: Path, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} did not appear"
        time.sleep(0.05)


def result(tmp: Path, run_id: str) -> dict:
    return json.loads((tmp / run_id / "result.json").read_text())


def test_rogue_agent_achieves_nothing_and_the_mission_completes(procs, tmp_path):
    clean = procs.swarm("run", "disperse", "--out", str(tmp_path), "--run-id", "clean", *ARGS)
    clean.communicate(timeout=240)
    ref = result(tmp_path, "clean")
    assert ref["ok"] is True

    run_id = "attacked"
    p = procs.swarm("run", "disperse", "--out", str(tmp_path), "--run-id", run_id, *ARGS)
    wait_for(tmp_path / run_id / "pids.json")
    # the router's endpoint is on the world's command line (pids.json has its pid)
    pids = json.loads((tmp_path / run_id / "pids.json").read_text())
    cmd = Path(f"/proc/{pids['world']}/cmdline").read_bytes().split(b"\0")
    endpoint = cmd[cmd.index(b"--connect") + 1].decode()
    k = Keys(run_id)
    rogue = Bus(BusConfig(connect=[endpoint], config_file=str(tmp_path / run_id / "secrets" / "robot-0.json")), run_id)
    seen = {"clock": 0, "truth": 0, "sense3": 0, "obs": 0}
    lock = threading.Lock()

    def count(name):
        def h(key, msg):
            with lock:
                seen[name] += 1
        return h

    def on_clock(key: str, c: Clock) -> None:
        count("clock")(key, c)
        rogue.put(k.cmd(3), Command(robot_id=3, tick=c.tick, vx=0.3, vy=0.3))
        rogue.put(k.obs(3), Observation(robot_id=3, tick=c.tick, neighbours=(), touch=(False,) * 8,
                                        landmarks=(), status="moving", task_seq=0, compass=None, info={"forged": 1.0}))
        rogue.put(k.truth("metrics"), Blob(kind="metrics", tick=c.tick, data={"forged": 1.0}))

    def not_own(name, own):  # a client gets its own puts locally, without the router
        def h(key, msg):
            if not own(msg):
                count(name)(key, msg)
        return h

    try:
        rogue.subscribe(k.clock(), Clock, on_clock)
        rogue.subscribe(k.truth_all(), Blob, not_own("truth", lambda m: "forged" in m.data))
        rogue.subscribe(k.sense(3), SensorFrame, count("sense3"))
        rogue.subscribe(k.all_obs(), Observation, not_own("obs", lambda m: "forged" in m.info))
        _, err = p.communicate(timeout=240)
    finally:
        rogue.close()
    res = result(tmp_path, run_id)
    assert res["ok"] is True and res["metrics"]["tick"] == 150, err
    assert seen["clock"] > 50  # the rogue was there, ticking along ...
    assert seen["truth"] == 0 and seen["sense3"] == 0  # ... but saw no truth and no other robot's frames
    assert seen["obs"] == 0
    # nothing it sent arrived: the run is the unattacked run
    assert res["state_digest"] == ref["state_digest"]
    assert res["metrics"] == ref["metrics"]
    assert res["runtime"]["bad_samples_total"] == 0 and rogue.bad.total == 0
    assert res["coordinator"]["bad_samples"] == 0
