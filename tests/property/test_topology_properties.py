"""Property tests (hypothesis) for complexes, Z2 homology and relative H2."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from coordinator.topology.cech import cech_complex
from coordinator.topology.complex import SimplicialComplex
from coordinator.topology.homology import betti_numbers, h1_cycles
from coordinator.topology.reduction import cycle_space, reduce_columns
from coordinator.topology.relative import relative_h2_generators, sufficient_set
from coordinator.topology.rips import rips_from_points

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True)

simplex_lists = st.lists(st.lists(st.integers(0, 9), min_size=1, max_size=4, unique=True), min_size=1, max_size=18)
point_sets = st.integers(0, 2**32 - 1).map(lambda s: np.random.default_rng(s).uniform(0, 4, size=(40, 2)))


def odd_edges(triangles: set[frozenset[int]]) -> set[frozenset[int]]:
    out: set[frozenset[int]] = set()
    for t in triangles:
        for v in t:
            out ^= {t - {v}}
    return out


@SETTINGS
@given(simplex_lists, st.permutations(list(range(10))))
def test_betti_numbers_invariant_under_relabelling(simplices: list[list[int]], perm: list[int]) -> None:
    K = SimplicialComplex(simplices)
    relabelled = SimplicialComplex([[f"r{perm[v]}" for v in s] for s in simplices])
    assert betti_numbers(relabelled) == betti_numbers(K)
    assert betti_numbers(SimplicialComplex(reversed(simplices))) == betti_numbers(K)


@SETTINGS
@given(simplex_lists)
def test_beta0_is_the_number_of_connected_components(simplices: list[list[int]]) -> None:
    K = SimplicialComplex(simplices)
    assert betti_numbers(K)[0] == nx.number_connected_components(K.graph())


@SETTINGS
@given(simplex_lists)
def test_euler_characteristic_is_the_alternating_betti_sum(simplices: list[list[int]]) -> None:
    K = SimplicialComplex(simplices)
    assert K.euler_characteristic() == sum((-1) ** k * b for k, b in enumerate(betti_numbers(K)))


@SETTINGS
@given(simplex_lists)
def test_h1_cycles_have_zero_boundary(simplices: list[list[int]]) -> None:
    K = SimplicialComplex(simplices)
    cycles = h1_cycles(K)
    assert len(cycles) == (betti_numbers(K)[1] if K.dim >= 1 else 0)
    for cyc in cycles:
        assert cyc and all(e in K and len(e) == 2 for e in cyc)
        degree: dict[int, int] = {}
        for e in cyc:
            for v in e:
                degree[v] = degree.get(v, 0) + 1
        assert all(d % 2 == 0 for d in degree.values())


@SETTINGS
@given(st.lists(st.lists(st.integers(0, 14), min_size=3, max_size=3, unique=True), min_size=1, max_size=30))
def test_pre_elimination_agrees_with_plain_reduction(rows: list[list[int]]) -> None:
    faces = np.array(rows)
    dim, cycles = cycle_space(faces, 15, basis=True)
    columns = [sum(1 << f for f in r) for r in rows]
    assert dim == len(rows) - reduce_columns(columns).rank
    for c in cycles:  # each basis vector is a cycle ...
        acc = 0
        for i in c.tolist():
            acc ^= columns[i]
        assert acc == 0
    # ... and they are independent
    assert reduce_columns([sum(1 << int(i) for i in c) for c in cycles]).rank == dim


@SETTINGS
@given(simplex_lists, st.data())
def test_relative_cycles_and_sufficient_set(simplices: list[list[int]], data: st.DataObject) -> None:
    K = SimplicialComplex(simplices, max_dim=2)
    edges = K.edges()
    fence = data.draw(st.lists(st.sampled_from(edges), unique=True, max_size=12)) if edges else []
    fence_set = set(fence)
    for g in relative_h2_generators(K, fence):
        assert g <= set(K.triangles())
        assert odd_edges(g) <= fence_set  # zero relative boundary
    keep = sufficient_set(K, fence)
    assert {v for e in fence for v in e} <= keep <= set(K.vertices())


RING = [(i, j) for i in range(-3, 4) for j in range(-3, 4) if max(abs(i), abs(j), abs(i + j)) == 3]
HEX = [(i, j) for i in range(-3, 4) for j in range(-3, 4) if abs(i + j) <= 3]


def swarm_with_extras(seed: int) -> np.ndarray:
    """A jittered hexagonal patch of 37 robots (spacing 1) plus up to 12 extra robots inside."""
    rng = np.random.default_rng(seed)
    base = np.array([(i + 0.5 * j, j * math.sqrt(3) / 2) for i, j in HEX])
    n = int(rng.integers(0, 13))
    ang, rad = rng.uniform(0, 2 * math.pi, n), 1.3 * np.sqrt(rng.uniform(0, 1, n))
    extra = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    return np.vstack([base + rng.normal(0, 0.03, base.shape), extra])


@SETTINGS
@given(st.integers(0, 2**32 - 1))
def test_sufficient_set_keeps_a_relative_cycle_through_the_fence(seed: int) -> None:
    pts = swarm_with_extras(seed)
    K = rips_from_points(pts, 1.3)
    ring = {HEX.index(p) for p in RING}
    fence = [e for e in K.edges() if e <= ring and math.dist(*pts[sorted(e)]) < 1.3]
    assert len(fence) == 18  # the outer ring
    keep = sufficient_set(K, fence)
    assert {v for e in fence for v in e} <= keep
    assert len(keep) <= 37  # the extra robots' worth is redundant
    sub = relative_h2_generators(K.induced(keep), fence)  # the kept robots still carry the class
    assert sub and odd_edges(sub[0]) == set(fence)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(point_sets, st.floats(0.2, 0.6))
def test_cech_is_sandwiched_between_rips_complexes(pts: np.ndarray, r: float) -> None:
    C = cech_complex(pts, r)
    inner = rips_from_points(pts, math.sqrt(3) * r * (1 - 1e-9))  # Jung: diameter d => MEC <= d / sqrt 3
    outer = rips_from_points(pts, 2 * r)
    assert set(inner.triangles()) <= set(C.triangles()) <= set(outer.triangles())
    assert set(C.edges()) == set(outer.edges())
