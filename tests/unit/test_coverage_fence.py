"""Fence / frontier / obstacle subcomplexes (dissertation §3.3.1, Algorithm 3, Figs 3.5–3.6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coordinator.coverage.fence import compute_exceptions, covered_sides, fence_subcomplex, side_key
from tests.unit.coverage_oracle import sense




def test_fig36_same_side_is_fence_opposite_is_not():
    # Left of Fig 3.6: k1, k2 on the same side of ij -> fence; right: opposite sides -> not.
    same = {1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.3, 0.6), 4: (0.6, 0.5)}
    b, adj = sense(same)
    assert covered_sides(1, 2, adj, b) == {1}
    f = fence_subcomplex(adj, b)
    assert frozenset((1, 2)) in f.frontier_edges
    opp = {1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.3, 0.6), 4: (0.6, -0.5)}
    b, adj = sense(opp)
    assert covered_sides(1, 2, adj, b) == {1, -1}
    assert frozenset((1, 2)) not in fence_subcomplex(adj, b).fence_edges


def _hex_patch(rows: int, cols: int, s: float = 0.95):
    pos = {}
    n = 0
    for r in range(rows):
        for c in range(cols):
            pos[n] = (c * s + (s / 2 if r % 2 else 0.0), r * s * math.sqrt(3) / 2)
            n += 1
    return pos


def _boundary_edges_by_geometry(pos, adj):
    """Oracle: an edge is on the boundary iff the triangles on it all lie on one side."""
    out = set()
    for i in adj:
        for j in adj[i]:
            if j < i:
                continue
            (xi, yi), (xj, yj) = pos[i], pos[j]
            sides = set()
            for k in adj[i] & adj[j]:
                xk, yk = pos[k]
                sides.add(np.sign((xj - xi) * (yk - yi) - (yj - yi) * (xk - xi)))
            if len(sides) < 2:
                out.add(frozenset((i, j)))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hex_patch_fence_is_the_outer_boundary(seed):
    rng = np.random.default_rng(seed)
    pos = _hex_patch(4, 5)
    headings = {i: float(rng.uniform(-math.pi, math.pi)) for i in pos}
    b, adj = sense(pos, headings=headings)
    f = fence_subcomplex(adj, b)
    assert f.fence_edges == _boundary_edges_by_geometry(pos, adj)
    # 4 x 5 patch: perimeter of the triangulated strip has 2*(5-1) + 2*(4-1) = 14 edges
    assert len(f.fence_edges) == 14
    assert not f.obstacle_edges
    # Every frontier side gets a deployment angle of magnitude <= pi/3 on the open side.
    for h in f.frontier_sides():
        assert 0 < abs(h.deployment.theta_i_new) <= math.pi / 3 + 1e-12
        assert np.sign(h.deployment.theta_i_new) == h.sigma


def test_fig35a_exception_case_detected_from_common_neighbour():
    # k sees i, k1, k2, j; {i, j} has the single 2-simplex {i, j, k}, but the chain of
    # 2-simplices {k,i,k1}, {k,k1,k2}, {k,k2,j} covers the other side of ij.
    k, i, j, k1, k2 = 0, 1, 2, 3, 4
    pos = {k: (0.0, -0.3), i: (-0.49, 0.0), j: (0.49, 0.0), k1: (-0.45, 0.35), k2: (0.45, 0.35)}
    b, adj = sense(pos)
    assert adj[i] & adj[j] == {k}
    assert frozenset((i, j)) in compute_exceptions(adj, b)
    f = fence_subcomplex(adj, b)
    assert frozenset((i, j)) not in f.fence_edges
    # Remove k2 -> no chain: {i, j} becomes a real fence edge again.
    pos.pop(k2)
    b, adj = sense(pos)
    assert frozenset((i, j)) not in compute_exceptions(adj, b)
    assert frozenset((i, j)) in fence_subcomplex(adj, b).fence_edges


def test_fig35b_touch_on_both_ends_makes_an_obstacle_simplex():
    # Two robots along a wall at y = 0 (below them), one robot above: the wall side is uncovered.
    pos = {1: (0.0, 0.05), 2: (0.9, 0.05), 3: (0.45, 0.8)}
    b, adj = sense(pos)
    touch = {1: [-math.pi / 2], 2: [-math.pi / 2]}
    f = fence_subcomplex(adj, b, touch)
    e = frozenset((1, 2))
    assert e in f.obstacle_edges and e not in f.frontier_edges
    assert {h.reason for h in f.half_edges if h.edge == e} == {"touch"}
    # Only one end touching: still a frontier (case i needs both), as in the text.
    f1 = fence_subcomplex(adj, b, {1: [-math.pi / 2]})
    assert e in f1.frontier_edges
    assert e in fence_subcomplex(adj, b, {1: [-math.pi / 2]}, touch_rule="either").obstacle_edges


def test_fig35c_convex_corner_rule():
    # i at a convex corner: j and k at 45 degrees from i do not see each other (occluded).
    i, j, k = 1, 2, 3
    pos = {i: (0.0, 0.0), j: (0.9, 0.0), k: (0.9 * math.cos(math.pi / 4), 0.9 * math.sin(math.pi / 4))}
    b, adj = sense(pos, blocked={frozenset((j, k))})
    f = fence_subcomplex(adj, b, beta=math.pi / 72)
    assert {frozenset((i, j)), frozenset((i, k))} <= f.obstacle_edges
    assert "corner" in {h.reason for h in f.half_edges}
    # At 80 degrees the gap is real free space: bisector deployment, frontier.
    pos[k] = (0.9 * math.cos(math.radians(80)), 0.9 * math.sin(math.radians(80)))
    b, adj = sense(pos, blocked={frozenset((j, k))})
    f = fence_subcomplex(adj, b, beta=math.pi / 72)
    h = [h for h in f.half_edges if h.edge == frozenset((i, j)) and h.sigma == 1][0]
    assert h.kind == "frontier"
    assert h.deployment.theta_i_new == pytest.approx(math.radians(40))


def test_marked_side_from_test_drive_is_obstacle():
    pos = {1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.45, 0.7)}
    b, adj = sense(pos)
    f = fence_subcomplex(adj, b, marked={side_key(2, 1, 1)})  # side below 1-2 seen from 2 is CCW
    below = [h for h in f.half_edges if h.edge == frozenset((1, 2))]
    assert len(below) == 1 and below[0].kind == "obstacle" and below[0].reason == "marked"


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000))
def test_fence_does_not_depend_on_unknown_headings(seed):
    rng = np.random.default_rng(seed)
    pos = {n: tuple(rng.uniform(0, 2.5, 2)) for n in range(9)}
    b0, adj = sense(pos)
    hd = {n: float(rng.uniform(-math.pi, math.pi)) for n in pos}
    b1, _ = sense(pos, headings=hd)
    f0, f1 = fence_subcomplex(adj, b0), fence_subcomplex(adj, b1)
    assert f0.fence_edges == f1.fence_edges
    assert f0.frontier_edges == f1.frontier_edges
    assert f0.exceptions == f1.exceptions


def test_small_convex_hole_is_closed_but_a_large_one_is_not():
    # A unit-ish square: the diagonals (1.27) are out of range, the 4-cycle covers it.
    sq = {1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.9, 0.9), 4: (0.0, 0.9)}
    b, adj = sense(sq, headings={1: 0.5, 2: -1.0, 3: 2.0, 4: 3.0})
    f = fence_subcomplex(adj, b, max_hole=5)
    # only the outer sides remain (each edge has one open side, the outside)
    assert len(f.half_edges) == 4 and len(f.closed) == 4
    f0 = fence_subcomplex(adj, b, max_hole=0)
    assert len(f0.half_edges) == 8 and not f0.closed
    # Touching robots may not close a hole (an obstacle corner may poke in).
    ft = fence_subcomplex(adj, b, {3: [0.0]}, max_hole=5)
    assert len(ft.half_edges) == 8
    # A hexagon of side 0.9 (circumradius 0.9, centre farther than 0.85 r_v) stays open.
    hexa = {k: (0.9 * math.cos(k * math.pi / 3), 0.9 * math.sin(k * math.pi / 3)) for k in range(6)}
    b, adj = sense(hexa)
    assert len(fence_subcomplex(adj, b, max_hole=5).half_edges) == 12
    # A concave 4-cycle is not closed: the turn test fails at the reflex vertex.
    dart = {1: (0.0, 0.0), 2: (0.8, 0.5), 3: (0.0, 0.25), 4: (-0.8, 0.5)}
    b, adj = sense(dart, blocked={frozenset((1, 3)), frozenset((2, 4))})
    assert not fence_subcomplex(adj, b, max_hole=5).closed
