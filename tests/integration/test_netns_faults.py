"""Network faults on one host: the in-process switch on the agents' links (``--net-fault``).

Loss here is datagram loss (a sensor frame, a command, an observation or a task simply
vanishes), harsher than a lossy TCP link, where Zenoh's reliable channel loses nothing and a
lost segment is a stall: the lockstep protocol has to notice and re-send (world_server/node.py,
swarm_runtime/rto.py). The namespace tests (test_netns_multihost.py) hurt real TCP links
between emulated hosts.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from swarm_msgs import Keys
from swarm_runtime.netem import _unit

pytestmark = pytest.mark.timeout(300)


def run(procs, tmp: Path, run_id: str, *args: str, scenario: str = "disperse") -> tuple[int, dict, str]:
    p = procs.swarm("run", scenario, "--out", str(tmp), "--run-id", run_id, "--quiet", "--no-record", *args)
    try:
        _, err = p.communicate(timeout=240)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    return p.returncode, json.loads((tmp / run_id / "result.json").read_text()), err.decode()


def seed_losing_first(key: str, loss: float) -> int:
    """A fault seed whose draw drops the first incoming message on ``key`` (see netem._unit)."""
    return next(s for s in range(1, 10_000) if _unit(s, "in:" + key, 0, "loss") < loss)


def test_datagram_loss_is_repaired_and_changes_nothing(procs, tmp_path):
    """10 % datagram loss and 100 ± 20 ms on every agent message: the world re-sends clock
    and frames on its round-trip timer, agents re-send cached answers, the coordinator
    re-sends the lost task; no tick times out, so the run equals the fault-free one."""
    common = ["--robots", "6", "--max-ticks", "12", "--set", "run.lockstep_timeout=10"]
    # the coverage mission sends its first task (robot 0, tick 2): this seed loses it
    seed = seed_losing_first(Keys("lossy").task(0), 0.1)
    code, res, err = run(procs, tmp_path, "lossy", *common, "--net-fault",
                         f"loss=0.1,delay=0.1,jitter=0.02,seed={seed}", scenario="coverage-quick")
    assert code in (0, 1), err  # 1: the mission is not finished after 12 ticks
    code0, ref, err0 = run(procs, tmp_path, "clean", *common, scenario="coverage-quick")
    assert code0 == code, err0
    rt = res["runtime"]
    print("in-process loss:", {k: rt[k] for k in ("missed_cmds", "missed_acks", "late_cmds", "resends",
                                                   "resent_frames", "rtt_cmd", "rtt_ack")},
          "resent tasks", res["coordinator"]["resent_tasks"], res["timing"])
    assert res["metrics"]["tick"] == ref["metrics"]["tick"] == 12
    assert rt["missed_cmds"] == 0 and rt["missed_acks"] == 0 and res["metrics"]["failed"] == 0
    assert rt["resends"] > 0 and rt["resent_frames"] > 0  # losses happened and were repaired
    assert res["coordinator"]["resent_tasks"] >= 1 and ref["coordinator"]["resent_tasks"] == 0
    # every agent message waited 80..120 ms each way: a round trip of about 200 ms was measured
    assert 0.15 <= rt["rtt_cmd"]["srtt_ms"] / 1000 <= 0.6, rt["rtt_cmd"]
    assert res["state_digest"] == ref["state_digest"]
    assert ref["runtime"]["resends"] == 0


def test_partition_that_heals_counts_missed_ticks(procs, tmp_path):
    # 50 ms each way keeps the run ticking at < 10 ticks/s while the partition (3 s .. 9 s
    # after each agent's start) is on
    code, res, err = run(procs, tmp_path, "part", "--robots", "4", "--max-ticks", "120",
                         "--net-fault", "delay=0.05,partition=3:6", "--set", "run.lockstep_timeout=0.5")
    assert code == 0, err
    assert res["ok"] is True and res["metrics"]["tick"] == 120
    rt = res["runtime"]
    assert res["metrics"]["failed"] == 0 and rt["drop_latency_s"] == {}  # nobody lost its token
    # about 6 s of 0.5 s timeouts for each of the 4 robots
    assert rt["missed_cmds"] >= 4 * 6, rt
    print("in-process partition:", rt, res["timing"])

