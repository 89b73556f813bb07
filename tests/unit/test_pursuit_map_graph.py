"""Graph from a known map (dissertation §6.1.1) on small shapely polygons."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

from coordinator.pursuit.baseline import baseline_min_pursuers
from coordinator.pursuit.errors import PursuitInputError
from coordinator.pursuit.map_graph import CONTAIN_TOL, footprint, graph_from_map
from coordinator.pursuit.synthesis import synthesize

R = 1.0
ROOM_WITH_PILLAR = box(0, 0, 5, 4).difference(box(1.8, 1.4, 3.2, 2.6))
L_CORRIDOR = box(0, 0, 6, 1).union(box(5, 0, 6, 5))


def _sees(poly: Polygon, a: tuple[float, float], b: tuple[float, float]) -> bool:
    return math.dist(a, b) <= R * (1 + 1e-6) and poly.buffer(1e-7).covers(LineString([a, b]))


@pytest.fixture(scope="module")
def room():
    return graph_from_map(ROOM_WITH_PILLAR, R)


@pytest.fixture(scope="module")
def corridor():
    return graph_from_map(L_CORRIDOR, R)


@pytest.mark.parametrize("which", ["room", "corridor"])
def test_every_free_point_is_seen_by_a_sample(which: str, request) -> None:
    mg = request.getfixturevalue(which)
    poly = mg.polygon
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = poly.bounds
    pts = rng.uniform([xmin, ymin], [xmax, ymax], size=(600, 2))
    pts = pts[shapely.contains_xy(poly.buffer(-0.02), pts[:, 0], pts[:, 1])]
    pos = mg.graph.positions
    for z in map(tuple, pts):
        assert any(_sees(poly, p, z) for p in pos if math.dist(p, z) <= R), z


def test_room_with_pillar_has_a_loop(room) -> None:
    g = room.graph
    assert g.is_connected()
    assert len(nx.cycle_basis(g.to_networkx())) >= 1
    res = synthesize(g)
    assert res.n_pursuers >= 2  # one pursuer never clears a loop
    assert baseline_min_pursuers(g, max_pursuers=res.n_pursuers).n_pursuers == res.n_pursuers


def test_straight_corridor_is_a_path_cleared_by_one() -> None:
    mg = graph_from_map(box(0, 0, 8, 1), R)
    assert nx.is_isomorphic(mg.graph.to_networkx(), nx.path_graph(mg.graph.n))
    assert synthesize(mg.graph).n_pursuers == 1


def test_l_corridor_agrees_with_baseline(corridor) -> None:
    res = synthesize(corridor.graph)
    assert baseline_min_pursuers(corridor.graph, max_pursuers=3).n_pursuers == res.n_pursuers


@pytest.mark.parametrize("which", ["room", "corridor"])
def test_edges_are_footprint_intersections(which: str, request) -> None:
    mg = request.getfixturevalue(which)
    fps = mg.footprints
    edges = set(mg.graph.edges())
    for i in range(mg.graph.n):
        for j in range(i + 1, mg.graph.n):
            inter = fps[i].intersection(fps[j]).area
            assert ((i, j) in edges) == (inter > 1e-4 * R * R)


@pytest.mark.parametrize("which", ["room", "corridor"])
def test_blockers_are_contained_intersections(which: str, request) -> None:
    mg = request.getfixturevalue(which)
    fps = mg.footprints
    tol = CONTAIN_TOL * R
    for u, v, m in mg.graph.blockers:
        inter = fps[u].intersection(fps[v])
        cover = shapely.union_all([fps[w].buffer(tol) for w in range(mg.graph.n) if (m >> w) & 1])
        assert inter.difference(cover).area <= 1e-4 * inter.area + 1e-12


def test_verified_paths_keep_the_intersection_in_view(room) -> None:
    mg, poly = room, room.polygon
    checked = 0
    for (u, v), path in mg.graph.paths.items():
        inter = mg.footprints[u].intersection(mg.footprints[v])
        zs = [inter.representative_point().coords[0]] + list(inter.exterior.coords)[::4]
        along = [LineString(path).interpolate(t, normalized=True).coords[0] for t in np.linspace(0, 1, 7)]
        if all(_sees(poly, w, z) for w in along for z in zs):
            checked += 1
    assert checked >= len(mg.graph.paths) - mg.info.unverified_paths


def test_footprint_respects_walls() -> None:
    poly = box(0, 0, 4, 1).union(box(0, 2, 4, 3)).union(box(3.5, 0, 4, 3))  # U with a wall
    walls = np.vstack([np.hstack([np.asarray(r.coords)[:-1], np.roll(np.asarray(r.coords)[:-1], -1, axis=0)]) for r in (poly.exterior, *poly.interiors)])
    fp = footprint((1.0, 0.5), 1.5, walls)
    assert not fp.contains(Point(1.0, 2.5))  # behind the wall
    assert fp.contains(Point(2.0, 0.5))


def test_bad_maps_raise() -> None:
    with pytest.raises(PursuitInputError):
        graph_from_map(ROOM_WITH_PILLAR, 0.0)
    with pytest.raises(PursuitInputError):
        graph_from_map(Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]), 1.0)
