"""Navigation-graph weights, cost, utility and greedy assignment (dissertation §5.2.2–5.2.3)."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coordinator.exploration.cost_utility import (
    NavigationIndex,
    frontier_costs,
    frontier_reach,
    greedy_assignment,
    navigation_weight,
    utility,
)
from tests.unit.test_exploration_support import StandInLandmarkComplex

# A hand-built complex: a strip of observations 1..7 (hand-checkable path costs)
OBS = [
    {1: 0.0, 2: 1.0, 3: 2.0, 4: 3.0},  # S0
    {2: 0.0, 3: 1.0, 4: 2.0, 5: 3.0},  # S1: shares 3 with S0 -> w = 1/2
    {4: 0.0, 5: 1.0, 6: 2.0},  # S2: shares 2 with S1 -> w = 1
    {5: 0.0, 6: 1.0, 7: 2.0},  # S3: shares 2 with S2 -> w = 1
    {1: 0.0, 2: 0.5},  # a face of S0: not free
]


def build(use_real: bool = False):
    if use_real:
        lc_mod = pytest.importorskip("coordinator.topology.landmark_complex")
        lc = lc_mod.LandmarkComplex()
    else:
        lc = StandInLandmarkComplex()
    for o in OBS:
        lc.add_observation(o)
    return lc


@pytest.mark.parametrize("use_real", [False, True])
def test_navigation_graph_weights_are_eq_5_1(use_real: bool) -> None:
    lc = build(use_real)
    g = lc.navigation_graph(n_l=2)
    S = [frozenset(o) for o in OBS]
    assert set(g.nodes) == set(S[:4])  # free simplices only
    assert g.edges[S[0], S[1]]["weight"] == pytest.approx(0.5)
    assert g.edges[S[1], S[2]]["weight"] == pytest.approx(1.0)
    assert g.edges[S[2], S[3]]["weight"] == pytest.approx(1.0)
    assert not g.has_edge(S[0], S[2])  # share only landmark 4
    for u, v, w in g.edges(data="weight"):
        assert w == pytest.approx(navigation_weight(u, v))


def test_navigation_weight_needs_two_shared() -> None:
    assert navigation_weight({1, 2, 3, 4}, {1, 2, 3, 4, 5}) == pytest.approx(1 / 3)
    with pytest.raises(ValueError):
        navigation_weight({1, 2}, {2, 3})


def test_costs_and_routes_on_hand_built_complex() -> None:
    g = build().navigation_graph()
    idx = NavigationIndex(g)
    cm = frontier_costs(g, idx, {1, 2}, [(6, 7), (7, 6), (5, 4), (1, 3), (9, 1)])
    # {1,2} is only in S0; <6,7> is only in S3: 0.5 + 1 + 1
    assert cm.costs[(6, 7)] == pytest.approx(2.5)
    assert cm.costs[(7, 6)] == pytest.approx(2.5)
    assert cm.costs[(5, 4)] == pytest.approx(0.5)
    assert cm.costs[(1, 3)] == 0.0 or cm.costs[(1, 3)] == pytest.approx(0.0)
    assert (9, 1) not in cm.costs  # never seen together: unreachable
    assert [sorted(n) for n in cm.path((6, 7))] == [[1, 2, 3, 4], [2, 3, 4, 5], [4, 5, 6], [5, 6, 7]]
    # already seeing both landmarks: zero cost, no route needed
    assert frontier_costs(g, idx, {5, 6, 7}, [(7, 5)]).costs == {(7, 5): 0.0}


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_costs_match_networkx_dijkstra(seed: int) -> None:
    rng = np.random.default_rng(seed)
    lc = StandInLandmarkComplex()
    for _ in range(12):
        ids = rng.choice(15, size=int(rng.integers(2, 6)), replace=False)
        lc.add_observation({int(i): 0.0 for i in ids})
    g = lc.navigation_graph()
    idx = NavigationIndex(g)
    start = next(iter(sorted(g.nodes, key=sorted)))
    pairs = [(a, b) for a, b in itertools.permutations(range(15), 2)][:60]
    cm = frontier_costs(g, idx, start, pairs)
    dist = nx.single_source_dijkstra_path_length(g, start, weight="weight")
    for a, b in pairs:
        if a in start and b in start:
            assert cm.costs[(a, b)] == 0.0
            continue
        truth = [dist[n] for n in g.nodes if a in n and b in n and n in dist]
        if truth:
            assert cm.costs[(a, b)] == pytest.approx(min(truth))
            path = cm.path((a, b))
            assert path[0] == start and {a, b} <= path[-1]
            assert sum(g.edges[u, v]["weight"] for u, v in zip(path, path[1:])) == pytest.approx(min(truth))
        else:
            assert (a, b) not in cm.costs


def test_utility_denominator_is_one_plus_assigned() -> None:
    assert utility(5, 0) == 5.0
    assert utility(5, 1) == 2.5


def test_greedy_assignment_hand_solved() -> None:
    frontiers = [(1, 2), (2, 3), (8, 9)]
    sharing = {(1, 2): 2, (2, 3): 2, (8, 9): 1}
    costs = {"r1": {(1, 2): 0.0, (2, 3): 0.0, (8, 9): 4.0}, "r2": {(1, 2): 0.5, (2, 3): 0.5, (8, 9): 0.25}}
    # beta = 1: r1 takes <1,2> (CU 2, the tie with <2,3> goes to the first column); then
    # <2,3> shares landmark 2: U = 2/2 = 1, CU(r2) = 0.5 < CU(r2, <8,9>) = 1 - 0.25
    got = greedy_assignment(["r1", "r2"], frontiers, costs, sharing, {}, beta=1.0)
    assert got == [("r1", (1, 2), 2.0), ("r2", (8, 9), 0.75)]
    # alone, r2 prefers <1,2> (2 - 0.5) ...
    assert greedy_assignment(["r2"], frontiers, costs, sharing, {}, beta=1.0) == [("r2", (1, 2), 1.5)]
    # ... but a busy robot near landmark 2 halves the utility of <1,2> and <2,3>
    got = greedy_assignment(["r2"], frontiers, costs, sharing, {"r9": (2, 7)}, beta=1.0)
    assert got == [("r2", (8, 9), 0.75)]
    # a frontier already in A is not handed out again; an unreachable robot is not listed
    got = greedy_assignment(["r1", "r3"], frontiers, costs, sharing, {"r2": (8, 9)}, beta=0.0)
    assert [(r, f) for r, f, _ in got] == [("r1", (1, 2))]
    with pytest.raises(ValueError):
        greedy_assignment(["r1"], frontiers, costs, sharing, {}, beta=-1.0)


def random_table(rng: np.random.Generator, n_landmarks: int):
    """Random robots, frontiers over ``n_landmarks`` IDs, sharing counts and (partial) costs."""
    robots = list(range(int(rng.integers(1, 5))))
    frontiers = sorted({(int(a), int(b)) for a, b in rng.integers(0, n_landmarks, (8, 2)) if a != b})
    sharing = {f: int(rng.integers(1, 6)) for f in frontiers}
    costs = {r: {f: float(rng.uniform(0, 3)) for f in frontiers if rng.random() < 0.8} for r in robots}
    return robots, frontiers, sharing, costs


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000))
def test_greedy_first_pick_is_global_max_and_assignment_is_injective(seed: int) -> None:
    robots, frontiers, sharing, costs = random_table(np.random.default_rng(seed), 6)
    if not frontiers:
        return
    got = greedy_assignment(robots, frontiers, costs, sharing, {}, beta=0.7)
    assert len({r for r, _, _ in got}) == len(got) and len({f for _, f, _ in got}) == len(got)
    all_cu = [sharing[f] - 0.7 * c for r in robots for f, c in costs[r].items()]
    if all_cu:
        assert got and got[0][2] == pytest.approx(max(all_cu))
    # every chosen CU is recomputable from the table at the time it was picked
    near = {f: 0 for f in frontiers}
    for r, f, cu in got:
        assert cu == pytest.approx(sharing[f] / (1 + near[f]) - 0.7 * costs[r][f])
        for g in frontiers:
            if set(g) & set(f):
                near[g] += 1


def test_frontier_reach_is_the_closed_star_of_the_pair() -> None:
    # free simplices {1,2,3}, {2,3,4}, {4,5,6}: landmark 1 is co-observed with 2, 3; 4 with 2, 3, 5, 6
    g = nx.Graph()
    a, b, c = frozenset({1, 2, 3}), frozenset({2, 3, 4}), frozenset({4, 5, 6})
    g.add_edge(a, b, weight=1.0)
    g.add_node(c)
    index = NavigationIndex(g)
    assert frontier_reach((1, 4), index) == frozenset({1, 2, 3, 4, 5, 6})
    assert frontier_reach((1, 7), index) == frozenset({1, 2, 3, 7})  # 7 not in the graph yet
    assert frontier_reach((8, 9), index) == frozenset({8, 9})


def test_greedy_assignment_with_reach_hand_solved() -> None:
    frontiers = [(1, 2), (3, 4), (8, 9)]
    sharing = {(1, 2): 2, (3, 4): 2, (8, 9): 1}
    costs = {"r2": {(1, 2): 0.6, (3, 4): 0.5, (8, 9): 0.25}}
    busy = {"r9": (5, 6)}
    # the text's rule: <5,6> shares no landmark with the others, so r2 takes <3,4> (2 - 0.5)
    got = greedy_assignment(["r2"], frontiers, costs, sharing, busy, beta=1.0)
    assert got == [("r2", (3, 4), 1.5)]
    # with the reach of <5,6> holding 3: U(<3,4>) = 2/2, CU 0.5 < CU(<1,2>) = 2 - 0.6
    reach = {(5, 6): frozenset({3, 5, 6})}
    got = greedy_assignment(["r2"], frontiers, costs, sharing, busy, beta=1.0, reach=reach)
    assert got == [("r2", (1, 2), pytest.approx(1.4))]
    # and when it holds 1 too, the isolated <8,9> wins: 1 - 0.25 > 2/2 - 0.5 > 2/2 - 0.6
    reach[(5, 6)] = frozenset({1, 3, 5, 6})
    got = greedy_assignment(["r2"], frontiers, costs, sharing, busy, beta=1.0, reach=reach)
    assert got == [("r2", (8, 9), 0.75)]


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000))
def test_greedy_with_reach_recomputes_from_the_reach_table(seed: int) -> None:
    rng = np.random.default_rng(seed)
    robots, frontiers, sharing, costs = random_table(rng, 8)
    if not frontiers:
        return
    reach = {f: frozenset(set(f) | {int(x) for x in rng.integers(0, 8, 3)}) for f in frontiers}
    got = greedy_assignment(robots, frontiers, costs, sharing, {}, beta=0.7, reach=reach)
    near = {f: 0 for f in frontiers}
    for r, f, cu in got:
        assert cu == pytest.approx(sharing[f] / (1 + near[f]) - 0.7 * costs[r][f])
        for g in frontiers:
            if set(g) & reach[f]:
                near[g] += 1
