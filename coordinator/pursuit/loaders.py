"""Reading PE graphs from files (GraphML, JSON edge lists, landmark complexes).

Formats:

* GraphML (``.graphml``) or GML (``.gml``); node attributes ``x``/``y`` become positions.
* JSON: ``{"edges": [[u, v], ...], "nodes": [...], "positions": {node: [x, y]},
  "blockers": [[u, v, [w, ...]], ...]}`` (only ``edges`` required), a bare list of pairs,
  networkx node-link data (``"nodes"`` + ``"links"``), or a landmark complex written by
  ``LandmarkComplex.to_json`` (its navigation graph is used, §6.1.2).
* Edge list (``.edgelist``, ``.txt``): one ``u v`` pair per line.

Every problem raises :class:`~.errors.PursuitInputError` naming the file and the field.
"""

from __future__ import annotations

import json
from collections.abc import Hashable
from pathlib import Path
from typing import Any

import networkx as nx

from .errors import PursuitInputError
from .graph import PursuitGraph
from .landmark import graph_from_navigation_graph

__all__ = ["GRAPH_SUFFIXES", "graph_from_json", "is_graph_document", "load_graph"]

GRAPH_SUFFIXES = (".graphml", ".gml", ".edgelist", ".txt", ".json")


def _node(x: Any, where: str) -> Hashable:
    if isinstance(x, list):
        return tuple(_node(y, where) for y in x)
    if isinstance(x, (str, int)) and not isinstance(x, bool):
        return x
    raise PursuitInputError(f"{where}: node {x!r} must be a string or an integer")


def is_graph_document(doc: Any) -> bool:
    """Whether parsed JSON looks like a graph (not a polygon map)."""
    if isinstance(doc, list):
        return True
    return isinstance(doc, dict) and ("edges" in doc or "links" in doc or doc.get("format") == "landmark_complex")


def graph_from_json(doc: Any, where: str = "graph") -> PursuitGraph:
    """PE graph from parsed JSON (see module doc for the accepted shapes)."""
    if isinstance(doc, dict) and doc.get("format") == "landmark_complex":
        from coordinator.topology.landmark_complex import LandmarkComplex

        try:
            lc = LandmarkComplex.from_json(json.dumps(doc))
        except ValueError as exc:
            raise PursuitInputError(f"{where}: {exc}") from exc
        return graph_from_navigation_graph(lc.navigation_graph())
    if isinstance(doc, dict) and "links" in doc:
        try:
            g = nx.node_link_graph(doc, edges="links")
        except Exception as exc:  # networkx raises several types for bad node-link data
            raise PursuitInputError(f"{where}: bad node-link data ({exc})") from exc
        return PursuitGraph.from_networkx(g)
    edges = doc if isinstance(doc, list) else doc.get("edges")
    if not isinstance(edges, list):
        raise PursuitInputError(f"{where}: 'edges' must be a list of [u, v] pairs")
    g = nx.Graph()
    if isinstance(doc, dict) and "nodes" in doc:
        if not isinstance(doc["nodes"], list):
            raise PursuitInputError(f"{where}: 'nodes' must be a list")
        g.add_nodes_from(_node(v, where) for v in doc["nodes"])
    for k, e in enumerate(edges):
        if not isinstance(e, (list, tuple)) or len(e) != 2:
            raise PursuitInputError(f"{where}: edges[{k}] = {e!r} must be a pair [u, v]")
        u, v = _node(e[0], where), _node(e[1], where)
        if u == v:
            raise PursuitInputError(f"{where}: edges[{k}] is a self loop on {u!r}; remove it")
        g.add_edge(u, v)
    if isinstance(doc, dict) and "positions" in doc:
        pos = doc["positions"]
        if not isinstance(pos, dict):
            raise PursuitInputError(f"{where}: 'positions' must map node to [x, y]")
        for key, xy in pos.items():
            node = next((n for n in g.nodes if str(n) == str(key)), None)
            if node is None:
                raise PursuitInputError(f"{where}: positions names unknown node {key!r}")
            try:
                g.nodes[node]["pos"] = (float(xy[0]), float(xy[1]))
            except (TypeError, ValueError, IndexError):
                raise PursuitInputError(f"{where}: position of {key!r} must be [x, y] in metres") from None
    blockers = []
    if isinstance(doc, dict) and "blockers" in doc:
        for k, b in enumerate(doc["blockers"]):
            if not isinstance(b, list) or len(b) != 3 or not isinstance(b[2], list):
                raise PursuitInputError(f"{where}: blockers[{k}] must be [u, v, [w, ...]]")
            u, v = _node(b[0], where), _node(b[1], where)
            ws = [_node(w, where) for w in b[2]]
            if not g.has_edge(u, v) or any(w not in g for w in ws):
                raise PursuitInputError(f"{where}: blockers[{k}] names an edge or vertex not in the graph")
            blockers.append((u, v, ws))
    if g.number_of_nodes() == 0:
        raise PursuitInputError(f"{where}: the graph has no vertices")
    return PursuitGraph.from_networkx(g, blockers)


def load_graph(path: str | Path) -> PursuitGraph:
    """Read a PE graph file (GraphML, GML, JSON or edge list)."""
    p = Path(path)
    where = f"graph file {str(p)!r}"
    if not p.is_file():
        raise PursuitInputError(f"{where} does not exist")
    suffix = p.suffix.lower()
    try:
        if suffix == ".graphml":
            return PursuitGraph.from_networkx(nx.read_graphml(p))
        if suffix == ".gml":
            return PursuitGraph.from_networkx(nx.read_gml(p))
        if suffix in (".edgelist", ".txt"):
            return PursuitGraph.from_networkx(nx.read_edgelist(p))
        if suffix == ".json":
            try:
                doc = json.loads(p.read_text())
            except ValueError as exc:
                raise PursuitInputError(f"{where}: not valid JSON ({exc})") from exc
            return graph_from_json(doc, where)
    except PursuitInputError:
        raise
    except Exception as exc:  # parsers raise many types on malformed files
        raise PursuitInputError(f"{where}: cannot parse ({exc})") from exc
    raise PursuitInputError(f"{where}: unknown type; use .graphml, .gml, .json or .edgelist")
