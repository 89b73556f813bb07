"""gudhi oracle shared by the tests: the clique (flag) complex of a graph up to 2-simplices."""

from __future__ import annotations

import gudhi
import networkx as nx


def flag_tree(graph: nx.Graph) -> tuple[gudhi.SimplexTree, dict]:
    """A gudhi simplex tree of the clique complex of ``graph`` (vertices, edges, triangles)
    and the vertex labels it uses."""
    label = {v: i for i, v in enumerate(graph.nodes())}
    tree = gudhi.SimplexTree()
    for v in graph:
        tree.insert([label[v]])
    for a, b in graph.edges():
        tree.insert([label[a], label[b]])
    for clique in nx.enumerate_all_cliques(graph):
        if len(clique) == 3:
            tree.insert([label[v] for v in clique])
        elif len(clique) > 3:
            break
    return tree, label
