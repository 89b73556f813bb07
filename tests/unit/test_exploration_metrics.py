"""Truth metrics ρ, κ, Acc (dissertation §5.3) on hand-checked cases and an independent oracle."""

from __future__ import annotations

import math

import pytest

from coordinator.exploration.metrics import accuracy, complex_beta1, completion, covered_mask, free_simplices_of, hole_ratio


def test_completion_counts_simplices_of_the_built_complex() -> None:
    built = [frozenset({1, 2, 3}), frozenset({3, 4})]
    samples = [{1}, {1, 3}, {1, 2, 3}, {3, 4}, {2, 4}, {5}, set(), {1, 2, 3, 4}]
    assert covered_mask(samples, built) == [True, True, True, True, False, False, False, False]
    assert completion(samples, built) == pytest.approx(4 / 8)
    # faces listed explicitly change nothing
    assert completion(samples, built + [frozenset({1, 2})]) == pytest.approx(0.5)
    assert completion([{1}], []) == 0.0
    with pytest.raises(ValueError):
        completion([], built)


def test_free_simplices_of() -> None:
    got = free_simplices_of([{1, 2}, {2, 1}, {1, 2, 3}, {5}, {4, 5}, set()])
    assert sorted(map(sorted, got)) == [[1, 2, 3], [4, 5]]


def test_kappa_and_accuracy_figures_of_section_5_3_2() -> None:
    # "a = 5 ... deduce the accuracy rate to 50 %, 25 % and 5 % if the complex misses 35 %, 50 % and 80 % of the holes"
    assert accuracy(1.0, 0.65) == pytest.approx(0.54, abs=0.01)
    assert accuracy(1.0, 0.50) == pytest.approx(0.29, abs=0.01)
    assert accuracy(1.0, 0.20) == pytest.approx(0.04, abs=0.01)
    assert accuracy(0.8, 1.0) == pytest.approx(0.8)
    assert accuracy(1.0, 1.5) == pytest.approx(math.exp(-1.25))  # extra holes penalised too
    assert hole_ratio(4, 4) == 1.0 and hole_ratio(2, 4) == 0.5
    assert hole_ratio(0, 0) == 1.0 and hole_ratio(1, 0) == 2.0
    with pytest.raises(ValueError):
        hole_ratio(-1, 2)


def test_beta1_of_a_complex_against_gudhi() -> None:
    pytest.importorskip("coordinator.topology.homology")
    gudhi = pytest.importorskip("gudhi")
    from coordinator.topology.complex import SimplicialComplex

    # an annulus of triangles (one hole) plus a filled tetrahedron-like blob (no hole)
    ring = [(0, 1, 6), (1, 6, 7), (1, 2, 7), (2, 7, 8), (2, 3, 8), (3, 8, 9), (3, 4, 9), (4, 9, 10),
            (4, 5, 10), (5, 10, 11), (5, 0, 11), (0, 11, 6)]
    blob = [(20, 21, 22, 23)]
    K = SimplicialComplex(ring + blob)
    st = gudhi.SimplexTree()
    for s in ring + blob:
        st.insert(list(s))
    st.compute_persistence(persistence_dim_max=True)
    assert complex_beta1(K) == st.betti_numbers()[1] == 1
