"""The pursuit–evasion graph G = (V, E) with its extra edge removals (dissertation §6.1.1, §6.2.1).

Vertices are 0..n−1 (the original node names are kept in ``labels``); the adjacency of each
vertex is an ``int`` bitmask, so a set of vertices (a contamination, an occupied set) is an
``int`` too. Besides its edges the graph carries *blockers*, the bookkeeping of §6.2.1's
additional edge removals: a blocker ``(u, v, mask)`` says that the evader can no longer pass
along the edge (u, v) once every vertex of ``mask`` is occupied, because the footprint
intersection O(u) ∩ O(v) is then fully observed (Fig 6.6: an intersection contained in a
third footprint gives a one-vertex mask; a 4-way intersection / crossing edges give a
two-vertex mask). A plain graph has no blockers.

Observation model (the same for the planners and the checker): a pursuer standing on vertex
v observes v (the footprint O(v) of the representative point), nothing else.

>>> import networkx as nx
>>> g = PursuitGraph.from_networkx(nx.path_graph(3))
>>> g.n, g.edges(), bin(g.adjacency[1])
(3, ((0, 1), (1, 2)), '0b101')
"""

from __future__ import annotations

import logging
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import networkx as nx

from .errors import PursuitInputError

__all__ = ["Blocker", "PursuitGraph", "bits", "popcount"]

logger = logging.getLogger(__name__)

Blocker = tuple[int, int, int]
"""(u, v, mask): edge (u, v) leaves the evader graph when all vertices of ``mask`` are occupied."""

Point = tuple[float, float]


def bits(mask: int) -> list[int]:
    """Indices of the set bits of ``mask``, ascending.

    >>> bits(0b10110)
    [1, 2, 4]
    """
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


def popcount(mask: int) -> int:
    """Number of set bits. >>> popcount(0b1011)
    3
    """
    return mask.bit_count()


@dataclass(frozen=True, eq=False)
class PursuitGraph:
    """Graph representation for pursuit–evasion (Definition 6) plus §6.2.1 bookkeeping.

    Attributes
    ----------
    adjacency : tuple of int
        Neighbour bitmask of every vertex (symmetric, no self loops).
    blockers : tuple of (u, v, mask)
        Additional edge removals (§6.2.1); ``u < v``, (u, v) an edge, u, v not in ``mask``.
    labels : tuple
        Original node name of every vertex (for output).
    positions : tuple of (x, y) or None
        Representative point of every vertex [m] when the graph comes from a map.
    paths : dict
        τ_uv waypoints [m] for edges (u, v) with u < v, from u to v (§6.1.1), if known.
    radius : float or None
        Footprint radius r [m] used to build the graph from a map.
    """

    adjacency: tuple[int, ...]
    blockers: tuple[Blocker, ...] = ()
    labels: tuple[Hashable, ...] = ()
    positions: tuple[Point, ...] | None = None
    paths: Mapping[tuple[int, int], tuple[Point, ...]] = field(default_factory=dict)
    radius: float | None = None

    def __post_init__(self) -> None:
        n = len(self.adjacency)
        if not self.labels:
            object.__setattr__(self, "labels", tuple(range(n)))
        if len(self.labels) != n:
            raise PursuitInputError(f"graph: {len(self.labels)} labels for {n} vertices")
        full = (1 << n) - 1
        for v, a in enumerate(self.adjacency):
            if a & ~full or (a >> v) & 1:
                raise PursuitInputError(f"graph: adjacency of vertex {v} has a self loop or an unknown vertex")
            for w in bits(a):
                if not (self.adjacency[w] >> v) & 1:
                    raise PursuitInputError(f"graph: edge ({v}, {w}) is not symmetric")
        for u, v, m in self.blockers:
            if not (0 <= u < v < n) or not (self.adjacency[u] >> v) & 1:
                raise PursuitInputError(f"graph: blocker names ({u}, {v}), which is not an edge")
            if m == 0 or m & ~full or (m >> u) & 1 or (m >> v) & 1:
                raise PursuitInputError(f"graph: blocker of edge ({u}, {v}) has an invalid vertex set")
        if self.positions is not None and len(self.positions) != n:
            raise PursuitInputError(f"graph: {len(self.positions)} positions for {n} vertices")

    @property
    def n(self) -> int:
        """Number of vertices |V|."""
        return len(self.adjacency)

    @cached_property
    def _reduced(self) -> tuple[tuple[int, ...], tuple[Blocker, ...]]:
        """Evader adjacency with the redundant blocked edges dropped, and the blockers left.

        A blocked edge (u, v) never matters for connectivity when one of its blocker sets
        consists of common neighbours w whose edges (u, w), (w, v) carry no blocker: while
        the set is not fully occupied some such w is free and u–w–v joins u and v anyway,
        and once it is occupied the edge is gone. Such edges are removed from the evader
        graph for good (pursuers still move along them); the result is exactly the same
        evader components for every occupied set, with far fewer blockers to evaluate.
        """
        clean = {(u, v) for u in range(self.n) for v in bits(self.adjacency[u]) if u < v}
        for u, v, _ in self.blockers:
            clean.discard((u, v))

        def free_edge(a: int, b: int) -> bool:
            return (min(a, b), max(a, b)) in clean

        adj = list(self.adjacency)
        live = []
        by_edge: dict[tuple[int, int], list[int]] = {}
        for u, v, m in self.blockers:
            by_edge.setdefault((u, v), []).append(m)
        for (u, v), masks in sorted(by_edge.items()):
            if any(all(free_edge(u, w) and free_edge(w, v) for w in bits(m)) for m in masks):
                adj[u] &= ~(1 << v)
                adj[v] &= ~(1 << u)
            else:
                live.extend((u, v, m) for m in masks)
        out = tuple(adj)
        return (self.adjacency if out == self.adjacency else out), tuple(live)

    @property
    def evader_adjacency(self) -> tuple[int, ...]:
        """Adjacency of the evader graph before occupation (see ``_reduced``)."""
        return self._reduced[0]

    @property
    def live_blockers(self) -> tuple[Blocker, ...]:
        """Blockers that still have to be evaluated per occupied set."""
        return self._reduced[1]

    @property
    def full(self) -> int:
        """Bitmask of all vertices."""
        return (1 << self.n) - 1

    def edges(self) -> tuple[tuple[int, int], ...]:
        """Edges (u, v) with u < v, sorted."""
        return tuple((u, v) for u in range(self.n) for v in bits(self.adjacency[u]) if u < v)

    def neighbours(self, v: int) -> list[int]:
        """Neighbours of ``v``, ascending."""
        return bits(self.adjacency[v])

    def is_connected(self) -> bool:
        """Whether G is connected (the empty graph is not)."""
        if self.n == 0:
            return False
        seen, frontier = 1, 1
        while frontier:
            nxt = 0
            for v in bits(frontier):
                nxt |= self.adjacency[v]
            frontier = nxt & ~seen
            seen |= frontier
        return seen == self.full

    def index_of(self, label: Hashable) -> int:
        """Vertex index of an original node name."""
        try:
            return self.labels.index(label)
        except ValueError:
            raise PursuitInputError(f"graph: no vertex named {label!r}") from None

    def to_networkx(self) -> nx.Graph:
        """The graph as networkx (nodes 0..n−1 with ``label`` and, if known, ``pos``)."""
        g = nx.Graph()
        for v in range(self.n):
            attrs: dict[str, object] = {"label": self.labels[v]}
            if self.positions is not None:
                attrs["pos"] = self.positions[v]
            g.add_node(v, **attrs)
        g.add_edges_from(self.edges())
        return g

    def relabelled(self, perm: Sequence[int]) -> "PursuitGraph":
        """The same graph with vertex v renamed ``perm[v]`` (labels follow their vertex)."""
        n = self.n
        if sorted(perm) != list(range(n)):
            raise PursuitInputError("relabelled: perm must be a permutation of 0..n-1")

        def move(mask: int) -> int:
            out = 0
            for v in bits(mask):
                out |= 1 << perm[v]
            return out

        adj = [0] * n
        labels: list[Hashable] = [None] * n
        for v in range(n):
            adj[perm[v]] = move(self.adjacency[v])
            labels[perm[v]] = self.labels[v]
        blockers = tuple(sorted((min(perm[u], perm[v]), max(perm[u], perm[v]), move(m)) for u, v, m in self.blockers))
        pos = None if self.positions is None else tuple(self.positions[perm.index(v)] for v in range(n))
        return PursuitGraph(tuple(adj), blockers, tuple(labels), pos, {}, self.radius)

    @classmethod
    def from_edges(
        cls,
        n: int,
        edges: Iterable[tuple[int, int]],
        blockers: Iterable[tuple[int, int, Iterable[int]]] = (),
        **kwargs: object,
    ) -> "PursuitGraph":
        """Build from vertex count, edge pairs and blockers given as (u, v, vertices)."""
        adj = [0] * n
        for u, v in edges:
            if not (0 <= u < n and 0 <= v < n) or u == v:
                raise PursuitInputError(f"graph: bad edge ({u}, {v}) for {n} vertices")
            adj[u] |= 1 << v
            adj[v] |= 1 << u
        bl = []
        for u, v, ws in blockers:
            m = 0
            for w in ws:
                m |= 1 << int(w)
            bl.append((min(u, v), max(u, v), m))
        return cls(tuple(adj), tuple(sorted(set(bl))), **kwargs)  # type: ignore[arg-type]

    @classmethod
    def from_networkx(
        cls, graph: nx.Graph, blockers: Iterable[tuple[Hashable, Hashable, Iterable[Hashable]]] = ()
    ) -> "PursuitGraph":
        """Build from a networkx graph (self loops ignored; node order kept).

        Node attribute ``pos`` (or ``x`` and ``y``) gives positions [m] when every node has it.
        ``blockers`` name nodes by their networkx names.
        """
        if graph.is_directed():
            graph = graph.to_undirected()
        nodes = list(graph.nodes)
        index = {v: i for i, v in enumerate(nodes)}
        edges = [(index[u], index[v]) for u, v in graph.edges if u != v]
        bl = [(index[u], index[v], [index[w] for w in ws]) for u, v, ws in blockers]
        pos: tuple[Point, ...] | None = None
        data = graph.nodes
        if nodes and all("pos" in data[v] for v in nodes):
            pos = tuple((float(data[v]["pos"][0]), float(data[v]["pos"][1])) for v in nodes)
        elif nodes and all("x" in data[v] and "y" in data[v] for v in nodes):
            pos = tuple((float(data[v]["x"]), float(data[v]["y"])) for v in nodes)
        return cls.from_edges(len(nodes), edges, bl, labels=tuple(nodes), positions=pos)
