"""Stitching APGVG^i and APGVG^{i+1} across the old frontier, and Λ^{i+1} (dissertation §4.2.2,
Algorithm 6, Fig 4.7, reading note 4)."""

from __future__ import annotations

import math

import gudhi
import networkx as nx
import pytest

from coordinator.mapping.apgvg import compute_apgvg
from coordinator.mapping.stitching import finished, redeployable, stitch

W, H = 11, 25  # corridor x in 0..10, y in 0..24
BLOCK = {(x, y) for x in range(4, 7) for y in range(10, 15)}  # straddles the stage border y = 12
SPLIT = 12


def king_grid(cells: set[tuple[int, int]]) -> nx.Graph:
    graph = nx.Graph()
    graph.add_nodes_from(cells)
    for x, y in cells:
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            if (x + dx, y + dy) in cells:
                graph.add_edge((x, y), (x + dx, y + dy))
    return graph


def flag_betti(graph: nx.Graph, vertices) -> list[int]:
    sub = graph.subgraph(vertices)
    index = {v: n for n, v in enumerate(sub)}
    tree = gudhi.SimplexTree()
    for v in sub:
        tree.insert([index[v]])
    for clique in nx.enumerate_all_cliques(sub):
        if len(clique) > 3:
            break
        tree.insert([index[v] for v in clique])
    tree.compute_persistence(persistence_dim_max=True)
    return (tree.betti_numbers() + [0, 0])[:2]


FREE = {(x, y) for x in range(W) for y in range(H)} - BLOCK
FULL = king_grid(FREE)


def near_block(v: tuple[int, int]) -> bool:
    return any(max(abs(v[0] - b[0]), abs(v[1] - b[1])) == 1 for b in BLOCK)


def wall_chain(cells: set[tuple[int, int]], pred) -> list[tuple]:
    return [(a, b) for a, b in FULL.subgraph(cells).edges() if pred(a) and pred(b) and math.dist(a, b) == 1]


def stage(lo: int, hi: int, frontier: set, old_frontier: set):
    """APGVG of the stage covering rows lo..hi, obstacles = walls x=0, x=W-1, closed ends, block."""
    cells = {v for v in FREE if lo <= v[1] <= hi}
    graph = FULL.subgraph(cells).copy()
    edges = (
        wall_chain(cells, lambda v: v[0] == 0)
        + wall_chain(cells, lambda v: v[0] == W - 1)
        + wall_chain(cells, near_block)
    )
    if lo == 0:
        edges += wall_chain(cells, lambda v: v[1] == 0)
    if hi == H - 1:
        edges += wall_chain(cells, lambda v: v[1] == H - 1)
    edges = [e for e in edges if not (set(e) <= frontier | old_frontier)]
    # bearings from grid geometry (robot frames aligned: fine, only differences are used)
    bearings = {
        v: {u: math.atan2(u[1] - v[1], u[0] - v[0]) for u in graph.neighbors(v)} for v in graph
    }
    result = compute_apgvg(graph, edges, bearings, frontier=frontier | old_frontier)
    return graph, result


def test_two_stage_stitch_keeps_the_loop_around_the_obstacle() -> None:
    k1 = {v for v in FREE if v[1] == SPLIT}
    g1, a1 = stage(0, SPLIT, k1, set())
    assert len(a1.corners) == 2  # the two room corners at the entrance wall
    k1_graph = FULL.subgraph(k1)
    assert nx.number_connected_components(k1_graph) == 2  # the frontier is split by the obstacle
    g2, a2 = stage(SPLIT, H - 1, set(), k1)
    s1 = stitch(k1_graph, a1.vertices, a2.vertices, g2)
    assert s1 <= k1
    assert 0 < len(s1) < len(k1)  # the trailing ends of 𝒦^1 are released
    kept = set(a1.vertices) | set(a2.vertices) | s1
    assert flag_betti(FULL, kept) == [1, 1]  # one obstacle, one loop, one piece
    free2 = redeployable(g2.nodes, a2.vertices, set(), s1)
    assert not free2 & kept
    assert (k1 - s1) <= free2
    # each stage alone has no loop: the loop only closes through the stitch
    assert flag_betti(FULL, set(a1.vertices) | s1)[1] == 0
    assert flag_betti(FULL, set(a2.vertices) | s1)[1] == 0
    # one stitch robot per frontier component, where the two branches meet
    assert len(s1) == 2 and {v[0] < 5 for v in s1} == {True, False}


def test_stitch_keeps_the_chain_between_offset_branches() -> None:
    frontier = nx.path_graph(9)
    graph = nx.path_graph(9)
    graph.add_edge(2, 100)  # old branch ends next to robot 2
    graph.add_edge(6, 200)
    assert stitch(frontier, {100, 101}, {200}, graph) == {2, 3, 4, 5, 6}
    assert stitch(frontier, {100}, {2}, graph) == {2}  # both branches meet at robot 2
    assert stitch(frontier, set(), set(), graph) == set()  # nothing to join: all released


def test_stitch_on_a_frontier_with_a_loop_spans_all_terminals() -> None:
    frontier = nx.cycle_graph(8)
    kept = stitch(frontier, {1}, {5}, frontier)
    assert {1, 5} <= kept
    assert nx.is_connected(frontier.subgraph(kept))
    assert len(kept) == 5  # one of the two half-rings, not both


@pytest.mark.parametrize(
    ("frontier", "free", "done"), [(set(), {1}, True), ({1}, set(), True), ({1}, {2}, False)]
)
def test_algorithm_6_stops_when_k_or_lambda_is_empty(frontier, free, done) -> None:
    assert finished(frontier, free) is done


def test_the_least_stitch_keeps_the_loop_and_drops_chains_the_new_apgvg_joins() -> None:
    k1 = {v for v in FREE if v[1] == SPLIT}
    g1, a1 = stage(0, SPLIT, k1, set())
    g2, a2 = stage(SPLIT, H - 1, set(), k1)
    k1_graph = FULL.subgraph(k1)
    plain = stitch(k1_graph, a1.vertices, a2.vertices, g2)
    least = stitch(k1_graph, a1.vertices, a2.vertices, g2, minimal=True)
    assert least <= plain
    # the loop round the obstacle closes through one join per frontier component
    assert flag_betti(FULL, set(a1.vertices) | set(a2.vertices) | least) == [1, 1]
    # a frontier chain between two branches already joined below it is not kept
    frontier = nx.path_graph(9)
    graph = nx.path_graph(9)
    graph.add_edges_from([(0, 50), (50, 51), (51, 8)])  # the new APGVG joins 0 and 8
    assert stitch(frontier, {4}, {0, 8, 50, 51}, graph) == set(range(9))
    least = stitch(frontier, {4}, {0, 8, 50, 51}, graph, minimal=True)
    assert least == {0, 1, 2, 3, 4}  # one join of the old branch to the new, the nearer end


def test_a_band_stage_keeps_one_path_of_the_old_frontier_with_the_frontier_rule() -> None:
    """A stage one row deep (no GVG of its own) along an old frontier that lies beside the
    old map along its whole length: the tree rule's terminals are every old-frontier robot
    next to the map, so the whole old frontier stays as 𝒮^i; with ``stitch_to_frontier``
    one path joins the old map to the new frontier and the rest of 𝒦^i is free."""
    from coordinator.mapping.stage import close_stage

    n = 9
    old_map = [("m", x) for x in range(n)]  # row y = 0: the map so far (a band's stitch)
    k_old = [("k", x) for x in range(n)]  # row y = 1: 𝒦^i
    k_new = [("n", x) for x in range(n)]  # row y = 2: the new robots, all frontier
    xy = {r: (r[1], {"m": 0, "k": 1, "n": 2}[r[0]]) for r in old_map + k_old + k_new}
    ids = {r: k for k, r in enumerate(xy)}
    whole = {ids[a]: {ids[b] for b in xy if b != a and max(abs(xy[a][0] - xy[b][0]), abs(xy[a][1] - xy[b][1])) == 1}
             for a in xy}
    stage_ids = {ids[r] for r in k_old + k_new}
    adj = {a: whole[a] & stage_ids for a in stage_ids}
    pos = {ids[r]: xy[r] for r in xy}
    bearings = {a: {b: math.atan2(pos[b][1] - pos[a][1], pos[b][0] - pos[a][0]) for b in adj[a]} for a in adj}
    tris = [t for t in nx.enumerate_all_cliques(nx.Graph([(a, b) for a in adj for b in adj[a]])) if len(t) == 3]
    # frontier sides: the new row's outward sides (σ = +1 for a side facing +y from a CCW view)
    sides = [(ids[("n", x)], ids[("n", x + 1)], -1) for x in range(n - 1)]
    old_edges = [frozenset((ids[("k", x)], ids[("k", x + 1)])) for x in range(n - 1)]
    walls = [(ids[("k", 0)], ids[("n", 0)]), (ids[("k", n - 1)], ids[("n", n - 1)])]
    kept_old = {ids[r] for r in old_map}
    common = dict(old_frontier_edges=old_edges, apgvg_old=kept_old, context_adj=whole)
    tree = close_stage(adj, tris, bearings, walls, sides, **common)
    band = close_stage(adj, tris, bearings, walls, sides, stitch_to_frontier=True, **common)
    k_ids = {ids[r] for r in k_old}
    assert tree.frontier == band.frontier == {ids[r] for r in k_new}
    assert tree.stitch == k_ids  # the cascade: every robot of 𝒦^i touches the old map
    # the wavefront puts a GVG robot in the middle of the band, which already joins old map
    # and new frontier: at most a robot or two of 𝒦^i stays beside it
    assert len(band.stitch) <= 2 and band.stitch <= k_ids
    assert len(band.free) >= n - 3 and band.free <= k_ids
    # what stays is still one piece: the old map, the stitch and the new frontier
    stays = kept_old | band.stitch | set(band.frontier) | set(band.gvg.vertices) | set(band.links)
    g = nx.Graph([(a, b) for a in stays for b in whole[a] if b in stays])
    assert nx.is_connected(g) and set(g) == stays
