"""Cost-utility of frontiers and greedy robot-to-frontier assignment (dissertation §5.2.3).

* Navigation weight (eq. 5.1): ``W(S_i, S_j) = 1 / (|S_i ∩ S_j| − 1)`` on edges of the
  navigation graph (free simplices sharing at least n_l = 2 landmarks).
* Cost ``C(S_i, ⟨a,b⟩)``: shortest path on the navigation graph from the robot's current
  observation to a free simplex holding both a and b (Dijkstra).
* Utility (eq. 5.2) ``U(⟨a,b⟩) = |{⟨c,d⟩ ∈ 𝓕 : {a,b} ∩ {c,d} ≠ ∅}| / (1 + |{R_i : A[i] ∩ {a,b} ≠ ∅}|)``.
  The text's denominator is 0 for a frontier nobody works on (reading note 5); we use
  **1 + (·)**, so that the first robot sent near a frontier already halves the utility of its
  neighbours (``max(1, ·)`` would not tell 0 from 1 robot).
* Cost-utility (eq. 5.3) ``CU = U − β C``; the pair (free robot, frontier) of maximal CU is
  assigned, the utilities updated, and so on while free robots and frontiers are left
  (greedy assignment, Algorithm 7 lines 4–7).
* Optional, a departure (mission parameter ``near = "star"``): a robot counts in the denominator
  of eq. 5.2 for every frontier with a landmark co-observed with one of its frontier's landmarks
  (:func:`frontier_reach`), not only for those sharing a landmark. A robot in phase 2 wanders
  over the whole region round its pair and clears the frontiers there by observation; measured on
  the structured map (20 seeds), counting only shared landmarks sent ~20 % of the follow-phase
  driving to frontiers another robot cleared before arrival, and the wider count ends the
  mission 12 % sooner (``benchmarks/exploration.py --study random``).

>>> import networkx as nx
>>> g = nx.Graph()
>>> A, B, C = frozenset({1, 2, 3}), frozenset({2, 3, 4}), frozenset({3, 4, 5})
>>> g.add_edge(A, B, weight=navigation_weight(A, B)); g.add_edge(B, C, weight=navigation_weight(B, C))
>>> cm = frontier_costs(g, NavigationIndex(g), {1, 2}, [(4, 5), (1, 2)])
>>> cm.costs, [sorted(n) for n in cm.path((4, 5))]
({(4, 5): 2.0, (1, 2): 0.0}, [[1, 2, 3], [2, 3, 4], [3, 4, 5]])
"""

from __future__ import annotations

import heapq
import logging
import math
from dataclasses import dataclass
from typing import Hashable, Iterable, Mapping, Sequence

import networkx as nx
import numpy as np

__all__ = [
    "navigation_weight",
    "NavigationIndex",
    "CostMap",
    "frontier_costs",
    "utility",
    "greedy_assignment",
    "frontier_reach",
]

logger = logging.getLogger(__name__)

Pair = tuple[int, int]
Node = frozenset


def navigation_weight(s_i: Iterable[int], s_j: Iterable[int]) -> float:
    """Edge weight of the navigation graph, eq. 5.1: ``1 / (|S_i ∩ S_j| − 1)``.

    Raises ``ValueError`` when the two observations share fewer than two landmarks (no edge).

    >>> navigation_weight({1, 2, 3}, {2, 3, 4}), navigation_weight({1, 2, 3, 4}, {1, 2, 3, 5})
    (1.0, 0.5)
    """
    shared = len(set(s_i) & set(s_j))
    if shared < 2:
        raise ValueError(f"navigation_weight: observations share {shared} landmark(s), need >= 2")
    return 1.0 / (shared - 1)


class NavigationIndex:
    """Landmark -> nodes index of a navigation graph (nodes are frozensets of landmark IDs)."""

    def __init__(self, graph: nx.Graph) -> None:
        self.graph = graph
        self.by_landmark: dict[int, set[Node]] = {}
        for node in graph.nodes:
            for lid in node:
                self.by_landmark.setdefault(lid, set()).add(node)

    def containing(self, ids: Iterable[int]) -> set[Node]:
        """Nodes that hold every landmark of ``ids`` (empty set of ids -> no node)."""
        ids = list(ids)
        if not ids:
            return set()
        pools = sorted((self.by_landmark.get(i, set()) for i in ids), key=len)
        out = set(pools[0])
        for p in pools[1:]:
            out &= p
        return out

    def start_nodes(self, observed: Iterable[int]) -> set[Node]:
        """Nodes for a robot that currently sees ``observed``.

        The free simplices containing the observation; when the graph is older than the
        observation (none contains it), those sharing the most landmarks with it.
        """
        obs = set(observed)
        exact = self.containing(obs)
        if exact:
            return exact
        best, out = 0, set()
        cand: set[Node] = set()
        for lid in obs:
            cand |= self.by_landmark.get(lid, set())
        for node in cand:
            k = len(node & obs)
            if k > best:
                best, out = k, {node}
            elif k == best:
                out.add(node)
        return out


def _dijkstra_tree(graph: nx.Graph, sources: Sequence[Node]) -> tuple[dict[Node, float], dict[Node, Node]]:
    """Multi-source Dijkstra on edge attribute ``weight``: (distance, predecessor) maps.

    Ties are broken by push order, so the result is deterministic for a given graph.
    """
    dist: dict[Node, float] = {}
    pred: dict[Node, Node] = {}
    heap: list[tuple[float, int, Node, Node | None]] = [(0.0, i, s, None) for i, s in enumerate(sources)]
    count = len(heap)
    heapq.heapify(heap)
    while heap:
        d, _, u, parent = heapq.heappop(heap)
        if u in dist:
            continue
        dist[u] = d
        if parent is not None:
            pred[u] = parent
        for v, attr in graph[u].items():
            if v not in dist:
                heapq.heappush(heap, (d + float(attr.get("weight", 1.0)), count, v, u))
                count += 1
    return dist, pred


@dataclass
class CostMap:
    """Costs of frontiers for one robot and the node sequences that reach them.

    ``costs[(a, b)]`` is the shortest-path cost C (0 when the robot already sees a and b;
    unreachable frontiers are absent); :meth:`path` gives S_i0 … S_ik (§5.2.4).
    """

    costs: dict[Pair, float]
    target: dict[Pair, Node | None]
    pred: dict[Node, Node]

    def path(self, pair: Pair) -> list[Node]:
        node = self.target.get(pair)
        out: list[Node] = []
        while node is not None:
            out.append(node)
            node = self.pred.get(node)
        return out[::-1]


def frontier_costs(
    graph: nx.Graph,
    index: NavigationIndex,
    observed: Iterable[int],
    frontiers: Sequence[Pair],
) -> CostMap:
    """Cost ``C(S_i, ⟨a,b⟩)`` of every frontier for one robot (§5.2.3), with the routes.

    Parameters
    ----------
    graph : networkx.Graph
        Navigation graph, nodes = free simplices (frozensets), edge attribute ``weight``.
    index : NavigationIndex
        Index of ``graph``.
    observed : iterable of int
        The robot's current observation (landmark IDs).
    frontiers : sequence of (a, b)
        Frontiers to cost.
    """
    obs = frozenset(observed)
    sources = sorted(index.start_nodes(obs), key=sorted)
    out = CostMap({}, {}, {})
    if not sources:
        return out
    dist, pred = _dijkstra_tree(graph, sources)
    out.pred = pred
    for pair in frontiers:
        if pair[0] in obs and pair[1] in obs:
            out.costs[pair] = 0.0
            out.target[pair] = None
            continue
        best, best_node = math.inf, None
        for node in index.containing(pair):
            d = dist.get(node)
            if d is not None and (d < best or (d == best and best_node is not None and sorted(node) < sorted(best_node))):
                best, best_node = d, node
        if best_node is not None:
            out.costs[pair] = float(best)
            out.target[pair] = best_node
    return out


def utility(sharing: int, n_near: int) -> float:
    """Eq. 5.2 with the ``1 + (·)`` denominator (reading note 5).

    Parameters
    ----------
    sharing : int
        Unexplored frontiers sharing a landmark with this one (itself included).
    n_near : int
        Robots whose assigned frontier shares a landmark with this one.

    >>> utility(6, 0), utility(6, 2)
    (6.0, 2.0)
    """
    return sharing / (1.0 + n_near)


def frontier_reach(pair: Pair, index: NavigationIndex) -> frozenset[int]:
    """Landmarks co-observed with ``a`` or ``b`` in a free simplex of the navigation graph, with a, b.

    The closed star of the frontier's two vertices, as landmark IDs: the region a robot sent to
    ⟨a, b⟩ explores in phase 2 (§5.2.4). Used by :func:`greedy_assignment` when it is given.

    >>> import networkx as nx
    >>> g = nx.Graph(); g.add_edge(frozenset({1, 2, 3}), frozenset({2, 3, 4}), weight=1.0)
    >>> sorted(frontier_reach((1, 9), NavigationIndex(g)))
    [1, 2, 3, 9]
    """
    out = set(pair)
    for lid in pair:
        for node in index.by_landmark.get(lid, ()):
            out |= node
    return frozenset(out)


def greedy_assignment(
    free_robots: Sequence[Hashable],
    frontiers: Sequence[Pair],
    costs: Mapping[Hashable, Mapping[Pair, float]],
    sharing: Mapping[Pair, int],
    assigned: Mapping[Hashable, Pair],
    beta: float = 1.0,
    reach: Mapping[Pair, frozenset[int]] | None = None,
) -> list[tuple[Hashable, Pair, float]]:
    """Greedy maximal cost-utility assignment of free robots to frontiers (Algorithm 7).

    Parameters
    ----------
    free_robots : sequence
        Robots without a frontier.
    frontiers : sequence of (a, b)
        Unexplored frontiers; those already in ``assigned`` are not given out again.
    costs : mapping
        robot -> {frontier -> cost C}; a missing entry means unreachable.
    sharing : mapping
        frontier -> numerator of eq. 5.2.
    assigned : mapping
        Current assignment table A (busy robots -> their frontier).
    beta : float
        Weight β ≥ 0 of the cost in eq. 5.3.
    reach : mapping, optional
        frontier -> landmark set (:func:`frontier_reach`): a robot on frontier P counts in the
        denominator of eq. 5.2 for every frontier with a landmark in ``reach[P]``. Without it
        (the text's rule) P counts for the frontiers sharing a landmark with P.

    Returns
    -------
    list of (robot, frontier, CU)
        In the order they were chosen; a robot with no reachable frontier is not listed.

    >>> greedy_assignment(["r1", "r2"], [(1, 2), (3, 4)],
    ...     {"r1": {(1, 2): 0.0, (3, 4): 1.0}, "r2": {(1, 2): 3.0, (3, 4): 0.5}},
    ...     {(1, 2): 2, (3, 4): 2}, {}, beta=1.0)
    [('r1', (1, 2), 2.0), ('r2', (3, 4), 1.5)]

    With a reach that holds landmark 3, r1's frontier halves the utility of (3, 4):

    >>> greedy_assignment(["r1", "r2"], [(1, 2), (3, 4)],
    ...     {"r1": {(1, 2): 0.0, (3, 4): 1.0}, "r2": {(1, 2): 3.0, (3, 4): 0.5}},
    ...     {(1, 2): 2, (3, 4): 2}, {}, beta=1.0, reach={(1, 2): frozenset({1, 2, 3})})
    [('r1', (1, 2), 2.0), ('r2', (3, 4), 0.5)]
    """
    if beta < 0:
        raise ValueError(f"greedy_assignment: beta must be >= 0, got {beta}")
    taken = set(assigned.values())
    cols = [f for f in frontiers if f not in taken]
    robots = list(free_robots)
    if not cols or not robots:
        return []
    fa = np.array([f[0] for f in cols])
    fb = np.array([f[1] for f in cols])
    num = np.array([float(sharing.get(f, 1)) for f in cols])
    near = np.zeros(len(cols))

    def touches(pair: Pair) -> np.ndarray:
        if reach is None or pair not in reach:
            return _touches(fa, fb, pair)
        ids = np.fromiter(reach[pair], np.int64)
        return (np.isin(fa, ids) | np.isin(fb, ids)).astype(float)

    for pair in assigned.values():
        near += touches(pair)
    cost = np.full((len(robots), len(cols)), np.inf)
    col_of = {f: j for j, f in enumerate(cols)}
    for i, r in enumerate(robots):
        for f, c in costs.get(r, {}).items():
            j = col_of.get(f)
            if j is not None:
                cost[i, j] = c
    reachable = np.isfinite(cost)
    penalty = np.where(reachable, beta * np.where(reachable, cost, 0.0), 0.0)
    out: list[tuple[Hashable, Pair, float]] = []
    row_free = np.ones(len(robots), bool)
    col_free = np.ones(len(cols), bool)
    while row_free.any() and col_free.any():
        cu = num / (1.0 + near) - penalty
        cu[~row_free, :] = -np.inf
        cu[:, ~col_free] = -np.inf
        cu[~reachable] = -np.inf
        flat = int(np.argmax(cu))
        i, j = divmod(flat, len(cols))
        if not np.isfinite(cu[i, j]):
            break
        out.append((robots[i], cols[j], float(cu[i, j])))
        row_free[i] = False
        col_free[j] = False
        near += touches(cols[j])
    return out


def _touches(fa: np.ndarray, fb: np.ndarray, pair: Pair) -> np.ndarray:
    """1.0 for frontiers sharing a landmark with ``pair`` (one robot counts once)."""
    c, d = pair
    return ((fa == c) | (fa == d) | (fb == c) | (fb == d)).astype(float)
