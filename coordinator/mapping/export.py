"""Export of the stitched APGVG as a graph of robot IDs (dissertation §4.1, Fig 4.1c).

The topological map the swarm leaves behind is the set of kept robots and the visibility
links among them: a graph whose vertices are robot IDs, nothing metric. Whoever knows true
positions (the world, for drawing) may add them as ``x``, ``y`` node attributes; they are
drawing hints only. Each node also carries the stage (APGVGCC number) it was kept in and
its role (``gvg``, ``stitch`` or ``frontier``).

The functions return text or JSON-ready dicts; writing files is the caller's job.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from typing import Any

import networkx as nx

__all__ = ["apgvg_graph", "to_graphml", "to_json", "from_json"]


def apgvg_graph(
    kept: Collection[int],
    edges: Iterable[Collection[int]],
    stage: Mapping[int, int] | None = None,
    role: Mapping[int, str] | None = None,
    positions: Mapping[int, tuple[float, float]] | None = None,
) -> nx.Graph:
    """The map as a graph: kept robots and the 1-simplices among them.

    Parameters
    ----------
    kept : Collection[int]
        Robot IDs of the APGVG (all stages, with stitches and the last frontier).
    edges : Iterable[Collection[int]]
        1-simplices of the Rips complex; those with both ends kept are used.
    stage, role : Mapping, optional
        Per-robot stage number and role.
    positions : Mapping[int, tuple[float, float]], optional
        True positions (m, world frame) as drawing hints.

    Examples
    --------
    >>> G = apgvg_graph({1, 2, 3}, [(1, 2), (2, 3), (3, 4)], stage={1: 1, 2: 1, 3: 2})
    >>> sorted(G.edges()), G.nodes[3]["stage"]
    ([(1, 2), (2, 3)], 2)
    """
    keep = set(kept)
    graph = nx.Graph()
    for rid in sorted(keep):
        attrs: dict[str, Any] = {}
        if stage is not None and rid in stage:
            attrs["stage"] = int(stage[rid])
        if role is not None and rid in role:
            attrs["role"] = str(role[rid])
        if positions is not None and rid in positions:
            attrs["x"], attrs["y"] = (float(c) for c in positions[rid])
        graph.add_node(int(rid), **attrs)
    for edge in edges:
        a, b = tuple(edge)
        if a in keep and b in keep and a != b:
            graph.add_edge(int(a), int(b))
    return graph


def to_graphml(graph: nx.Graph) -> str:
    """GraphML text of the map.

    >>> "<graphml" in to_graphml(apgvg_graph({1, 2}, [(1, 2)]))
    True
    """
    return "\n".join(nx.generate_graphml(graph)) + "\n"


def to_json(graph: nx.Graph) -> dict[str, Any]:
    """JSON-ready dict: ``{"nodes": [{"id": .., attrs}], "edges": [[a, b], ...]}``.

    >>> to_json(apgvg_graph({1, 2}, [(2, 1)], role={1: "gvg"}))
    {'nodes': [{'id': 1, 'role': 'gvg'}, {'id': 2}], 'edges': [[1, 2]]}
    """
    nodes = [{"id": int(n), **dict(graph.nodes[n])} for n in sorted(graph.nodes)]
    edges = sorted([sorted((int(a), int(b))) for a, b in graph.edges()])
    return {"nodes": nodes, "edges": edges}


def from_json(data: Mapping[str, Any]) -> nx.Graph:
    """Inverse of :func:`to_json`.

    >>> g = apgvg_graph({1, 2}, [(1, 2)], stage={1: 1})
    >>> to_json(from_json(to_json(g))) == to_json(g)
    True
    """
    graph = nx.Graph()
    for node in data.get("nodes", []):
        attrs = {k: v for k, v in node.items() if k != "id"}
        graph.add_node(int(node["id"]), **attrs)
    for a, b in data.get("edges", []):
        graph.add_edge(int(a), int(b))
    return graph
