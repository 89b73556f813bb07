"""Partition algorithm, as written (dissertation §6.2.2, Algorithm 9).

Forward search over the configuration space P from an arbitrary p_I. When p is taken from
the queue, every already visited neighbour p′ (Adjacent: one pursuer along one edge) is
compared with it: if ρ_{p,p′} is a bijection (Definition 9) p joins γ(p′) — and if p had
already joined another abstract state the two are merged ("resolve conflict", line 12);
otherwise γ(p′) is an adjacent abstract state of p (lines 14–15, M is updated). Unvisited
neighbours are queued. A p that joined nobody starts a new abstract state (lines 21–22).

This module is the readable reference and the check for :mod:`.partition_grouped`, which
computes the same partition much faster; both hand their moves to
:func:`~.abstraction.build_abstraction`. ``ordered=True`` runs the search over ordered
tuples (the dissertation's P) to measure what multisets save.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> g = PursuitGraph.from_networkx(nx.cycle_graph(6))
>>> forward_search(g, 2).n_states          # pursuers together/adjacent, or apart (§6.4.2)
2
>>> forward_search(g, 2, ordered=True).n_configs, forward_search(g, 2).n_configs
(36, 21)
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from .abstraction import Abstraction, MoveSink, build_abstraction
from .baseline import _ordered_adjacent
from .configuration import Config, ConfigurationSpace, adjacent, support
from .errors import PursuitInputError
from .graph import PursuitGraph
from .transition import evader_components, match_components, transition_relation

__all__ = ["ForwardSearch", "forward_search", "partition_forward_search"]


@dataclass(frozen=True)
class ForwardSearch:
    """Result of Algorithm 9's forward search.

    Attributes
    ----------
    gamma : dict
        γ: configuration → abstract state id (0..n_states−1).
    n_states : int
    n_configs : int
        Configurations visited (all of P when G is connected).
    merges : int
        Conflicts resolved by merging two abstract states.
    """

    gamma: dict[Config, int]
    n_states: int
    n_configs: int
    merges: int


def forward_search(
    graph: PursuitGraph,
    n: int,
    start: Sequence[int] | None = None,
    *,
    ordered: bool = False,
    sink: MoveSink | None = None,
    space: ConfigurationSpace | None = None,
) -> ForwardSearch:
    """Algorithm 9: partition P into abstract states by forward search.

    Parameters
    ----------
    graph : PursuitGraph
    n : int
        Number of pursuers N.
    start : sequence of int, optional
        p_I (default all pursuers on vertex 0).
    ordered : bool
        Search ordered tuples instead of multisets (no ``sink`` then).
    sink, space : optional
        Where to report every examined move (ranks in ``space``), for
        :func:`~.abstraction.build_abstraction`.

    Notes
    -----
    O(d N |V|^{N+1}) as in §6.2.2 (|P| configurations, O(dN) neighbours, O(|V|) per test).
    """
    if n < 1:
        raise PursuitInputError(f"pursuers: need N >= 1, got {n}")
    p0: Config = tuple(start) if start is not None else (0,) * n
    if not ordered:
        p0 = tuple(sorted(p0))
    moves = _ordered_adjacent if ordered else adjacent
    cc_memo: dict[int, tuple[int, ...]] = {}

    def cc(cfg: Config) -> tuple[int, ...]:
        s = support(cfg)
        got = cc_memo.get(s)
        if got is None:
            got = cc_memo[s] = evader_components(graph, s)
        return got

    parent: list[int] = []  # union-find over abstract-state ids (conflict merging)

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    gamma: dict[Config, int] = {}
    visited: set[Config] = set()
    alive: set[Config] = {p0}
    queue = deque([p0])
    merges = 0
    while queue:
        p = queue.popleft()
        alive.discard(p)
        visited.add(p)
        cp = cc(p)
        state = -1
        if sink is not None and space is not None:
            sink.ncomp[space.rank(p)] = len(cp)
        for q in moves(graph, p):
            if q in visited:
                cq = cc(q)
                sigma = match_components(cp, cq)
                if sigma is not None:
                    sq = find(gamma[q])
                    if state < 0:
                        state = sq
                    elif find(state) != sq:
                        parent[find(state)] = sq  # resolve conflict: merge the two states
                        merges += 1
                        state = sq
                    if sink is not None and space is not None:
                        sink.bp.append(space.rank(p))
                        sink.bq.append(space.rank(q))
                        sink.bs.append(sink.pid(sigma))
                elif sink is not None and space is not None:
                    sink.np_.append(space.rank(p))
                    sink.nq.append(space.rank(q))
                    sink.nr.append(sink.rid(transition_relation(cp, cq)))
            elif q not in alive:
                alive.add(q)
                queue.append(q)
        if state < 0:
            state = len(parent)
            parent.append(state)
        gamma[p] = state
    roots: dict[int, int] = {}
    out = {}
    for p, s in gamma.items():
        r = find(s)
        out[p] = roots.setdefault(r, len(roots))
    return ForwardSearch(out, len(roots), len(gamma), merges)


def partition_forward_search(graph: PursuitGraph, n: int, start: Sequence[int] | None = None) -> Abstraction:
    """Algorithm 9 as written, then frames, monodromy and M (:func:`~.abstraction.build_abstraction`)."""
    if not graph.is_connected():
        raise PursuitInputError("graph: must be connected for pursuit-evasion")
    space = ConfigurationSpace(graph.n, n)
    sink = MoveSink(space.size)
    fs = forward_search(graph, n, start, sink=sink, space=space)
    ab = build_abstraction(graph, n, space, sink)
    ab.stats["merges"] = float(fs.merges)
    return ab
