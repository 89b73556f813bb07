"""The mapping mission (dissertation §4.2, Algorithm 6) end to end in-process on mapping-loop
(28 robots in the 5 m × 4.5 m "quick-loop" room), mapping-quick and mapping-simple seed 1:
the kept robots' Rips sub-complex at their true positions is connected, its β1 equals the
number of holes of the free space, and every kept robot is within r_v of the medial axis."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from scipy.spatial import Voronoi
from shapely.geometry import LineString, Point

from coordinator.mapping.redundant import z2_beta1

pytest.importorskip("world_server.world")


@pytest.fixture()
def registered(monkeypatch: pytest.MonkeyPatch) -> None:
    from coordinator.missions import MISSIONS
    from swarm_agents.behaviours import BEHAVIOURS

    monkeypatch.setitem(MISSIONS, "mapping", MISSIONS.get("mapping", "coordinator.mapping.mission:MappingMission"))
    monkeypatch.setitem(BEHAVIOURS, "mapping", BEHAVIOURS.get("mapping", "swarm_agents.behaviours.mapping:MappingBehaviour"))


def medial_axis_samples(poly, step: float = 0.05, clearance: float = 0.2) -> np.ndarray:
    rings = [poly.exterior, *poly.interiors]
    pts = np.array([r.interpolate(t).coords[0] for r in rings for t in np.arange(0.0, r.length, step)])
    vor = Voronoi(pts)
    return np.array([v for v in vor.vertices if poly.contains(Point(v)) and poly.boundary.distance(Point(v)) > clearance])


def _run_and_judge(name: str, seed: int, codec: bool = True) -> tuple[dict, bool, int, float]:
    """Run a mapping scenario in-process; (summary, connected, β1 of the kept, worst axis distance / r_v).
    ``codec=False`` passes messages as objects (lossless, tests/unit/test_inproc_codec.py; ~4x faster)."""
    from swarm_runtime.inproc import InprocRun
    from swarm_runtime.scenario import load_scenario

    sc = load_scenario(name, {"run.seed": seed})
    run = InprocRun(sc, codec=codec)
    while run.world.tick < int(sc["run"]["max_ticks"]) and not run.done:
        run.step()
    assert run.done
    summary = run.mission.summary()
    kept = summary["kept"]
    st = run.world.state()
    xy = {int(i): np.asarray(p) for i, p in zip(st["ids"], st["xy"])}
    r_v = float(sc["sensing"]["r_v"])
    poly = run.map.polygon
    graph = nx.Graph()
    graph.add_nodes_from(kept)
    graph.add_edges_from(
        (a, b) for a, b in itertools.combinations(kept, 2)
        if np.hypot(*(xy[a] - xy[b])) < r_v and poly.covers(LineString([tuple(xy[a]), tuple(xy[b])]))
    )
    tri = [frozenset(c) for c in nx.enumerate_all_cliques(graph) if len(c) == 3]
    beta1 = z2_beta1(set(graph), [frozenset(e) for e in graph.edges()], tri)
    axis = medial_axis_samples(poly)
    far = max(float(np.min(np.hypot(*(axis - xy[r]).T))) for r in kept) / r_v
    summary["holes"] = run.map.n_holes
    summary["robot_count"] = int(sc["robots"]["count"])
    from world_server.truth.holes import hole_loops, hole_points

    # the loop(s) go round the hole(s), not round free floor
    summary["hole_loops"] = hole_loops(hole_points(run.map), {r: tuple(xy[r]) for r in graph}, graph.edges())
    return summary, nx.is_connected(graph), beta1, far


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_mapping_loop_builds_one_loop_on_the_medial_axis(registered: None) -> None:
    """Seeds 1, 4, 6, 9 and 10, every one. With the scenario's settings (sturdier links,
    ``covered_back``, brakes, the merge rule, both kinds of loop evidence, and the covered
    floor with ``final_cut`` for the finished map) 11 of seeds 1–10 and 42 pass; 10 without
    the last two (seed 9 keeps a ring round floor), 9 without the loop rules (1 loses the
    loop, 10 keeps one more round free floor), and 8 with the mission's defaults when first
    measured."""
    for seed in (1, 4, 6, 9, 10):  # about half a minute each in-process
        summary, connected, beta1, far = _run_and_judge("mapping-loop", seed)
        assert summary["done"] and summary["apgvg_cycles"] >= 2, seed
        assert summary["robots_used"] <= summary["robot_count"]
        assert connected and beta1 == summary["holes"] == summary["hole_loops"], (seed, connected, beta1)
        assert far <= 1.0, (seed, far)


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_mapping_quick_topology_holds_on_most_seeds(registered: None) -> None:
    """Regression guard for the seed study of the README: 8 of seeds 1–10 pass with this
    machine's library versions (9 with the ones it was written with: the runs are chaotic,
    and a change in the last digits of a layout changes which robots stay)."""
    passed = []
    for seed in range(1, 11):
        summary, connected, beta1, far = _run_and_judge("mapping-quick", seed)
        assert far <= 1.0, (seed, far)  # the geometry holds on every seed
        if connected and beta1 == summary["holes"] == summary["hole_loops"]:
            passed.append(seed)
    assert len(passed) >= 8, passed


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_mapping_simple_seed1_keeps_three_loops_on_the_medial_axis(registered: None) -> None:
    """The scenario's seed with its settings, the axis phase included (Round 11 of
    docs/mapping-rounds.md): β0 = 1, β1 = 3, all three round the holes, and every kept robot
    within r_v of the medial axis (measured 0.87 r_v; 1.97 r_v with 18 robots beyond
    without the axis phase). Some five minutes in-process."""
    summary, connected, beta1, far = _run_and_judge("mapping-simple", 1, codec=False)
    assert summary["done"] and summary["axis_trips"] > 0
    assert connected and beta1 == summary["holes"] == summary["hole_loops"] == 3, (connected, beta1)
    assert far <= 1.0, far
