"""Relative homology H2(R, F) by the cone construction and redundant robots (§2.1.2, §3.3.3)."""

from __future__ import annotations

import logging

import networkx as nx
import numpy as np
import pytest
from shapely.geometry import Polygon
from shapely.ops import unary_union

from coordinator.topology._greedy import hollow_tetrahedra, minimal_cycle
from coordinator.topology.complex import SimplicialComplex
from coordinator.topology.errors import InvalidInput
from coordinator.topology.homology import betti_numbers
from coordinator.topology.relative import CONE_APEX, cone_complex, relative_h2_generators, sufficient_set
from coordinator.topology.rips import rips_from_points


def relative_boundary(cycle: set[frozenset[int]]) -> set[frozenset[int]]:
    """Edges lying in an odd number of the cycle's triangles."""
    odd: set[frozenset[int]] = set()
    for t in cycle:
        for v in t:
            odd ^= {t - {v}}
    return odd


def hex_patch(rings: int) -> np.ndarray:
    """Triangular-lattice points (spacing 1) within ``rings`` steps of the origin."""
    pts = []
    for i in range(-rings, rings + 1):
        for j in range(-rings, rings + 1):
            if abs(i) <= rings and abs(j) <= rings and abs(i + j) <= rings:
                pts.append((i + 0.5 * j, j * np.sqrt(3) / 2))
    return np.array(pts)


def boundary_fence(K: SimplicialComplex) -> list[tuple[int, int]]:
    return [tuple(e) for e in K.edges() if len(K.cofaces(e)) == 1]  # type: ignore[misc]


def covered(K: SimplicialComplex, pts: np.ndarray) -> Polygon:
    """Union of the (planar) triangles of K at the true positions."""
    return unary_union([Polygon(pts[sorted(t)]) for t in K.triangles()])


def test_triangle_relative_to_its_boundary_has_one_class() -> None:
    K = SimplicialComplex([(0, 1, 2)])
    fence = [(0, 1), (1, 2), (2, 0)]
    gens = relative_h2_generators(K, fence)
    assert gens == [{frozenset({0, 1, 2})}]
    assert betti_numbers(cone_complex(K, fence)) == [1, 0, 1]
    assert CONE_APEX in cone_complex(K, fence).vertices()
    assert betti_numbers(K) == [1, 0, 0]  # absolute H2 is trivial


def test_annulus_relative_to_both_boundaries_has_one_class() -> None:
    n = 8
    tris = []
    for i in range(n):
        j = (i + 1) % n
        tris += [(i, j, n + i), (j, n + j, n + i)]
    K = SimplicialComplex(tris)
    fence = [(i, (i + 1) % n) for i in range(n)] + [(n + i, n + (i + 1) % n) for i in range(n)]
    gens = relative_h2_generators(K, fence)
    assert len(gens) == 1 and gens[0] == set(K.triangles())
    assert relative_boundary(gens[0]) == {frozenset(e) for e in fence}


def test_hollow_tetrahedra_are_kept_as_classes() -> None:
    # a fan of 4 triangles around 0 plus robot 5 seeing 0, 1, 2: one 4-clique {0, 1, 2, 5}
    K = SimplicialComplex([(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1), (0, 1, 2, 5)], max_dim=2)
    fence = [(1, 2), (2, 3), (3, 4), (4, 1)]
    gens = relative_h2_generators(K, fence)
    assert len(gens) == 2  # fundamental class + the hollow tetrahedron (reading note 3)
    assert relative_boundary(gens[0]) == {frozenset(e) for e in fence}  # fundamental first
    tetra = {frozenset(s) for s in [(0, 1, 2), (0, 1, 5), (0, 2, 5), (1, 2, 5)]}
    assert gens[1] == tetra or gens[0] ^ gens[1] == tetra  # the 4-clique class is in the span
    for g in gens:
        assert relative_boundary(g) <= {frozenset(e) for e in fence}


def test_disc_with_a_redundant_interior_robot_figure_2_4() -> None:
    pts = hex_patch(2)  # 19 robots, 6 interior
    extra = np.array([[0.5, np.sqrt(3) / 6]])  # centroid of the triangle 0-(1,0)-(0.5,0.87)
    allp = np.vstack([pts, extra])
    K = rips_from_points(allp, 1.1)  # the extra robot sees exactly its 3 corners
    assert len(K.cofaces((19,), dim=1)) == 3
    fence = boundary_fence(K)
    assert len(fence) == 12
    keep = sufficient_set(K, fence)
    assert keep == set(range(19))  # robot 19 is redundant, every lattice robot is needed
    assert covered(K.induced(keep), allp).equals(covered(K, allp))


def test_square_with_a_centre_robot_needs_only_the_corners() -> None:
    K = SimplicialComplex([(0, 1, 2, 3, 4)], max_dim=2)  # all five see each other
    assert sufficient_set(K, [(0, 1), (1, 2), (2, 3), (3, 0)]) == {0, 1, 2, 3}


def test_interior_robot_with_a_four_cycle_link_is_redundant() -> None:
    # corners 0..3 see their neighbours and 0 sees 2 (not 1-3); robot 4 sees every corner
    G = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (4, 0), (4, 1), (4, 2), (4, 3)])
    R = SimplicialComplex.from_graph_cliques(G)
    fence = [(0, 1), (1, 2), (2, 3), (3, 0)]
    assert sufficient_set(R, fence) == {0, 1, 2, 3}
    # start the greedy from the fan around 4: removing 4 takes two tetrahedra at once
    fan = [R.index(t) for t in [(0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)]]
    assert R.vertices() == [0, 1, 2, 3, 4]
    assert minimal_cycle(R, R.count(2), np.array(sorted(fan)), [], {0, 1, 2, 3}) == {0, 1, 2, 3}


def test_jittered_lattice_with_extra_robots_keeps_coverage() -> None:
    rng = np.random.default_rng(4)
    base = hex_patch(6)
    base = base + rng.normal(0, 0.03, base.shape)
    interior = np.flatnonzero(np.hypot(base[:, 0], base[:, 1]) < 4.0)
    extra = base[rng.choice(interior, 15, replace=False)] + rng.normal(0, 0.25, (15, 2))
    pts = np.vstack([base, extra])
    K = rips_from_points(pts, 1.2)
    fence = boundary_fence(K)
    keep = sufficient_set(K, fence)
    assert {v for e in fence for v in e} <= keep
    assert len(keep) <= len(base)  # at least the 15 extra robots' worth is redundant
    assert covered(K.induced(keep), pts).symmetric_difference(covered(K, pts)).area < 1e-9
    # what is kept still carries a relative cycle through the whole fence
    sub = K.induced(keep)
    assert relative_boundary(relative_h2_generators(sub, fence)[0]) == {frozenset(e) for e in fence}


def test_region_with_an_obstacle_keeps_both_fences() -> None:
    pts = hex_patch(4)
    pts = pts[np.hypot(pts[:, 0], pts[:, 1]) > 1.1]  # the centre hexagon is an obstacle
    K = rips_from_points(pts, 1.1)
    assert betti_numbers(K)[:2] == [1, 1]
    fence = boundary_fence(K)
    gens = relative_h2_generators(K, fence)
    assert len(gens) == 1 and relative_boundary(gens[0]) == {frozenset(e) for e in fence}
    assert sufficient_set(K, fence) == set(K.vertices())


def test_open_fence_keeps_everyone(caplog: pytest.LogCaptureFixture) -> None:
    K = rips_from_points(hex_patch(2), 1.1)
    fence = boundary_fence(K)[1:]  # one boundary edge missing: the fence is not a cycle
    with caplog.at_level(logging.WARNING):
        assert sufficient_set(K, fence) == set(K.vertices())
    assert "keeping all" in caplog.text


def test_vertices_in_no_triangle_are_kept() -> None:
    K = SimplicialComplex([(0, 1, 2, 3), (2, 9)], max_dim=2)
    assert sufficient_set(K, [(0, 1), (1, 2), (2, 0), (2, 9)]) == {0, 1, 2, 9}


@pytest.mark.parametrize("bad", [[(0, 5)], [(0,)], [(0, 1, 2)], [5]])
def test_bad_fence_edges_raise(bad: list[object]) -> None:
    K = SimplicialComplex([(0, 1, 2)])
    with pytest.raises(InvalidInput):
        relative_h2_generators(K, bad)  # type: ignore[arg-type]


def test_hollow_tetrahedra_match_brute_force() -> None:
    rng = np.random.default_rng(9)
    K = rips_from_points(rng.uniform(0, 3, size=(60, 2)), 0.7)
    quads = {tuple(q) for q in hollow_tetrahedra(K).tolist()}
    verts = K.vertices()
    brute = set()
    for t in K.triangles():
        for w in verts:
            q = t | {w}
            if len(q) == 4 and all(q - {x} in K for x in q):
                brute.add(tuple(sorted(verts.index(x) for x in q)))
    assert quads == brute and len(quads) > 5
