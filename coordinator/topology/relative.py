"""Relative homology H2(R, F) and the robots sufficient for coverage (§2.1.2, §3.3.3).

Dissertation §2.1.2, Remark 2 and §3.3.3 (R. Ramaithitima, after de Silva and Ghrist): the
relative chain complex C(R, F) is built by adding a cone vertex Q, an edge {i, Q} for every
fence vertex i and a triangle {i, j, Q} for every fence edge {i, j}; H2 of this cone complex
is H2(R, F). Any non-zero Z2 combination of its generating 2-cycles is again a relative
cycle, and the vertices of one that passes through every fence vertex suffice to keep the
coverage; the others are redundant. The dissertation finds the combination with the fewest
vertices by a greedy search.

The Rips complex is truncated at dimension 2, so its hollow tetrahedra (4-cliques) are
classes of H2(R) and of H2(R, F) too (reading note 3 of the reference). They are kept: the
greedy search adds them to the fundamental relative class, which is what drops interior
vertices (the same as adding boundaries of 3-simplices in de Silva–Ghrist).

>>> K = SimplicialComplex([(0, 1, 2, 3)], max_dim=2)      # 4 robots in mutual view
>>> sorted(sufficient_set(K, [(0, 1), (1, 2), (2, 0)]))   # 3 is inside the fence triangle
[0, 1, 2]
"""

from __future__ import annotations

import logging
from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._greedy import minimal_cycle
from .complex import SimplicialComplex
from .errors import InvalidInput
from .reduction import bits_from_indices, cycle_space, indices_from_bits, reduce_columns

__all__ = ["CONE_APEX", "cone_complex", "relative_h2_generators", "sufficient_set"]

logger = logging.getLogger(__name__)


class _Apex:
    """The cone vertex Q (a unique sentinel, never equal to a robot ID)."""

    _instance: _Apex | None = None

    def __new__(cls) -> _Apex:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "Q"

    def __reduce__(self) -> str:
        return "CONE_APEX"


CONE_APEX = _Apex()


def _fence(K: SimplicialComplex, fence_edges: Iterable[Iterable[Hashable]]) -> list[int]:
    """Indices (into ``K.edges()``) of the fence edges, validated and deduplicated."""
    out: dict[int, None] = {}
    for fe in fence_edges:
        try:
            fs = frozenset(fe)
        except TypeError as exc:
            raise InvalidInput(f"fence edge {fe!r} is not a pair of vertex IDs") from exc
        if len(fs) != 2:
            raise InvalidInput(f"fence edge {fe!r} must have exactly two distinct vertices")
        if fs not in K:
            raise InvalidInput(f"fence edge {sorted(fs, key=repr)!r} is not an edge of the complex")
        out[K.index(fs)] = None
    return list(out)


def cone_complex(K: SimplicialComplex, fence_edges: Iterable[Iterable[Hashable]]) -> SimplicialComplex:
    """The complex (R, F) of §3.3.3: K plus the cone ``CONE_APEX`` over the fence F.

    Parameters
    ----------
    K : SimplicialComplex
        The Rips complex R.
    fence_edges : iterable of pairs
        Edges of K forming the fence subcomplex F = K_frontier ∪ O.

    Returns
    -------
    SimplicialComplex
        A copy of K with Q, the edges {i, Q} (i a fence vertex) and triangles {i, j, Q}
        ({i, j} a fence edge). Its H2 is H2(R, F).

    Examples
    --------
    >>> from coordinator.topology.homology import betti_numbers
    >>> C = cone_complex(SimplicialComplex([(0, 1, 2)]), [(0, 1), (1, 2), (0, 2)])
    >>> betti_numbers(C)
    [1, 0, 1]
    """
    C = K.copy()
    edges = K.edges()
    for e in _fence(K, fence_edges):
        C.add(tuple(edges[e]) + (CONE_APEX,))
    return C


@dataclass
class _Relative:
    """Cone system: triangles of K (cells < n2) then one cone triangle per fence edge."""

    n2: int
    fence: list[int]  # K-edge index of the cone triangle n2 + j
    gens: list[NDArray[np.int64]]  # generating 2-cycles as sorted cell indices
    fundamental: NDArray[np.int64] | None = None  # cycle through every live cone triangle


def _relative(K: SimplicialComplex, fence_edges: Iterable[Iterable[Hashable]]) -> _Relative:
    fence = _fence(K, fence_edges)
    n1, n2 = K.count(1), K.count(2)
    E = K.face_index_array(1)
    T = K.face_index_array(2)
    fverts = np.unique(E[fence].ravel()) if fence else np.zeros(0, dtype=np.int64)
    apex_edge = np.full(K.count(0), -1, dtype=np.int64)
    apex_edge[fverts] = n1 + np.arange(len(fverts))
    cone = np.column_stack([np.asarray(fence, dtype=np.int64), apex_edge[E[fence, 0]], apex_edge[E[fence, 1]]])
    cells = np.vstack([T, cone.reshape(-1, 3)])
    _, gens = cycle_space(cells, n1 + len(fverts), basis=True)
    if K.dim >= 3 and gens:
        gens = _modulo_boundaries(K, gens, len(cells))
    rel = _Relative(n2, fence, gens)
    found = _fundamental(rel)
    if found is not None:
        j, cycle = found
        rel.gens = [cycle] + gens[:j] + gens[j + 1 :]
        rel.fundamental = cycle
    return rel


def _modulo_boundaries(K: SimplicialComplex, gens: list[NDArray[np.int64]], ncell: int) -> list[NDArray[np.int64]]:
    """Keep the cycles that are independent modulo the boundaries of the 3-simplices."""
    red = reduce_columns([bits_from_indices(row, ncell) for row in K.face_index_array(3)])
    piv = {low: red.reduced[j] for low, j in red.pivots.items()}
    kept = []
    for g in gens:
        x = bits_from_indices(g, ncell)
        while x and (x.bit_length() - 1) in piv:
            x ^= piv[x.bit_length() - 1]
        if x:
            piv[x.bit_length() - 1] = x
            kept.append(g)
    return kept


def _fundamental(rel: _Relative) -> tuple[int, NDArray[np.int64]] | None:
    """A combination of generators whose cone part is every live cone triangle, if any.

    Returns the index of one generator in the combination and the combined cycle.
    """
    coned = [i for i, g in enumerate(rel.gens) if len(g) and g[-1] >= rel.n2]
    if not coned:
        return None
    parts = [bits_from_indices(rel.gens[i][rel.gens[i] >= rel.n2] - rel.n2, len(rel.fence)) for i in coned]
    target = 0
    for c in parts:
        target |= c
    red = reduce_columns(parts + [target], track=True)
    last = len(parts)
    for v in red.kernel:
        if (v >> last) & 1:
            combo = [coned[i] for i in indices_from_bits(v & ~(1 << last)).tolist()]
            cycle = rel.gens[combo[0]]
            for i in combo[1:]:
                cycle = np.setxor1d(cycle, rel.gens[i], assume_unique=True)
            return combo[0], cycle
    return None


def relative_h2_generators(
    K: SimplicialComplex, fence_edges: Iterable[Iterable[Hashable]]
) -> list[set[frozenset[Any]]]:
    """Generating 2-cycles of H2(R, F; Z2), as sets of triangles of R.

    Parameters
    ----------
    K : SimplicialComplex
        The Rips complex R.
    fence_edges : iterable of pairs
        Edges of K forming the fence F.

    Returns
    -------
    list of set of frozenset
        A basis of H2(R, F): each entry is the set of triangles of R of one relative 2-cycle
        (cone triangles dropped), so its boundary lies in F. When a class reaches every fence
        edge (the fundamental class of the covered region), it comes first.

    Raises
    ------
    InvalidInput
        If a fence edge is not an edge of K.

    Notes
    -----
    Cone construction of §3.3.3 on integer arrays, then
    :func:`~coordinator.topology.reduction.cycle_space`; if K has 3-simplices, the cycles
    are reduced modulo their boundaries.

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.2 (Remark 2, Fig. 2.4) and §3.3.3.

    Examples
    --------
    A triangle relative to its boundary has one class:

    >>> gens = relative_h2_generators(SimplicialComplex([(0, 1, 2)]), [(0, 1), (1, 2), (0, 2)])
    >>> [sorted(sorted(t) for t in g) for g in gens]
    [[[0, 1, 2]]]
    """
    rel = _relative(K, fence_edges)
    tri = K.triangles()
    return [{tri[i] for i in g.tolist() if i < rel.n2} for g in rel.gens]


def sufficient_set(K: SimplicialComplex, fence_edges: Iterable[Iterable[Hashable]]) -> set[Any]:
    """Robots sufficient to keep the coverage, from a minimal relative 2-cycle (§3.3.3).

    Parameters
    ----------
    K : SimplicialComplex
        The Rips complex R of the deployed robots.
    fence_edges : iterable of pairs
        Fence F = frontier ∪ obstacle edges (Algorithm 3).

    Returns
    -------
    set
        Vertices of a relative 2-cycle through every fence vertex, with few vertices,
        together with every fence vertex and every vertex in no triangle (no 2-cycle can
        vouch for those). The remaining robots are redundant. If no relative 2-cycle runs
        along the fence (e.g. the fence is not closed, so it bounds nothing), nothing is
        provably redundant and all vertices are returned (with a warning).

    Raises
    ------
    InvalidInput
        If a fence edge is not an edge of K.

    Notes
    -----
    Start from the fundamental class (the combination whose cone part covers every fence
    edge). Then repeat until nothing improves: (a) eliminate a non-fence vertex v by adding
    boundaries of 4-cliques through v — the star of v in the cycle is the cone over a
    1-cycle z of the link of v; if z bounds triangles T of K spanned by vertices already in
    the cycle (with v adjacent to all of them), adding sum_{t in T} d(t + v) removes v and
    no vertex is added; (b) add any generator that lowers the vertex count. Fence vertices
    are never removed. O(n) elimination attempts per pass, each on the link of one vertex.

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.2 (Remark 2) and §3.3.3.
    .. [2] V. de Silva, R. Ghrist, "Coordinate-free coverage in sensor networks with
       controlled boundaries via homology", IJRR 25 (2006).

    Examples
    --------
    Robot 4 sits inside the square 0-1-2-3 and sees all corners (as do the corners
    each other):

    >>> K = SimplicialComplex([(0, 1, 2, 3, 4)], max_dim=2)
    >>> sorted(sufficient_set(K, [(0, 1), (1, 2), (2, 3), (3, 0)]))
    [0, 1, 2, 3]
    """
    rel = _relative(K, fence_edges)
    verts = K.vertices()
    E = K.face_index_array(1)
    fence_v = set(np.unique(E[rel.fence].ravel()).tolist()) if rel.fence else set()
    if rel.fundamental is None:
        logger.warning("no relative 2-cycle runs along the fence (%d edges): keeping all %d robots", len(rel.fence), len(verts))
        return set(verts)
    keep = minimal_cycle(K, rel.n2, rel.fundamental, rel.gens[1:], fence_v)
    in_triangle = np.zeros(len(verts), dtype=bool)
    if K.count(2):
        in_triangle[np.unique(E[K.face_index_array(2)].ravel())] = True
    keep |= fence_v
    keep |= set(np.flatnonzero(~in_triangle).tolist())
    return {verts[i] for i in keep}

