"""Betti numbers and relative H2 checked against gudhi (an independent library, Z2 field)."""

from __future__ import annotations

import numpy as np
import pytest

from coordinator.topology.complex import SimplicialComplex
from coordinator.topology.homology import betti_numbers, h1_cycles
from coordinator.topology.relative import cone_complex, relative_h2_generators
from coordinator.topology.rips import rips_from_points

gudhi = pytest.importorskip("gudhi")


def gudhi_betti(K: SimplicialComplex) -> list[int]:
    """Betti numbers of K over Z2 from gudhi (vertices relabelled to ints)."""
    label = {v: i for i, v in enumerate(K.vertices())}
    st = gudhi.SimplexTree()
    for s in K:
        st.insert(sorted(label[v] for v in s))
    st.compute_persistence(homology_coeff_field=2, persistence_dim_max=True)
    b = list(st.betti_numbers())
    return b + [0] * (K.dim + 1 - len(b))


def random_complex(rng: np.random.Generator) -> SimplicialComplex:
    n = int(rng.integers(3, 14))
    K = SimplicialComplex()
    for _ in range(int(rng.integers(1, 25))):
        k = int(rng.integers(1, min(5, n) + 1))
        K.add(rng.choice(n, size=k, replace=False).tolist())
    return K


def points_with_holes(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniform points in a 6 x 4 rectangle minus two discs of radius 0.8."""
    pts = rng.uniform([0, 0], [6, 4], size=(4 * n, 2))
    keep = (np.hypot(pts[:, 0] - 1.7, pts[:, 1] - 2) > 0.8) & (np.hypot(pts[:, 0] - 4.3, pts[:, 1] - 2) > 0.8)
    return pts[keep][:n]


@pytest.mark.parametrize("seed", range(160))
def test_random_complexes_match_gudhi(seed: int) -> None:
    K = random_complex(np.random.default_rng(seed))
    assert betti_numbers(K) == gudhi_betti(K)


@pytest.mark.parametrize("seed", range(50))
def test_rips_of_points_with_holes_match_gudhi(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    pts = points_with_holes(rng, int(rng.integers(80, 200)))
    K = rips_from_points(pts, float(rng.uniform(0.4, 0.9)), max_dim=int(rng.integers(2, 4)))
    b = betti_numbers(K)
    assert b == gudhi_betti(K)
    assert len(h1_cycles(K)) == b[1]


def test_dense_rips_with_many_hollow_tetrahedra_matches_gudhi() -> None:
    rng = np.random.default_rng(7)
    K = rips_from_points(rng.uniform(0, 3, size=(120, 2)), 0.6)
    b = betti_numbers(K)
    assert b[2] > 10  # truncated at dimension 2: hollow 4-cliques are H2 classes
    assert b == gudhi_betti(K)


@pytest.mark.parametrize("seed", range(25))
def test_relative_h2_rank_matches_gudhi_on_the_cone(seed: int) -> None:
    rng = np.random.default_rng(2000 + seed)
    K = rips_from_points(points_with_holes(rng, 120), float(rng.uniform(0.5, 0.9)))
    edges = K.edges()
    fence = [tuple(edges[i]) for i in rng.choice(len(edges), size=min(len(edges), 30), replace=False)]
    boundary = [tuple(e) for e in edges if len(K.cofaces(e)) == 1]
    for f in (fence, boundary):
        gens = relative_h2_generators(K, f)
        assert len(gens) == gudhi_betti(cone_complex(K, f))[2]
