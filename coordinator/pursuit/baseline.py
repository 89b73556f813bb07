"""Brute-force planner over the full belief space (dissertation §6.1.3).

A belief state is x = (p, c): the pursuers' configuration p and the contaminated vertices c
(an ``int`` bitmask). Update(x, p′) = (p′, UpdateContaminate(c, p′)), where the new
contamination is everything reachable from c ∖ p′ in the evader graph G_{p′} (G minus the
occupied vertices, their edges and the §6.2.1 blocked edges). Actions move one pursuer along
one edge (the same action model as Algorithm 9, reading note 9); pursuers may share a vertex.
A pursuer observes the vertex it stands on. Initially every unobserved vertex is
contaminated; the goal is c = ∅.

Breadth-first search gives a shortest strategy (fewest moves). The search is exhaustive, so
"impossible" is a proof that N pursuers cannot clear G from this start. Configurations are
multisets by default (``ordered=True`` searches ordered tuples as the dissertation does, for
comparison). The components of every occupied set are memoised.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> g = PursuitGraph.from_networkx(nx.cycle_graph(5))
>>> baseline_plan(g, 1).status, baseline_plan(g, 2).status
('impossible', 'cleared')
"""

from __future__ import annotations

import logging
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from .configuration import Config, adjacent, support
from .errors import PursuitInputError
from .graph import PursuitGraph, bits
from .transition import evader_components, update_contamination

__all__ = ["BaselineResult", "baseline_min_pursuers", "baseline_plan"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class BaselineResult:
    """Outcome of :func:`baseline_plan`.

    Attributes
    ----------
    status : str
        ``"cleared"`` (a strategy was found), ``"impossible"`` (the reachable belief space
        was exhausted) or ``"aborted"`` (``max_beliefs`` or ``should_stop`` ended it).
    configs : tuple of Config
        The strategy as configurations p_0 … p_T (empty unless cleared).
    beliefs : int
        Number of belief states generated.
    n_pursuers : int
    """

    status: str
    configs: tuple[Config, ...]
    beliefs: int
    n_pursuers: int


def _ordered_adjacent(graph: PursuitGraph, config: Config) -> list[Config]:
    out = []
    for i, u in enumerate(config):
        for w in bits(graph.adjacency[u]):
            out.append(config[:i] + (w,) + config[i + 1 :])
    return out


def baseline_plan(
    graph: PursuitGraph,
    n: int,
    start: Sequence[int] | None = None,
    *,
    ordered: bool = False,
    max_beliefs: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> BaselineResult:
    """Breadth-first search of the belief space X = P × C for N pursuers (§6.1.3).

    Parameters
    ----------
    graph : PursuitGraph
    n : int
        Number of pursuers N ≥ 1.
    start : sequence of int, optional
        Initial vertices p_I (default: all pursuers on vertex 0).
    ordered : bool
        Search ordered tuples (the dissertation's configuration space) instead of multisets.
    max_beliefs : int, optional
        Abort after generating this many belief states.
    should_stop : callable, optional
        Polled every 4096 expansions; abort when it returns True (e.g. a wall-clock cap
        supplied by a benchmark — this module reads no clock).

    Returns
    -------
    BaselineResult

    Notes
    -----
    Time and memory O(Σ_p 2^{|CC(p)|}) in the worst case — exponential in |V|.
    """
    if n < 1:
        raise PursuitInputError(f"pursuers: need N >= 1, got {n}")
    p0: Config = tuple(start) if start is not None else (0,) * n
    if len(p0) != n or any(not 0 <= v < graph.n for v in p0):
        raise PursuitInputError(f"start: need {n} vertices in 0..{graph.n - 1}, got {p0}")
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

    c0 = graph.full & ~support(p0)
    start_key = (p0, c0)
    parent: dict[tuple[Config, int], tuple[Config, int] | None] = {start_key: None}
    queue = deque([start_key])
    goal = start_key if c0 == 0 else None
    expanded = 0
    while queue and goal is None:
        key = queue.popleft()
        p, c = key
        expanded += 1
        if expanded % 4096 == 0 and should_stop is not None and should_stop():
            return BaselineResult("aborted", (), len(parent), n)
        for q in moves(graph, p):
            c2 = update_contamination(c, cc(q))
            k2 = (q, c2)
            if k2 in parent:
                continue
            parent[k2] = key
            if c2 == 0:
                goal = k2
                break
            queue.append(k2)
        if max_beliefs is not None and len(parent) > max_beliefs:
            return BaselineResult("aborted", (), len(parent), n)
    if goal is None:
        return BaselineResult("impossible", (), len(parent), n)
    path = []
    k: tuple[Config, int] | None = goal
    while k is not None:
        path.append(k[0])
        k = parent[k]
    return BaselineResult("cleared", tuple(reversed(path)), len(parent), n)


def baseline_min_pursuers(
    graph: PursuitGraph,
    start_vertex: int = 0,
    *,
    max_pursuers: int | None = None,
    ordered: bool = False,
    max_beliefs: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> BaselineResult:
    """Smallest N for which :func:`baseline_plan` clears G, trying N = 1, 2, ….

    Returns the first ``"cleared"`` result, or the last result when ``max_pursuers`` is
    reached or a search is aborted. G must be connected (then N does not depend on the
    start: walking while everything is contaminated loses nothing).
    """
    if not graph.is_connected():
        raise PursuitInputError("graph: must be connected for pursuit-evasion")
    top = max_pursuers if max_pursuers is not None else graph.n
    res = BaselineResult("impossible", (), 0, 0)
    for n in range(1, top + 1):
        res = baseline_plan(
            graph, n, (start_vertex,) * n, ordered=ordered, max_beliefs=max_beliefs, should_stop=should_stop
        )
        logger.debug("baseline N=%d: %s after %d beliefs", n, res.status, res.beliefs)
        if res.status != "impossible":
            return res
    return res
