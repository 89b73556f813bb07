"""Landmark complex, BLT and navigation graph (Algorithm 8, §5.2.2, eq. 5.1)."""

from __future__ import annotations

import json
import math

import networkx as nx
import numpy as np
import pytest
import shapely
from shapely.geometry import box

from coordinator.topology.errors import InvalidInput, LandmarkFileError
from coordinator.topology.homology import betti_numbers
from coordinator.topology.landmark_complex import LandmarkComplex

OBSTACLE = box(-1, -1, 1, 1)
_INTERIOR = OBSTACLE.buffer(-1e-9)
_GRID = np.arange(-3.5, 3.51, 1.0)
LANDMARKS = np.array([(x, y) for x in _GRID for y in _GRID if max(abs(x), abs(y)) > 1.05])


def sighting(p: tuple[float, float], r: float, occlusion: bool = True) -> dict[int, float]:
    """World-frame bearings of the landmarks within r of p whose line of sight misses the
    square obstacle (§5.1 sensing model)."""
    d = np.hypot(LANDMARKS[:, 0] - p[0], LANDMARKS[:, 1] - p[1])
    idx = np.flatnonzero(d <= r)
    if occlusion and len(idx):
        rays = shapely.linestrings([[p, LANDMARKS[i]] for i in idx])
        idx = idx[~shapely.intersects(rays, _INTERIOR)]
    return {int(i): math.atan2(LANDMARKS[i, 1] - p[1], LANDMARKS[i, 0] - p[0]) for i in idx}


def loop_around_square(h: float, step: float) -> list[tuple[float, float]]:
    corners = [(h, -h), (h, h), (-h, h), (-h, -h), (h, -h)]
    path = []
    for a, b in zip(corners[:-1], corners[1:]):
        n = int(math.dist(a, b) / step)
        path += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n)]
    return path


def walk(r: float, occlusion: bool = True) -> LandmarkComplex:
    lc = LandmarkComplex()
    for p in loop_around_square(1.2, 0.05):
        lc.add_observation(sighting(p, r, occlusion), robot=1)
    return lc


def test_walk_around_a_square_obstacle_finds_one_hole() -> None:
    lc = walk(2.2)
    assert betti_numbers(lc.complex)[:2] == [1, 1]
    # Dowker duality: the observation complex has the same beta_0 and beta_1
    assert betti_numbers(lc.observation_complex())[:2] == [1, 1]
    assert betti_numbers(lc.observation_complex(free_only=False))[:2] == [1, 1]
    # control: without occlusion the robot sees across the obstacle and the hole fills in
    assert betti_numbers(walk(2.2, occlusion=False).complex)[:2] == [1, 0]


def test_navigation_graph_of_the_walk() -> None:
    lc = walk(2.2)
    G = lc.navigation_graph()
    free = lc.free_simplices()
    assert set(G.nodes) == set(free)
    assert nx.is_connected(G)
    for u, v, d in G.edges(data=True):
        k = len(u & v)
        assert k >= 2 and d["n_shared"] == k and d["shared"] == u & v
        assert d["weight"] == pytest.approx(1.0 / (k - 1))
    # every pair of free simplices sharing >= 2 landmarks is joined, and no other pair
    pairs = {frozenset((a, b)) for i, a in enumerate(free) for b in free[i + 1 :] if len(a & b) >= 2}
    assert {frozenset(e) for e in G.edges} == pairs
    assert nx.number_of_edges(lc.navigation_graph(n_l=4)) < G.number_of_edges()
    assert all(G.nodes[s]["bearings"] == lc.blt[s] for s in free)


def test_free_simplices_are_the_maximal_observations() -> None:
    lc = walk(2.2)
    free = set(lc.free_simplices())
    obs = lc.observed_simplices()
    assert free == {s for s in obs if not any(s < t for t in obs)}
    assert {s for s in free if len(s) <= 3} <= set(lc.complex.maximal_simplices())
    full = LandmarkComplex(max_dim=None)
    for p in loop_around_square(1.2, 0.2):
        full.add_observation(sighting(p, 1.5))
    assert set(full.free_simplices()) == set(full.complex.maximal_simplices())


def test_blt_keeps_the_circular_mean_of_repeated_sightings() -> None:
    rng = np.random.default_rng(0)
    lc = LandmarkComplex()
    truth = {3: math.pi - 0.01, 4: 0.5}
    for _ in range(200):
        lc.add_observation({k: v + rng.normal(0, math.pi / 72) for k, v in truth.items()})
    row = lc.blt[frozenset(truth)]
    for k, v in truth.items():  # mean near the wrap-around at pi stays correct
        assert abs(math.remainder(row[k] - v, 2 * math.pi)) < 0.01
        assert -math.pi <= row[k] < math.pi
    assert lc.observation_count(frozenset(truth)) == 200


@pytest.mark.parametrize(("policy", "expected"), [("first", 0.1), ("last", 0.3), ("mean", 0.2)])
def test_blt_policies(policy: str, expected: float) -> None:
    lc = LandmarkComplex(blt_policy=policy)
    for b in (0.1, 0.2, 0.3):
        lc.add_observation({1: b, 2: 0.0})
    assert lc.blt[frozenset({1, 2})][1] == pytest.approx(expected)


def test_algorithm_8_inserts_the_power_set() -> None:
    lc = LandmarkComplex(max_dim=None)
    assert lc.add_observation({1: 0.0, 2: 1.0, 3: 2.0, 4: 3.0}) == frozenset({1, 2, 3, 4})
    assert lc.complex.f_vector() == [4, 6, 4, 1]
    assert lc.add_observation({}) is None
    assert LandmarkComplex().add_observation({i: 0.0 for i in range(6)}) is not None


def test_json_round_trip_keeps_complex_blt_and_observers() -> None:
    lc = walk(1.8)
    back = LandmarkComplex.from_json(lc.to_json())
    assert back.complex == lc.complex
    assert back.blt == lc.blt
    assert back.free_simplices() == lc.free_simplices()
    s = lc.free_simplices()[0]
    assert back.observers(s) == [1] and back.observation_count(s) == lc.observation_count(s)
    back.add_observation(lc.blt[s])  # averaging goes on after loading
    assert back.observation_count(s) == lc.observation_count(s) + 1


@pytest.mark.parametrize(
    ("mutate", "field"),
    [
        (lambda d: d.pop("format"), "format"),
        (lambda d: d.update(version=9), "version"),
        (lambda d: d.update(blt_policy="median"), "blt_policy"),
        (lambda d: d["observations"][0].update(landmarks=["a"]), "landmarks"),
        (lambda d: d["observations"][0].update(cos=[0.0]), "cos"),
        (lambda d: d["observations"][0].update(count=0), "count"),
    ],
)
def test_json_loader_names_the_bad_field(mutate, field: str) -> None:  # type: ignore[no-untyped-def]
    lc = LandmarkComplex()
    lc.add_observation({1: 0.0, 2: 1.0})
    doc = json.loads(lc.to_json())
    mutate(doc)
    with pytest.raises(LandmarkFileError, match=field):
        LandmarkComplex.from_json(json.dumps(doc))
    with pytest.raises(LandmarkFileError):
        LandmarkComplex.from_json("{not json")


@pytest.mark.parametrize("bad", [{"a": 0.0}, {1: float("nan")}, {1: "north"}, [(1, 0.0)]])
def test_bad_observations_raise(bad: object) -> None:
    with pytest.raises(InvalidInput):
        LandmarkComplex().add_observation(bad)  # type: ignore[arg-type]


def test_navigation_graph_rejects_n_l_below_two() -> None:
    with pytest.raises(InvalidInput):
        LandmarkComplex().navigation_graph(n_l=1)


def test_numpy_ids_and_bearings_are_accepted() -> None:
    lc = LandmarkComplex()
    s = lc.add_observation({np.int64(3): np.float32(0.5), np.int32(4): 4.0}, robot=np.int64(9))
    assert s == frozenset({3, 4}) and all(type(i) is int for i in s)
    assert lc.blt[s][4] == pytest.approx(4.0 - 2 * math.pi)  # wrapped to [-pi, pi)
    assert LandmarkComplex.from_json(lc.to_json()).observers(s) == [9]
