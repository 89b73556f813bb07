"""SimplicialComplex, Rips from neighbour lists (Algorithm 2) and the Čech complex."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest

from coordinator.topology.cech import cech_complex, discs_have_common_point, smallest_enclosing_circle
from coordinator.topology.complex import SimplicialComplex
from coordinator.topology.errors import InvalidInput
from coordinator.topology.rips import neighbours_within, rips_from_neighbours, rips_from_points


# ---------------------------------------------------------------- SimplicialComplex
def test_closure_under_faces_any_dimension() -> None:
    K = SimplicialComplex([("a", "b", "c", "d", "e")])
    assert K.f_vector() == [5, 10, 10, 5, 1]
    for k in range(1, 5):
        for s in K.simplices(k):
            assert all(s - {v} in K for v in s)


def test_max_dim_truncates_to_the_skeleton_of_the_closure() -> None:
    K = SimplicialComplex([range(6)], max_dim=2)
    assert K.f_vector() == [6, 15, 20]
    assert K.dim == 2


def test_cofaces_lookup() -> None:
    K = SimplicialComplex([(0, 1, 2), (0, 1, 3), (0, 1, 4, 5)])
    assert {frozenset(t) for t in K.cofaces((0, 1))} == {
        frozenset(s) for s in [(0, 1, 2), (0, 1, 3), (0, 1, 4), (0, 1, 5)]
    }
    assert K.cofaces((0, 1), dim=3) == [frozenset({0, 1, 4, 5})]
    assert set(K.cofaces((2,), dim=1)) == {frozenset({0, 2}), frozenset({1, 2})}
    assert K.cofaces((0, 1, 2)) == []
    with pytest.raises(KeyError):
        K.cofaces((2, 3))


def test_faces_and_index_are_consistent() -> None:
    K = SimplicialComplex([(0, 1, 2, 3)])
    for k in range(1, 4):
        F = K.face_index_array(k)
        for i, s in enumerate(K.simplices(k)):
            assert {K.simplices(k - 1)[j] for j in F[i]} == {s - {v} for v in s}
            assert set(K.faces(s)) == {s - {v} for v in s}
            assert K.index(s) == i


def test_membership_and_equality_ignore_order() -> None:
    K = SimplicialComplex([(3, 1, 2)])
    L = SimplicialComplex([(1, 2), (2, 3), (1, 3), (2, 1, 3)])
    assert (1, 2, 3) in K and [3, 2] in K and (1, 4) not in K and 7 not in K
    assert K == L and K != SimplicialComplex([(1, 2, 3, 4)])


def test_induced_subcomplex_and_skeleton() -> None:
    K = SimplicialComplex([(0, 1, 2, 3), (3, 4)])
    assert K.induced([0, 1, 2]) == SimplicialComplex([(0, 1, 2)])
    assert K.induced([3, 4, 9]).f_vector() == [2, 1]
    S = K.skeleton(1)
    assert S.f_vector() == [5, 7] and S.cofaces((0, 1)) == []


def test_maximal_simplices() -> None:
    K = SimplicialComplex([(0, 1, 2), (2, 3), (5,)])
    assert set(K.maximal_simplices()) == {frozenset({0, 1, 2}), frozenset({2, 3}), frozenset({5})}


def test_networkx_round_trip() -> None:
    G = nx.petersen_graph()
    G.add_edges_from([(0, 2), (0, 3)])  # adds the triangle 0-2-3 (edge 2-3 exists)
    K = SimplicialComplex.from_graph_cliques(G)
    H = K.graph()
    assert set(H.nodes) == set(G.nodes) and {frozenset(e) for e in H.edges} == {frozenset(e) for e in G.edges}
    triangles = {frozenset(c) for c in nx.enumerate_all_cliques(G) if len(c) == 3}
    assert set(K.triangles()) == triangles
    assert SimplicialComplex.from_graph_cliques(nx.complete_graph(5), max_dim=None).f_vector() == [5, 10, 10, 5, 1]


@pytest.mark.parametrize("bad", [(), "ab", [[1], [2]], 5])
def test_bad_simplices_raise(bad: object) -> None:
    with pytest.raises(InvalidInput):
        SimplicialComplex().add(bad)  # type: ignore[arg-type]


# ---------------------------------------------------------------- Algorithm 2
def test_rips_needs_mutual_visibility_for_edges_and_triangles() -> None:
    nb = {1: [2, 3, 4], 2: [1, 3, 4], 3: [1, 2], 4: [1, 2, 3]}  # 3 does not see 4
    K = rips_from_neighbours(nb)
    assert frozenset({3, 4}) not in K
    assert set(K.triangles()) == {frozenset({1, 2, 3}), frozenset({1, 2, 4})}
    L = rips_from_neighbours(nb, mutual=False, max_dim=3)
    assert frozenset({3, 4}) in L and frozenset({1, 2, 3, 4}) in L


def test_rips_is_truncated_at_dimension_two_by_default() -> None:
    nb = {i: [j for j in range(5) if j != i] for i in range(5)}
    assert rips_from_neighbours(nb).f_vector() == [5, 10, 10]
    assert rips_from_neighbours(nb, max_dim=None).f_vector() == [5, 10, 10, 5, 1]


def test_rips_matches_brute_force_on_random_points() -> None:
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 4, size=(40, 2))
    K = rips_from_points(pts, 1.0, max_dim=3)
    close = {(i, j) for i, j in itertools.combinations(range(40), 2) if math.dist(pts[i], pts[j]) <= 1.0}
    for k in (2, 3, 4):
        brute = {frozenset(c) for c in itertools.combinations(range(40), k) if all(p in close for p in itertools.combinations(c, 2))}
        assert set(K.simplices(k - 1)) == brute
    nb = neighbours_within(pts, 1.0)
    assert all(nb[i] == sorted({b for a, b in close if a == i} | {a for a, b in close if b == i}) for i in range(40))


def test_rips_ignores_self_loops_and_keeps_isolated_robots() -> None:
    K = rips_from_neighbours({"a": ["a", "b"], "b": ["a"], "c": []})
    assert sorted(K.vertices()) == ["a", "b", "c"] and K.f_vector() == [3, 1]


def test_rips_bad_neighbour_list() -> None:
    with pytest.raises(InvalidInput):
        rips_from_neighbours({1: 5})  # type: ignore[dict-item]


# ---------------------------------------------------------------- Čech
def brute_common_point(centers: np.ndarray, r: float) -> bool:
    """Independent oracle: a non-empty intersection of equal discs contains a centre or a
    pairwise boundary-intersection point, so testing those candidates is exact."""
    cands = [c for c in centers]
    for a, b in itertools.combinations(centers, 2):
        d = math.dist(a, b)
        if 0 < d <= 2 * r:
            mid = (a + b) / 2
            h = math.sqrt(max(r * r - d * d / 4, 0.0))
            perp = np.array([-(b - a)[1], (b - a)[0]]) / d
            cands += [mid + h * perp, mid - h * perp]
    return any(all(math.dist(p, c) <= r * (1 + 1e-7) for c in centers) for p in cands)


def test_common_point_agrees_with_brute_force() -> None:
    rng = np.random.default_rng(11)
    agree = 0
    for _ in range(400):
        k = int(rng.integers(2, 6))
        centers = rng.uniform(0, 2, size=(k, 2))
        r = float(rng.uniform(0.4, 1.4))
        mec = smallest_enclosing_circle(centers)[2]
        if abs(mec - r) < 1e-6:
            continue  # too close to call in float
        assert discs_have_common_point(centers, r) == brute_common_point(centers, r)
        agree += 1
    assert agree > 350


def test_smallest_enclosing_circle_encloses_and_is_tight() -> None:
    rng = np.random.default_rng(5)
    for _ in range(100):
        pts = rng.normal(size=(int(rng.integers(1, 9)), 2))
        x, y, r = smallest_enclosing_circle(pts)
        d = np.hypot(pts[:, 0] - x, pts[:, 1] - y)
        assert np.all(d <= r + 1e-9)
        assert len(pts) == 1 or np.sum(d >= r - 1e-9) >= 2  # at least two points on the circle


def test_cech_differs_from_rips_figure_2_3() -> None:
    h = 1.9 * math.sqrt(3) / 2
    pts = np.array([[0, 0], [1.9, 0], [0.95, h]])
    assert cech_complex(pts, 1.0).f_vector() == [3, 3]  # hollow: a hole in the cover
    assert rips_from_points(pts, 2.0).f_vector() == [3, 3, 1]  # Rips fills it


def test_cech_matches_brute_force_on_random_points() -> None:
    rng = np.random.default_rng(8)
    pts = rng.uniform(0, 3, size=(30, 2))
    K = cech_complex(pts, 0.5, max_dim=3)
    near = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1)) <= 1.0  # necessary condition
    for k in (2, 3, 4):
        brute = {
            frozenset(c)
            for c in itertools.combinations(range(30), k)
            if all(near[a, b] for a, b in itertools.combinations(c, 2)) and brute_common_point(pts[list(c)], 0.5)
        }
        assert set(K.simplices(k - 1)) == brute
    assert 0 < K.count(2) < rips_from_points(pts, 1.0).count(2)  # some Rips triangles are not Čech


@pytest.mark.parametrize("bad", [np.zeros((3, 3)), np.array([[0.0, np.nan]])])
def test_cech_bad_points(bad: np.ndarray) -> None:
    with pytest.raises(InvalidInput):
        cech_complex(bad, 1.0)
