"""Z2 Betti numbers and H1 representatives on hand-checked complexes."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from coordinator.topology.complex import SimplicialComplex
from coordinator.topology.homology import betti_numbers, boundary_matrix, h1_cycles
from coordinator.topology.reduction import reduce_columns
from coordinator.topology.rips import rips_from_neighbours, rips_from_points


def annulus(n: int = 6) -> SimplicialComplex:
    """Inner ring 0..n-1, outer ring n..2n-1, a strip of 2n triangles between."""
    tris = []
    for i in range(n):
        j = (i + 1) % n
        tris += [(i, j, n + i), (j, n + j, n + i)]
    return SimplicialComplex(tris)


def grid_with_holes(w: int, h: int, holes: set[tuple[int, int]]) -> SimplicialComplex:
    """w x h unit squares, each split into two triangles, except the squares in ``holes``."""
    K = SimplicialComplex()
    for x, y in itertools.product(range(w), range(h)):
        if (x, y) in holes:
            continue
        a, b, c, d = (x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)
        K.add((a, b, c))
        K.add((a, c, d))
    return K


def torus7() -> SimplicialComplex:
    """Möbius' 7-vertex torus: triangles {i, i+1, i+3} and {i, i+2, i+3} mod 7."""
    return SimplicialComplex([(i, (i + 1) % 7, (i + 3) % 7) for i in range(7)] + [(i, (i + 2) % 7, (i + 3) % 7) for i in range(7)])


def rp2() -> SimplicialComplex:
    """6-vertex real projective plane (Z2 Betti numbers 1, 1, 1; over Q they would be 1, 0, 0)."""
    tris = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5), (0, 5, 1), (1, 2, 4), (2, 3, 5), (3, 4, 1), (4, 5, 2), (5, 1, 3)]
    return SimplicialComplex(tris)


@pytest.mark.parametrize(
    ("K", "betti"),
    [
        (annulus(), [1, 1, 0]),
        (grid_with_holes(5, 3, {(1, 1), (3, 1)}), [1, 2, 0]),
        (grid_with_holes(5, 3, {(1, 1), (2, 1)}), [1, 1, 0]),  # adjacent squares: one hole
        (grid_with_holes(5, 3, {(0, 1), (3, 1)}), [1, 1, 0]),  # a notch is no hole
        (SimplicialComplex([(0, 1, 2, 3)], max_dim=2), [1, 0, 1]),  # hollow tetrahedron
        (SimplicialComplex([(0, 1, 2, 3)]), [1, 0, 0, 0]),
        (torus7(), [1, 2, 1]),
        (rp2(), [1, 1, 1]),
        (SimplicialComplex([(0,), (1,), (2, 3)]), [3, 0]),
        (SimplicialComplex(), []),
    ],
)
def test_hand_checked_betti_numbers(K: SimplicialComplex, betti: list[int]) -> None:
    assert betti_numbers(K) == betti


def test_ring_of_robots_from_neighbour_lists_has_one_hole() -> None:
    angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    pts = np.column_stack([2 * np.cos(angles), 2 * np.sin(angles)])
    K = rips_from_points(pts, 1.1)  # neighbours at 1.035, next at 2.0
    assert betti_numbers(K) == [1, 1]
    assert betti_numbers(rips_from_points(pts, 2.1)) == [1, 1, 0]  # chords i, i+2: still an annulus
    assert betti_numbers(rips_from_points(pts, 4.1))[:2] == [1, 0]  # everyone sees everyone


def dense_rank(vectors: list[set[frozenset[int]]], basis_of: list[frozenset[int]]) -> int:
    """Rank over Z2 of 0/1 vectors given as sets of basis elements (test-only dense oracle)."""
    pos = {b: i for i, b in enumerate(basis_of)}
    return reduce_columns([sum(1 << pos[x] for x in v) for v in vectors]).rank


@pytest.mark.parametrize(
    "K",
    [annulus(), grid_with_holes(5, 3, {(1, 1), (3, 1)}), grid_with_holes(6, 6, {(1, 1), (4, 1), (1, 4), (4, 4)}), torus7(), rp2()],
)
def test_h1_cycles_are_independent_simple_cycles(K: SimplicialComplex) -> None:
    cycles = h1_cycles(K)
    b1 = betti_numbers(K)[1]
    assert len(cycles) == b1
    for cyc in cycles:
        assert all(e in K for e in cyc)
        assert len(set(cyc)) == len(cyc)
        # consecutive edges share a vertex, the loop closes, every vertex has degree 2
        assert all(cyc[i] & cyc[(i + 1) % len(cyc)] for i in range(len(cyc)))
        deg: dict[int, int] = {}
        for e in cyc:
            for v in e:
                deg[v] = deg.get(v, 0) + 1
        assert set(deg.values()) == {2}
    # independent modulo boundaries: adding the cycles to the boundaries raises the rank by b1
    edges = K.edges()
    bnd = [set(K.faces(t)) for t in K.triangles()]
    assert dense_rank(bnd + [set(c) for c in cycles], edges) - dense_rank(bnd, edges) == b1


def loop_vertices(cycle: list[frozenset[tuple[int, int]]]) -> list[tuple[int, int]]:
    """Vertices of an ordered edge loop, in order."""
    out = [next(iter(cycle[0] - cycle[1]))]
    for e in cycle[:-1]:
        (nxt,) = e - {out[-1]}
        out.append(nxt)
    return out


@pytest.mark.parametrize("holes", [{(1, 1), (3, 1)}, {(1, 1), (4, 1), (1, 4), (4, 4)}])
def test_h1_cycles_each_go_around_one_hole(holes: set[tuple[int, int]]) -> None:
    from shapely.geometry import Point, Polygon

    K = grid_with_holes(6, 6, holes)
    enclosed = []
    for cyc in h1_cycles(K):
        poly = Polygon(loop_vertices(cyc))
        assert poly.is_valid  # a simple loop
        inside = {h for h in holes if poly.contains(Point(h[0] + 0.5, h[1] + 0.5))}
        assert len(inside) == 1
        enclosed.append(inside.pop())
    assert sorted(enclosed) == sorted(holes)


def test_boundary_matrix_composes_to_zero() -> None:
    K = SimplicialComplex([(0, 1, 2, 3, 4)])
    for k in (2, 3, 4):
        d_k = boundary_matrix(K, k)
        d_km1 = boundary_matrix(K, k - 1)
        for col in d_k:
            acc = 0
            for i in range(col.bit_length()):
                if col >> i & 1:
                    acc ^= d_km1[i]
            assert acc == 0


def test_rips_of_lattice_with_two_holes() -> None:
    rng = np.random.default_rng(0)
    pts = np.array([(i + 0.5 * (j % 2), j * np.sqrt(3) / 2) for j in range(16) for i in range(24)])
    keep = (np.hypot(pts[:, 0] - 6, pts[:, 1] - 6.5) > 2.5) & (np.hypot(pts[:, 0] - 17, pts[:, 1] - 6.5) > 2.5)
    pts = pts[keep] + rng.normal(0, 0.03, size=(int(keep.sum()), 2))
    nb = {i: [j for j in range(len(pts)) if j != i and np.hypot(*(pts[i] - pts[j])) <= 1.2] for i in range(len(pts))}
    assert betti_numbers(rips_from_neighbours(nb)) == [1, 2, 0]
