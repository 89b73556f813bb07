"""Independent strategy checker (hand-solved cases)."""

from __future__ import annotations

import networkx as nx

from coordinator.pursuit.checker import check_strategy
from coordinator.pursuit.graph import PursuitGraph
from coordinator.pursuit.strategy import Strategy


def test_path_sweep_is_clear_without_recontamination() -> None:
    g = PursuitGraph.from_networkx(nx.path_graph(4))
    r = check_strategy(g, [(0,), (1,), (2,), (3,)])
    assert r.ok and r.cleared_at == 3 and r.recontaminations == () and r.contaminated == (3, 2, 1, 0)


def test_one_pursuer_on_a_cycle_recontaminates() -> None:
    g = PursuitGraph.from_networkx(nx.cycle_graph(4))
    steps = [(0,), (1,), (2,), (3,), (0,)]
    r = check_strategy(g, steps)
    assert r.valid and not r.cleared and r.cleared_at is None
    assert r.first_recontamination == 1 and r.recontaminations[0][1] == frozenset({0})


def test_two_pursuers_clear_a_cycle() -> None:
    g = PursuitGraph.from_networkx(nx.cycle_graph(5))
    steps = [(0, 0), (0, 1), (0, 2), (4, 2), (4, 3)]
    r = check_strategy(g, steps)
    assert r.ok and r.cleared_at == 4


def test_illegal_steps_are_reported() -> None:
    g = PursuitGraph.from_networkx(nx.path_graph(4))
    assert "no edge" in check_strategy(g, [(0,), (2,)]).error
    assert "2 pursuers moved" in check_strategy(g, [(0, 1), (1, 2)]).error
    assert check_strategy(g, [(0, 1), (1, 2)], one_move_per_step=False).valid
    assert not check_strategy(g, [(0,), (9,)]).valid
    assert not check_strategy(g, []).valid


def test_blocker_cuts_the_edge_when_its_vertex_is_occupied() -> None:
    # thick path (square of P5): lens(i, i+2) lies inside O(i+1), Fig 6.6a
    edges = [(i, i + 1) for i in range(4)] + [(i, i + 2) for i in range(3)]
    g = PursuitGraph.from_edges(5, edges, [(i, i + 2, [i + 1]) for i in range(3)])
    plain = PursuitGraph.from_edges(5, edges)
    steps = [(0,), (1,), (2,), (3,), (4,)]
    assert check_strategy(g, steps).ok
    r = check_strategy(plain, steps)  # without the removal 0 and 2 stay joined
    assert not r.cleared and r.first_recontamination == 1


def test_strategy_json_has_vertices_and_waypoints() -> None:
    g = PursuitGraph.from_edges(3, [(0, 1), (1, 2)], positions=((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)),
                                paths={(0, 1): ((0.0, 0.0), (0.5, 0.2), (1.0, 0.0))})
    s = Strategy.from_configs([(0,), (1,), (2,)])
    doc = s.to_json(g)
    assert doc["vertices"] == [[0, 1, 2]] and doc["steps"] == 2
    assert doc["waypoints_m"][0] == [[0.0, 0.0], [0.5, 0.2], [1.0, 0.0], [2.0, 0.0]]
    assert doc["moves"][0]["path_m"][1] == [0.5, 0.2]
