"""Properties of the pursuit–evasion framework (dissertation §6.2–6.3) under random graphs."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coordinator.pursuit.checker import check_strategy
from coordinator.pursuit.configuration import moved_vertex
from coordinator.pursuit.graph import PursuitGraph
from coordinator.pursuit.partition_grouped import partition_grouped
from coordinator.pursuit.planning import plan_abstract
from coordinator.pursuit.refinement import refine
from coordinator.pursuit.strategy import Strategy
from coordinator.pursuit.synthesis import synthesize


@st.composite
def connected_graphs(draw: st.DrawFn, max_n: int = 8) -> PursuitGraph:
    n = draw(st.integers(2, max_n))
    order = draw(st.permutations(range(n)))
    edges = {tuple(sorted((order[i], order[i + 1]))) for i in range(n - 1)}  # spanning path
    pairs = [(u, v) for u in range(n) for v in range(u + 1, n)]
    extra = draw(st.lists(st.sampled_from(pairs), max_size=2 * n)) if pairs else []
    edges |= set(extra)
    blockers = []
    if draw(st.booleans()):
        for u, v in sorted(edges)[: draw(st.integers(0, 3))]:
            common = [w for w in range(n) if w not in (u, v)]
            if common:
                blockers.append((u, v, draw(st.lists(st.sampled_from(common), min_size=1, max_size=2, unique=True))))
    return PursuitGraph.from_edges(n, sorted(edges), blockers)


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(connected_graphs(), st.integers(1, 3), st.data())
def test_refinement_moves_one_pursuer_along_one_edge(graph: PursuitGraph, n: int, data: st.DataObject) -> None:
    start = tuple(data.draw(st.lists(st.integers(0, graph.n - 1), min_size=n, max_size=n)))
    ab = partition_grouped(graph, n)
    plan = plan_abstract(ab, start)
    if plan is None:
        return
    configs = refine(ab, plan, start)
    assert configs[0] == tuple(sorted(start))
    for a, b in zip(configs, configs[1:]):
        mv = moved_vertex(a, b)
        assert mv is not None, (a, b)
        assert (graph.adjacency[mv[0]] >> mv[1]) & 1
    assert check_strategy(graph, Strategy.from_configs(configs, start).steps).ok


@SETTINGS
@given(connected_graphs(max_n=7), st.data())
def test_relabelling_keeps_minimum_pursuers(graph: PursuitGraph, data: st.DataObject) -> None:
    perm = data.draw(st.permutations(range(graph.n)))
    a = synthesize(graph, max_pursuers=4)
    b = synthesize(graph.relabelled(list(perm)), max_pursuers=4, start_vertex=perm[0])
    assert a.n_pursuers == b.n_pursuers
    assert sorted(partition_grouped(graph, 2).k.tolist()) == sorted(partition_grouped(graph.relabelled(list(perm)), 2).k.tolist())


@SETTINGS
@given(connected_graphs(max_n=7))
def test_min_pursuers_independent_of_start(graph: PursuitGraph) -> None:
    got = {synthesize(graph, max_pursuers=4, start_vertex=v).n_pursuers for v in range(graph.n)}
    assert len(got) == 1
