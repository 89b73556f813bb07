"""world_server.sensing: line of sight, bearings in the local frame, touch, landmarks, faults."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_maps.model import WorldMap
from world_server.geometry import wrap_angle
from world_server.landmarks import Landmarks, generate_landmarks
from world_server.sensing import SensingParams, Sensor

# 6 m x 4 m room with a wall-like obstacle x in [2.9, 3.1], y in [1, 3]
ROOM = WorldMap("room", ((0, 0), (6, 0), (6, 4), (0, 4)), (((2.9, 1.0), (3.1, 1.0), (3.1, 3.0), (2.9, 3.0)),), {})
NOISELESS = SensingParams(r_v=1.0, sigma=0.0, n_touch=8, landmark_range=1.5)


def sense(xy, heading=None, params=NOISELESS, contacts=None, beacons=None, landmarks=None, seed=0, sensor=None):
    xy = np.asarray(xy, dtype=float)
    n = len(xy)
    ids = np.arange(10, 10 + n)
    heading = np.zeros(n) if heading is None else np.asarray(heading, dtype=float)
    s = sensor or Sensor(ROOM, params, landmarks)
    return s.sense(ids, xy, heading, np.ones(n, bool), contacts or {}, np.random.default_rng(seed), beacons=beacons)


def ids_seen(reading) -> list[int]:
    return sorted(i for i, _ in reading.neighbours)


def test_robot_behind_a_wall_is_not_seen_one_beside_it_is() -> None:
    # 10 left of the obstacle, 11 right of it (0.8 m apart, through the wall), 12 beside 10
    r = sense([[2.6, 2.0], [3.4, 2.0], [2.6, 2.8]])
    assert ids_seen(r[10]) == [12]
    assert ids_seen(r[11]) == []
    # above the obstacle's end the line of sight is free
    r = sense([[2.6, 3.3], [3.4, 3.3]])
    assert ids_seen(r[10]) == [11] and ids_seen(r[11]) == [10]


def test_range_is_r_v() -> None:
    r = sense([[0.5, 0.5], [1.49, 0.5], [0.5, 1.51]])
    assert ids_seen(r[10]) == [11]


@pytest.mark.parametrize("heading", [0.0, 0.5, math.pi / 2, -2.0, math.pi - 1e-9])
def test_bearings_rotate_with_heading_and_match_atan2(heading: float) -> None:
    xy = np.array([[1.0, 1.0], [1.6, 1.4], [0.7, 1.5], [1.2, 0.3]])
    r = sense(xy, heading=[heading, 0, 0, 0])
    got = dict(r[10].neighbours)
    for k, j in enumerate((11, 12, 13), start=1):
        d = xy[k] - xy[0]
        expect = wrap_angle(math.atan2(d[1], d[0]) - heading)
        assert got[j] == pytest.approx(float(expect), abs=1e-12)
        assert -math.pi <= got[j] < math.pi


def test_bearing_noise_has_the_requested_sigma() -> None:
    sigma = math.pi / 72
    params = SensingParams(r_v=1.0, sigma=sigma)
    s = Sensor(ROOM, params)
    xy = np.array([[1.0, 1.0], [1.5, 1.0]])
    errs = []
    for seed in range(400):
        r = sense(xy, params=params, seed=seed, sensor=s)
        errs.append(r[10].neighbours[0][1] - 0.0)
    errs = np.asarray(errs)
    assert abs(errs.mean()) < 3 * sigma / math.sqrt(400)
    assert errs.std() == pytest.approx(sigma, rel=0.15)


def test_touch_sector_of_a_wall_contact() -> None:
    # wall to the world's east (angle 0) of a robot heading north (pi/2): local angle -pi/2,
    # sector k covers [-pi + 2pi k/8, -pi + 2pi (k+1)/8): -pi/2 is the start of sector 2
    r = sense([[5.95, 2.0]], heading=[math.pi / 2], contacts={10: [0.0]})
    assert r[10].touch == (False, False, True, False, False, False, False, False)
    # behind (local pi - tiny) is the last sector; straight behind (local -pi) the first
    r = sense([[5.95, 2.0]], heading=[0.0], contacts={10: [math.pi - 1e-9, -math.pi]})
    assert r[10].touch[0] and r[10].touch[-1] and sum(r[10].touch) == 2
    r = sense([[1.0, 1.0]], contacts={})
    assert r[10].touch == (False,) * 8


def test_touch_from_physics_contacts() -> None:
    from world_server.physics import Physics

    ph = Physics(ROOM)
    ph.add_robot(10, (5.9, 2.0), heading=math.pi / 2)
    ph.set_velocity_local(10, 0.0, -0.3)  # local -y = world +x for this heading: into the east wall
    for _ in range(10):
        ph.step()
    ids, xy, heading, deployed, failed = ph.state()
    r = Sensor(ROOM, NOISELESS).sense(ids, xy, heading, deployed, ph.contacts(), np.random.default_rng(0))
    assert r[10].touch == (False, False, True, False, False, False, False, False)
    r2 = Sensor(ROOM, NOISELESS).sense(ids, xy, heading, deployed, ph.contact_arrays(), np.random.default_rng(0))
    assert r2[10].touch == r[10].touch


def test_corner_and_edge_landmarks_of_a_rectangular_obstacle() -> None:
    lm = generate_landmarks(ROOM, None, np.random.default_rng(0), kinds=("corner", "edge"), include_outer=False)
    corners = lm.xy[lm.kind == "corner"]
    assert sorted(map(tuple, corners.round(6).tolist())) == [(2.9, 1.0), (2.9, 3.0), (3.1, 1.0), (3.1, 3.0)]
    edges = lm.ends[lm.kind == "edge"]
    assert len(edges) == 4
    name = {tuple(np.round(p, 6)): int(i) for i, p, k in zip(lm.ids, lm.xy, lm.kind)}
    s = Sensor(ROOM, SensingParams(sigma=0.0, landmark_range=1.5), lm)
    # a robot facing the middle of the west face (x = 2.9, y 1.5 .. 2.5 within range)
    r = sense([[2.3, 2.0]], landmarks=lm, sensor=s)
    seen = {i for i, _ in r[10].landmarks}
    assert name[(2.9, 1.0)] in seen and name[(2.9, 3.0)] in seen  # both west corners, 1.17 m away
    assert name[(3.1, 1.0)] not in seen and name[(3.1, 3.0)] not in seen  # behind the obstacle
    west_edge = name[(2.9, 2.0)]
    assert west_edge in seen  # both corners and the whole face visible
    assert name[(3.1, 2.0)] not in seen and name[(3.0, 1.0)] not in seen and name[(3.0, 3.0)] not in seen
    # bearing to the edge points at its midpoint
    assert dict(r[10].landmarks)[west_edge] == pytest.approx(0.0, abs=1e-9)
    # from the south-west: the south face and its corners
    r = sense([[2.5, 0.6]], landmarks=lm, sensor=s)
    seen = {i for i, _ in r[10].landmarks}
    assert {name[(2.9, 1.0)], name[(3.1, 1.0)], name[(3.0, 1.0)]} <= seen
    assert name[(2.9, 3.0)] not in seen  # 2.44 m away


def test_edge_hidden_by_a_small_obstacle_in_front() -> None:
    m = WorldMap(
        "m", ((0, 0), (6, 0), (6, 4), (0, 4)),
        (((2.9, 1.0), (3.1, 1.0), (3.1, 3.0), (2.9, 3.0)), ((2.5, 1.95), (2.6, 1.95), (2.6, 2.05), (2.5, 2.05))),
        {},
    )
    lm = generate_landmarks(m, None, np.random.default_rng(0), kinds=("edge",), include_outer=False)
    s = Sensor(m, SensingParams(sigma=0.0, landmark_range=1.5), lm)
    west = int(lm.ids[np.flatnonzero(np.all(np.isclose(lm.xy, [2.9, 2.0]), axis=1))[0]])
    r = s.sense(np.array([0]), np.array([[2.0, 2.0]]), np.zeros(1), np.ones(1, bool), {}, np.random.default_rng(0))
    assert west not in {i for i, _ in r[0].landmarks}  # the pillar hides part of the face
    r = s.sense(np.array([0]), np.array([[2.7, 2.0]]), np.zeros(1), np.ones(1, bool), {}, np.random.default_rng(0))
    assert west in {i for i, _ in r[0].landmarks}  # between pillar and face: the whole face in view


def test_point_landmarks_and_compass() -> None:
    lm = Landmarks.points(np.array([[1.0, 2.0], [3.5, 2.0], [1.0, 3.4]]), start_id=100)
    params = SensingParams(sigma=0.0, landmark_range=1.0, compass=True)
    r = sense([[1.0, 2.5]], heading=[1.0], params=params, landmarks=lm)
    got = dict(r[10].landmarks)
    assert sorted(got) == [100, 102]
    assert got[100] == pytest.approx(float(wrap_angle(-math.pi / 2 - 1.0)))
    assert r[10].compass == pytest.approx(1.0)
    assert sense([[1.0, 2.5]], landmarks=lm)[10].compass is None


def test_beacons_are_seen_like_robots_but_do_not_sense() -> None:
    r = sense([[5.5, 2.0], [2.0, 2.0]], beacons={4096: (5.9, 2.0), 4097: (5.9, 2.5)})
    assert ids_seen(r[10]) == [4096, 4097]
    assert dict(r[10].neighbours)[4096] == pytest.approx(0.0)
    assert ids_seen(r[11]) == []
    assert set(r) == {10, 11}


def test_invisible_robots_are_not_reported_and_do_not_sense() -> None:
    s = Sensor(ROOM, NOISELESS)
    xy = np.array([[1.0, 1.0], [1.5, 1.0], [1.0, 1.5]])
    vis = np.array([True, False, True])
    r = s.sense(np.array([1, 2, 3]), xy, np.zeros(3), vis, {}, np.random.default_rng(0))
    assert set(r) == {1, 3}
    assert ids_seen(r[1]) == [3]


def test_missed_detections_and_confused_ids() -> None:
    xy = np.array([[1.0, 1.0]] + [[1.0 + 0.5 * math.cos(a), 1.0 + 0.5 * math.sin(a)] for a in np.linspace(0, 6, 20)])
    none = sense(xy, params=SensingParams(sigma=0.0, p_miss=1.0))
    assert all(not r.neighbours for r in none.values())
    half = sense(xy, params=SensingParams(sigma=0.0, p_miss=0.5), seed=4)
    frac = np.mean([len(r.neighbours) for r in half.values()]) / np.mean(
        [len(r.neighbours) for r in sense(xy).values()]
    )
    assert 0.35 < frac < 0.65
    wrong = sense(xy, params=SensingParams(sigma=0.0, p_confuse=1.0), seed=1)
    right = sense(xy)
    valid = set(range(10, 10 + len(xy)))
    for k in right:
        truth = dict(right[k].neighbours)
        for (j, b), (j_true, b_true) in zip(wrong[k].neighbours, right[k].neighbours):
            assert j != j_true and j in valid and b == b_true
        assert len(wrong[k].neighbours) == len(truth)


def test_params_validation() -> None:
    with pytest.raises(ValueError):
        SensingParams(r_v=0.0)
    with pytest.raises(ValueError):
        SensingParams(p_miss=1.5)
