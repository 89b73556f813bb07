"""ComputeGVG, the labelled wavefront of Algorithm 5, and the redundant-vertex post-check of
Fig 4.6 (dissertation §4.2.1), on grid graphs with independent oracles (breadth-first
distances from networkx, Betti numbers from gudhi)."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coordinator.mapping.redundant import is_redundant, remove_redundant_vertices, z2_beta1
from coordinator.mapping.wavefront import compute_gvg
from tests.unit.flag_oracle import flag_tree


def king_grid(nx_: int, ny: int, blocked: set[tuple[int, int]] = frozenset()) -> nx.Graph:
    """8-connected grid of free cells: a stand-in for a dense Rips 1-skeleton."""
    graph = nx.Graph()
    cells = [(x, y) for x in range(nx_) for y in range(ny) if (x, y) not in blocked]
    graph.add_nodes_from(cells)
    for x, y in cells:
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            other = (x + dx, y + dy)
            if other in graph:
                graph.add_edge((x, y), other)
    return graph


def flag_betti(graph: nx.Graph, vertices) -> list[int]:
    """β0, β1 of the clique complex (dim ≤ 2) induced on ``vertices`` (gudhi oracle)."""
    tree, _ = flag_tree(graph.subgraph(vertices))
    tree.compute_persistence(persistence_dim_max=True)
    betti = tree.betti_numbers() + [0, 0]
    return betti[:2]


def test_strip_between_two_walls_odd_width_gives_the_middle_line() -> None:
    graph = nx.grid_2d_graph(12, 7)
    walls = [{(x, 0) for x in range(12)}, {(x, 6) for x in range(12)}]
    wave = compute_gvg(graph, walls)
    assert set(wave.vertices) == {(x, 3) for x in range(12)}
    assert all(wave.g[(x, y)] == min(y, 6 - y) for x, y in graph)


def test_strip_even_width_on_a_king_grid_gives_one_robot_per_column_connected() -> None:
    graph = king_grid(12, 8)
    walls = [{(x, 0) for x in range(12)}, {(x, 7) for x in range(12)}]
    wave = compute_gvg(graph, walls)
    gvg = set(wave.vertices)
    assert all(y in (3, 4) for _, y in gvg)
    assert {x for x, _ in gvg} == set(range(12))
    thin = remove_redundant_vertices(gvg, graph, g=wave.g)
    assert nx.is_connected(graph.subgraph(thin))
    assert {x for x, _ in thin} == set(range(12))


def test_distances_and_collision_rule_against_breadth_first_oracle() -> None:
    blocked = {(x, y) for x in range(5, 8) for y in range(4, 7)}
    graph = king_grid(14, 11, blocked)
    segments = [
        {(x, 0) for x in range(14)},
        {(x, 10) for x in range(14)},
        {v for v in graph if any(math.dist(v, b) < 1.5 for b in blocked)},
    ]
    wave = compute_gvg(graph, segments)
    sources = set().union(*segments)
    oracle = nx.multi_source_dijkstra_path_length(graph, sources)
    assert all(wave.g[v] == oracle[v] for v in graph)
    per_segment = [nx.multi_source_dijkstra_path_length(graph, s) for s in segments]
    for v in graph:  # the label is a nearest segment
        assert per_segment[wave.label[v]][v] == wave.g[v]
    for q in wave.vertices:  # a GVG robot is within one hop of equidistance to two segments
        assert any(
            k != wave.label[q] and per_segment[k].get(q, math.inf) <= wave.g[q] + 1
            for k in range(len(segments))
        )
    # a robot strictly closer (by 2 or more hops) to its own segment than to every other is not on the GVG
    for v in graph:
        others = [per_segment[k].get(v, math.inf) for k in range(len(segments)) if k != wave.label[v]]
        if min(others) >= wave.g[v] + 2:
            assert v not in wave.vertices


def room_with_square_obstacle():
    n = 15
    blocked = {(x, y) for x in range(6, 9) for y in range(6, 9)}
    graph = king_grid(n, n, blocked)
    walls = [
        {(x, 0) for x in range(n)},
        {(n - 1, y) for y in range(1, n)},
        {(x, n - 1) for x in range(n - 1)},
        {(0, y) for y in range(1, n - 1)},
    ]
    ring = {v for v in graph if max(abs(v[0] - 7), abs(v[1] - 7)) == 2}
    return graph, walls + [ring], blocked


def test_square_obstacle_gives_one_loop_with_branches_to_the_corners() -> None:
    graph, segments, _ = room_with_square_obstacle()
    wave = compute_gvg(graph, segments)
    assert flag_betti(graph, wave.vertices) == [1, 1]
    tips = {v for v in wave.vertices if wave.g[v] == 0}  # branch ends on 𝒪 (as compute_apgvg keeps them)
    thin = remove_redundant_vertices(wave.vertices, graph, g=wave.g, protected=tips)
    assert flag_betti(graph, thin) == [1, 1]
    assert len(thin) < len(wave.vertices)
    # the loop lies between the obstacle ring (Chebyshev radius 2) and the walls (radius 7)
    loop_radius = [max(abs(x - 7), abs(y - 7)) for x, y in thin]
    assert min(loop_radius) >= 3
    # the four concave room corners are reached by GVG branches
    for corner in ((0, 0), (14, 0), (0, 14), (14, 14)):
        assert any(math.dist(corner, v) <= 1.5 for v in thin)


def test_without_the_obstacle_ring_there_is_no_loop() -> None:
    graph, segments, _ = room_with_square_obstacle()
    # the same room, obstacle wall unlabelled-free: drop the ring segment and fill the hole
    full = king_grid(15, 15)
    wave = compute_gvg(full, segments[:4])
    thin = remove_redundant_vertices(wave.vertices, full, g=wave.g)
    assert flag_betti(full, thin) == [1, 0]


# --- Fig 4.6: the redundant-vertex post-check ------------------------------------------


def test_fig_4_6_thick_band_is_thinned_but_stays_connected() -> None:
    # a band two robots wide: a strip of triangles (0,1,2), (1,2,3), (2,3,4), ...
    graph = nx.Graph()
    n = 12
    for k in range(n - 1):
        graph.add_edge(k, k + 1)
    for k in range(n - 2):
        graph.add_edge(k, k + 2)
    thin = remove_redundant_vertices(set(graph), graph)
    assert nx.is_connected(graph.subgraph(thin))
    assert len(thin) < n
    # the triangle strip's ends stay (a branch is not eroded)
    assert {0, n - 1} & thin or {1, n - 2} & thin


def test_wheel_centre_is_kept_because_its_link_is_a_cycle() -> None:
    # centre 0, rim 1..6 in a cycle: 6 GVG edges and 6 triangles (≥ n − 1), but the rim is not
    # filled: removing the centre would open a hole
    graph = nx.wheel_graph(7)
    has = lambda a, b, c: graph.has_edge(a, b) and graph.has_edge(b, c) and graph.has_edge(a, c)
    assert not is_redundant(0, set(graph), graph, has)
    assert flag_betti(graph, set(graph)) == [1, 0]
    thin = remove_redundant_vertices(set(graph), graph)
    assert flag_betti(graph, thin) == [1, 0]


def test_vertex_whose_triangles_miss_one_edge_is_kept() -> None:
    # v=0 has GVG edges to 1, 2, 3, 4 and triangles (0,1,2), (0,2,3), (0,1,3): n − 1 = 3 of them,
    # but edge {0, 4} is on none: removing 0 would cut 4 off
    graph = nx.Graph([(0, 1), (0, 2), (0, 3), (0, 4), (1, 2), (2, 3), (1, 3)])
    tri = [(0, 1, 2), (0, 2, 3), (0, 1, 3), (1, 2, 3)]
    assert not is_redundant(0, set(graph), graph, lambda a, b, c: frozenset((a, b, c)) in {frozenset(t) for t in tri})
    assert 0 in remove_redundant_vertices(set(graph), graph, tri)


def test_z2_beta1_of_an_annulus() -> None:
    ring = nx.cycle_graph(6)
    edges = [frozenset(e) for e in ring.edges()]
    assert z2_beta1(set(ring), edges, []) == 1


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), n=st.integers(8, 40), radius=st.floats(0.2, 0.45))
def test_post_check_preserves_beta0_beta1_on_random_rips_complexes(seed: int, n: int, radius: float) -> None:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 1, size=(n, 2))
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    graph.add_edges_from(
        (a, b) for a, b in itertools.combinations(range(n), 2) if np.hypot(*(pts[a] - pts[b])) < radius
    )
    subset = {v for v in graph if rng.random() < 0.8}
    g = {v: float(rng.integers(0, 5)) for v in graph}
    before = flag_betti(graph, subset)
    thin = remove_redundant_vertices(subset, graph, g=g)
    assert thin <= subset
    assert flag_betti(graph, thin) == before
