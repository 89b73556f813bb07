"""CC function, transition relation ρ and its bijection test (dissertation §6.2.1, Definition 9).

``evader_components(graph, occupied)`` is CC(p): the connected components of the evader
graph G_p, which is G minus the occupied vertices, minus their edges, minus the additional
edges of §6.2.1 whose blocker set is occupied. Components come as bitmasks sorted by their
lowest vertex; that order is the *local frame* of a configuration used everywhere below.

``transition_relation(cc_p, cc_q)`` is ρ_{p,q} of Definition 9: (i, j) ∈ ρ iff
cc_p[i] ∩ cc_q[j] ≠ ∅. ``match_components`` returns ρ as a permutation when it is a
bijection and ``None`` otherwise.

Contamination update (§6.1.3, UpdateContaminate): with c a union of components of the
previous configuration, the new contamination is the union of the components of the new
configuration that meet c (``update_contamination``); eq. 6.1 is the same rule on labels.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> g = PursuitGraph.from_networkx(nx.cycle_graph(6))
>>> [bin(c) for c in evader_components(g, 0b001001)]   # pursuers on 0 and 3
['0b110', '0b110000']
>>> match_components(evader_components(g, 0b001001), evader_components(g, 0b010001))
(0, 1)
>>> match_components(evader_components(g, 0b001001), evader_components(g, 0b000011)) is None
True
"""

from __future__ import annotations

from collections.abc import Sequence

from .graph import PursuitGraph

__all__ = [
    "evader_adjacency",
    "evader_components",
    "match_components",
    "transition_relation",
    "update_contamination",
]


def evader_adjacency(graph: PursuitGraph, occupied: int) -> dict[int, int]:
    """Adjacency overrides for the §6.2.1 edges removed when ``occupied`` is occupied.

    Returns ``{vertex: adjacency mask}`` for the endpoints of removed extra edges only; every
    other vertex keeps ``graph.evader_adjacency``. Occupied vertices are handled by the caller.
    """
    over: dict[int, int] = {}
    adj = graph.evader_adjacency
    for u, v, m in graph.live_blockers:
        if m & ~occupied == 0 and not (occupied >> u) & 1 and not (occupied >> v) & 1:
            over[u] = over.get(u, adj[u]) & ~(1 << v)
            over[v] = over.get(v, adj[v]) & ~(1 << u)
    return over


def evader_components(graph: PursuitGraph, occupied: int) -> tuple[int, ...]:
    """CC(p): components of the evader graph for the occupied vertex set (§6.2.1).

    Parameters
    ----------
    graph : PursuitGraph
        G with its blockers.
    occupied : int
        Bitmask of the vertices holding at least one pursuer (multiplicities do not matter).

    Returns
    -------
    tuple of int
        Component bitmasks, sorted by lowest vertex (the local frame).

    Notes
    -----
    O(|V| + |E|) big-int operations. Blockers are applied only when all their vertices are
    occupied and both endpoints are free; blocked edges that never matter are dropped once
    (``PursuitGraph.evader_adjacency``).
    """
    adj = graph.evader_adjacency
    over = evader_adjacency(graph, occupied) if graph.live_blockers else None
    rest = graph.full & ~occupied
    comps = []
    while rest:
        comp = rest & -rest
        frontier = comp
        while frontier:
            nb = 0
            while frontier:
                low = frontier & -frontier
                v = low.bit_length() - 1
                nb |= over[v] if over and v in over else adj[v]
                frontier ^= low
            frontier = nb & rest & ~comp
            comp |= frontier
        comps.append(comp)
        rest &= ~comp
    return tuple(comps)


def transition_relation(cc_p: Sequence[int], cc_q: Sequence[int]) -> tuple[tuple[int, int], ...]:
    """ρ_{p,q} of Definition 9 as sorted index pairs (i, j) with cc_p[i] ∩ cc_q[j] ≠ ∅."""
    return tuple((i, j) for i, a in enumerate(cc_p) for j, b in enumerate(cc_q) if a & b)


def match_components(cc_p: Sequence[int], cc_q: Sequence[int]) -> tuple[int, ...] | None:
    """ρ_{p,q} as a permutation σ (σ[i] = j) if it is a bijection, else ``None``.

    Components present unchanged in both frames match each other (a component of q equal
    to one of p meets no other component of p); only the changed ones are intersected.
    """
    if len(cc_p) != len(cc_q):
        return None
    where = {m: j for j, m in enumerate(cc_q)}
    sigma = [-1] * len(cc_p)
    left = []
    for i, m in enumerate(cc_p):
        j = where.pop(m, -1)
        if j >= 0:
            sigma[i] = j
        else:
            left.append(i)
    if not left:
        return tuple(sigma)
    right = list(where.values())
    used = 0
    for i in left:
        a = cc_p[i]
        hit = [j for j in right if a & cc_q[j]]
        if len(hit) != 1 or (used >> hit[0]) & 1:
            return None
        used |= 1 << hit[0]
        sigma[i] = hit[0]
    return tuple(sigma)


def update_contamination(contaminated: int, cc_next: Sequence[int]) -> int:
    """UpdateContaminate (§6.1.3): union of the next components that meet ``contaminated``.

    Valid when ``contaminated`` is a union of components of the previous configuration (it
    always is after one update): reachability from c ∖ p′ in G_{p′} is then exactly this.
    """
    out = 0
    for m in cc_next:
        if m & contaminated:
            out |= m
    return out
