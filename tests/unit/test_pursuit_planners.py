"""Exactness: the abstraction framework (Algorithms 9–10) against the §6.1.3 baseline.

Independent truth: the brute-force belief-space search is exhaustive, so its minimum N is
the true minimum for the shared action/observation model; every returned strategy is replayed
by the independent checker.
"""

from __future__ import annotations

import random

import networkx as nx
import numpy as np
import pytest

from coordinator.pursuit.baseline import baseline_min_pursuers, baseline_plan
from coordinator.pursuit.checker import check_strategy
from coordinator.pursuit.graph import PursuitGraph
from coordinator.pursuit.partition import forward_search, partition_forward_search
from coordinator.pursuit.partition_grouped import partition_grouped
from coordinator.pursuit.planning import plan_abstract
from coordinator.pursuit.refinement import refine
from coordinator.pursuit.strategy import Strategy
from coordinator.pursuit.synthesis import synthesize


def _random_graphs(count: int, seed: int) -> list[tuple[str, PursuitGraph]]:
    rng = random.Random(seed)
    out = []
    while len(out) < count:
        n = rng.randint(4, 9)
        g = nx.gnp_random_graph(n, rng.uniform(0.2, 0.55), seed=rng.randrange(10**6))
        if not nx.is_connected(g):
            continue
        bl = []
        if len(out) % 3 == 2:  # some with §6.2.1 blockers among common neighbours
            for u, v in rng.sample(list(g.edges), min(3, g.number_of_edges())):
                pool = [w for w in g if w not in (u, v) and g.has_edge(u, w) and g.has_edge(v, w)]
                if pool:
                    bl.append((u, v, rng.sample(pool, min(len(pool), rng.randint(1, 2)))))
        out.append((f"gnp{len(out)}", PursuitGraph.from_networkx(g, bl)))
    return out


FAMILIES = [
    ("path6", nx.path_graph(6)),
    ("cycle3", nx.cycle_graph(3)),
    ("cycle4", nx.cycle_graph(4)),
    ("cycle7", nx.cycle_graph(7)),
    ("star5", nx.star_graph(5)),
    ("spider3x2", nx.Graph([(0, 1), (1, 2), (0, 3), (3, 4), (0, 5), (5, 6)])),
    ("grid2x3", nx.grid_2d_graph(2, 3)),
    ("grid3x3", nx.grid_2d_graph(3, 3)),
    ("ladder4", nx.ladder_graph(4)),
    ("complete5", nx.complete_graph(5)),
]
CASES = [(name, PursuitGraph.from_networkx(g)) for name, g in FAMILIES] + _random_graphs(52, 2024)


def _ok(graph: PursuitGraph, configs, n: int) -> bool:
    return check_strategy(graph, Strategy.from_configs(configs, tuple(configs[0])).steps).ok


@pytest.mark.parametrize("name,graph", CASES, ids=[c[0] for c in CASES])
def test_minimum_pursuers_equals_baseline(name: str, graph: PursuitGraph) -> None:
    res = synthesize(graph, max_pursuers=5)
    base = baseline_min_pursuers(graph, max_pursuers=5)
    assert base.status in ("cleared", "impossible"), name
    assert res.n_pursuers == (base.n_pursuers if base.status == "cleared" else None), name
    if res.n_pursuers is None:
        return
    assert _ok(graph, list(res.configs), res.n_pursuers)
    assert _ok(graph, list(base.configs), base.n_pursuers)
    if res.n_pursuers > 1:  # one fewer is impossible for both
        assert plan_abstract(partition_grouped(graph, res.n_pursuers - 1), (0,) * (res.n_pursuers - 1)) is None


@pytest.mark.parametrize("n", [2, 3, 5, 9])
def test_path_needs_one_pursuer(n: int) -> None:
    assert synthesize(PursuitGraph.from_networkx(nx.path_graph(n)), start_vertex=n // 2).n_pursuers == 1


@pytest.mark.parametrize("n", [4, 5, 8, 12])
def test_cycle_needs_two_pursuers(n: int) -> None:
    g = PursuitGraph.from_networkx(nx.cycle_graph(n))
    res = synthesize(g)
    assert res.n_pursuers == 2
    assert baseline_plan(g, 1).status == "impossible"
    # §6.4.2: two pursuers on one loop give two abstract states (together/adjacent, apart);
    # on C4 "apart" means opposite corners, with no bijective move between the two pairs
    assert partition_grouped(g, 2).n_states == (2 if n > 4 else 3)


def test_two_pursuers_on_a_cycle_have_monodromy() -> None:
    """Half-way round the cycle the two arcs swap: the labels are only defined up to Z2."""
    ab = partition_grouped(PursuitGraph.from_networkx(nx.cycle_graph(6)), 2)
    apart = [s for s in range(ab.n_states) if ab.k[s] == 2]
    assert len(apart) == 1 and ab.generators[apart[0]] == [(1, 0)]


@pytest.mark.parametrize("name,graph", CASES[:10] + CASES[10:40:3], ids=[c[0] for c in CASES[:10] + CASES[10:40:3]])
def test_grouped_partition_equals_algorithm_9(name: str, graph: PursuitGraph) -> None:
    for n in (1, 2, 3):
        fast = partition_grouped(graph, n)
        slow = partition_forward_search(graph, n)
        literal = forward_search(graph, n)
        lit = np.array([literal.gamma[fast.space.unrank(r)] for r in range(fast.space.size)])
        for other in (slow.gamma, lit):
            pairs = set(zip(fast.gamma.tolist(), other.tolist()))
            assert len(pairs) == fast.n_states == len({b for _, b in pairs})
        assert np.array_equal(fast.k[fast.gamma], slow.k[slow.gamma])
        assert bool(fast.generators) == bool(slow.generators)


def test_refined_strategies_pass_checker_for_fixed_n() -> None:
    for name, graph in CASES[10:30]:
        for n in (2, 3):
            ab = partition_grouped(graph, n)
            plan = plan_abstract(ab, (0,) * n)
            base = baseline_plan(graph, n)
            assert (plan is not None) == (base.status == "cleared"), name
            if plan is not None:
                assert _ok(graph, refine(ab, plan, (0,) * n), n)


def test_ordered_tuples_give_same_answer_more_states() -> None:
    g = PursuitGraph.from_networkx(nx.ladder_graph(3))
    assert baseline_plan(g, 2, ordered=True).status == baseline_plan(g, 2).status
    fo, fm = forward_search(g, 2, ordered=True), forward_search(g, 2)
    assert fo.n_configs == g.n**2 and fm.n_configs == g.n * (g.n + 1) // 2
    assert fo.n_states >= fm.n_states


def test_baseline_limits() -> None:
    g = PursuitGraph.from_networkx(nx.grid_2d_graph(3, 3))
    assert baseline_plan(g, 2, max_beliefs=10).status == "aborted"
    assert baseline_plan(g, 2, should_stop=lambda: True).status in ("aborted", "cleared", "impossible")


def test_refiner_neighbour_ranks() -> None:
    from coordinator.pursuit.configuration import adjacent
    from coordinator.pursuit.refinement import _Refiner

    g = PursuitGraph.from_networkx(nx.petersen_graph())
    ab = partition_grouped(g, 3)
    rf = _Refiner(ab)
    for r in range(0, ab.space.size, 7):
        cfg = ab.space.unrank(r)
        got = rf.moves(cfg)
        assert sorted(q for q, _ in got) == sorted(adjacent(g, cfg))
        assert all(ab.space.rank(q) == rq for q, rq in got)
