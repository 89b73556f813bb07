"""Topology-preserving release of free robots and thinning of the finished map
(coordinator.mapping.retract; dissertation §4.1 "deformation retract", Fig 4.6), checked with
gudhi Betti numbers on grid and random Rips graphs."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from coordinator.mapping.redundant import is_redundant, remove_redundant_vertices
from coordinator.mapping.retract import prune_dead_ends, release_free, thin_map
from coordinator.mapping.wavefront import compute_gvg
from tests.unit.test_mapping_wavefront import flag_betti, room_with_square_obstacle


def test_a_wall_merged_with_the_obstacle_loses_the_loop_and_the_release_restores_it() -> None:
    # mapping-quick seed 1: the bottom wall and the obstacle got one label (an obstacle
    # 1-simplex bridged them), no fronts collided below the obstacle and the map had β1 = 0
    graph, seg, _ = room_with_square_obstacle()
    merged = [seg[0] | seg[4], seg[1], seg[2], seg[3]]
    wave = compute_gvg(graph, merged)
    tips = {v for v in wave.vertices if wave.g[v] == 0}
    gvg = remove_redundant_vertices(wave.vertices, graph, g=wave.g, protected=tips)
    assert flag_betti(graph, gvg) == [1, 0]
    released, retained = release_free(graph, gvg, set(graph) - gvg, wave.g)
    assert released | retained == set(graph) - gvg and not released & retained
    assert flag_betti(graph, gvg | retained) == [1, 1]
    # one thin path round the bottom of the obstacle (rows 6–8, columns 6–8), away from
    # the walls and the obstacle: lowest g leaves first
    assert len(retained) <= 11
    assert all(y <= 6 for _, y in retained)
    assert all(wave.g[v] >= 1 for v in retained)  # none on a wall or the obstacle ring


def random_rips(seed: int, n: int, radius: float) -> nx.Graph:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 4, size=(n, 2))
    # two square holes: points inside are dropped, edges through them are blocked
    holes = [(1.0, 1.0, 1.6, 1.6), (2.4, 2.2, 3.0, 2.9)]

    def inside(p):
        return any(a <= p[0] <= c and b <= p[1] <= d for a, b, c, d in holes)

    pts = np.array([p for p in pts if not inside(p)])
    graph = nx.Graph()
    graph.add_nodes_from(range(len(pts)))
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            if np.hypot(*(pts[i] - pts[j])) < radius:
                if not any(inside(pts[i] + t * (pts[j] - pts[i])) for t in np.linspace(0, 1, 21)):
                    graph.add_edge(i, j)
    return graph.subgraph(max(nx.connected_components(graph), key=len)).copy()


@pytest.mark.parametrize("seed", range(6))
def test_release_keeps_the_betti_numbers_of_the_whole_complex(seed: int) -> None:
    graph = random_rips(seed, 90, 0.75)
    rng = np.random.default_rng(100 + seed)
    nodes = sorted(graph)
    keep = set(rng.choice(nodes, size=8, replace=False).tolist())
    g = {v: float(rng.integers(0, 4)) for v in nodes}
    released, retained = release_free(graph, keep, set(nodes) - keep, g)
    assert flag_betti(graph, keep | retained) == flag_betti(graph, nodes)
    assert len(released) > len(retained)  # it is a thinning, not a copy


@pytest.mark.parametrize("seed", range(4))
def test_thin_map_keeps_topology_and_protected_robots_and_leaves_nothing_redundant(seed: int) -> None:
    graph = random_rips(seed, 90, 0.75)
    nodes = set(graph)
    protected = set(sorted(nodes)[:5])
    thin = thin_map(graph, nodes, {v: 0.0 for v in nodes}, protected)
    assert flag_betti(graph, thin) == flag_betti(graph, nodes)
    assert protected <= thin and len(thin) < len(nodes)

    def tri(a, b, c):
        return graph.has_edge(a, b) and graph.has_edge(b, c) and graph.has_edge(a, c)

    assert not any(is_redundant(v, thin, graph, tri) for v in thin - protected)


def test_trimming_the_last_frontier_drops_only_its_hanging_chains() -> None:
    """Mapping stopped: a ring (the map's loop, GVG robots 0–5) with a GVG branch 6–7 ending
    at frontier robots 8–9, and a chain of frontier robots 10–12 hanging off robot 3. With
    the GVG robots kept (``trim_frontier``), the frontier chain 10–12 and the frontier end
    8–9 go; the branch 6–7 stays, and the ring's β0, β1 do not change."""
    g = nx.cycle_graph(6)
    g.add_edges_from([(0, 6), (6, 7), (7, 8), (8, 9), (3, 10), (10, 11), (11, 12)])
    gvg = set(range(8))
    left = prune_dead_ends(g, set(g), gvg)
    assert left == gvg
    sub = g.subgraph(left)
    assert nx.is_connected(sub) and len(nx.cycle_basis(sub)) == 1
    # with the frontier protected (the old final pass) nothing goes
    assert prune_dead_ends(g, set(g), {8, 9, 10, 11, 12}) == set(g)
