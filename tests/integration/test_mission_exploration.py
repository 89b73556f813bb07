"""Landmark exploration (ch. 5) end to end over Zenoh: exploration-quick to termination.

The figures come from the world's ground truth: completion ρ over free space and the
complex's β1 against the number of obstacles. The distributed run must equal the
in-process run of the same resolved scenario.
"""

from __future__ import annotations

import json

import pytest

from tests.conftest import pids_in_session

pytestmark = pytest.mark.timeout(400)


def test_exploration_quick_terminates_and_completes(procs, tmp_path):
    p = procs.swarm("run", "exploration-quick", "--out", str(tmp_path), "--run-id", "eq", "--quiet")
    _, err = p.communicate(timeout=380)
    res = json.loads((tmp_path / "eq" / "result.json").read_text())
    assert p.returncode == 0, err.decode()[-2000:]
    assert res["mission_done"] is True
    m = res["metrics"]
    assert m["completion"] >= 0.95
    assert m["beta1"] == m["holes"] == 0
    assert m["tick"] < res["scenario"]["run"]["max_ticks"]
    assert res["runtime"]["missed_cmds"] == 0
    assert pids_in_session(p.pid) == []
    # the complex and its bearing table are saved with the run for exploitation
    saved = json.loads((tmp_path / "eq" / "landmark_complex.json").read_text())
    assert saved["final"] and len(saved["free_simplices"]) == res["coordinator"]["free_simplices"]
    # the recording verifies
    import subprocess

    v = subprocess.run(["rerun", "rrd", "verify", str(tmp_path / "eq" / "world.rrd")], capture_output=True, text=True, timeout=120)
    assert v.returncode == 0, v.stderr
    from swarm_runtime.inproc import run_inproc
    from swarm_runtime.scenario import load_scenario

    again = run_inproc(load_scenario(str(tmp_path / "eq" / "scenario.toml")))
    assert again["state_digest"] == res["state_digest"]
