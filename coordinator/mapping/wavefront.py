"""ComputeGVG: the labelled wavefront on the 1-skeleton (dissertation §4.2.1, Algorithm 5).

A Dijkstra search with unit edge costs (hop counts: robots have no ranges) starts from all
robots of the obstacle subcomplex at once, each carrying the label of its segment 𝒪_k.
Labels spread with the wavefront. When a robot ``q`` is expanded, it is a vertex of the
approximate GVG if some already expanded neighbour ``u`` with a *different* label has
``g(u) + 1 = g(q)`` or ``g(u) = g(q)``: two wavefronts from different segments met there
(Algorithm 5, lines 18–21). Unreached robots keep ``g = ∞`` and label −1.

Ties between vertices of equal ``g`` are broken by the order of the segments and then of
the vertices, so a run is reproducible.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection, Hashable, Mapping, Sequence
from dataclasses import dataclass, field

import networkx as nx

__all__ = ["Wavefront", "compute_gvg"]

NO_LABEL = -1


@dataclass(frozen=True)
class Wavefront:
    """Result of :func:`compute_gvg`.

    Attributes
    ----------
    vertices : frozenset
        𝒱, the robots where wavefronts of different labels collide.
    g : dict
        Hop distance of every robot to the obstacle subcomplex (``math.inf`` if unreached).
    label : dict
        Segment index (0-based position in ``segments``) that reached each robot first,
        or −1.
    order : tuple
        The robots in the order they were expanded.
    """

    vertices: frozenset[Hashable]
    g: dict[Hashable, float] = field(default_factory=dict)
    label: dict[Hashable, int] = field(default_factory=dict)
    order: tuple[Hashable, ...] = ()


def _key(v: Hashable) -> tuple[str, str]:
    return ("", f"{v:020d}") if isinstance(v, int) else (type(v).__name__, repr(v))


def compute_gvg(graph: nx.Graph, segments: Sequence[Collection[Hashable]],
                seeds: Mapping[Hashable, tuple[float, int]] | None = None) -> Wavefront:
    """Algorithm 5, ComputeGVG(𝒢_rv, {𝒪_α}).

    Parameters
    ----------
    graph : networkx.Graph
        𝒢_rv, the 1-skeleton of the Rips complex (robots as vertices).
    segments : Sequence[Collection[Hashable]]
        V(𝒪_1), …, V(𝒪_σ). A robot listed in two segments gets the later label, as in
        lines 5–10 of Algorithm 5. Robots not in ``graph`` are ignored.
    seeds : Mapping[Hashable, tuple[float, int]], optional
        Robots that start with a known distance and label ``(g, label)`` instead of
        ``(∞, −1)``, unless a segment gives them less: the wavefront of an earlier stage
        carried on (the ``seed_wave`` option of the mapping mission,
        :func:`coordinator.mapping.apgvg.carry_labels`). Not in the dissertation, whose
        stages each start from their own walls only.

    Returns
    -------
    Wavefront
        The GVG vertex set 𝒱 with the distances and labels.

    Notes
    -----
    O(|E| log |V|) with a binary heap and lazy deletion.

    Examples
    --------
    A strip five robots wide between two walls (rows 0 and 4): the GVG is row 2.

    >>> G = nx.grid_2d_graph(6, 5)
    >>> walls = [{(x, 0) for x in range(6)}, {(x, 4) for x in range(6)}]
    >>> sorted(compute_gvg(G, walls).vertices) == [(x, 2) for x in range(6)]
    True

    Only the bottom wall is seen, but row 4 is known to lie on another wall (g = 0, label 1):
    the same middle row.

    >>> seeds = {(x, 4): (0.0, 1) for x in range(6)}
    >>> sorted(compute_gvg(G, walls[:1], seeds).vertices) == [(x, 2) for x in range(6)]
    True
    """
    g: dict[Hashable, float] = {v: math.inf for v in graph}
    label: dict[Hashable, int] = {v: NO_LABEL for v in graph}
    for k, segment in enumerate(segments):  # lines 5–10
        for v in segment:
            if v in g:
                g[v] = 0.0
                label[v] = k
    for v, (g0, k) in (seeds or {}).items():
        if v in g and g0 < g[v]:
            g[v], label[v] = float(g0), int(k)
    rank = {v: n for n, v in enumerate(sorted(graph, key=_key))}
    heap: list[tuple[float, int, int, Hashable]] = [
        (g[v], label[v], rank[v], v) for v in graph if g[v] < math.inf
    ]
    heapq.heapify(heap)
    expanded: set[Hashable] = set()
    order: list[Hashable] = []
    gvg: set[Hashable] = set()
    while heap:  # line 12: the heap holds the open part of Q
        gq, _, _, q = heapq.heappop(heap)
        if q in expanded or gq != g[q]:
            continue  # stale heap entry
        expanded.add(q)  # line 17
        order.append(q)
        others = [g[u] for u in graph.neighbors(q) if u in expanded and label[u] != label[q]]
        if others:  # lines 18-21
            gu = min(others)
            if gu + 1 == g[q] or gu == g[q]:
                gvg.add(q)
        for w in graph.neighbors(q):  # lines 22-26
            if w not in expanded and g[w] > g[q] + 1:
                g[w] = g[q] + 1
                label[w] = label[q]
                heapq.heappush(heap, (g[w], label[w], rank[w], w))
    return Wavefront(frozenset(gvg), g, label, tuple(order))
