"""Stitching consecutive APGVGs and choosing the robots to redeploy (dissertation §4.2.2,
Algorithm 6, Fig 4.7).

After APGVGCC^{i+1}, the branches of APGVG^i and APGVG^{i+1} both reach the old frontier
𝒦^i. For each connected component of 𝒦^i we keep the robots 𝒮^i ⊆ 𝒦^i that join those
branches to each other, "eliminating the robots at the trailing ends of the connected
component" (Fig 4.7b). Here 𝒮^i restricted to a component C is the smallest subtree of C
spanning its *terminals*: the robots of C on APGVG^i or APGVG^{i+1} (or, for a side whose
branch stops next to C rather than on it, the robots of C adjacent to that branch). It is
found by pruning the non-terminal leaves of a breadth-first spanning tree of C, which is
exact when C is a chain, the usual shape of a frontier.

The robots free for APGVGCC^{i+2} are then

    Λ^{i+1} = 𝒢^{i+1} − (APGVG^{i+1} ∪ 𝒦^{i+1} ∪ 𝒮^i)

with 𝒢^{i+1} (not 𝒢^i as printed in Algorithm 6; the text and Fig 4.7 use 𝒢^{i+1}), and
Algorithm 6 stops when 𝒦 or Λ is empty.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection, Hashable

import networkx as nx

__all__ = ["stitch", "redeployable", "finished"]


def _key(v: Hashable) -> tuple[str, str]:
    return ("", f"{v:020d}") if isinstance(v, int) else (type(v).__name__, repr(v))


def _terminals(
    component: set[Hashable], branch: Collection[Hashable], graph: nx.Graph
) -> set[Hashable]:
    on = component & set(branch)
    if on:
        return on
    return {c for c in component if c in graph and any(u in branch for u in graph.neighbors(c))}


def _spanning_tree(component: nx.Graph, terminals: set[Hashable]) -> nx.Graph:
    """The pruned BFS spanning tree of ``component`` that spans ``terminals``."""
    root = min(terminals, key=_key)
    tree = nx.bfs_tree(component, root).to_undirected()
    leaves = [v for v in tree if tree.degree(v) <= 1 and v not in terminals]
    while leaves:
        leaf = leaves.pop()
        nbrs = list(tree.neighbors(leaf))
        tree.remove_node(leaf)
        for u in nbrs:
            if tree.degree(u) <= 1 and u not in terminals:
                leaves.append(u)
    return tree


def _joins(tree: nx.Graph, terminals: set[Hashable], branch: set[Hashable], graph: nx.Graph) -> set[Hashable]:
    """The least of ``tree`` that joins the pieces of the branches its terminals touch.

    Kruskal over the terminals: a terminal alone, or the tree path between two, is taken
    (shortest first) when it joins branch pieces not yet joined through this component.
    """
    pieces = nx.connected_components(graph.subgraph(v for v in branch if v in graph))
    piece = {v: k for k, c in enumerate(pieces) for v in c}
    touch = {t: {piece[u] for u in [t, *graph.neighbors(t)] if u in piece} for t in terminals if t in graph}
    root = {k: k for ks in touch.values() for k in ks}

    def find(k: int) -> int:
        while root[k] != k:
            root[k] = root[root[k]]
            k = root[k]
        return k

    ts = sorted(touch, key=_key)
    options = [(0, (_key(t),), [t]) for t in ts]
    options += [(len(p), (_key(a), _key(b)), p) for a, b in itertools.combinations(ts, 2)
                for p in [nx.shortest_path(tree, a, b)]]
    out: set[Hashable] = set()
    for _, _, path in sorted(options, key=lambda o: (o[0], o[1])):
        ends = {find(k) for t in (path[0], path[-1]) for k in touch[t]}
        if len(ends) < 2:
            continue
        out |= set(path)
        first = ends.pop()
        for k in ends:
            root[k] = first
    return out


def stitch(
    frontier: nx.Graph,
    apgvg_old: Collection[Hashable],
    apgvg_new: Collection[Hashable],
    graph: nx.Graph,
    minimal: bool = False,
) -> set[Hashable]:
    """𝒮^i: robots of the old frontier 𝒦^i that keep APGVG^i and APGVG^{i+1} joined.

    Parameters
    ----------
    frontier : networkx.Graph
        𝒦^i as a graph (its 0- and 1-simplices).
    apgvg_old, apgvg_new : Collection[Hashable]
        Vertex sets of APGVG^i and APGVG^{i+1}.
    graph : networkx.Graph
        𝒢^{i+1}, the 1-skeleton in which adjacency to a branch is judged.
    minimal : bool
        False: per component, the whole subtree spanning its terminals (Fig 4.7b). True:
        per component, only the robots that join branch pieces not yet joined through
        that component (shortest first), so a frontier chain is not kept between two
        branches the new APGVG already joins. Each component still joins what it can, so
        loops that close only through the old frontier (one per component) stay.

    Returns
    -------
    set
        𝒮^i ⊆ V(𝒦^i).

    Examples
    --------
    A frontier chain 0–…–6; the old branch ends on robot 1, the new one leaves from
    robot 4: robots 1…4 stay, the trailing ends 0, 5, 6 go.

    >>> K = nx.path_graph(7)
    >>> sorted(stitch(K, {1, 10}, {4, 20}, nx.path_graph(7)))
    [1, 2, 3, 4]

    Two new branches, on robots 1 and 5, already joined below the frontier by robot 9;
    the old branch ends on robot 3. The whole span 1…5 is the plain stitch; the least
    one that joins old to new is robots 1…3:

    >>> G = nx.path_graph(7)
    >>> G.add_edges_from([(1, 9), (9, 5)])
    >>> sorted(stitch(K, {3}, {1, 5, 9}, G)), sorted(stitch(K, {3}, {1, 5, 9}, G, minimal=True))
    ([1, 2, 3, 4, 5], [1, 2, 3])
    """
    kept: set[Hashable] = set()
    for comp in nx.connected_components(frontier):
        comp = set(comp)
        terminals = _terminals(comp, apgvg_old, graph) | _terminals(comp, apgvg_new, graph)
        if not terminals:
            continue
        tree = _spanning_tree(frontier.subgraph(comp), terminals)
        if minimal:
            kept |= _joins(tree, terminals, set(apgvg_old) | set(apgvg_new), graph)
        else:
            kept |= set(tree.nodes)
    return kept


def redeployable(
    stage_robots: Collection[Hashable],
    apgvg: Collection[Hashable],
    frontier: Collection[Hashable],
    stitched: Collection[Hashable],
) -> set[Hashable]:
    """Λ^{i+1} = 𝒢^{i+1} − (APGVG^{i+1} ∪ 𝒦^{i+1} ∪ 𝒮^i) (§4.2.2, reading note 4).

    >>> sorted(redeployable(range(8), {1, 2}, {6, 7}, {0}))
    [3, 4, 5]
    """
    return set(stage_robots) - set(apgvg) - set(frontier) - set(stitched)


def finished(frontier: Collection[Hashable], free: Collection[Hashable]) -> bool:
    """Algorithm 6's loop condition negated: stop when 𝒦^i = ∅ or Λ^i = ∅.

    >>> finished(set(), {1}), finished({1}, set()), finished({1}, {2})
    (True, True, False)
    """
    return not frontier or not free
