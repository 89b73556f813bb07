"""Properties of world sensing and coverage (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from swarm_maps.catalogue import CATALOGUE
from world_server.sensing import SensingParams, Sensor
from world_server.truth import VisibilityRaster, coverage_fraction

MAP = CATALOGUE["structured"][0]()
XMIN, YMIN, XMAX, YMAX = MAP.bounds
NOISELESS = Sensor(MAP, SensingParams(r_v=1.5, sigma=0.0))
NOISY = Sensor(MAP, SensingParams(r_v=1.5, sigma=0.5, p_confuse=0.1))
RASTER = VisibilityRaster(MAP, resolution=0.1)


def free_points(seed: int, n: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts = rng.uniform([XMIN, YMIN], [XMAX, YMAX], (4 * n + 20, 2))
    return pts[MAP.contains(pts)][:n]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 60))
def test_visibility_is_symmetric(seed: int, n: int) -> None:
    xy = free_points(seed, n)
    rng = np.random.default_rng(seed)
    ids = np.arange(len(xy)) * 3 + 1
    heading = rng.uniform(-math.pi, math.pi, len(xy))
    r = NOISELESS.sense(ids, xy, heading, np.ones(len(xy), bool), {}, rng)
    sees = {(int(i), j) for i, rd in r.items() for j, _ in rd.neighbours}
    assert all((j, i) in sees for i, j in sees)
    # and they are exactly the pairs within r_v whose segment misses every wall (shapely oracle)
    import shapely

    truth = set()
    for a in range(len(xy)):
        for b in range(len(xy)):
            if a != b and np.hypot(*(xy[a] - xy[b])) <= 1.5:
                if not shapely.intersects(shapely.LineString([xy[a], xy[b]]), MAP.polygon.boundary):
                    truth.add((int(ids[a]), int(ids[b])))
    assert sees == truth


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 40), h=st.floats(-10.0, 10.0))
def test_bearings_are_within_pi(seed: int, n: int, h: float) -> None:
    xy = free_points(seed, n)
    rng = np.random.default_rng(seed)
    heading = rng.uniform(-1, 1, len(xy)) * h  # also headings far outside [-π, π)
    r = NOISY.sense(np.arange(len(xy)), xy, heading, np.ones(len(xy), bool), {}, rng, beacons={4096: (9.9, 4.3)})
    for rd in r.values():
        for _, b in rd.neighbours:
            assert -math.pi <= b < math.pi


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(0, 25), extra=st.integers(1, 10))
def test_coverage_is_monotone_when_robots_are_added(seed: int, n: int, extra: int) -> None:
    xy = free_points(seed, n + extra)
    base = coverage_fraction(RASTER, xy[:n], r_v=1.0)
    more = coverage_fraction(RASTER, xy, r_v=1.0)
    assert 0.0 <= base <= more <= 1.0
    assert np.all(RASTER.seen(xy[:n], 1.0) <= RASTER.seen(xy, 1.0))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 80), ticks=st.integers(1, 12), step=st.floats(0.0, 0.4))
def test_verlet_pairs_match_a_fresh_search(seed: int, n: int, ticks: int, step: float) -> None:
    """The cached robot pair list (rebuilt when some robot has moved r_v / 8) gives, tick after
    tick, exactly the pairs within r_v of a brute-force search, whatever the motion."""
    s = Sensor(MAP, SensingParams(r_v=1.5, sigma=0.0))
    rng = np.random.default_rng(seed)
    xy = free_points(seed, n)
    for t in range(ticks):
        if t == ticks // 2 and len(xy) > 2:
            xy = xy[1:]  # a robot leaves: the row set changes
        i, j, d = s._near_pairs(xy)
        diff = xy[None, :, :] - xy[:, None, :]
        dist2 = (diff ** 2).sum(axis=2)
        a, b = np.nonzero(np.triu(dist2 <= 1.5 ** 2, k=1))
        assert list(zip(i.tolist(), j.tolist())) == list(zip(a.tolist(), b.tolist()))  # row order
        assert np.array_equal(d, xy[j] - xy[i])
        xy = xy + rng.uniform(-step, step, xy.shape)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 200))
def test_wall_index_clearance_is_a_lower_bound_and_sight_lines_are_exact(seed: int, n: int) -> None:
    import shapely

    from world_server.geometry import WallIndex

    idx = WallIndex(MAP.segments(), cell=1.0)
    rng = np.random.default_rng(seed)
    p = rng.uniform([XMIN - 1, YMIN - 1], [XMAX + 1, YMAX + 1], (n, 2))
    q = p + rng.uniform(-1.5, 1.5, (n, 2))
    walls = MAP.polygon.boundary
    true = shapely.distance(shapely.points(p), walls)
    assert np.all(idx.clearance_lb(p) <= true)
    assert np.all(idx.clearance_lb(np.array([[np.nan, 0.0], [1e9, -1e9]])) == 0.0)
    lines = shapely.linestrings(np.stack([p, q], axis=1))
    assert np.array_equal(idx.blocked(p, q), shapely.intersects(lines, walls))
