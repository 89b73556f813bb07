"""The coordinator's medial-axis estimate from a placement history
(coordinator.mapping.axis_estimate) against the world's ground-truth medial axis."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from shapely.geometry import LineString, Point

from coordinator.mapping.axis_estimate import covered_mask, estimate_axis
from coordinator.mapping.free_loops import graph_triangles
from swarm_maps.catalogue import CATALOGUE
from world_server.truth.medial_axis import medial_axis


def _history(name: str, spacing: float = 0.85, wall_gap: float = 0.35, r_v: float = 1.0):
    """A hex lattice of places over the map's free space, kept ``wall_gap`` off the walls
    (robots stop short of what blocks them), linked within r_v by line of sight."""
    world_map = CATALOGUE[name][0]()
    poly = world_map.polygon
    x0, y0, x1, y1 = poly.bounds
    pts = []
    for row, y in enumerate(np.arange(y0 + wall_gap, y1, spacing * math.sqrt(3) / 2)):
        for x in np.arange(x0 + wall_gap + (row % 2) * spacing / 2, x1, spacing):
            p = Point(x, y)
            if poly.contains(p) and poly.boundary.distance(p) >= wall_gap:
                pts.append((float(x), float(y)))
    graph = nx.Graph()
    graph.add_nodes_from(range(len(pts)))
    for a, b in itertools.combinations(range(len(pts)), 2):
        if math.dist(pts[a], pts[b]) < r_v and poly.covers(LineString([pts[a], pts[b]])):
            graph.add_edge(a, b)
    return world_map, np.array(pts), graph


def _similarity(xy: np.ndarray, scale: float = 1.7, angle: float = 0.6, shift=(3.0, -2.0)) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return scale * xy @ np.array([[c, s], [-s, c]]) + np.array(shift)


@pytest.mark.parametrize("name", ["simple-entrance", "structured"])
def test_estimate_follows_the_true_medial_axis(name: str) -> None:
    world_map, pts, graph = _history(name)
    # the layout is known only up to a similarity: estimate in a scaled, turned frame
    lay = _similarity(pts)
    est = estimate_axis({k: tuple(lay[k]) for k in graph}, graph.edges(), graph_triangles(graph))
    back = _similarity(est.points - np.array((3.0, -2.0)), scale=1 / 1.7, angle=-0.6, shift=(0.0, 0.0))
    truth = medial_axis(world_map)
    d = truth.distance(back)
    assert np.median(d) < 0.2 and np.percentile(d, 90) < 0.5, (np.median(d), np.percentile(d, 90))
    # and it covers the axis where the free space is wide (the truth's corner tips, where
    # the clearance runs to 0, are left out of the estimate by its min_clearance)
    from scipy.spatial import cKDTree

    near, _ = cKDTree(back).query(truth.points[truth.radius > 1.0])
    assert np.mean(near < 0.5) > 0.95
    # the places' estimated distance to the axis (links of ~0.85 m) against the true one:
    # every place truly beyond r_v = 1 m is estimated beyond 0.8 links, and every place
    # estimated within 0.5 links is truly within r_v
    est_links = est.distance(lay)
    true_d = truth.distance(pts)
    assert np.all(est_links[true_d > 1.0] > 0.8)
    assert np.all(true_d[est_links < 0.5] < 1.0)


def test_covered_mask_is_the_union_of_triangles() -> None:
    tri = np.array([[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]], [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]])
    mask = covered_mask(tri, np.array([-1.0, -1.0]), (40, 40), 0.1)
    assert abs(mask.sum() * 0.01 - 4.0) < 0.25  # the 2 m square
    assert not mask[:10].any() and not mask[:, :10].any()


def test_no_triangles_no_axis() -> None:
    est = estimate_axis({0: (0.0, 0.0), 1: (1.0, 0.0)}, [(0, 1)], [])
    assert len(est.points) == 0 and np.isinf(est.distance([[0.5, 0.0]])[0])


def _room_and_corridor(gap: float = 0.15, spacing: float = 0.85):
    """A 6 m x 4.4 m room under a corridor 1.9 m wide, parted by a 0.2 m wall with a 1 m
    door (the office's rooms), places on a hex lattice and in a row along both sides of
    the wall, ``gap`` off the walls, linked within 1 m by line of sight."""
    from shapely.geometry import box

    from swarm_maps.model import WorldMap

    free = box(0, 0, 6, 6.5).difference(box(0, 4.4, 2.5, 4.6)).difference(box(3.5, 4.4, 6, 4.6))
    world_map = WorldMap.from_polygon("room-corridor", free, {"source": (3, 5.5), "base": (3, 6)})
    poly = world_map.polygon
    pts: list[tuple[float, float]] = []
    for row, y in enumerate(np.arange(gap, 6.5, spacing * math.sqrt(3) / 2)):
        for x in np.arange(gap + (row % 2) * spacing / 2, 6, spacing):
            if poly.contains(Point(x, y)) and poly.boundary.distance(Point(x, y)) >= gap:
                pts.append((float(x), float(y)))
    for x in np.arange(0.3, 6, 0.6):
        for y in (4.4 - gap, 4.6 + gap):
            if poly.boundary.distance(Point(x, y)) >= gap - 1e-9 and min(math.dist((x, y), q) for q in pts) > 0.3:
                pts.append((float(x), float(y)))
    graph = nx.Graph()
    graph.add_nodes_from(range(len(pts)))
    for a, b in itertools.combinations(range(len(pts)), 2):
        if math.dist(pts[a], pts[b]) < 1.0 and poly.covers(LineString([pts[a], pts[b]])):
            graph.add_edge(a, b)
    return world_map, np.array(pts), graph


def test_a_thin_wall_stays_a_wall_with_the_cut() -> None:
    # Robots 0.15 m off both sides of a 0.2 m wall: the covered floor grown by 0.35 links
    # closes over the wall, and the plain estimate's distances hardly follow the truth's
    # (the axis of the merged floor runs where the wall is). Cutting the growth between
    # places far apart in the history keeps the wall (mapping-office, Round 13).
    world_map, pts, graph = _room_and_corridor()
    lay = _similarity(pts)
    truth = medial_axis(world_map).distance(pts)
    xy = {k: tuple(lay[k]) for k in graph}
    corr = {}
    for hops in (0, 3):
        est = estimate_axis(xy, graph.edges(), graph_triangles(graph), cut_hops=hops)
        corr[hops] = float(np.corrcoef(est.distance(lay[list(graph)]) * est.link / 1.7, truth[list(graph)])[0, 1])
    assert corr[3] > 0.7 and corr[3] > corr[0] + 0.3, corr


@pytest.mark.parametrize("name", ["simple-entrance", "structured"])
def test_the_cut_leaves_thick_obstacles_alone(name: str) -> None:
    # where no wall is thin, the cut changes little: the estimate still follows the truth
    world_map, pts, graph = _history(name)
    xy = {k: tuple(pts[k]) for k in graph}
    est = estimate_axis(xy, graph.edges(), graph_triangles(graph), cut_hops=3)
    d = medial_axis(world_map).distance(est.points)
    assert np.median(d) < 0.2 and np.percentile(d, 90) < 0.5, (np.median(d), np.percentile(d, 90))
