"""Redundant-vertex post-check of the approximate GVG (dissertation §4.2.1, Fig 4.6).

Algorithm 5 may keep a band of robots two or three wide where wavefronts meet across a
triangle of the Rips complex (Fig 4.6b). The text removes a GVG vertex ``v`` "connected to
``n`` edges that are part of the GVG, which in turn form a boundary of at least ``n − 1``
2-simplices that are also part of the GVG": the GVG triangles at ``v`` then join all its GVG
edges and the star of ``v`` retracts onto the rest.

The count alone does not guarantee that (``n − 1`` triangles can sit on some of the edges
and leave another edge hanging, and triangles forming a ring around ``v`` leave a hole when
``v`` goes). We use the exact local form of the same test. Let Lk(v) be the link of ``v`` in
the GVG sub-complex: its vertices are ``v``'s ``n`` GVG neighbours, its edges the GVG
triangles at ``v``. Removing ``v`` keeps β0 and β1 of the sub-complex when

1. ``n ≥ 2`` and Lk(v) is connected (so it has at least ``n − 1`` edges: the text's count),
2. every cycle of Lk(v) bounds in the sub-complex induced on ``v``'s GVG neighbours
   (checked as β1 = 0 of that small complex, Z2 coefficients).

Proof sketch (Mayer–Vietoris on K = (K − v) ∪ St(v), with St(v) ∩ (K − v) = Lk(v)):
condition 1 keeps the components and makes H1(K − v) → H1(K) onto; its kernel is the
image of H1(Lk(v)), which condition 2 makes zero. ``n ≥ 2`` keeps the ends of branches
(a leaf has a contractible link, but removing leaves would erode every branch to a point).
The end of a band two robots wide has ``n = 2`` and a connected link too, so repeated
removal would eat such a band from its end: callers pass the branch tips as ``protected``
(:func:`coordinator.mapping.apgvg.compute_apgvg` protects the GVG robots on 𝒪 — the tips
at concave corners — and those on or next to the frontier).

Vertices are tried lowest ``g`` first (closest to an obstacle, so the farthest from the
medial axis), and the test is repeated until nothing changes.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Collection, Hashable, Iterable, Mapping

import networkx as nx

__all__ = ["is_redundant", "remove_redundant_vertices", "z2_beta1"]


def _key(v: Hashable) -> tuple[str, str]:
    return ("", f"{v:020d}") if isinstance(v, int) else (type(v).__name__, repr(v))


def z2_beta1(vertices: Collection[Hashable], edges: Iterable[frozenset], triangles: Iterable[frozenset]) -> int:
    """First Betti number (Z2) of a small 2-complex given by its simplices.

    β1 = |E| − |V| + β0 − rank ∂2; the rank is found by Gaussian elimination on bitsets.

    >>> tri = [frozenset({0, 1}), frozenset({1, 2}), frozenset({0, 2})]
    >>> z2_beta1({0, 1, 2}, tri, []), z2_beta1({0, 1, 2}, tri, [frozenset({0, 1, 2})])
    (1, 0)
    """
    edge_list = sorted({frozenset(e) for e in edges}, key=lambda e: sorted(map(_key, e)))
    index = {e: n for n, e in enumerate(edge_list)}
    graph = nx.Graph()
    graph.add_nodes_from(vertices)
    graph.add_edges_from(tuple(e) for e in edge_list)
    beta0 = nx.number_connected_components(graph)
    pivots: dict[int, int] = {}
    rank = 0
    for t in {frozenset(t) for t in triangles}:
        row = 0
        for face in itertools.combinations(t, 2):
            row ^= 1 << index[frozenset(face)]
        while row:
            top = row.bit_length() - 1
            if top not in pivots:
                pivots[top] = row
                rank += 1
                break
            row ^= pivots[top]
    return len(edge_list) - graph.number_of_nodes() + beta0 - rank


def is_redundant(
    v: Hashable,
    kept: Collection[Hashable],
    graph: nx.Graph,
    has_triangle: Callable[[Hashable, Hashable, Hashable], bool],
) -> bool:
    """Whether GVG vertex ``v`` can leave the kept set ``kept`` (Fig 4.6, exact form)."""
    nbrs = [u for u in graph.neighbors(v) if u in kept and u != v]
    if len(nbrs) < 2:
        return False
    link = nx.Graph()
    link.add_nodes_from(nbrs)
    link.add_edges_from((a, b) for a, b in itertools.combinations(nbrs, 2) if has_triangle(v, a, b))
    if not nx.is_connected(link):
        return False
    if link.number_of_edges() == len(nbrs) - 1:
        return True  # the link is a tree: contractible
    edges = [frozenset((a, b)) for a, b in itertools.combinations(nbrs, 2) if graph.has_edge(a, b)]
    triangles = [
        frozenset(t) for t in itertools.combinations(nbrs, 3) if has_triangle(*t)
    ]
    return z2_beta1(nbrs, edges, triangles) == 0


def remove_redundant_vertices(
    gvg: Collection[Hashable],
    graph: nx.Graph,
    triangles: Iterable[Collection[Hashable]] | None = None,
    g: Mapping[Hashable, float] | None = None,
    protected: Collection[Hashable] = (),
) -> set[Hashable]:
    """Drop the redundant robots of the approximate GVG (§4.2.1, Fig 4.6).

    Parameters
    ----------
    gvg : Collection[Hashable]
        𝒱 from :func:`coordinator.mapping.wavefront.compute_gvg`.
    graph : networkx.Graph
        𝒢_rv, the 1-skeleton of the Rips complex.
    triangles : Iterable[Collection[Hashable]], optional
        The 2-simplices of the Rips complex; default: every 3-clique of ``graph`` (the Rips
        complex of Algorithm 2 is the clique complex of the mutual-visibility graph).
    g : Mapping[Hashable, float], optional
        Distances to the obstacles; lower ``g`` is tried first.
    protected : Collection[Hashable]
        Robots never removed.

    Returns
    -------
    set
        The thinned GVG vertex set.

    Examples
    --------
    A filled triangle 0-1-2 with a tail 2-3: vertex 0 (or 1) is redundant, 2 and 3 are not.

    >>> G = nx.Graph([(0, 1), (1, 2), (0, 2), (2, 3)])
    >>> sorted(remove_redundant_vertices({0, 1, 2, 3}, G))
    [1, 2, 3]
    """
    if triangles is None:
        def has_triangle(a: Hashable, b: Hashable, c: Hashable) -> bool:
            return graph.has_edge(a, b) and graph.has_edge(b, c) and graph.has_edge(a, c)
    else:
        tri_set = {frozenset(t) for t in triangles}

        def has_triangle(a: Hashable, b: Hashable, c: Hashable) -> bool:
            return frozenset((a, b, c)) in tri_set

    dist = g or {}
    kept = {v for v in gvg if v in graph}
    frozen = set(protected)
    changed = True
    while changed:
        changed = False
        for v in sorted(kept, key=lambda u: (dist.get(u, math.inf), _key(u))):
            if v not in frozen and is_redundant(v, kept, graph, has_triangle):
                kept.discard(v)
                changed = True
    return kept
