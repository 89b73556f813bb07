"""Loops of the map that the swarm's history fills, found without a layout
(extends dissertation §4.1–4.2.2; an alternative to the layout evidence of
:mod:`coordinator.mapping.free_loops`).

Every robot stood still at a sequence of *places*, and the coordinator recorded which
places saw each other while both stood still (:class:`~coordinator.mapping.free_loops.PlacementHistory`).
Places are intervals of time, so three places that saw each other pairwise also stood
together at one moment (Helly's theorem on the line): the clique complex 𝒞 of the history
graph is the union of the swarm's Rips complexes over the whole run. Hole-less coverage
(§3.3) triangulates the floor it covers, so 𝒞 has a hole exactly where an obstacle is, or
floor no robot ever covered.

A loop of the map that bounds in 𝒞 goes round floor the swarm has triangulated, i.e. round
no obstacle. The map should carry, of H1(𝒞), what it can: a map robot may go when that
keeps the map's β0 and the rank of the map's image in H1(𝒞). Unlike the crossing parities
of the layout, this needs no positions and no touch points, so a layout error cannot make a
loop round an obstacle look empty; what it cannot tell apart is an obstacle from a pocket
of floor that no robot entered.
"""

from __future__ import annotations

import itertools
from collections.abc import Hashable, Iterable

import networkx as nx

__all__ = ["CoveredFloor"]


def _reduce(v: int, pivots: dict[int, int]) -> int:
    while v:
        top = v.bit_length() - 1
        p = pivots.get(top)
        if p is None:
            return v
        v ^= p
    return 0


class CoveredFloor:
    """Z2 boundaries of the clique complex 𝒞 of a history graph (pure data).

    Parameters
    ----------
    history : networkx.Graph
        Places and the links between places that saw each other; its 3-cliques are the
        2-simplices of 𝒞.

    Examples
    --------
    A filled square (two triangles) and a ring of four round a hole, joined at place 0.

    >>> H = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (0, 4), (4, 5), (5, 6), (6, 0)])
    >>> floor = CoveredFloor(H)
    >>> floor.loop_rank(nx.cycle_graph([0, 1, 2, 3])), floor.loop_rank(nx.cycle_graph([0, 4, 5, 6]))
    (0, 1)
    >>> floor.loop_rank(H)
    1
    """

    def __init__(self, history: nx.Graph) -> None:
        self._index: dict[frozenset, int] = {}
        for e in history.edges():
            self._index.setdefault(frozenset(e), len(self._index))
        self._pivots: dict[int, int] = {}
        order = {v: n for n, v in enumerate(sorted(history.nodes(), key=repr))}
        for a in history:
            up = [b for b in history.neighbors(a) if order[b] > order[a]]
            for b, c in itertools.combinations(up, 2):
                if history.has_edge(b, c):
                    row = _reduce(self._bit(a, b) ^ self._bit(b, c) ^ self._bit(a, c), self._pivots)
                    if row:
                        self._pivots[row.bit_length() - 1] = row

    def _bit(self, a: Hashable, b: Hashable) -> int:
        e = frozenset((a, b))
        if e not in self._index:  # a link 𝒞 never saw: a coordinate no boundary has
            self._index[e] = len(self._index)
        return 1 << self._index[e]

    def loop_rank(self, sub: nx.Graph) -> int:
        """Rank of the image of H1 of ``sub``'s clique complex in H1(𝒞): how many of its
        independent loops go round something 𝒞 does not fill (``sub``'s own triangles are
        simplices of 𝒞 when its links are links of 𝒞, so they need no separate care)."""
        basis = dict(self._pivots)
        rank = 0
        for cycle in nx.cycle_basis(sub):
            v = 0
            for a, b in zip(cycle, cycle[1:] + cycle[:1]):
                v ^= self._bit(a, b)
            v = _reduce(v, basis)
            if v:
                basis[v.bit_length() - 1] = v
                rank += 1
        return rank
