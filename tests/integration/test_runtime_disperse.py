"""The distributed runtime end to end: real processes over real Zenoh on loopback.

Every test starts ``swarm run`` (or single roles) as OS processes in their own session,
with an explicit router endpoint on a free port and multicast scouting off, and kills
the whole process group at teardown.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.conftest import pids_in_session, run_pids_alive

pytestmark = pytest.mark.timeout(300)

RESULT_KEYS = {"ok", "mission", "metrics", "state_digest", "runtime", "timing", "scenario", "processes", "run_id"}


def run_swarm(procs, tmp: Path, run_id: str, *extra: str, timeout: float = 240) -> tuple[int, dict, str]:
    p = procs.swarm("run", "disperse", "--out", str(tmp), "--run-id", run_id, "--quiet", *extra)
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    # the launcher is gone: nothing of its session and no process it listed may survive it
    assert pids_in_session(p.pid) == []
    assert run_pids_alive(tmp / run_id / "pids.json") == []
    res = json.loads((tmp / run_id / "result.json").read_text())
    return p.returncode, res, err.decode()


def wait_for(path: Path, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > deadline:
            raise AssertionError(f"{path} did not appear")
        time.sleep(0.1)


def test_disperse_20_agents_200_ticks(procs, tmp_path):
    code, res, err = run_swarm(procs, tmp_path, "disp20", "--robots", "20", "--max-ticks", "200")
    assert code == 0, err
    assert RESULT_KEYS <= set(res), set(res) ^ RESULT_KEYS
    assert res["ok"] is True
    assert res["metrics"]["tick"] == 200
    assert res["runtime"]["missed_cmds"] == 0 and res["runtime"]["late_cmds"] == 0
    assert res["processes"]["count"] == 22  # router + world + 20 agents
    assert res["processes"]["errors"] == {}
    # robots spread out: far fewer neighbours than in the initial cluster, which the pure
    # world rebuilds from the saved scenario (same seed, same placement)
    from world_server.node import build_world

    from swarm_runtime.scenario import load_scenario as _load

    world0, _ = build_world(_load(str(tmp_path / "disp20" / "scenario.toml")))
    initial = [len(f.neighbours) for f in world0.frames().values() if f.deployed]
    assert res["metrics"]["mean_neighbours"] < 0.5 * (sum(initial) / len(initial)), (res["metrics"], initial)
    assert res["metrics"]["share_le_k"] > max(0.2, sum(c <= 3 for c in initial) / len(initial))
    # the resolved scenario is saved next to the result and reloads
    from swarm_runtime.scenario import load_scenario

    again = load_scenario(str(tmp_path / "disp20" / "scenario.toml"))
    assert again["robots"]["count"] == 20 and again["run"]["max_ticks"] == 200
    # every recording verifies
    rrds = sorted((tmp_path / "disp20").glob("*.rrd"))
    assert rrds, "no recording written"
    assert not list((tmp_path / "disp20").glob("*.part"))
    for rrd in rrds:
        v = subprocess.run(["rerun", "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
        assert v.returncode == 0, v.stderr


def test_same_seed_same_result(procs, tmp_path):
    runs = []
    for i in range(2):
        code, res, err = run_swarm(procs, tmp_path, f"det{i}", "--robots", "8", "--max-ticks", "120", "--seed", "7",
                                   "--no-record")
        assert code == 0, err
        runs.append(res)
    a, b = runs
    assert a["state_digest"] == b["state_digest"]
    assert a["metrics"] == b["metrics"]
    assert a["scenario"] == b["scenario"]
    # and a different seed gives a different run
    code, c, err = run_swarm(procs, tmp_path, "det2", "--robots", "8", "--max-ticks", "120", "--seed", "8", "--no-record")
    assert c["state_digest"] != a["state_digest"]


def test_sigkill_three_agents_mid_run(procs, tmp_path, free_port):
    import threading

    from swarm_msgs import Clock
    from swarm_runtime.bus import Bus, BusConfig

    run_id = "faults"
    ep = f"tcp/127.0.0.1:{free_port}"
    procs.swarm("router", "--listen", ep)
    p = procs.swarm("run", "disperse", "--robots", "12", "--max-ticks", "3000", "--out", str(tmp_path),
                    "--run-id", run_id, "--router", ep, "--quiet", "--no-record", "--set", "run.lockstep_timeout=5.0")
    ticking = threading.Event()
    with Bus(BusConfig(connect=[ep]), run_id) as bus:
        # kill once the run is really ticking (every agent joined), whatever the machine's speed
        bus.subscribe(bus.keys.clock(), Clock, lambda k, c: ticking.set() if c.tick >= 20 else None)
        assert ticking.wait(120), "the run never started ticking"
    pids = tmp_path / run_id / "pids.json"
    table = json.loads(pids.read_text())
    victims = [table["agent-2"], table["agent-5"], table["agent-9"]]
    for pid in victims:
        os.kill(pid, signal.SIGKILL)
    _, err = p.communicate(timeout=240)
    res = json.loads((tmp_path / run_id / "result.json").read_text())
    assert res["metrics"]["tick"] == 3000, err
    assert res["metrics"]["failed"] == 3
    assert sorted(res["processes"]["killed_by_signal"]) == ["agent-2", "agent-5", "agent-9"]
    lat = res["runtime"]["drop_latency_s"]
    assert set(lat) == {"2", "5", "9"}
    # dropped through liveliness, never by the 5 s lockstep timeout
    assert res["runtime"]["missed_cmds"] == 0
    assert all(v < 1.5 for v in lat.values()), lat
    assert pids_in_session(p.pid) == [] and run_pids_alive(pids) == []


def test_sigkill_launcher_leaves_no_process(procs, tmp_path):
    run_id = "orphans"
    p = procs.swarm("run", "disperse", "--robots", "10", "--max-ticks", "100000", "--out", str(tmp_path),
                    "--run-id", run_id, "--quiet", "--no-record")
    pids = tmp_path / run_id / "pids.json"
    wait_for(pids)
    time.sleep(2.0)
    assert len(run_pids_alive(pids)) == 12  # router, world, 10 agents
    assert len(pids_in_session(p.pid)) >= 13  # + launcher and its fork server
    os.kill(p.pid, signal.SIGKILL)
    time.sleep(5.0)
    assert run_pids_alive(pids) == []
    assert pids_in_session(p.pid) == []


def test_agent_started_before_router_joins(procs, tmp_path, free_port):
    ep = f"tcp/127.0.0.1:{free_port}"
    run_id = "early"
    scen = tmp_path / "one.toml"
    scen.write_text('[run]\nmission = "disperse"\nmax_ticks = 30\ncoordinator = false\n'
                    '[map]\nname = "quick-room"\n[robots]\ncount = 1\ninitial = "cluster"\n')
    agent = procs.swarm("agent", "--run", run_id, "--connect", ep)  # no --robot-id: asks the world
    time.sleep(2.0)
    assert agent.poll() is None, "agent gave up before the router came up"
    procs.swarm("router", "--listen", ep)
    world = procs.swarm("world", "--run", run_id, "--scenario", str(scen), "--out", str(tmp_path / run_id),
                        "--no-coordinator", "--connect", ep)
    _, err = world.communicate(timeout=120)
    assert world.returncode == 0, err.decode()
    res = json.loads((tmp_path / run_id / "result.json").read_text())
    assert res["metrics"]["tick"] == 30 and res["ok"]
    assert agent.wait(timeout=20) == 0


def test_bad_arguments_exit_2(procs, tmp_path):
    for args in (["run", "no-such-scenario"], ["run", "disperse", "--set", "robots.count=-3"],
                 ["run", "disperse", "--set", "map.name=\"atlantis\""], ["frobnicate"],
                 ["run", "mapping-quick", "--set", "mission.order=\"bogus\""],
                 ["run", "mapping-quick", "--set", "mission.gamma=\"wide\""]):
        p = procs.swarm(*args, "--out", str(tmp_path)) if args[0] == "run" else procs.swarm(*args)
        _, err = p.communicate(timeout=60)
        assert p.returncode == 2, (args, err)
        lines = [ln for ln in err.decode().strip().splitlines() if ln]
        assert len(lines) == 1, lines
        if "mission." in args[-1]:  # a bad mission value names its field, before any process starts
            assert args[-1].split("=")[0] in lines[0], lines
            assert not list(tmp_path.iterdir()), "no run folder for a run that never started"
