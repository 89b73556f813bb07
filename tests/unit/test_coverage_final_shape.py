"""``final_shape`` in the coverage mission: in-process ``coverage-quick`` judged by the world's truth.

The shape-based redundancy test (``coordinator.coverage.shape``) runs at termination; the
robots it keeps must still cover the room in the world (line of sight included), and the
fence robots must all stay.
"""

from __future__ import annotations

import numpy as np

from swarm_runtime.inproc import InprocRun
from swarm_runtime.scenario import load_scenario
from world_server.truth.coverage import coverage_fraction


def test_coverage_quick_with_final_shape_keeps_coverage_in_truth() -> None:
    sc = load_scenario("coverage-quick", {"run.seed": 1, "mission.final_shape": True})
    run = InprocRun(sc)
    while not run.done and run.world.tick < 20000:
        run.step()
    assert run.done
    mission = run.mission
    redundant = set(mission.redundant)
    assert redundant, "the quick room's lattice has room for at least one redundant robot"
    fence = mission.fence
    assert not redundant & (fence.frontier_vertices | fence.obstacle_vertices)
    st = run.world.state()
    live = np.asarray(st["deployed"]) & ~np.asarray(st["failed"])
    ids = [int(i) for i, k in zip(st["ids"], live) if k]
    xy = np.asarray(st["xy"])[live]
    keep = np.array([p for i, p in zip(ids, xy) if i not in redundant])
    assert len(keep) == len(ids) - len(redundant & set(ids))
    assert coverage_fraction(run.map, xy, float(sc["sensing"]["r_v"])) >= 0.99
    assert coverage_fraction(run.map, keep, float(sc["sensing"]["r_v"])) >= 0.99
