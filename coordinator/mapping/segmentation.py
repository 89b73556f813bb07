"""Segmentation of the obstacle subcomplex by concave corners (dissertation §4.2.1, Fig 4.5).

"We assign identical labels to all robots between two concave corners, while the corner
robot is assigned either of the labels of the obstacle robots on its two sides. This gives
a segmentation 𝒪 = 𝒪_1 ∪ 𝒪_2 ∪ ⋯ ∪ 𝒪_σ." Here: the segments are the connected components
of 𝒪 with the corner robots taken out; each corner robot then joins the segment of one of
its obstacle neighbours (the one with the smallest label, so the result is deterministic);
a corner with no labelled obstacle neighbour forms a segment of its own. An obstacle loop
with no concave corner (a convex obstacle in the middle of the room) is one segment, as in
the continuous GVG where one obstacle is one generator.
"""

from __future__ import annotations

from collections.abc import Collection, Hashable, Iterable

import networkx as nx

__all__ = ["obstacle_graph", "segment_obstacles"]


def _key(v: Hashable) -> tuple[str, str]:
    return (type(v).__name__, repr(v)) if not isinstance(v, int) else ("", f"{v:020d}")


def obstacle_graph(
    obstacle_edges: Iterable[Collection[Hashable]],
    obstacle_vertices: Iterable[Hashable] = (),
) -> nx.Graph:
    """The graph of 𝒪 from its 1-simplices (and isolated 0-simplices)."""
    graph = nx.Graph()
    graph.add_nodes_from(obstacle_vertices)
    for edge in obstacle_edges:
        a, b = tuple(edge)
        graph.add_edge(a, b)
    return graph


def segment_obstacles(obstacle: nx.Graph, corners: Collection[Hashable]) -> list[set[Hashable]]:
    """Split 𝒪 into the segments 𝒪_1 … 𝒪_σ between concave corners (§4.2.1).

    Parameters
    ----------
    obstacle : networkx.Graph
        The obstacle subcomplex 𝒪 as a graph (its 0- and 1-simplices).
    corners : Collection[Hashable]
        Its concave-corner robots (:func:`coordinator.mapping.corners.concave_corners`).

    Returns
    -------
    list[set]
        The vertex sets V(𝒪_1), …, V(𝒪_σ): disjoint, covering V(𝒪), ordered by their
        smallest vertex.

    Examples
    --------
    A U-shaped wall chain 0–1–2–3–4–5 with corners at 2 and 3 has three segments; each
    corner takes a neighbour's label:

    >>> seg = segment_obstacles(nx.path_graph(6), {2, 3})
    >>> [sorted(s) for s in seg]
    [[0, 1, 2], [3, 4, 5]]

    A closed chain with no corner is one segment:

    >>> [sorted(s) for s in segment_obstacles(nx.cycle_graph(4), set())]
    [[0, 1, 2, 3]]
    """
    corner_set = {c for c in corners if c in obstacle}
    rest = obstacle.subgraph(v for v in obstacle if v not in corner_set)
    parts = sorted(
        (set(c) for c in nx.connected_components(rest)), key=lambda s: min(_key(v) for v in s)
    )
    base = {v: k for k, part in enumerate(parts) for v in part}
    label = dict(base)
    for corner in sorted(corner_set, key=_key):
        labelled = [base[u] for u in obstacle.neighbors(corner) if u in base]
        if not labelled:  # only corners around it: join one already labelled
            labelled = [label[u] for u in obstacle.neighbors(corner) if u in label]
        if labelled:
            k = min(labelled)
            parts[k].add(corner)
        else:
            k = len(parts)
            parts.append({corner})
        label[corner] = k
    return parts
