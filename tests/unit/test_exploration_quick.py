"""Scenario smoke test: ``exploration-quick`` terminates in-process (World + behaviours + mission).

The truth check (completion ρ of the published complex on free-space samples) uses the
world's landmarks and map, as the judge does.
"""

from __future__ import annotations

import numpy as np
import pytest

from coordinator.exploration.metrics import completion

REGISTRY = {
    "exploration": "coordinator.exploration.mission:ExplorationMission",
    "exploration-random": "coordinator.exploration.baseline:RandomWalkExplorationMission",
    "exploitation": "coordinator.exploration.exploitation:ExploitationMission",
}


@pytest.fixture(autouse=True)
def registered() -> None:
    """Use the registered classes; register them for this test if the registry lacks them."""
    from coordinator.missions import MISSIONS
    from swarm_agents.behaviours import BEHAVIOURS

    for name, path in REGISTRY.items():
        MISSIONS.setdefault(name, path)
        BEHAVIOURS.setdefault(name, "swarm_agents.behaviours.exploration:ExplorationBehaviour")


def visible_sets(run, pts: np.ndarray) -> list[list[int]]:
    import shapely
    from shapely.prepared import prep

    free = prep(run.map.polygon.buffer(1e-7))
    ids, xy = np.asarray(run.world.landmarks.ids), np.asarray(run.world.landmarks.xy)
    r = float(run.sc["sensing"]["landmark_range"])
    out = []
    for p in pts:
        near = np.flatnonzero(np.hypot(*(xy - p).T) <= r)
        out.append([int(ids[j]) for j in near if free.contains(shapely.LineString([tuple(p), tuple(xy[j])]))])
    return out


def test_exploration_quick_terminates_in_process() -> None:
    from swarm_runtime.inproc import InprocRun
    from swarm_runtime.scenario import load_scenario

    sc = load_scenario("exploration-quick", {"run.seed": 42})
    run = InprocRun(sc)
    while run.world.tick < int(sc["run"]["max_ticks"]) and not run.done:
        run.step()
    assert run.done, run.mission.summary()
    assert len(run.mission.frontiers) == 0
    blob = run.coord["landmark_complex"]
    assert blob["final"] and blob["free_simplices"] and blob["blt"]
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = run.map.bounds
    p = rng.uniform([xmin, ymin], [xmax, ymax], (1200, 2))
    p = p[np.asarray(run.map.contains(p), bool)][:400]
    rho = completion(visible_sets(run, p), blob["free_simplices"])
    assert rho > 0.9, rho
    res = run.result()
    assert res["mission_done"]
