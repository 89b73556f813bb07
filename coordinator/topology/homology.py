"""Z2 simplicial homology: Betti numbers and representative 1-cycles.

Dissertation §2.1.1 (R. Ramaithitima): H_n(S) = ker d_n / im d_(n+1); H_0 counts connected
components and H_1 the holes of the covered region. Over Z2,

    beta_k = dim ker d_k - rank d_(k+1),   rank d_k = n_k - dim ker d_k,

with ker d_1 from the connected components of the 1-skeleton and ker d_k (k >= 2) from
:func:`coordinator.topology.reduction.cycle_space` (free-face elimination, merging across
faces of degree 2, then bitset column reduction of what is left).

Representative cycles of H_1 (:func:`h1_cycles`) come from an annotation of the edges
(a linear map C_1 -> Z2^beta_1 that vanishes on boundaries and is an isomorphism on H_1),
computed on the core left by elementary collapses and pushed back through them; short
fundamental cycles of a breadth-first spanning tree are then picked greedily until they
are independent in homology, so each returned loop is a simple cycle around one hole.

>>> from coordinator.topology.rips import rips_from_neighbours
>>> ring = {i: [(i - 1) % 6, (i + 1) % 6] for i in range(6)}
>>> betti_numbers(rips_from_neighbours(ring))
[1, 1]
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from .complex import SimplicialComplex
from .reduction import components, cycle_space

__all__ = ["betti_numbers", "h1_cycles", "boundary_matrix", "euler_characteristic"]

logger = logging.getLogger(__name__)


def boundary_matrix(K: SimplicialComplex, k: int) -> list[int]:
    """Sparse Z2 boundary matrix d_k as bitset columns.

    Parameters
    ----------
    K : SimplicialComplex
    k : int
        Dimension of the chains the map starts from (k >= 1).

    Returns
    -------
    list[int]
        Column ``j`` is the bitset of the faces (indices into ``K.simplices(k-1)``) of the
        ``j``-th k-simplex.

    Examples
    --------
    >>> K = SimplicialComplex([(0, 1, 2)])
    >>> [bin(c) for c in boundary_matrix(K, 2)]
    ['0b111']
    """
    return [sum(1 << f for f in set(row)) for row in K.face_index_array(k).tolist()]


def _components(K: SimplicialComplex) -> tuple[int, NDArray[np.int32]]:
    E = K.face_index_array(1)
    return components(K.count(0), E[:, 0], E[:, 1])


def euler_characteristic(K: SimplicialComplex) -> int:
    """Euler characteristic sum_k (-1)^k n_k (equal to sum_k (-1)^k beta_k)."""
    return K.euler_characteristic()


def betti_numbers(K: SimplicialComplex) -> list[int]:
    """Z2 Betti numbers beta_0..beta_dim of a simplicial complex.

    Parameters
    ----------
    K : SimplicialComplex

    Returns
    -------
    list[int]
        ``[beta_0, ..., beta_d]`` for ``d = K.dim`` (``[]`` for the empty complex).

    Notes
    -----
    Near-linear for Rips complexes of planar swarms: one connected-components pass for
    d_1 and the vectorised elimination of :func:`~coordinator.topology.reduction.cycle_space`
    for every higher d_k. A complex truncated at dimension 2 reports hollow tetrahedra
    (4-cliques) in beta_2 (reading note 3 of the reference).

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.1 (homology of a simplicial complex).
    .. [2] V. de Silva, R. Ghrist, "Coverage in sensor networks via persistent homology",
       AGT 7 (2007).

    Examples
    --------
    A hollow tetrahedron (the 2-skeleton of a 3-simplex) is a sphere:

    >>> betti_numbers(SimplicialComplex([(0, 1, 2, 3)], max_dim=2))
    [1, 0, 1]
    """
    d = K.dim
    if d < 0:
        return []
    n = K.f_vector()
    ker = [n[0]] + [0] * d
    if d >= 1:
        ncomp, _ = _components(K)
        ker[1] = n[1] - (n[0] - ncomp)
    for k in range(2, d + 1):
        ker[k] = cycle_space(K.face_index_array(k), n[k - 1])[0]
    rank = [0] + [n[k] - ker[k] for k in range(1, d + 1)] + [0]
    return [ker[k] - rank[k + 1] for k in range(d + 1)]


def _collapse_annotation(K: SimplicialComplex, beta1: int) -> list[int]:
    """Edge annotation a: C_1 -> Z2^beta1 (as int bitsets) vanishing on boundaries."""
    n1, n2 = K.count(1), K.count(2)
    E = K.face_index_array(1).tolist()
    T = K.face_index_array(2).tolist() if n2 else []
    cof = K.coface_index_lists(1) if n2 else [[] for _ in range(n1)]
    cnt = [len(c) for c in cof]
    t_alive = bytearray(b"\x01") * n2
    e_alive = bytearray(b"\x01") * n1
    stack = [e for e in range(n1) if cnt[e] == 1]
    pairs: list[tuple[int, int]] = []
    while stack:  # elementary collapses (free edge, its triangle)
        e = stack.pop()
        if cnt[e] != 1 or not e_alive[e]:
            continue
        for t in cof[e]:
            if t_alive[t]:
                break
        t_alive[t] = 0
        e_alive[e] = 0
        pairs.append((e, t))
        for f in T[t]:
            cnt[f] -= 1
            if cnt[f] == 1 and f != e:
                stack.append(f)
    # Core L: spanning forest, cycle coordinates on its non-tree edges.
    parent = list(range(K.count(0)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    coord: dict[int, int] = {}
    for e in range(n1):
        if e_alive[e]:
            ra, rb = find(E[e][0]), find(E[e][1])
            if ra == rb:
                coord[e] = len(coord)
            else:
                parent[ra] = rb
    piv: dict[int, int] = {}
    for t in range(n2):
        if t_alive[t]:
            col = sum(1 << coord[f] for f in T[t] if f in coord)
            while col:
                low = col.bit_length() - 1
                if low not in piv:
                    piv[low] = col
                    break
                col ^= piv[low]
    free = [p for p in range(len(coord)) if p not in piv]
    if len(free) != beta1:  # pragma: no cover - guards the algebra above
        raise RuntimeError(f"annotation rank {len(free)} != beta_1 {beta1}")
    free_bit = {p: 1 << i for i, p in enumerate(free)}
    ann = [0] * n1
    for e, p in coord.items():
        x, out = 1 << p, 0
        while x:
            low = x.bit_length() - 1
            if low in piv:
                x ^= piv[low]
            else:
                out |= free_bit[low]
                x ^= 1 << low
        ann[e] = out
    for e, t in reversed(pairs):
        a = 0
        for f in T[t]:
            if f != e:
                a ^= ann[f]
        ann[e] = a
    return ann


def h1_cycles(K: SimplicialComplex) -> list[list[frozenset[Any]]]:
    """Representative 1-cycles of a basis of H_1(K; Z2), one simple loop per hole.

    Parameters
    ----------
    K : SimplicialComplex

    Returns
    -------
    list of list of frozenset
        ``beta_1`` cycles; each is a list of edges (2-element frozensets) ordered along the
        loop. The classes of the cycles form a basis of H_1.

    Notes
    -----
    Elementary collapses reduce K to a core L (a homotopy equivalent subcomplex); a basis of
    H^1 on L is pushed back through the collapses to annotate every edge. For a BFS tree
    the class of the loop root -> u -> v -> root through a non-tree edge {u, v} is then
    p(u) + p(v) + a(uv), with p the annotation summed along tree paths, so candidates are
    screened in O(1). Trees are grown from one root per component plus up to
    min(24, 2 beta_1 + 2) farthest-point roots; candidates are taken shortest first while
    independent (the greedy of a shortest homology basis), and each is returned as its
    simple fundamental cycle. O((roots) * E) Python work plus the collapse.

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.1; T. K. Dey et al., "Computing topological
       persistence for simplicial maps" (annotations), SoCG 2014.

    Examples
    --------
    >>> square = SimplicialComplex([(0, 1), (1, 2), (2, 3), (3, 0)])
    >>> [sorted(sorted(e) for e in c) for c in h1_cycles(square)]
    [[[0, 1], [0, 3], [1, 2], [2, 3]]]
    """
    if K.dim < 1:
        return []
    n = K.f_vector()
    beta1 = n[1] - (n[0] - _components(K)[0])
    if K.dim >= 2:
        beta1 -= n[2] - cycle_space(K.face_index_array(2), n[1])[0]
    if beta1 == 0:
        return []
    ann = _collapse_annotation(K, beta1)
    n0 = K.count(0)
    E = K.face_index_array(1)
    a, b = E[:, 0], E[:, 1]
    graph = csr_matrix((np.ones(2 * len(E), dtype=np.int8), (np.r_[a, b], np.r_[b, a])), shape=(n0, n0))
    _, label = components(n0, a, b)
    forest = _Forests(graph, E, ann)
    has_edge = np.zeros(n0, dtype=bool)
    has_edge[E.ravel()] = True
    roots = [int(np.flatnonzero((label == c) & has_edge)[0]) for c in np.unique(label[has_edge])]
    trees = [forest.tree(r) for r in roots]
    near = np.min([t.depth_or_inf for t in trees], axis=0)
    near[~has_edge] = 0
    for _ in range(min(_EXTRA_ROOTS, 2 * beta1 + 2)):
        far = int(np.argmax(near))
        if near[far] <= 1:
            break
        trees.append(forest.tree(far))
        near = np.minimum(near, trees[-1].depth_or_inf)
    cands: list[tuple[int, int, int, int]] = []
    eidx = np.arange(len(E))
    for ti, t in enumerate(trees):
        nt = np.flatnonzero((t.depth[a] >= 0) & (t.up_edge[a] != eidx) & (t.up_edge[b] != eidx))
        cls = t.pot[a[nt]] ^ t.pot[b[nt]] ^ forest.ann[nt]
        keep = np.flatnonzero(cls != 0)
        length = (t.depth[a[nt]] + t.depth[b[nt]])[keep].tolist()
        for k, e, c in zip(length, nt[keep].tolist(), cls[keep].tolist()):
            cands.append((k, ti, e, c))
    cands.sort()
    piv: dict[int, int] = {}
    chosen: list[tuple[int, int]] = []
    for _, ti, e, cls in cands:
        while cls:
            low = cls.bit_length() - 1
            if low not in piv:
                piv[low] = cls
                chosen.append((ti, e))
                break
            cls ^= piv[low]
        if len(chosen) == beta1:
            break
    edges = K.edges()
    return [[edges[i] for i in trees[ti].loop(int(a[e]), int(b[e]), e)] for ti, e in chosen]


_EXTRA_ROOTS = 24  # cap on extra BFS roots used to find short loops


@dataclass
class _Tree:
    """Breadth-first tree: depth, parent, parent edge and annotation potential per vertex."""

    depth: NDArray[np.int64]
    up: NDArray[np.int64]
    up_edge: NDArray[np.int64]
    pot: NDArray[np.object_]  # sum of the annotation along root -> v (Python int bitsets)

    @property
    def depth_or_inf(self) -> NDArray[np.int64]:
        return np.where(self.depth >= 0, self.depth, np.iinfo(np.int64).max)

    def loop(self, u: int, v: int, e: int) -> list[int]:
        """Edge indices of the fundamental cycle of the non-tree edge e = {u, v}, in order."""
        left: list[int] = []
        right: list[int] = []
        depth, up, up_edge = self.depth, self.up, self.up_edge
        while u != v:
            if depth[u] >= depth[v]:
                left.append(int(up_edge[u]))
                u = int(up[u])
            else:
                right.append(int(up_edge[v]))
                v = int(up[v])
        return left + right[::-1] + [e]


class _Forests:
    """Builds BFS trees of one graph (scipy breadth-first order, vectorised bookkeeping)."""

    def __init__(self, graph: csr_matrix, E: NDArray[np.int64], ann: list[int]) -> None:
        self.graph = graph
        self.n0 = graph.shape[0]
        lo, hi = np.minimum(E[:, 0], E[:, 1]), np.maximum(E[:, 0], E[:, 1])
        key = lo * self.n0 + hi
        self.order = np.argsort(key)
        self.keys = key[self.order]
        self.ann = np.array(ann + [0], dtype=object)[:-1]

    def tree(self, root: int) -> _Tree:
        order, pred = breadth_first_order(self.graph, root, directed=False, return_predecessors=True)
        n0 = self.n0
        vs = order[1:]
        ps = pred[vs]
        up_edge = np.full(n0, -1, dtype=np.int64)
        up_edge[vs] = self.order[np.searchsorted(self.keys, np.minimum(ps, vs) * n0 + np.maximum(ps, vs))]
        depth = [-1] * n0
        pot = [0] * n0
        depth[root] = 0
        ann = self.ann
        for v, p, e in zip(vs.tolist(), ps.tolist(), up_edge[vs].tolist()):
            depth[v] = depth[p] + 1
            pot[v] = pot[p] ^ ann[e]
        up = np.full(n0, -1, dtype=np.int64)
        up[vs] = ps
        pot_arr = np.empty(n0, dtype=object)
        pot_arr[:] = pot
        return _Tree(np.asarray(depth, dtype=np.int64), up, up_edge, pot_arr)
