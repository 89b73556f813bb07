"""A free robot is held for a loop only when the map would keep it (the mapping mission's
``hold_rule = "map"``, :func:`coordinator.mapping.retract.map_needs`), checked against
gudhi's Betti numbers of the map's clique complex."""

from __future__ import annotations

import itertools

import gudhi
import networkx as nx
import numpy as np
import pytest

from coordinator.mapping.mission import MappingMission
from coordinator.mapping.retract import map_needs


def _betti(graph: nx.Graph, members: set[int]) -> tuple[int, int]:
    """β0, β1 of the clique complex of ``graph`` on ``members`` (gudhi)."""
    st = gudhi.SimplexTree()
    for v in members:
        st.insert([v])
    sub = graph.subgraph(members)
    for clique in nx.enumerate_all_cliques(sub):
        if len(clique) > 3:
            break
        st.insert(sorted(clique))
    st.compute_persistence(persistence_dim_max=True)
    b = st.betti_numbers() + [0, 0]
    return b[0], b[1]


def test_a_robot_that_closes_the_map_loop_is_needed_and_a_dead_end_is_not() -> None:
    ring = nx.cycle_graph(6)  # the map is the chain 0-1-2-3-4; robot 5 closes the ring
    assert map_needs(ring, {0, 1, 2, 3, 4}, 5)
    assert not map_needs(ring, {0, 1, 2}, 5)  # only 0 is on the map next to it: a dead end
    fan = nx.Graph([(0, 1), (1, 2), (0, 9), (1, 9), (2, 9)])
    assert not map_needs(fan, {0, 1, 2}, 9)  # two triangles on the chain: a collapse


def test_a_robot_the_map_does_not_need_leaves_its_betti_numbers_as_they_are() -> None:
    checked = needed = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        xy = rng.uniform(0.0, 3.0, size=(22, 2))
        graph = nx.Graph()
        graph.add_nodes_from(range(len(xy)))
        graph.add_edges_from((a, b) for a, b in itertools.combinations(range(len(xy)), 2)
                             if np.hypot(*(xy[a] - xy[b])) < 1.0)
        members = {int(v) for v in rng.choice(len(xy), size=14, replace=False)}
        for v in sorted(set(graph) - members):
            if sum(1 for u in graph.neighbors(v) if u in members) < 2:
                assert not map_needs(graph, members, v)  # a dead end or alone: pruned anyway
            elif not map_needs(graph, members, v):
                checked += 1
                assert _betti(graph, members) == _betti(graph, members | {v}), (seed, v)
            else:
                needed += 1
    assert checked >= 20 and needed >= 20  # both verdicts occur often enough to mean something


def test_the_mission_reads_the_rule_and_names_a_bad_one() -> None:
    cfg = {"sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission({**cfg, "mission": {"hold_rule": "map"}}, [0, 1], np.random.default_rng(0))
    assert m.hold_rule == "map" and m.summary()["unheld"] == 0
    with pytest.raises(ValueError, match="mission.hold_rule"):
        MappingMission({**cfg, "mission": {"hold_rule": "all"}}, [0, 1], np.random.default_rng(0))
