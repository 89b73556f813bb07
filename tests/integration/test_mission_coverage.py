"""Coverage (ch. 3) end to end: coverage-quick with one OS process per robot over Zenoh.

Judged by the world's ground truth (result.json), not by the coordinator's belief; the
distributed run must also reproduce the in-process run of the same scenario exactly.
"""

from __future__ import annotations

import json

import pytest

from tests.conftest import pids_in_session

pytestmark = pytest.mark.timeout(600)


def test_coverage_quick_terminates_with_full_coverage(procs, tmp_path):
    p = procs.swarm("run", "coverage-quick", "--out", str(tmp_path), "--run-id", "cq", "--quiet")
    _, err = p.communicate(timeout=580)
    res = json.loads((tmp_path / "cq" / "result.json").read_text())
    assert p.returncode == 0, err.decode()[-2000:]
    assert res["mission_done"] is True
    m = res["metrics"]
    assert m["coverage"] >= 0.99
    assert m["robots_used"] <= res["scenario"]["robots"]["count"]
    # economy (§3.4.2): robots used against the hexagonal packing of the free area (seed 1
    # uses 10 for 9; the spacing near r_v comes from the scale correction of §3.3.2)
    assert m["robots_used"] <= 1.5 * m["hex_packing_count"]
    assert res["runtime"]["missed_cmds"] == 0
    assert pids_in_session(p.pid) == []
    # the same seed in-process gives the very same final state
    from swarm_runtime.inproc import run_inproc
    from swarm_runtime.scenario import load_scenario

    again = run_inproc(load_scenario(str(tmp_path / "cq" / "scenario.toml")))
    assert again["state_digest"] == res["state_digest"]
    assert again["metrics"]["coverage"] == m["coverage"]
