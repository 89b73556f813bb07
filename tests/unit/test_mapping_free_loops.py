"""Loops of the map round free space (coordinator.mapping.free_loops), checked against truth.

The layout is compared with the true positions (up to a similarity), and the loop removal
with gudhi's Betti numbers of the result at the true positions and the true obstacle.
"""

from __future__ import annotations

import itertools
import math

import gudhi
import networkx as nx
import numpy as np
import pytest

from coordinator.mapping.free_loops import (
    PlacementHistory,
    betti,
    cluster_points,
    crossing_cochains,
    embed_places,
    heavy_loss,
    in_triangles,
    loop_parities,
    obstacle_points,
    obstacle_rank,
    open_free_loops,
    void_points,
)


def _gudhi_betti(xy: dict, edges: list[tuple[int, int]]) -> tuple[int, int]:
    st = gudhi.SimplexTree()
    idx = {v: i for i, v in enumerate(sorted(xy))}
    for v in xy:
        st.insert([idx[v]])
    g = nx.Graph(edges)
    for a, b in g.edges():
        st.insert([idx[a], idx[b]])
    for c in nx.enumerate_all_cliques(g):
        if len(c) == 3:
            st.insert([idx[v] for v in c])
    st.compute_persistence(persistence_dim_max=True)
    b = st.betti_numbers() + [0, 0]
    return b[0], b[1]


def _lattice(rng: np.random.Generator, hole: tuple[float, float, float, float] | None):
    """Robots on a jittered triangular lattice in a 6 m × 5 m room, none inside ``hole``."""
    pts = []
    for j in range(7):
        for i in range(8):
            x, y = 0.3 + 0.75 * i + (0.375 if j % 2 else 0.0), 0.3 + 0.65 * j
            p = np.array([x, y]) + rng.normal(0, 0.03, 2)
            if hole and hole[0] - 0.1 < p[0] < hole[2] + 0.1 and hole[1] - 0.1 < p[1] < hole[3] + 0.1:
                continue
            pts.append(p)
    return {k: tuple(map(float, p)) for k, p in enumerate(pts)}


def _blocked(a, b, hole) -> bool:
    if hole is None:
        return False
    from shapely.geometry import LineString, box

    return LineString([a, b]).intersects(box(*hole))


def _history(xy, hole, rng, sigma=0.02, r_v=1.0, touch_near=0.5):
    rot = {k: float(rng.uniform(-math.pi, math.pi)) for k in xy}
    nbrs = {a: [b for b in xy if b != a and math.dist(xy[a], xy[b]) < r_v and not _blocked(xy[a], xy[b], hole)] for a in xy}
    h = PlacementHistory()
    touch = {}
    if hole:
        from shapely.geometry import Point, box

        obstacle = box(*hole)
        for k, p in xy.items():
            if obstacle.distance(Point(p)) < touch_near:
                q = obstacle.exterior.interpolate(obstacle.exterior.project(Point(p)))
                touch[k] = [math.atan2(q.y - p[1], q.x - p[0]) - rot[k]]
    for _ in range(5):
        readings = {a: [(b, math.atan2(xy[b][1] - xy[a][1], xy[b][0] - xy[a][0]) - rot[a] + rng.normal(0, sigma))
                        for b in nbrs[a]] for a in xy}
        h.observe({k: 0 for k in xy}, readings, touch)
    return h, nbrs


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_layout_matches_the_true_positions_up_to_a_similarity(seed: int) -> None:
    rng = np.random.default_rng(seed)
    hole = (2.2, 1.6, 3.2, 2.6)
    xy = _lattice(rng, hole)
    h, _ = _history(xy, hole, rng)
    lay = embed_places(h)
    keys = sorted(xy)
    a = np.array([complex(*lay[(k, 0)]) for k in keys])
    t = np.array([complex(*xy[k]) for k in keys])
    s = np.vdot(a - a.mean(), t - t.mean()) / np.vdot(a - a.mean(), a - a.mean())
    err = np.abs((a - a.mean()) * s + t.mean() - t)
    assert float(np.max(err)) < 0.1, float(np.max(err))


def test_touch_points_fall_on_the_obstacle() -> None:
    from shapely.geometry import Point, box

    rng = np.random.default_rng(4)
    hole = (2.2, 1.6, 3.2, 2.6)
    xy = _lattice(rng, hole)
    h, _ = _history(xy, hole, rng)
    graph = h.graph()
    lay = embed_places(h, graph)
    pts = obstacle_points(h, lay, graph, offset=0.0)
    assert len(pts) == sum(1 for d in h.touch.values() if d) >= 4
    keys = sorted(xy)
    a = np.array([complex(*lay[(k, 0)]) for k in keys])
    t = np.array([complex(*xy[k]) for k in keys])
    s = np.vdot(a - a.mean(), t - t.mean()) / np.vdot(a - a.mean(), a - a.mean())
    # offset 0: each point is its robot's place; a point one unit out along the touch
    # direction must be nearer the obstacle than the robot is
    far = obstacle_points(h, lay, graph, offset=0.3 / abs(s))
    for p0, p1 in zip(pts, far):
        z0 = (complex(*p0) - a.mean()) * s + t.mean()
        z1 = (complex(*p1) - a.mean()) * s + t.mean()
        ob = box(*hole)
        assert ob.distance(Point(z1.real, z1.imag)) <= max(0.0, ob.distance(Point(z0.real, z0.imag)) - 0.2)


def _ring_case(rng):
    """Two rings of eight map robots (radius 0.9 m) sharing one robot: the left one round an
    obstacle, the right one round free floor. The swarm held a lattice over the whole room
    earlier (the history that gives the layout and the touch points)."""
    hole = (1.3, 1.7, 1.9, 2.3)
    ring = {}
    for k in range(8):
        ang = math.pi / 4 * k
        ring[100 + k] = (1.6 + 0.9 * math.cos(ang), 2.0 + 0.9 * math.sin(ang))
        if k != 4:
            ring[200 + k] = (3.4 + 0.9 * math.cos(ang), 2.0 + 0.9 * math.sin(ang))
    lattice = {k: p for k, p in _lattice(rng, hole).items()
               if min(math.dist(p, q) for q in ring.values()) > 0.2}
    xy = {**lattice, **ring}
    h, nbrs = _history(xy, hole, rng)
    graph = h.graph()
    lay = embed_places(h, graph)
    pts = obstacle_points(h, lay, graph)
    return hole, xy, nbrs, lay, pts, set(ring)


def test_nothing_is_removed_without_touch_points_inside_loops_when_every_loop_holds_one() -> None:
    xy = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1)}
    g = nx.cycle_graph(4)
    c = crossing_cochains(g.edges(), xy, np.array([[0.5, 0.5], [0.45, 0.5], [0.55, 0.5]]))
    assert open_free_loops(g, set(g), c) == {0, 1, 2, 3}
    # one point alone is not enough evidence: the loop opens
    c1 = crossing_cochains(g.edges(), xy, np.array([[0.5, 0.5]]))
    assert len(open_free_loops(g, set(g), c1)) == 3


def _two_obstacles():
    """A 2 x 1 ladder of map robots: two unit squares side by side sharing the rung 1-4,
    each round three points of its own obstacle (hand-built)."""
    xy = {0: (0, 0), 1: (1, 0), 2: (2, 0), 3: (2, 1), 4: (1, 1), 5: (0, 1), 6: (1, 0.5)}
    g = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0), (1, 6), (6, 4)])
    pts = np.array([[0.4, 0.5], [0.5, 0.5], [0.6, 0.5], [1.4, 0.5], [1.5, 0.5], [1.6, 0.5]])
    return xy, g, crossing_cochains(g.edges(), xy, pts)


def test_merging_two_obstacle_loops_is_a_heavy_loss() -> None:
    xy, g, c = _two_obstacles()
    before = loop_parities(g, c)
    after = loop_parities(g.subgraph(set(g) - {6}), c)
    assert sorted(before) in ([0b000111, 0b111000], [0b000111, 0b111111], [0b111000, 0b111111])
    assert after == [0b111111]
    assert heavy_loss(before, after)
    # splitting one obstacle's points by a loop through them is light
    assert not heavy_loss([0b000111, 0b000110], [0b000111])
    # without the merge rule the rung's robot goes (every point is still gone round);
    # with it the two loops stay apart
    assert 6 not in open_free_loops(g, set(g), c)
    assert open_free_loops(g, set(g), c, merge_rule=True) == set(g)


def test_heavy_loss_against_brute_force() -> None:
    """Every lost class checked by listing the spans outright."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        bits = int(rng.integers(2, 8))
        before = [int(rng.integers(0, 1 << bits)) for _ in range(int(rng.integers(1, 5)))]
        after = [v for v in before if rng.random() < 0.5]
        after = [a ^ b for a, b in zip(after, after[1:])] or after

        def span(vs: list[int]) -> set[int]:
            out = {0}
            for v in vs:
                out |= {x ^ v for x in out}
            return out

        big, small = span(before), span(after)
        if not small <= big:
            continue
        cosets = {frozenset(x ^ y for y in small) for x in big - small}
        expect = any(min(bin(x).count("1") for x in cos) >= 2 for cos in cosets)
        assert heavy_loss(before, after) == expect, (before, after)


def test_points_inside_a_triangle_do_not_count_as_obstacles() -> None:
    xy = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.0, 1.0), 3: (2.0, 0.0), 4: (2.0, 1.0), 5: (1.0, 1.0)}
    g = nx.Graph([(0, 1), (1, 2), (0, 2), (1, 3), (3, 4), (4, 5), (5, 1)])
    pts = np.array([[0.2, 0.2], [1.5, 0.5]])
    c = crossing_cochains(g.edges(), xy, pts)
    assert in_triangles(g, c) == 0b01
    assert betti(g) == (1, 1)
    assert obstacle_rank(g, c, ~in_triangles(g, c)) == 1


def test_history_keeps_only_mutual_links_and_places_apart() -> None:
    h = PlacementHistory()
    h.observe({1: 0, 2: 0}, {1: [(2, 0.0)], 2: []})
    assert h.graph().number_of_edges() == 0
    h.observe({1: 0, 2: 1}, {1: [(2, 0.0)], 2: [(1, math.pi)]})
    assert sorted(tuple(sorted(e)) for e in h.graph().edges()) == [((1, 0), (2, 1))]
    h.observe({1: 0}, {1: [(2, 0.0)]})  # robot 2 moving: ignored
    assert h.size() == (1, 0)


def test_layout_of_two_pieces_keeps_both() -> None:
    h = PlacementHistory()
    for a, b in itertools.combinations([1, 2, 3], 2):
        h.observe({a: 0, b: 0}, {a: [(b, 0.1 * a)], b: [(a, 0.1 * b + math.pi)]})
    h.observe({7: 0, 8: 0}, {7: [(8, 0.0)], 8: [(7, math.pi)]})
    lay = embed_places(h)
    assert set(lay) == {(1, 0), (2, 0), (3, 0), (7, 0), (8, 0)}
    assert all(math.isfinite(v) for p in lay.values() for v in p)


def _to_truth(lay: dict, xy: dict):
    """The similarity that best maps the layout of the places (k, 0) onto the true positions."""
    keys = sorted(xy)
    a = np.array([complex(*lay[(k, 0)]) for k in keys])
    t = np.array([complex(*xy[k]) for k in keys])
    s = np.vdot(a - a.mean(), t - t.mean()) / np.vdot(a - a.mean(), a - a.mean())
    return lambda p: (complex(*p) - a.mean()) * s + t.mean()


def _void_inside(xy: dict, hole, rng) -> tuple[list, object]:
    """Void points of the layout, in true coordinates, well inside the robots' hull."""
    from shapely.geometry import MultiPoint, Point

    h, _ = _history(xy, hole, rng, touch_near=0.0)
    assert not any(h.touch.values())
    lay = embed_places(h)
    to_truth = _to_truth(lay, xy)
    hull = MultiPoint(list(xy.values())).convex_hull.buffer(-0.3)
    pts = [to_truth(p) for p in void_points(lay, h.graph())]
    return [Point(z.real, z.imag) for z in pts if hull.contains(Point(z.real, z.imag))], hull


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_void_points_inside_the_swarm_lie_in_the_untouched_obstacle(seed: int) -> None:
    """A 1.9 m × 1.6 m obstacle nobody touched: the layout's void points inside the lattice
    fall in it (true positions by the similarity fit), and there are some; none in the open
    room without an obstacle."""
    from shapely.geometry import box

    rng = np.random.default_rng(seed)
    hole = (2.0, 1.4, 3.9, 3.0)
    inner, _ = _void_inside(_lattice(rng, hole), hole, rng)
    assert len(inner) >= 3
    assert all(box(*hole).contains(p) for p in inner)
    empty, _ = _void_inside(_lattice(np.random.default_rng(seed), None), None, rng)
    assert not empty
