"""PE graph, CC function with §6.2.1 blockers, ρ / bijection, configuration space, loaders."""

from __future__ import annotations

import itertools
import json
import random

import networkx as nx
import pytest

from coordinator.pursuit.configuration import ConfigurationSpace, adjacent, moved_vertex
from coordinator.pursuit.errors import PursuitInputError
from coordinator.pursuit.graph import PursuitGraph, bits
from coordinator.pursuit.landmark import graph_from_landmark_complex
from coordinator.pursuit.loaders import graph_from_json, load_graph
from coordinator.pursuit.transition import (
    evader_components,
    match_components,
    transition_relation,
    update_contamination,
)


def oracle_components(graph: PursuitGraph, occupied: set[int]) -> set[frozenset[int]]:
    """Components straight from the definition, on networkx with the raw blockers."""
    h = nx.Graph()
    h.add_nodes_from(v for v in range(graph.n) if v not in occupied)
    for u, v in graph.edges():
        if u in occupied or v in occupied:
            continue
        if any(a == u and b == v and set(bits(m)) <= occupied for a, b, m in graph.blockers):
            continue
        h.add_edge(u, v)
    return {frozenset(c) for c in nx.connected_components(h)}


def random_graph(rng: random.Random, n: int, local_blockers: bool) -> PursuitGraph:
    while True:
        g = nx.gnp_random_graph(n, rng.uniform(0.25, 0.6), seed=rng.randrange(10**6))
        if nx.is_connected(g):
            break
    bl = []
    for u, v in rng.sample(list(g.edges), min(5, g.number_of_edges())):
        pool = [w for w in g if w not in (u, v) and (not local_blockers or (g.has_edge(u, w) and g.has_edge(v, w)))]
        if pool:
            bl.append((u, v, rng.sample(pool, min(len(pool), rng.randint(1, 2)))))
    return PursuitGraph.from_networkx(g, bl)


@pytest.mark.parametrize("local", [False, True])
def test_evader_components_match_definition(local: bool) -> None:
    """CC(p) (with the blocked-edge reduction) equals the definition on every occupied set."""
    rng = random.Random(7 if local else 8)
    for _ in range(25):
        g = random_graph(rng, rng.randint(4, 9), local)
        for k in range(0, 4):
            for occ in itertools.combinations(range(g.n), k):
                mask = sum(1 << v for v in occ)
                got = {frozenset(bits(c)) for c in evader_components(g, mask)}
                assert got == oracle_components(g, set(occ))


def test_reduction_drops_redundant_blocked_edge() -> None:
    # triangle u=0, w=1, v=2 with lens(0,2) inside O(1): the blocked edge never matters
    g = PursuitGraph.from_edges(3, [(0, 1), (1, 2), (0, 2)], [(0, 2, [1])])
    assert g.live_blockers == ()
    assert not (g.evader_adjacency[0] >> 2) & 1
    assert (g.adjacency[0] >> 2) & 1  # pursuers still move along it


def test_components_sorted_by_lowest_vertex() -> None:
    g = PursuitGraph.from_networkx(nx.path_graph(7))
    comps = evader_components(g, (1 << 2) | (1 << 4))
    assert [bits(c) for c in comps] == [[0, 1], [3], [5, 6]]


def test_transition_relation_and_bijection() -> None:
    g = PursuitGraph.from_networkx(nx.cycle_graph(6))
    a = evader_components(g, 0b001001)  # pursuers on 0, 3: arcs {1,2}, {4,5}
    b = evader_components(g, 0b010001)  # 0, 4: arcs {1,2,3}, {5}
    c = evader_components(g, 0b000011)  # 0, 1: one arc
    assert transition_relation(a, b) == ((0, 0), (1, 1))
    assert match_components(a, b) == (0, 1)
    assert transition_relation(a, c) == ((0, 0), (1, 0))
    assert match_components(a, c) is None
    assert update_contamination(a[1], c) == c[0]


def test_match_components_is_bijection_of_relation() -> None:
    rng = random.Random(3)
    for _ in range(200):
        n = rng.randint(3, 9)
        g = random_graph(rng, n, True)
        p = rng.sample(range(n), rng.randint(1, 3))
        q = list(p)
        i = rng.randrange(len(q))
        nb = bits(g.adjacency[q[i]])
        q[i] = rng.choice(nb)
        cp = evader_components(g, sum(1 << v for v in p))
        cq = evader_components(g, sum(1 << v for v in q))
        rel = transition_relation(cp, cq)
        left = [sum(1 for a, _ in rel if a == i) for i in range(len(cp))]
        right = [sum(1 for _, b in rel if b == j) for j in range(len(cq))]
        bij = len(cp) == len(cq) and all(x == 1 for x in left + right)
        sigma = match_components(cp, cq)
        assert (sigma is not None) == bij
        if sigma is not None:
            assert set(rel) == {(i, sigma[i]) for i in range(len(cp))}


@pytest.mark.parametrize("nv,n", [(1, 1), (5, 1), (5, 3), (7, 4), (3, 5)])
def test_configuration_space_ranks_are_a_bijection(nv: int, n: int) -> None:
    space = ConfigurationSpace(nv, n)
    configs = list(itertools.combinations_with_replacement(range(nv), n))
    assert space.size == len(configs)
    assert sorted(space.rank(c) for c in configs) == list(range(space.size))
    assert all(space.unrank(space.rank(c)) == c for c in configs)


def test_adjacent_moves_one_pursuer_along_an_edge() -> None:
    g = PursuitGraph.from_networkx(nx.petersen_graph())
    for cfg in [(0, 0, 3), (1, 5, 9), (2, 2, 2)]:
        nxt = adjacent(g, cfg)
        assert len(nxt) == len(set(nxt))
        expected = set()
        for i in range(3):
            for w in bits(g.adjacency[cfg[i]]):
                expected.add(tuple(sorted(cfg[:i] + (w,) + cfg[i + 1 :])))
        assert set(nxt) == expected
        for q in nxt:
            u, w = moved_vertex(cfg, q)
            assert (g.adjacency[u] >> w) & 1


def test_graph_validation_errors() -> None:
    with pytest.raises(PursuitInputError):
        PursuitGraph((0b10, 0b00))  # asymmetric
    with pytest.raises(PursuitInputError):
        PursuitGraph.from_edges(2, [(0, 0)])
    with pytest.raises(PursuitInputError):
        PursuitGraph.from_edges(3, [(0, 1)], [(0, 2, [1])])  # blocker on a non-edge


def test_relabelled_preserves_structure() -> None:
    g = PursuitGraph.from_networkx(nx.cycle_graph(5), [(0, 1, [2])])
    perm = [3, 0, 4, 1, 2]
    h = g.relabelled(perm)
    assert sorted(tuple(sorted((perm[u], perm[v]))) for u, v in g.edges()) == list(h.edges())
    assert h.blockers == ((0, 3, 1 << 4),)


def test_json_loader_and_errors(tmp_path) -> None:
    doc = {"edges": [["a", "b"], ["b", "c"]], "positions": {"a": [0, 0], "b": [1, 0], "c": [2, 0]}, "blockers": [["a", "b", ["c"]]]}
    g = graph_from_json(doc)
    assert g.n == 3 and g.positions == ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)) and len(g.blockers) == 1
    assert graph_from_json([[0, 1], [1, 2]]).edges() == ((0, 1), (1, 2))
    for bad in ({"edges": [[1]]}, {"edges": "x"}, {"edges": [[1, 1]]}, {"edges": [[0, 1]], "blockers": [[0, 1, [7]]]}):
        with pytest.raises(PursuitInputError):
            graph_from_json(bad)
    p = tmp_path / "g.json"
    p.write_text("{not json")
    with pytest.raises(PursuitInputError, match="g.json"):
        load_graph(p)
    with pytest.raises(PursuitInputError, match="does not exist"):
        load_graph(tmp_path / "missing.graphml")


def test_graphml_and_edgelist(tmp_path) -> None:
    g = nx.grid_2d_graph(2, 3)
    g = nx.convert_node_labels_to_integers(g)
    for v in g:
        g.nodes[v]["x"] = float(v)
        g.nodes[v]["y"] = 0.0
    nx.write_graphml(g, tmp_path / "g.graphml")
    pg = load_graph(tmp_path / "g.graphml")
    assert pg.n == 6 and len(pg.edges()) == 7 and pg.positions is not None
    nx.write_edgelist(g, tmp_path / "g.edgelist", data=False)
    assert len(load_graph(tmp_path / "g.edgelist").edges()) == 7


def test_landmark_complex_navigation_graph() -> None:
    from coordinator.topology.landmark_complex import LandmarkComplex

    lc = LandmarkComplex()
    for obs in ({1: 0.0, 2: 0.5, 3: 1.0}, {2: 0.0, 3: 0.5, 4: 1.0}, {3: 0.1, 4: 0.2, 5: 0.3}, {5: 0.0, 6: 0.1}):
        lc.add_observation(obs)
    g = graph_from_landmark_complex(lc)
    nav = lc.navigation_graph()
    assert g.n == nav.number_of_nodes() and len(g.edges()) == nav.number_of_edges()
    assert set(g.labels) == {tuple(sorted(s)) for s in nav.nodes}
    doc = json.loads(lc.to_json())
    assert graph_from_json(doc).n == g.n
