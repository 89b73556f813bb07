"""Sliding map robots toward the estimated medial axis (coordinator.mapping.slide): a wall
ring of the ring room steps toward the true axis round by round and keeps every map link,
judged at true positions against the world's ground-truth medial axis; the desired
bearings put a robot at its target in its own turned frame (triangulated back)."""

from __future__ import annotations

import math

import numpy as np

from coordinator.mapping.axis_estimate import estimate_axis
from coordinator.mapping.free_loops import betti, graph_triangles
from coordinator.mapping.slide import slide_bearings, slide_targets
from tests.unit.test_mapping_tighten import ROOM, _history, _rips
from world_server.truth.medial_axis import medial_axis


def _ring(offset: float, spacing: float) -> dict[int, tuple[float, float]]:
    from shapely.geometry import LineString

    lo, hx, hy = offset, 9.0 - offset, 7.0 - offset
    ring = LineString([(lo, lo), (hx, lo), (hx, hy), (lo, hy), (lo, lo)])
    n = int(ring.length / spacing)
    return {1000 + k: tuple(ring.interpolate(k * ring.length / n).coords[0]) for k in range(n)}


def test_a_wall_ring_slides_toward_the_axis_and_keeps_its_links() -> None:
    places, hist = _history()
    axis = estimate_axis(places, hist.edges(), graph_triangles(hist))
    truth = medial_axis(ROOM)
    xy = _ring(0.45, 0.7)  # links 0.7 m: slack to slide
    ring = list(xy)
    xy[2000] = (4.0, 2.2)  # a pair by the obstacle with a link at 0.95 r_v, the longest
    xy[2001] = (4.95, 2.2)
    g = _rips(xy)
    cap = 0.85 * max(math.dist(xy[a], xy[b]) for a, b in g.edges())
    assert math.isclose(cap, 0.85 * 0.95) and not set(g.neighbors(2000)) & set(ring)
    links = {tuple(sorted(e)) for e in g.subgraph(ring).edges()}
    before = betti(g.subgraph(ring))

    def true_far(p: dict) -> float:
        return max(truth.distance(np.array([p[r] for r in ring])))

    start = true_far(xy)
    moved = set()
    for _ in range(4):
        dist = {r: float(d) for r, d in zip(ring, axis.distance([xy[r] for r in ring]))}
        out = slide_targets(g, set(xy), xy, axis, dist, tol=0.5, step=0.25)
        assert not any(g.has_edge(a, b) for a in out for b in out)  # no two neighbours at once
        assert not any(set(g.neighbors(a)) & set(g.neighbors(b)) for a in out for b in out if a < b)
        for v, q in out.items():
            for n in g.neighbors(v):  # no map link longer than now or 0.85 of the longest
                assert math.dist(q, xy[n]) <= max(math.dist(xy[v], xy[n]), cap) + 1e-9
            # closer to the estimated axis, by at most 0.25 links
            assert axis.distance([q])[0] < dist[v]
            assert math.dist(q, xy[v]) <= 0.25 * axis.link + 1e-9
        xy.update(out)
        moved |= set(out)
    g2 = _rips(xy)
    assert links <= {tuple(sorted(e)) for e in g2.edges()}  # every ring link still stands
    assert betti(g2.subgraph(ring)) == before == (1, 1)
    assert len(moved) >= len(ring) // 2
    assert true_far(xy) < start - 0.1  # the ring's worst robot is nearer the true axis


def test_no_slide_with_a_neighbour_missing_from_the_layout_or_nothing_far() -> None:
    places, hist = _history()
    axis = estimate_axis(places, hist.edges(), graph_triangles(hist))
    xy = _ring(0.45, 0.7)
    g = _rips(xy)
    dist = {r: float(d) for r, d in zip(xy, axis.distance(list(xy.values())))}
    assert slide_targets(g, set(xy), xy, axis, {r: 0.2 for r in xy}) == {}
    gone = 1003
    part = {r: p for r, p in xy.items() if r != gone}
    out = slide_targets(g, set(xy), part, axis, dist)
    assert not set(out) & set(g.neighbors(gone))


def test_slide_bearings_triangulate_back_to_the_target_in_a_turned_frame() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        xy = {0: (0.0, 0.0), 1: tuple(rng.uniform(0.5, 0.9) * np.array([1.0, 0.2])),
              2: tuple(rng.uniform(0.5, 0.9) * np.array([-0.3, 1.0])), 3: (-0.6, -0.5)}
        turn = float(rng.uniform(-math.pi, math.pi))  # the robot's frame against the layout's
        seen = {n: math.remainder(math.atan2(xy[n][1], xy[n][0]) + turn, 2 * math.pi) for n in (1, 2, 3)}
        target = tuple(rng.uniform(-0.2, 0.2, 2))
        desired = slide_bearings(0, target, xy, seen, [1, 2, 3])
        # least-squares intersection of the lines through each reference along the
        # desired bearing (back in the layout frame): the target
        A, b = [], []
        for n, th in desired.items():
            u = (math.cos(th - turn), math.sin(th - turn))
            nrm = (-u[1], u[0])
            A.append(nrm)
            b.append(nrm[0] * xy[n][0] + nrm[1] * xy[n][1])
        p = np.linalg.lstsq(np.array(A), np.array(b), rcond=None)[0]
        assert np.allclose(p, target, atol=1e-9)
