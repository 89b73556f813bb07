"""The pure core of the mapping mission's axis phase (coordinator.mapping.tighten): a map
ring that hugs the outer walls is moved onto the medial axis, its β kept, judged by the
world's ground-truth medial axis."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
from shapely.geometry import LineString, Point

from coordinator.coverage.placement import apex_offset
from coordinator.mapping.axis_estimate import estimate_axis
from coordinator.mapping.free_loops import betti, graph_triangles
from coordinator.mapping.tighten import adopt, collapse_far, shift_sides
from swarm_maps.model import WorldMap
from world_server.truth.medial_axis import medial_axis

R_V = 1.0
ROOM = WorldMap("ring-room", ((0, 0), (9, 0), (9, 7), (0, 7)), (((3.5, 3.0), (5.5, 3.0), (5.5, 4.0), (3.5, 4.0)),),
                {"source": (8.5, 3.5), "base": (8.8, 3.5)})


def _rips(xy: dict[int, tuple[float, float]]) -> nx.Graph:
    poly = ROOM.polygon
    g = nx.Graph()
    g.add_nodes_from(xy)
    for a, b in itertools.combinations(sorted(xy), 2):
        if math.dist(xy[a], xy[b]) < R_V and poly.covers(LineString([xy[a], xy[b]])):
            g.add_edge(a, b)
    return g


def _history() -> tuple[dict, nx.Graph]:
    """Places of a hex lattice over the room, 0.35 m off the walls: the covered floor."""
    poly, pts, row = ROOM.polygon, {}, 0
    for y in np.arange(0.35, 7.0, 0.85 * math.sqrt(3) / 2):
        for x in np.arange(0.35 + (row % 2) * 0.425, 9.0, 0.85):
            if poly.contains(Point(x, y)) and poly.boundary.distance(Point(x, y)) >= 0.35:
                pts[len(pts)] = (float(x), float(y))
        row += 1
    return pts, _rips(pts)


def _wall_ring() -> dict[int, tuple[float, float]]:
    """A ring of robots 0.45 m inside the outer walls, 0.8 m apart."""
    ring = LineString([(0.45, 0.45), (8.55, 0.45), (8.55, 6.55), (0.45, 6.55), (0.45, 0.45)])
    n = int(ring.length / 0.8)
    return {1000 + k: tuple(ring.interpolate(k * ring.length / n).coords[0]) for k in range(n)}


def _bearings(xy: dict[int, tuple[float, float]], g: nx.Graph) -> dict[int, dict[int, float]]:
    return {a: {b: math.atan2(xy[b][1] - xy[a][1], xy[b][0] - xy[a][0]) for b in g.neighbors(a)} for a in g}


def test_a_wall_ring_moves_onto_the_medial_axis_with_its_loop() -> None:
    places, hist = _history()
    axis = estimate_axis(places, hist.edges(), graph_triangles(hist))
    truth = medial_axis(ROOM)
    xy = _wall_ring()
    members = set(xy)
    start = truth.distance([xy[r] for r in members])
    assert start.max() > 1.2 * R_V  # the ring starts well beyond r_v of the axis
    tried: set = set()
    next_id = 0
    for _ in range(200):
        g = _rips(xy)
        far = {r: float(d) for r, d in zip(sorted(members), axis.distance([xy[r] for r in sorted(members)])) if d > 0.8}
        for r in collapse_far(g, members, far):
            members.discard(r)
            del xy[r]
            far.pop(r)
        g = _rips(xy)
        assert betti(g.subgraph(members)) == (1, 1)
        sides = shift_sides(g.subgraph(members), xy, axis, far, _bearings(xy, g),
                            np.array(list(xy.values())), tried=tried)
        if not sides:
            break
        _, h, _ = sides[0]
        tried.add(h.key)
        v, w = h.i, h.j
        base = math.atan2(xy[w][1] - xy[v][1], xy[w][0] - xy[v][0])
        dx, dy = apex_offset(base, math.dist(xy[v], xy[w]), h.deployment.theta_i_new, h.deployment.theta_j_new)
        xy[next_id] = (xy[v][0] + dx, xy[v][1] + dy)
        ok, swap = adopt(_rips(xy), members, next_id)  # the phase's adoption rule
        if ok:
            members = (members | {next_id}) - swap
            for r in swap:
                del xy[r]
        else:
            del xy[next_id]
        next_id += 1
    g = _rips(xy)
    end = truth.distance([xy[r] for r in members])
    assert betti(g.subgraph(members)) == (1, 1)
    assert end.max() <= R_V, [(r, xy[r], float(d)) for r, d in zip(sorted(members), truth.distance([xy[r] for r in sorted(members)])) if d > R_V]
    assert len(members) < len(start) + 10  # it moved the ring; it did not refill the room


def test_shift_sides_skips_tried_and_occupied_sides() -> None:
    places, hist = _history()
    axis = estimate_axis(places, hist.edges(), graph_triangles(hist))
    xy = {1: (4.0, 0.45), 2: (4.8, 0.45)}
    g = nx.Graph([(1, 2)])
    b = _bearings(xy, g)
    (gain, h, _), = shift_sides(g, xy, axis, {1: 1.5}, b, np.array(list(xy.values())))
    assert (h.i, h.j) == (1, 2) and gain > 0.3
    assert shift_sides(g, xy, axis, {1: 1.5}, b, np.array(list(xy.values())), tried={h.key}) == []
    apex = (4.4, 0.45 + 0.8 * math.sqrt(3) / 2)
    assert shift_sides(g, xy, axis, {1: 1.5}, b, np.array([*xy.values(), apex])) == []


def test_collapse_far_keeps_the_loop() -> None:
    ring = nx.cycle_graph(8)
    assert collapse_far(ring, set(ring), {r: 2.0 for r in ring}) == set()
    strip = nx.Graph([(0, 1), (1, 2), (0, 3), (3, 4), (4, 2), (1, 3), (1, 4)])  # two rows, triangulated
    gone = collapse_far(strip, set(strip), {1: 1.5})
    assert gone == {1} and betti(strip.subgraph(set(strip) - gone)) == betti(strip)
