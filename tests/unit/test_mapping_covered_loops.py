"""The covered-floor rank of :mod:`coordinator.mapping.covered_loops` against gudhi and hand cases.

Independent check: for a connected complex 𝒞 and a connected sub-complex S, the exact
sequence of the pair gives rank(H1(S) → H1(𝒞)) = β1(𝒞) − β1(𝒞 ∪ cone S), and gudhi
computes both Betti numbers.
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest

from coordinator.mapping.covered_loops import CoveredFloor
from tests.unit.flag_oracle import flag_tree



def gudhi_beta1(graph: nx.Graph, cone: set | None = None) -> int:
    """β1 (Z2) of the clique complex of ``graph`` (up to 2-simplices), with a cone on ``cone``."""
    st, label = flag_tree(graph)
    if cone:
        apex = len(label)
        sub = graph.subgraph(cone)
        for v in sub:
            st.insert([label[v], apex])
        for a, b in sub.edges():
            st.insert([label[a], label[b], apex])
    st.compute_persistence(homology_coeff_field=2, persistence_dim_max=True)
    b = list(st.betti_numbers()) + [0, 0]
    return int(b[1])


def rips_with_obstacles(rng: np.random.Generator, n: int, r: float) -> tuple[nx.Graph, np.ndarray]:
    """Rips graph of points in 6 m x 4 m minus two squares; links through a square are cut."""
    squares = [(1.0, 1.2, 2.4, 2.8), (3.6, 1.2, 5.0, 2.8)]
    pts = rng.uniform([0, 0], [6, 4], size=(3 * n, 2))
    out = np.ones(len(pts), bool)
    for x0, y0, x1, y1 in squares:
        out &= ~((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1))
    pts = pts[out][:n]

    def blocked(p: np.ndarray, q: np.ndarray) -> bool:
        for s in np.linspace(0, 1, 25):
            x, y = p + s * (q - p)
            if any(x0 < x < x1 and y0 < y < y1 for x0, y0, x1, y1 in squares):
                return True
        return False

    g = nx.Graph()
    g.add_nodes_from(range(len(pts)))
    for i, j in itertools.combinations(range(len(pts)), 2):
        if np.hypot(*(pts[i] - pts[j])) < r and not blocked(pts[i], pts[j]):
            g.add_edge(i, j)
    return g, pts


def test_hand_cases() -> None:
    # a figure eight: two rings of four round two holes, sharing vertex 0
    eight = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 0), (0, 4), (4, 5), (5, 6), (6, 0)])
    floor = CoveredFloor(eight)
    assert floor.loop_rank(eight) == 2
    assert floor.loop_rank(nx.Graph([(1, 2), (2, 3)])) == 0
    # the same ring filled in the history (a hub that saw everyone): nothing is essential
    hub = eight.copy()
    hub.add_edges_from((9, v) for v in range(7))
    assert CoveredFloor(hub).loop_rank(eight) == 0
    # a loop over a link the history never saw cannot bound
    assert CoveredFloor(nx.path_graph(3)).loop_rank(nx.cycle_graph(3)) == 1


@pytest.mark.parametrize("seed", range(12))
def test_rank_matches_gudhi(seed: int) -> None:
    rng = np.random.default_rng(500 + seed)
    g, _ = rips_with_obstacles(rng, int(rng.integers(90, 160)), float(rng.uniform(0.55, 0.8)))
    g = g.subgraph(max(nx.connected_components(g), key=len)).copy()
    floor = CoveredFloor(g)
    assert floor.loop_rank(g) == gudhi_beta1(g)
    for _ in range(4):
        keep = {v for v in g if rng.random() < rng.uniform(0.3, 0.9)}
        sub = g.subgraph(keep)
        if not keep:
            continue
        piece = g.subgraph(max(nx.connected_components(sub), key=len)).copy()
        assert floor.loop_rank(piece) == gudhi_beta1(g) - gudhi_beta1(g, set(piece)), seed


def test_pockets_are_filled_and_obstacles_are_not() -> None:
    """A triangular lattice (0.8 m) round a 1.6 m square obstacle with one robot missing far
    from it: two holes in the history's complex (checked with gudhi), a six-link pocket and
    the obstacle, whose neighbours touched it. Filling pockets of up to six links leaves
    the obstacle alone."""
    import math

    from coordinator.mapping.covered_loops import pocket_loops

    ox0, oy0, ox1, oy1 = 2.2, 1.2, 3.8, 2.8
    pts = {}
    for j in range(7):
        for i in range(9):
            x, y = 0.4 + 0.8 * i + (0.4 if j % 2 else 0.0), 0.3 + 0.8 * math.sqrt(0.75) * j
            if ox0 - 0.15 < x < ox1 + 0.15 and oy0 - 0.15 < y < oy1 + 0.15:
                continue
            pts[len(pts)] = (x, y)
    hole = min(pts, key=lambda k: math.dist(pts[k], (5.6, 3.2)))
    del pts[hole]

    def blocked(p, q) -> bool:
        return any(ox0 < p[0] + s * (q[0] - p[0]) < ox1 and oy0 < p[1] + s * (q[1] - p[1]) < oy1
                   for s in np.linspace(0, 1, 30))

    g = nx.Graph()
    g.add_edges_from((a, b) for a, b in itertools.combinations(pts, 2)
                     if math.dist(pts[a], pts[b]) < 0.85 and not blocked(pts[a], pts[b]))

    def bearing(p, q) -> float:
        return math.atan2(pts[q][1] - pts[p][1], pts[q][0] - pts[p][0])

    touch = {}
    for k, (x, y) in pts.items():
        cx, cy = min(max(x, ox0), ox1), min(max(y, oy0), oy1)
        if math.dist((x, y), (cx, cy)) < 0.45:
            touch[k] = [math.atan2(cy - y, cx - x)]
    assert gudhi_beta1(g) == 2
    assert CoveredFloor(g).loop_rank(g) == 2
    pockets = pocket_loops(g, bearing, touch, 6)
    assert pockets and all(len(p) <= 6 for p in pockets)
    assert CoveredFloor(g, pockets).loop_rank(g) == 1
    # the one left is the obstacle's, even without the touches and with long loops allowed:
    # along a straight side the places facing the obstacle open by about π, so no corner
    # of the lattice looks into it
    assert CoveredFloor(g, pocket_loops(g, bearing, {}, 6)).loop_rank(g) == 1
    assert CoveredFloor(g, pocket_loops(g, bearing, {}, 20)).loop_rank(g) == 1
