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
of the layout, this needs no positions, so a layout error cannot make a loop round an
obstacle look empty.

What 𝒞 cannot tell apart is an obstacle from a *pocket*: a few square metres of floor that
the coverage left untriangulated (mapping-simple seed 1: seven after cycle 1, none of them
round an obstacle). :func:`pocket_loops` finds the short ones from the places' bearings:
where two neighbours of a place follow each other in bearing order less than π apart with
no triangle between them, the shortest loop of at most ``k`` links through that corner is
taken as a pocket and filled, unless the place touched something in that sector. A loop of
``k`` links shorter than r_v each cannot go round an obstacle whose perimeter exceeds
``k`` r_v, so ``k`` is a bound the user sets from the smallest obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence

import networkx as nx

from coordinator.mapping.free_loops import graph_triangles, z2_reduce as _reduce

__all__ = ["CoveredFloor", "pocket_loops"]


def _ccw(a: float, b: float) -> float:
    """Angle from bearing ``a`` to bearing ``b`` counter-clockwise, in [0, 2π)."""
    return (b - a) % (2 * math.pi)


def _short_path(graph: nx.Graph, a: Hashable, b: Hashable, avoid: Hashable, hops: int) -> list[Hashable] | None:
    """A shortest path from ``a`` to ``b`` of at most ``hops`` links that misses ``avoid``."""
    parent: dict[Hashable, Hashable | None] = {a: None}
    layer = [a]
    for _ in range(hops):
        nxt = []
        for u in layer:
            for w in graph.neighbors(u):
                if w == avoid or w in parent:
                    continue
                parent[w] = u
                if w == b:
                    path = [b]
                    while parent[path[-1]] is not None:
                        path.append(parent[path[-1]])
                    return path[::-1]
                nxt.append(w)
        layer = nxt
    return None


def _touched_inside(loop: Sequence[Hashable], bearing: Callable[[Hashable, Hashable], float],
                    touch: Mapping[Hashable, Sequence[float]]) -> bool:
    """Whether a place of ``loop`` touched something on the loop's inside (the loop runs so
    that its inside is counter-clockwise from the next place to the previous one)."""
    for i, v in enumerate(loop):
        nxt, prev = loop[(i + 1) % len(loop)], loop[i - 1]
        start = bearing(v, nxt)
        inside = _ccw(start, bearing(v, prev))
        if any(_ccw(start, d) < inside for d in touch.get(v, ())):
            return True
    return False


def pocket_loops(
    history: nx.Graph,
    bearing: Callable[[Hashable, Hashable], float],
    touch: Mapping[Hashable, Sequence[float]],
    k: int,
) -> list[list[Hashable]]:
    """Short loops of the history graph round untriangulated corners (see the module doc).

    Parameters
    ----------
    history : networkx.Graph
        Places and their links.
    bearing : callable
        ``bearing(p, q)``: bearing of place ``q`` from place ``p`` (rad, p's frame).
    touch : Mapping
        Per place, the directions (rad, its frame) in which it touched something.
    k : int
        Most links of a pocket's loop (below 3: none).

    Returns
    -------
    list of list
        Each pocket's loop as its places in order.

    Examples
    --------
    A square of four places with no diagonal: one pocket, unless a corner touched inside
    (touching outwards, a wall, does not count).

    >>> sq = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1)}
    >>> G = nx.cycle_graph(4)
    >>> b = lambda p, q: math.atan2(sq[q][1] - sq[p][1], sq[q][0] - sq[p][0])
    >>> [sorted(c) for c in pocket_loops(G, b, {}, 4)]
    [[0, 1, 2, 3]]
    >>> pocket_loops(G, b, {2: [-3 * math.pi / 4]}, 4), pocket_loops(G, b, {}, 3)
    ([], [])
    >>> len(pocket_loops(G, b, {2: [math.pi / 4]}, 4))
    1
    """
    if k < 3:
        return []
    seen: set[frozenset] = set()
    out: list[list[Hashable]] = []
    for p in history:
        nbrs = sorted(history.neighbors(p), key=lambda q: bearing(p, q))
        if len(nbrs) < 2:
            continue
        for q1, q2 in zip(nbrs, nbrs[1:] + nbrs[:1]):
            gap = _ccw(bearing(p, q1), bearing(p, q2))
            if gap >= math.pi or gap == 0.0 or history.has_edge(q1, q2):
                continue
            path = _short_path(history, q1, q2, p, k - 2)
            if path is None:
                continue
            loop = [p, *path]
            key = frozenset(loop)
            if key in seen:
                continue
            seen.add(key)
            if not _touched_inside(loop, bearing, touch):
                out.append(loop)
    return out


class CoveredFloor:
    """Z2 boundaries of the clique complex 𝒞 of a history graph (pure data).

    Parameters
    ----------
    history : networkx.Graph
        Places and the links between places that saw each other; its 3-cliques are the
        2-simplices of 𝒞.
    fills : Iterable of sequences
        Loops of places to fill as well (the pockets of :func:`pocket_loops`).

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

    def __init__(self, history: nx.Graph, fills: Iterable[Sequence[Hashable]] = ()) -> None:
        self._index: dict[frozenset, int] = {}
        for e in history.edges():
            self._index.setdefault(frozenset(e), len(self._index))
        self._pivots: dict[int, int] = {}
        # the triangles' boundaries, then the pockets' loops (filled as if triangulated)
        for loop in [*graph_triangles(history), *fills]:
            row = 0
            for a, b in zip(loop, [*loop[1:], *loop[:1]]):
                row ^= self._bit(a, b)
            row = _reduce(row, self._pivots)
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
