"""Hierarchical strategy synthesis and the minimum number of pursuers (dissertation §6.3.3, Algorithm 10).

For N = 1, 2, …: partition G^N into abstract states (Algorithm 9), plan in the abstract
belief space (§6.3.1); the first N with a plan is the minimum (incrementing beats bisection
because the cost is exponential in N), and its plan is refined into a strategy (§6.3.2).
Because the abstraction is exact (labels up to monodromy, every stored ρ tried), the
minimum equals the belief-space baseline's (:mod:`.baseline`).

Timing is optional and injected (``clock``), so this module reads no clock itself.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> res = synthesize(PursuitGraph.from_networkx(nx.cycle_graph(6)))
>>> res.n_pursuers, res.strategy.n_pursuers
(2, 2)
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .abstraction import Abstraction
from .errors import PursuitInputError
from .graph import PursuitGraph
from .partition import partition_forward_search
from .partition_grouped import partition_grouped
from .planning import AbstractPlan, plan_abstract
from .refinement import refine
from .strategy import Strategy

__all__ = ["Attempt", "SynthesisResult", "plan_with", "synthesize"]

logger = logging.getLogger(__name__)

ENGINES: dict[str, Callable[[PursuitGraph, int], Abstraction]] = {
    "grouped": partition_grouped,
    "forward": partition_forward_search,
}


@dataclass(frozen=True)
class Attempt:
    """Figures of one N: abstraction size, whether a plan exists, times [s] (0 without a clock)."""

    n: int
    solved: bool
    abstract_states: int
    configurations: int
    abstract_beliefs: int
    t_partition: float
    t_planning: float
    t_refinement: float
    monodromy_states: int


@dataclass(frozen=True)
class SynthesisResult:
    """Outcome of :func:`synthesize`: ``n_pursuers`` is None when no tried N clears G."""

    n_pursuers: int | None
    strategy: Strategy | None
    configs: tuple[tuple[int, ...], ...]
    attempts: tuple[Attempt, ...]
    abstraction: Abstraction | None = field(default=None, repr=False)
    plan: AbstractPlan | None = field(default=None, repr=False)


def plan_with(
    graph: PursuitGraph,
    n: int,
    start: Sequence[int],
    *,
    engine: str = "grouped",
    clock: Callable[[], float] | None = None,
    refine_plan: bool = True,
) -> tuple[Attempt, Abstraction, AbstractPlan | None, list[tuple[int, ...]] | None]:
    """Partition, plan and (if a plan exists) refine for a fixed N."""
    tick = clock or (lambda: 0.0)
    if engine not in ENGINES:
        raise PursuitInputError(f"engine: unknown {engine!r}, use one of {sorted(ENGINES)}")
    t0 = tick()
    ab = ENGINES[engine](graph, n)
    t1 = tick()
    plan = plan_abstract(ab, start)
    t2 = tick()
    configs = refine(ab, plan, start) if plan is not None and refine_plan else None
    t3 = tick()
    att = Attempt(
        n,
        plan is not None,
        ab.n_states,
        ab.space.size,
        plan.beliefs if plan is not None else -1,
        t1 - t0,
        t2 - t1,
        t3 - t2,
        len(ab.generators),
    )
    logger.info("N=%d: %d abstract states, solved=%s", n, ab.n_states, att.solved)
    return att, ab, plan, configs


def synthesize(
    graph: PursuitGraph,
    n: int | None = None,
    *,
    start_vertex: int = 0,
    max_pursuers: int | None = None,
    engine: str = "grouped",
    clock: Callable[[], float] | None = None,
) -> SynthesisResult:
    """Algorithm 10: strategy for ``n`` pursuers, or for the smallest N if ``n`` is None.

    Parameters
    ----------
    graph : PursuitGraph
        Connected graph G.
    n : int, optional
        Fixed number of pursuers; None searches N = 1 … ``max_pursuers`` (default |V|).
    start_vertex : int
        All pursuers start on this vertex (p_I).
    engine : {"grouped", "forward"}
        Partition engine (same result; "forward" is Algorithm 9 as written, slower).
    clock : callable, optional
        Time source for the figures (e.g. ``time.perf_counter``).

    Returns
    -------
    SynthesisResult
    """
    if not graph.is_connected():
        raise PursuitInputError("graph: must be connected for pursuit-evasion (one component)")
    if not 0 <= start_vertex < graph.n:
        raise PursuitInputError(f"start: vertex {start_vertex} not in 0..{graph.n - 1}")
    if n is not None and n < 1:
        raise PursuitInputError(f"pursuers: need N >= 1, got {n}")
    tries = [n] if n is not None else range(1, (max_pursuers or graph.n) + 1)
    attempts = []
    for k in tries:
        start = (start_vertex,) * k
        att, ab, plan, configs = plan_with(graph, k, start, engine=engine, clock=clock)
        attempts.append(att)
        if configs is not None:
            strategy = Strategy.from_configs(configs, start)
            return SynthesisResult(k, strategy, tuple(configs), tuple(attempts), ab, plan)
    return SynthesisResult(None, None, (), tuple(attempts))
