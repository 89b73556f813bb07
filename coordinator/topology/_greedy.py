"""Greedy search for a relative 2-cycle with few vertices (dissertation §3.3.3).

Helper of :func:`coordinator.topology.relative.sufficient_set` (R. Ramaithitima,
dissertation §3.3.3, "greedy search for the best linear combination ... that contains the
least number of 0-simplices that also contain all the fence 0-simplices"). It starts from
the fundamental relative class and adds 2-cycles — boundaries of 4-cliques (the hollow
tetrahedra classes of reading note 3) and the other generators — while the number of
vertices drops and every fence vertex stays in the cycle.

>>> from coordinator.topology.complex import SimplicialComplex
>>> K = SimplicialComplex([(0, 1, 2, 3), (0, 1, 4)], max_dim=2)
>>> hollow_tetrahedra(K).tolist()
[[0, 1, 2, 3]]
"""

from __future__ import annotations

import logging
from collections import deque

import numpy as np
from numpy.typing import NDArray

from .complex import SimplicialComplex
from .reduction import indices_from_bits, reduce_columns

__all__ = ["minimal_cycle", "vertex_triangles", "hollow_tetrahedra"]

logger = logging.getLogger(__name__)

Pair = tuple[int, int]


def vertex_triangles(K: SimplicialComplex) -> NDArray[np.int64]:
    """(n2, 3) sorted vertex indices (into ``K.vertices()``) of every triangle of K."""
    if not K.count(2):
        return np.zeros((0, 3), dtype=np.int64)
    E = K.face_index_array(1)
    return np.sort(E[K.face_index_array(2)].reshape(-1, 6), axis=1)[:, ::2]


def _triangle_lookup(V3: NDArray[np.int64], n0: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    code = (V3[:, 0] * n0 + V3[:, 1]) * n0 + V3[:, 2]
    order = np.argsort(code)
    return code[order], order


def _find(codes: NDArray[np.int64], order: NDArray[np.int64], q: NDArray[np.int64]) -> NDArray[np.int64]:
    """Triangle index of each code in ``q`` (-1 when absent)."""
    pos = np.minimum(np.searchsorted(codes, q), max(len(codes) - 1, 0))
    return np.where(codes[pos] == q, order[pos], -1)


def hollow_tetrahedra(K: SimplicialComplex) -> NDArray[np.int64]:
    """Vertex quadruples (sorted, as indices into ``K.vertices()``) whose 4 triangles are in K.

    Each is found once, from the two triangles on its smallest edge; vectorised.
    """
    n0, n2 = K.count(0), K.count(2)
    if n2 < 4:
        return np.zeros((0, 4), dtype=np.int64)
    V3 = vertex_triangles(K)
    codes, order = _triangle_lookup(V3, n0)
    # triangles on the edge (V3[:,0], V3[:,1]) — the smallest edge of each triangle
    key = V3[:, 0] * n0 + V3[:, 1]
    srt = np.argsort(key, kind="stable")
    k = key[srt]
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    sizes = np.diff(np.r_[starts, len(k)])
    quads = []
    for m in np.unique(sizes[sizes >= 2]).tolist():
        groups = srt[starts[sizes == m][:, None] + np.arange(m)]  # (g, m) triangle ids
        i, j = np.triu_indices(m, 1)
        t1, t2 = groups[:, i].ravel(), groups[:, j].ravel()
        a, b = V3[t1, 0], V3[t1, 1]
        c, d = np.minimum(V3[t1, 2], V3[t2, 2]), np.maximum(V3[t1, 2], V3[t2, 2])
        ok = (_find(codes, order, (a * n0 + c) * n0 + d) >= 0) & (_find(codes, order, (b * n0 + c) * n0 + d) >= 0)
        quads.append(np.column_stack([a, b, c, d])[ok])
    return np.vstack(quads) if quads else np.zeros((0, 4), dtype=np.int64)


class _Cycle:
    """A 2-cycle restricted to the triangles of K, with per-vertex stars."""

    def __init__(self, V3: list[tuple[int, int, int]], n0: int, triangles: list[int]) -> None:
        self.V3 = V3
        self.tris = set(triangles)
        self.star: list[set[int]] = [set() for _ in range(n0)]
        for t in self.tris:
            a, b, c = V3[t]
            self.star[a].add(t), self.star[b].add(t), self.star[c].add(t)

    def delta(self, toggled: list[int]) -> dict[int, int]:
        """Change of every vertex's star size if the triangles ``toggled`` are flipped."""
        d: dict[int, int] = {}
        for t in toggled:
            s = -1 if t in self.tris else 1
            for u in self.V3[t]:
                d[u] = d.get(u, 0) + s
        return d

    def flip(self, toggled: list[int]) -> None:
        for t in toggled:
            if t in self.tris:
                self.tris.discard(t)
                for u in self.V3[t]:
                    self.star[u].discard(t)
            else:
                self.tris.add(t)
                for u in self.V3[t]:
                    self.star[u].add(t)


def _elimination(cyc: _Cycle, v: int, opposite: list[int]) -> list[int] | None:
    """Triangles to flip to remove ``v`` from the cycle through 4-cliques, or None.

    ``opposite`` lists the triangles t of K with t + v a hollow tetrahedron.
    """
    V3 = cyc.V3
    z_pairs: list[Pair] = []
    for t in cyc.star[v]:
        a, b, c = V3[t]
        z_pairs.append((b, c) if v == a else (a, c) if v == b else (a, b))
    W = {u for p in z_pairs for u in p}
    cand = [t for t in opposite if V3[t][0] in W and V3[t][1] in W and V3[t][2] in W]
    if not cand:
        return None
    eid: dict[Pair, int] = {}

    def bit(p: Pair) -> int:
        return 1 << eid.setdefault(p, len(eid))

    target = 0
    for p in z_pairs:
        target ^= bit(p)
    cols = []
    for t in cand:
        a, b, c = V3[t]
        cols.append(bit((a, b)) ^ bit((a, c)) ^ bit((b, c)))
    red = reduce_columns(cols + [target], track=True)
    last = len(cols)
    for k in red.kernel:
        if (k >> last) & 1:
            chosen = [cand[i] for i in indices_from_bits(k & ~(1 << last)).tolist()]
            return list(cyc.star[v]) + chosen
    return None


def minimal_cycle(
    K: SimplicialComplex,
    n2: int,
    fundamental: NDArray[np.int64],
    others: list[NDArray[np.int64]],
    fence: set[int],
) -> set[int]:
    """Vertex indices of a relative 2-cycle with few vertices, found greedily.

    Parameters
    ----------
    K : SimplicialComplex
        The Rips complex R.
    n2 : int
        Number of triangles of K; cells >= n2 are cone triangles.
    fundamental : ndarray of int
        Cells of the starting relative cycle (the fundamental class).
    others : list of ndarray of int
        Further generating cycles (cells, same numbering).
    fence : set[int]
        Indices of the fence vertices; those in the starting cycle are never removed.

    Returns
    -------
    set[int]
        Indices (into ``K.vertices()``) of the vertices of the final cycle.

    Notes
    -----
    A work list of candidate vertices (those on a hollow tetrahedron, fewest triangles
    first); a vertex is retried only after a move touched its star. Every accepted move
    removes at least one vertex, so there are at most n moves.
    """
    n0 = K.count(0)
    V3a = vertex_triangles(K)
    V3 = [tuple(r) for r in V3a.tolist()]
    opposite: dict[int, list[int]] = {}
    quads = hollow_tetrahedra(K)
    if len(quads):
        codes, order = _triangle_lookup(V3a, n0)
        for i in range(4):
            rest = np.delete(quads, i, axis=1)
            tri = _find(codes, order, (rest[:, 0] * n0 + rest[:, 1]) * n0 + rest[:, 2])
            for v, t in zip(quads[:, i].tolist(), tri.tolist()):
                opposite.setdefault(v, []).append(t)
    cyc = _Cycle(V3, n0, [t for t in fundamental.tolist() if t < n2])  # type: ignore[misc]
    required = {u for u in fence if cyc.star[u]}

    def acceptable(d: dict[int, int]) -> bool:
        return all(len(cyc.star[u]) + dv > 0 for u, dv in d.items() if u in required)

    big = [g[g < n2].tolist() for g in others if not (len(g) == 4 and g[-1] < n2)]
    improved = True
    while improved:
        improved = False
        order_v = sorted((u for u in opposite if cyc.star[u] and u not in fence), key=lambda u: len(cyc.star[u]))
        work = deque(order_v)
        queued = set(order_v)
        while work:
            v = work.popleft()
            queued.discard(v)
            if not cyc.star[v]:
                continue
            flip = _elimination(cyc, v, opposite[v])
            if flip is None or not acceptable(cyc.delta(flip)):
                continue
            cyc.flip(flip)
            for t in flip:
                for u in V3[t]:
                    if u in opposite and u not in fence and u not in queued and cyc.star[u]:
                        work.append(u)
                        queued.add(u)
        for flip in big:  # other generators (non-tetrahedral 2-cycles)
            d = cyc.delta(flip)
            gain = sum(1 for u, dv in d.items() if cyc.star[u] and len(cyc.star[u]) + dv == 0)
            loss = sum(1 for u, dv in d.items() if not cyc.star[u] and dv > 0)
            if gain > loss and acceptable(d):
                cyc.flip(flip)
                improved = True
    return {u for u in range(n0) if cyc.star[u]}
