"""Topology-preserving release of the free robots and thinning of the final map
(dissertation §4.1, §4.2.1 Fig 4.6).

The text says the stitched APGVGs are "a deformation retract of the environment" (§4.1).
The wavefront of Algorithm 5 makes that true only when the obstacle subcomplex is well
segmented: with the walls known only where robots touched them, one label can run along a
wall *and* the obstacle next to it, no fronts collide in the passage between them, and a
loop of the map round the obstacle is missing (mapping-quick: the kept robots had β1 = 0 on
half the seeds). The free robots Λ^{i+1} are therefore released one at a time, lowest ``g``
first (nearest an obstacle, farthest from the medial axis), only while each release is an
elementary collapse of the swarm's Rips complex: the robot has at most one neighbour left
in the complex, or its link there is connected and has no cycle that does not bound
(:func:`coordinator.mapping.redundant.is_redundant`, the exact form of the Fig 4.6 test).
The robots left behind keep β0 and β1 of the whole swarm's complex; they join the map.

:func:`thin_map` is the Fig 4.6 post-check applied once more, to the finished map in the
whole swarm's complex: the stitch and link robots of neighbouring cycles often form bands
two or three robots wide that no single cycle could thin.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Hashable, Iterable, Mapping

import networkx as nx

from coordinator.mapping.redundant import is_redundant, remove_redundant_vertices

__all__ = ["release_free", "thin_map", "prune_dead_ends", "map_needs"]


def _key(v: Hashable) -> tuple[str, str]:
    return ("", f"{v:020d}") if isinstance(v, int) else (type(v).__name__, repr(v))


def _clique_triangle(graph: nx.Graph):
    def has_triangle(a: Hashable, b: Hashable, c: Hashable) -> bool:
        return graph.has_edge(a, b) and graph.has_edge(b, c) and graph.has_edge(a, c)

    return has_triangle


def release_free(
    graph: nx.Graph,
    keep: Collection[Hashable],
    candidates: Iterable[Hashable],
    g: Mapping[Hashable, float] | None = None,
) -> tuple[set[Hashable], set[Hashable]]:
    """Split the candidates into robots that may leave and robots the map needs.

    Parameters
    ----------
    graph : networkx.Graph
        1-skeleton of the whole swarm's Rips complex (its 2-simplices are the 3-cliques).
    keep : Collection[Hashable]
        Robots that stay in any case (APGVGs, 𝒦, 𝒮, links).
    candidates : Iterable[Hashable]
        Λ as Algorithm 6 computes it.
    g : Mapping[Hashable, float], optional
        Wavefront distances; lower ``g`` leaves first (unknown: 0).

    Returns
    -------
    (released, retained) : tuple[set, set]
        ``keep ∪ retained`` has the β0 and β1 of ``keep ∪ candidates`` in ``graph``.

    Examples
    --------
    A ring of six robots round a hole, 0 and 3 kept: the ring must stay whole.

    >>> released, retained = release_free(nx.cycle_graph(6), {0, 3}, {1, 2, 4, 5})
    >>> sorted(released), sorted(retained)
    ([], [1, 2, 4, 5])

    A filled triangle strip 0-1-2-3 (two triangles), 0 and 3 kept: one robot may leave.

    >>> G = nx.Graph([(0, 1), (0, 2), (1, 2), (1, 3), (2, 3)])
    >>> release_free(G, {0, 3}, {1, 2})
    ({1}, {2})
    """
    dist = g or {}
    has_triangle = _clique_triangle(graph)
    cand = {v for v in candidates if v in graph} - set(keep)
    current = set(keep) & set(graph) | cand
    released: set[Hashable] = set()
    changed = True
    while changed:
        changed = False
        for v in sorted(cand - released, key=lambda u: (dist.get(u, 0.0), _key(u))):
            nbrs = sum(1 for u in graph.neighbors(v) if u in current and u != v)
            if nbrs <= 1 or is_redundant(v, current, graph, has_triangle):
                current.discard(v)
                released.add(v)
                changed = True
    released |= {v for v in candidates if v not in graph}
    return released, cand - released


def thin_map(
    graph: nx.Graph,
    kept: Collection[Hashable],
    g: Mapping[Hashable, float] | None = None,
    protected: Collection[Hashable] = (),
) -> set[Hashable]:
    """Fig 4.6 post-check on the whole finished map (see the module docstring).

    >>> G = nx.Graph([(0, 1), (0, 2), (1, 2), (1, 3), (2, 3), (3, 4)])
    >>> sorted(thin_map(G, {0, 1, 2, 3, 4}, protected={0}))
    [0, 2, 3, 4]
    """
    dist = {v: float(x) for v, x in (g or {}).items() if not math.isinf(float(x))}
    return remove_redundant_vertices(set(kept) & set(graph), graph, None, dist, protected)


def prune_dead_ends(graph: nx.Graph, kept: Collection[Hashable], protected: Collection[Hashable] = ()) -> set[Hashable]:
    """Drop, repeatedly, map robots with a single map neighbour that are not ``protected``.

    A branch of the GVG of Algorithm 5 ends where two obstacle segments meet (a tip, on 𝒪)
    or at the frontier; a chain of the map that ends anywhere else is what is left of a
    join (:func:`coordinator.mapping.stage.connect`) or a stitch whose far side was freed.
    Removing a robot with one neighbour is an elementary collapse: β0 and β1 stay.

    >>> G = nx.Graph([(0, 1), (1, 2), (2, 0), (2, 3), (3, 4)])
    >>> sorted(prune_dead_ends(G, {0, 1, 2, 3, 4})), sorted(prune_dead_ends(G, {0, 1, 2, 3, 4}, {4}))
    ([0, 1, 2], [0, 1, 2, 3, 4])
    """
    current = {v for v in kept if v in graph}
    frozen = set(protected)
    changed = True
    while changed:
        changed = False
        for v in sorted(current - frozen, key=_key):
            if len(current) > 1 and sum(1 for u in graph.neighbors(v) if u in current and u != v) == 1:
                current.discard(v)
                changed = True
    return current | (set(kept) - set(graph))


def map_needs(graph: nx.Graph, members: Collection[Hashable], v: Hashable) -> bool:
    """Whether the map ``members`` with ``v`` added would keep ``v`` at a cycle's close.

    The close drops a map robot with at most one map neighbour that is no tip
    (:func:`prune_dead_ends`) and one whose link in the map is connected and has no cycle
    that does not bound (Fig 4.6, :func:`thin_map`). A free robot the map would drop in
    either way is not held for a loop of the swarm (the ``hold_rule`` "map" of the mapping
    mission): holding it only puts it on the map until the close takes it off again.

    >>> G = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 0), (0, 4), (1, 4)])
    >>> map_needs(G, {0, 1, 2}, 3), map_needs(G, {0, 1, 2, 3}, 4), map_needs(G, {0}, 4)
    (True, False, False)
    """
    current = set(members) | {v}
    if v not in graph or sum(1 for u in graph.neighbors(v) if u in current and u != v) <= 1:
        return False
    return not is_redundant(v, current, graph, _clique_triangle(graph))
