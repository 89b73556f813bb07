"""Network faults on one host: the in-process switch on the agents' links (``--net-fault``).

Loss here is datagram loss (a sensor frame or a command simply vanishes), harsher than a
lossy TCP link, so the lockstep protocol has to time out and recover. The namespace tests
(test_netns_multihost.py) hurt real links between emulated hosts.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

pytestmark = pytest.mark.timeout(300)


def run(procs, tmp: Path, run_id: str, *args: str) -> tuple[int, dict, str]:
    p = procs.swarm("run", "disperse", "--out", str(tmp), "--run-id", run_id, "--quiet", "--no-record", *args)
    try:
        _, err = p.communicate(timeout=240)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    return p.returncode, json.loads((tmp / run_id / "result.json").read_text()), err.decode()


def test_loss_and_delay_on_agent_links_still_terminate(procs, tmp_path):
    code, res, err = run(procs, tmp_path, "lossy", "--robots", "4", "--max-ticks", "40",
                         "--net-fault", "loss=0.1,delay=0.1,jitter=0.02,seed=1",
                         "--set", "run.lockstep_timeout=0.6")
    assert code == 0, err
    assert res["ok"] is True and res["metrics"]["tick"] == 40
    assert res["metrics"]["failed"] == 0
    rt = res["runtime"]
    # 10 % of frames and of commands were lost: the world re-sent clock and frames to the
    # silent robots, they re-sent their cached commands, and no tick had to time out
    assert rt["resends"] > 0, rt
    assert rt["missed_cmds"] == 0, rt
    print("in-process loss:", rt, res["timing"])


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

