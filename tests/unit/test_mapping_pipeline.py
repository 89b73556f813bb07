"""One APGVG stage on a geometric swarm (dissertation §4.2.1): robots on a triangular lattice
in a room with a square obstacle, visibility with line of sight, the fence found from the
triangle sides, bearings in random robot frames. The kept robots must form one loop (β0 = β1
= 1) near the true medial axis."""

from __future__ import annotations

import itertools
import math

import gudhi
import networkx as nx
import numpy as np
import pytest
from scipy.spatial import Voronoi
from shapely.geometry import LineString, Point, Polygon

from coordinator.mapping.apgvg import compute_apgvg
from coordinator.mapping.export import apgvg_graph, from_json, to_graphml, to_json

R_V = 1.0
ROOM = Polygon([(0, 0), (7, 0), (7, 6), (0, 6)], [[(2.8, 2.3), (4.2, 2.3), (4.2, 3.7), (2.8, 3.7)]])


def lattice(poly: Polygon, spacing: float, margin: float) -> np.ndarray:
    inner = poly.buffer(-margin)
    xmin, ymin, xmax, ymax = poly.bounds
    pts = []
    for row, y in enumerate(np.arange(ymin + margin, ymax, spacing * math.sqrt(3) / 2)):
        for x in np.arange(xmin + margin + (spacing / 2) * (row % 2), xmax, spacing):
            if inner.covers(Point(x, y)):
                pts.append((x, y))
    return np.array(pts)


def swarm(poly: Polygon, spacing: float = 0.8, seed: int = 0):
    rng = np.random.default_rng(seed)
    pts = lattice(poly, spacing, 0.15)
    pts = pts + rng.normal(0, 0.03, size=pts.shape)
    n = len(pts)
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    for a, b in itertools.combinations(range(n), 2):
        if np.hypot(*(pts[a] - pts[b])) < R_V and poly.covers(LineString([pts[a], pts[b]])):
            graph.add_edge(a, b)
    heading = rng.uniform(-math.pi, math.pi, size=n)
    bearings = {
        a: {
            b: (math.atan2(*(pts[b] - pts[a])[::-1]) - heading[a] + math.pi) % (2 * math.pi) - math.pi
            for b in graph.neighbors(a)
        }
        for a in graph
    }
    return pts, graph, bearings


def fence_edges(pts: np.ndarray, graph: nx.Graph) -> list[tuple[int, int]]:
    """Edges with 2-simplices on at most one side (the UnCov test of Algorithm 3, from truth)."""
    out = []
    for a, b in graph.edges():
        d = pts[b] - pts[a]
        sides = set()
        for c in nx.common_neighbors(graph, a, b):
            e = pts[c] - pts[a]
            sides.add(np.sign(d[0] * e[1] - d[1] * e[0]))
        if len(sides) < 2:
            out.append((a, b))
    return out


def flag_betti(graph: nx.Graph, vertices) -> list[int]:
    sub = graph.subgraph(vertices)
    tree = gudhi.SimplexTree()
    for clique in nx.enumerate_all_cliques(sub):
        if len(clique) > 3:
            break
        tree.insert(list(clique))
    tree.compute_persistence(persistence_dim_max=True)
    return (tree.betti_numbers() + [0, 0])[:2]


def medial_axis_samples(poly: Polygon, step: float = 0.05, clearance: float = 0.2) -> np.ndarray:
    """Voronoi vertices of dense boundary samples, inside and away from the boundary."""
    rings = [poly.exterior, *poly.interiors]
    samples = np.array([ring.interpolate(t).coords[0] for ring in rings for t in np.arange(0, ring.length, step)])
    vor = Voronoi(samples)
    keep = [v for v in vor.vertices if poly.contains(Point(v)) and poly.exterior.distance(Point(v)) > 0
            and poly.boundary.distance(Point(v)) > clearance]
    return np.array(keep)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_room_with_one_obstacle_gives_one_loop_on_the_medial_axis(seed: int) -> None:
    pts, graph, bearings = swarm(ROOM, seed=seed)
    assert nx.is_connected(graph)
    obstacle = fence_edges(pts, graph)
    stage = compute_apgvg(graph, obstacle, bearings)
    assert len(stage.corners) == 4  # the four room corners; the obstacle's corners are convex
    assert len(stage.segments) == 5  # four walls + the obstacle
    kept = set(stage.vertices)
    assert flag_betti(graph, kept) == [1, 1]
    assert len(kept) < graph.number_of_nodes() / 2
    axis = medial_axis_samples(ROOM)
    for v in kept:
        assert np.min(np.hypot(*(axis - pts[v]).T)) <= R_V


def test_export_round_trip_keeps_ids_and_hints() -> None:
    pts, graph, bearings = swarm(ROOM)
    stage = compute_apgvg(graph, fence_edges(pts, graph), bearings)
    positions = {v: (float(pts[v][0]), float(pts[v][1])) for v in stage.vertices}
    g = apgvg_graph(stage.vertices, graph.edges(), role={v: "gvg" for v in stage.vertices}, positions=positions)
    assert set(g.nodes) == set(stage.vertices)
    assert all(graph.has_edge(a, b) for a, b in g.edges())
    data = to_json(g)
    assert to_json(from_json(data)) == data
    text = to_graphml(g)
    parsed = nx.parse_graphml(text, node_type=int)
    assert set(parsed.nodes) == set(g.nodes) and parsed.number_of_edges() == g.number_of_edges()
    assert parsed.nodes[min(g.nodes)]["x"] == positions[min(g.nodes)][0]
