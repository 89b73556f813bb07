"""Topological mapping (ch. 4) end to end over Zenoh: mapping-quick with one OS process per robot.

Judged by the world's ground truth (result.json): the kept robots' true visibility
sub-complex is connected, its β1 is the number of holes of the free space (one), every kept
robot lies within r_v of the medial axis, the map is written to the run folder, and the
distributed run reproduces the in-process run of the same resolved scenario exactly.
"""

from __future__ import annotations

import json

import pytest

from tests.conftest import pids_in_session


# The scenario's seed 1 passes the truth check; over seeds 1-10, 8 do (README, Mapping).
# Lockstep makes the run deterministic, so this is a regression test of seed 1, not a
# claim about the pass rate. About 50 s.
@pytest.mark.timeout(900)
def test_mapping_quick_builds_a_gvg_with_the_right_topology(procs, tmp_path):
    p = procs.swarm("run", "mapping-quick", "--out", str(tmp_path), "--run-id", "mq", "--quiet")
    _, err = p.communicate(timeout=600)
    res = json.loads((tmp_path / "mq" / "result.json").read_text())
    # the same seed in-process gives the very same final state (checked first: it tells a
    # wrong map from a distributed run that went another way)
    from swarm_runtime.inproc import run_inproc
    from swarm_runtime.scenario import load_scenario

    again = run_inproc(load_scenario(str(tmp_path / "mq" / "scenario.toml")))
    assert again["state_digest"] == res["state_digest"]
    assert p.returncode == 0, err.decode()[-2000:]
    assert res["mission_done"] is True
    m = res["metrics"]
    assert m["kept_beta0"] == 1 and m["kept_beta1"] == m["holes"] == 1
    assert m["kept_hole_loops"] == 1  # and that loop goes round the obstacle
    assert m["share_within_rv_of_medial_axis"] == 1.0
    assert m["apgvg_cycles"] >= 2  # the robots ran out once: stitching was exercised
    assert m["kept_robots"] <= m["robots_used"] <= res["scenario"]["robots"]["count"]
    assert m["tick"] < res["scenario"]["run"]["max_ticks"]
    assert res["runtime"]["missed_cmds"] == 0
    graph = json.loads((tmp_path / "mq" / "apgvg.json").read_text())
    assert (tmp_path / "mq" / "apgvg.graphml").exists()
    assert pids_in_session(p.pid) == []
    assert again["metrics"]["kept_robots"] == m["kept_robots"] == len(graph["nodes"])


# The axis phase after Algorithm 6 (coordinator/mapping/tighten.py) over Zenoh: mapping-quick
# passes geometry without it, so a tolerance of 0.4 links makes it move the map's robots
# the coordinator's estimate puts farthest off the axis (seed 1 in-process: one trip, one
# robot placed, then one map robot slides, with slide_tol 0.3). Its trips, placements,
# collapses and slides must leave the same map topology, every
# kept robot within r_v of the true axis, and the distributed run must reproduce the
# in-process one. About 50 s.
@pytest.mark.timeout(900)
def test_mapping_quick_with_the_axis_phase_over_zenoh(procs, tmp_path):
    p = procs.swarm("run", "mapping-quick", "--out", str(tmp_path), "--run-id", "mqa", "--quiet",
                    "--set", "mission.axis_shift=10", "--set", "mission.axis_tol=0.4",
                    "--set", "mission.axis_slide=2", "--set", "mission.slide_tol=0.3")
    _, err = p.communicate(timeout=600)
    res = json.loads((tmp_path / "mqa" / "result.json").read_text())
    from swarm_runtime.inproc import run_inproc
    from swarm_runtime.scenario import load_scenario

    again = run_inproc(load_scenario(str(tmp_path / "mqa" / "scenario.toml")))
    assert again["state_digest"] == res["state_digest"]
    assert p.returncode == 0, err.decode()[-2000:]
    m = res["metrics"]
    assert m["axis_trips"] >= 1 and m["axis_placed"] >= 1 and m["axis_slides"] >= 1  # the phase moved the map
    assert m["kept_beta0"] == 1 and m["kept_beta1"] == m["holes"] == m["kept_hole_loops"] == 1
    assert m["share_within_rv_of_medial_axis"] == 1.0
    assert res["runtime"]["missed_cmds"] == 0
    assert pids_in_session(p.pid) == []
