"""Pursuit–evasion on the landmark complex (dissertation §6.1.2).

When landmarks are dense enough the landmark complex equals the Čech complex, so the
navigation graph of §5.2.2 (free simplices, edges between simplices sharing ≥ n_l landmarks)
serves as the PE graph. Clearing it captures every evader provided the complex covers the
environment and pursuers keep the shared landmarks in view while moving between free
simplices (the two assumptions of §6.1.2). Vertex labels are the free simplices as sorted
tuples of landmark IDs; there are no metric positions (the coordinator has bearings only).

>>> from coordinator.topology.landmark_complex import LandmarkComplex
>>> lc = LandmarkComplex()
>>> for obs in ({1: 0.0, 2: 0.5, 3: 1.0}, {2: 0.0, 3: 0.5, 4: 1.0}, {3: 0.1, 4: 0.2, 5: 0.3}):
...     _ = lc.add_observation(obs)
>>> g = graph_from_landmark_complex(lc)
>>> g.n, g.edges(), g.labels[0]
(3, ((0, 1), (1, 2)), (1, 2, 3))
"""

from __future__ import annotations

from typing import Any

import networkx as nx

from .errors import PursuitInputError
from .graph import PursuitGraph

__all__ = ["graph_from_landmark_complex", "graph_from_navigation_graph"]


def graph_from_navigation_graph(nav: nx.Graph) -> PursuitGraph:
    """PE graph from a navigation graph whose nodes are free simplices (frozensets)."""
    if nav.number_of_nodes() == 0:
        raise PursuitInputError("landmark complex: the navigation graph is empty; record observations first")
    nodes = sorted(nav.nodes, key=lambda s: tuple(sorted(s)) if isinstance(s, (set, frozenset)) else (s,))
    relabel = {s: (tuple(sorted(s)) if isinstance(s, (set, frozenset)) else s) for s in nodes}
    g = nx.Graph()
    g.add_nodes_from(relabel[s] for s in nodes)
    g.add_edges_from((relabel[a], relabel[b]) for a, b in nav.edges)
    return PursuitGraph.from_networkx(g)


def graph_from_landmark_complex(lc: Any, n_l: int = 2) -> PursuitGraph:
    """PE graph of a :class:`~coordinator.topology.landmark_complex.LandmarkComplex` (§6.1.2).

    Parameters
    ----------
    lc : LandmarkComplex
        Anything with ``navigation_graph(n_l)``.
    n_l : int
        Landmarks two free simplices must share for an edge (default 2).
    """
    return graph_from_navigation_graph(lc.navigation_graph(n_l))
