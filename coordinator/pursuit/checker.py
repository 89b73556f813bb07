"""Independent checker: replay a strategy on G and track worst-case contamination (§6.1.1).

This deliberately shares no code with the planners: it uses networkx and Python sets on the
graph's edge list and blockers. Rules (Definitions 6–8 with §6.2.1):

* a pursuer observes the vertex it stands on; occupied vertices are clear;
* the evader graph at step t is G minus the occupied vertices and their edges, minus each
  blocked edge (u, v) whose blocker set is entirely occupied (u, v free);
* initially every unoccupied vertex is contaminated; after each step a vertex is
  contaminated iff it is reachable in the evader graph from a vertex contaminated before
  the step and not occupied now;
* with ``one_move_per_step`` each step moves exactly one pursuer along one edge; otherwise
  every pursuer may stay or move along one edge.

A *recontamination* at step t is a vertex that was clear at t − 1 and is contaminated at t.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> g = PursuitGraph.from_networkx(nx.path_graph(3))
>>> r = check_strategy(g, [(0,), (1,), (2,)])
>>> r.valid, r.cleared, r.cleared_at, r.recontaminations
(True, True, 2, ())
>>> check_strategy(g, [(1,), (0,), (1,)]).recontaminations   # vertex 1 recontaminated
((1, frozenset({1})),)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx

from .graph import PursuitGraph

__all__ = ["CheckReport", "check_strategy"]


@dataclass(frozen=True)
class CheckReport:
    """Result of :func:`check_strategy`.

    Attributes
    ----------
    valid : bool
        Every step is a legal move (``error`` says why not).
    cleared : bool
        No vertex is contaminated after the last step.
    cleared_at : int or None
        First step index with no contaminated vertex.
    recontaminations : tuple of (step, frozenset)
        Steps at which clear vertices became contaminated, with those vertices.
    contaminated : tuple of int
        Number of contaminated vertices after every step (index 0 = initial).
    error : str or None
    """

    valid: bool
    cleared: bool
    cleared_at: int | None
    recontaminations: tuple[tuple[int, frozenset[int]], ...]
    contaminated: tuple[int, ...]
    error: str | None = None

    @property
    def first_recontamination(self) -> int | None:
        """Step of the first recontamination, or None."""
        return self.recontaminations[0][0] if self.recontaminations else None

    @property
    def ok(self) -> bool:
        """Valid and ends clear."""
        return self.valid and self.cleared


def _evader_graph(base: nx.Graph, blockers: Sequence[tuple[int, int, frozenset[int]]], occupied: set[int]) -> nx.Graph:
    h = base.copy()
    h.remove_nodes_from(occupied)
    for u, v, ws in blockers:
        if ws <= occupied and h.has_edge(u, v):
            h.remove_edge(u, v)
    return h


def check_strategy(
    graph: PursuitGraph, steps: Sequence[Sequence[int]], *, one_move_per_step: bool = True
) -> CheckReport:
    """Replay ``steps`` (positions of pursuers 0..N−1 at every step) and report.

    Parameters
    ----------
    graph : PursuitGraph
    steps : sequence of sequence of int
        ``steps[t][i]`` is the vertex of pursuer i after step t (``steps[0]`` is the start).
    one_move_per_step : bool
        Require exactly one pursuer to move per step (the planners' action model).

    Returns
    -------
    CheckReport
    """
    base = nx.Graph()
    base.add_nodes_from(range(graph.n))
    base.add_edges_from(graph.edges())
    blockers = [(u, v, frozenset(i for i in range(graph.n) if (m >> i) & 1)) for u, v, m in graph.blockers]
    if not steps:
        return CheckReport(False, False, None, (), (), "empty strategy")
    n = len(steps[0])
    error = None
    contaminated: set[int] = set()
    counts: list[int] = []
    recont: list[tuple[int, frozenset[int]]] = []
    cleared_at = None
    for t, cfg in enumerate(steps):
        cfg = tuple(int(v) for v in cfg)
        if len(cfg) != n or any(not 0 <= v < graph.n for v in cfg):
            error = f"step {t}: expected {n} vertices in 0..{graph.n - 1}, got {cfg}"
            break
        occupied = set(cfg)
        if t == 0:
            contaminated = set(range(graph.n)) - occupied
        else:
            prev = tuple(steps[t - 1])
            changed = [i for i in range(n) if cfg[i] != prev[i]]
            if one_move_per_step and len(changed) != 1:
                error = f"step {t}: {len(changed)} pursuers moved, expected exactly 1"
                break
            bad = [i for i in changed if not base.has_edge(prev[i], cfg[i])]
            if bad:
                error = f"step {t}: pursuer {bad[0]} jumps from {prev[bad[0]]} to {cfg[bad[0]]} (no edge)"
                break
            h = _evader_graph(base, blockers, occupied)
            seeds = contaminated - occupied
            now: set[int] = set()
            for s in seeds:
                if s not in now:
                    now |= nx.node_connected_component(h, s)
            fresh = now - contaminated
            if fresh:
                recont.append((t, frozenset(fresh)))
            contaminated = now
        counts.append(len(contaminated))
        if not contaminated and cleared_at is None:
            cleared_at = t
    valid = error is None
    return CheckReport(valid, valid and not contaminated, cleared_at, tuple(recont), tuple(counts), error)
