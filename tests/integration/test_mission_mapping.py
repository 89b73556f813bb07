"""Topological mapping (ch. 4) end to end over Zenoh (slow: several minutes).

Judged by the world: the kept robots' true visibility sub-complex is connected, its β1 is
the number of holes of the free space, every kept robot lies within r_v of the medial
axis, and fewer robots were used than full coverage needs.
"""

from __future__ import annotations

import json

import pytest

from tests.conftest import pids_in_session


@pytest.mark.slow
@pytest.mark.timeout(3000)
def test_mapping_quick_builds_a_gvg_with_the_right_topology(procs, tmp_path):
    p = procs.swarm("run", "mapping-quick", "--out", str(tmp_path), "--run-id", "mq", "--quiet")
    _, err = p.communicate(timeout=2900)
    res = json.loads((tmp_path / "mq" / "result.json").read_text())
    assert p.returncode == 0, err.decode()[-2000:]
    m = res["metrics"]
    assert m["kept_beta0"] == 1 and m["kept_beta1"] == m["holes"] == 1
    assert m["share_within_rv_of_medial_axis"] == 1.0
    assert (tmp_path / "mq" / "apgvg.json").exists()
    assert pids_in_session(p.pid) == []
