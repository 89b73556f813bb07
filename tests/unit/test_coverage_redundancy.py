"""Redundant robots of the coverage mission (dissertation §3.3.3): relative H2 with small holes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordinator.coverage.fence import fence_subcomplex
from coordinator.coverage.redundancy import filled_complex, greedy_redundant
from coordinator.topology.relative import sufficient_set
from coordinator.topology.rips import rips_from_neighbours
from tests.unit.coverage_oracle import sense


def _grid_with_centre_pair():
    """3 x 4 square grid, spacing 0.9 (diagonals 1.27 > r_v: every square is a Rips hole
    that the 4-cycle rule counts as covered), and two robots near the centre of one square."""
    pos = {}
    for r in range(3):
        for c in range(4):
            pos[r * 4 + c] = (0.9 * c, 0.9 * r)
    pos[100] = (0.45, 0.45)
    pos[101] = (0.50, 0.42)
    return pos


@pytest.mark.parametrize("seed", [0, 1])
def test_filled_small_holes_give_the_relative_cycle_and_find_the_redundant_robot(seed):
    rng = np.random.default_rng(seed)
    pos = _grid_with_centre_pair()
    headings = {i: float(rng.uniform(-math.pi, math.pi)) for i in pos}
    b, adj = sense(pos, headings=headings)
    R = rips_from_neighbours({i: sorted(n) for i, n in adj.items()}, max_dim=2, mutual=True)
    fence = fence_subcomplex(adj, b, max_hole=5)
    boundary = {0, 1, 2, 3, 4, 7, 8, 9, 10, 11}
    assert {v for e in fence.fence_edges for v in e} == boundary
    assert not fence.frontier_sides() or all(h.i in boundary and h.j in boundary for h in fence.frontier_sides())
    # The 5 other squares are holes of R closed by the 4-cycle rule: without filling them
    # H2(R, F) has no class along the whole fence and nothing is provably redundant.
    assert len({frozenset(c) for c in fence.closed.values()}) == 5
    assert sufficient_set(R, fence.fence_edges) == set(pos)
    kept = sufficient_set(filled_complex(R, fence), fence.fence_edges)
    # Exactly one of the two robots in the centre square is redundant (the square needs one).
    assert set(pos) - kept in ({100}, {101})
    # R itself is untouched.
    assert R.count(2) == rips_from_neighbours({i: sorted(n) for i, n in adj.items()}, max_dim=2).count(2)


def test_filled_complex_is_the_same_object_without_holes():
    pos = {0: (0.0, 0.0), 1: (0.9, 0.0), 2: (0.45, 0.78)}
    b, adj = sense(pos)
    R = rips_from_neighbours({i: sorted(n) for i, n in adj.items()}, max_dim=2)
    assert filled_complex(R, fence_subcomplex(adj, b)) is R


def test_greedy_removal_keeps_every_side_covered():
    # Brute-force oracle: after removing the greedy set, the fence test finds no side open
    # that the full configuration had covered.
    pos = _grid_with_centre_pair()
    b, adj = sense(pos)
    fence = fence_subcomplex(adj, b, max_hole=5)
    fv = fence.frontier_vertices | fence.obstacle_vertices
    red = greedy_redundant(adj, b, fv)
    # Both centre robots go: the square they leave is closed by the 4-cycle rule.
    assert red == {100, 101}
    keep = {i: p for i, p in pos.items() if i not in red}
    b2, adj2 = sense(keep)
    f2 = fence_subcomplex(adj2, b2, max_hole=5)
    assert {h.key for h in f2.half_edges} == {h.key for h in fence.half_edges}



def _triangular_patch(spacing=0.9, rows=5, cols=6):
    pos = {}
    for r in range(rows):
        for c in range(cols):
            pos[r * cols + c] = (spacing * (c + 0.5 * (r % 2)), spacing * math.sqrt(3) / 2 * r)
    return pos


def test_hexagonal_ring_is_covered_so_its_centre_is_redundant_only_with_max_hole_6():
    pos = _triangular_patch()
    b, adj = sense(pos, headings={i: 0.37 * i for i in pos})
    fence = fence_subcomplex(adj, b, max_hole=5)
    fv = fence.frontier_vertices | fence.obstacle_vertices
    # Second neighbours are 0.9 √3 = 1.56 apart: a removed vertex leaves a 6-ring, which the
    # 4-5 cycle rule does not close.
    assert greedy_redundant(adj, b, fv, max_hole=5) == set()
    red = greedy_redundant(adj, b, fv, max_hole=6)
    assert red and not red & fv
    assert all(not (adj[u] & red) for u in red)  # two neighbours never both go (an 8-ring)
    # Truth: every point of the patch's hull is still within r_v of a kept robot.
    keep = np.array([p for i, p in pos.items() if i not in red])
    rng = np.random.default_rng(0)
    pts = rng.uniform((0.45, 0.0), (4.5, 3.12), (4000, 2))
    d = np.min(np.hypot(pts[:, None, 0] - keep[None, :, 0], pts[:, None, 1] - keep[None, :, 1]), axis=1)
    assert d.max() < 1.0
