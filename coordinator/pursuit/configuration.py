"""Configuration space P of N interchangeable pursuers on G (dissertation §6.1.3, §6.2.2).

Pursuers are interchangeable, so a configuration is a *multiset* of vertices, stored as a
sorted tuple; the dissertation uses ordered tuples, which have up to N! copies of each
multiset (|V|^N instead of C(|V|+N−1, N) configurations). Measured by
``benchmarks/pursuit.py`` on a 25-vertex two-loop ladder with N = 3: 15 625 → 2 925
configurations, 44 → 10 abstract states (ordered tuples also split states that only differ
by which pursuer is where), Algorithm 9 3× faster, and 40 940 → 7 328 baseline belief
states. The price is more monodromy: with multisets, two pursuers going half-way round a
loop swap the arcs between them (see :mod:`.abstraction`). Multisets are indexed by the
combinatorial number system: a sorted (a_0 ≤ … ≤ a_{N−1}) maps to the strictly increasing
b_i = a_i + i and rank = Σ C(b_i, i+1), a bijection onto 0 .. C(|V|+N−1, N) − 1.

``adjacent`` is Adjacent(·) of Algorithm 9: one pursuer moves along one edge (line ~1412 of
the dissertation, "restrict the adjacent states to one pursuer movement only"); pursuers may
share a vertex.

>>> space = ConfigurationSpace(5, 2)
>>> space.size, space.rank((0, 0)), space.rank((4, 4)), space.unrank(7)
(15, 0, 14, (1, 3))
>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> adjacent(PursuitGraph.from_networkx(nx.path_graph(3)), (0, 2))
[(1, 2), (0, 1)]
"""

from __future__ import annotations

from bisect import insort
from math import comb

from .graph import PursuitGraph, bits

__all__ = ["Config", "ConfigurationSpace", "adjacent", "moved_vertex", "support"]

Config = tuple[int, ...]


def support(config: Config) -> int:
    """Bitmask of the occupied vertices."""
    m = 0
    for v in config:
        m |= 1 << v
    return m


def adjacent(graph: PursuitGraph, config: Config) -> list[Config]:
    """Adjacent(p): configurations reached by moving one pursuer along one edge (sorted tuples).

    Stacked pursuers are interchangeable, so each distinct occupied vertex is moved once.
    """
    out = []
    prev = -1
    for i, u in enumerate(config):
        if u == prev:
            continue
        prev = u
        rest = list(config[:i] + config[i + 1 :])
        for w in bits(graph.adjacency[u]):
            q = rest.copy()
            insort(q, w)
            out.append(tuple(q))
    return out


def moved_vertex(a: Config, b: Config) -> tuple[int, int] | None:
    """(u, w) if multiset ``b`` is ``a`` with one pursuer moved from u to w, else None."""
    if len(a) != len(b):
        return None
    ra, rb = list(a), list(b)
    for v in b:
        if v in ra:
            ra.remove(v)
    for v in a:
        if v in rb:
            rb.remove(v)
    if len(ra) == 1 and len(rb) == 1:
        return ra[0], rb[0]
    return None


class ConfigurationSpace:
    """Rank/unrank of the multisets of size ``n`` over ``n_vertices`` vertices.

    Parameters
    ----------
    n_vertices : int
        |V|.
    n : int
        Number of pursuers N ≥ 1.
    """

    def __init__(self, n_vertices: int, n: int) -> None:
        if n < 1 or n_vertices < 1:
            raise ValueError("ConfigurationSpace needs at least one vertex and one pursuer")
        self.n_vertices = n_vertices
        self.n = n
        top = n_vertices + n
        # binom[i][b] = C(b, i + 1)
        self.binom = [[comb(b, i + 1) for b in range(top)] for i in range(n)]
        self.size = comb(n_vertices + n - 1, n)

    def rank(self, config: Config) -> int:
        """Index of a sorted tuple."""
        binom = self.binom
        return sum(binom[i][a + i] for i, a in enumerate(config))

    def unrank(self, r: int) -> Config:
        """Sorted tuple of an index."""
        out = [0] * self.n
        b = self.n_vertices + self.n - 2
        for i in range(self.n - 1, -1, -1):
            row = self.binom[i]
            while row[b] > r:
                b -= 1
            out[i] = b - i
            r -= row[b]
            b -= 1
        return tuple(out)
