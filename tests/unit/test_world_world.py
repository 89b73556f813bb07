"""world_server.world: the per-tick world (depot, release, cluster, failure, frames, seeds)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.model import WorldMap
from swarm_msgs import BASE_ID, SensorFrame, decode, encode
from world_server.sensing import SensingParams
from world_server.world import World

ROOM = CATALOGUE["quick-room"][0]()


def test_depot_release_and_base_beacon() -> None:
    w = World(ROOM, robot_ids=[3, 5], seed=1)
    f = w.frames()
    assert set(f) == {3, 5} and not f[3].deployed and not f[5].deployed
    assert f[3].neighbours == () and f[3].touch == (False,) * 8
    assert w.base_xy == ROOM.spots["base"]
    w.release(3)
    f = w.frames()
    assert f[3].deployed and not f[5].deployed
    assert [j for j, _ in f[3].neighbours] == [BASE_ID]
    st = w.state()
    assert st["xy"][0] == pytest.approx(ROOM.spots["source"])
    # the base is behind the source: bearing to it = world angle 0 (east) − heading
    expect = (0.0 - st["heading"][0] + math.pi) % (2 * math.pi) - math.pi
    assert f[3].neighbours[0][1] == pytest.approx(expect, abs=4 * math.pi / 72)
    w.release(3)  # already out: ignored
    w.release(5)  # source occupied: placed next to it, not on top
    xy = w.state()["xy"]
    assert np.linalg.norm(xy[0] - xy[1]) >= 0.1
    f = w.frames()
    assert {j for j, _ in f[3].neighbours} == {5, BASE_ID}


def test_step_moves_in_the_robot_frame_and_counts_ticks() -> None:
    w = World(ROOM, robot_ids=[0], seed=2, dt=0.1)
    w.release(0)
    h = w.state()["heading"][0]
    p0 = w.state()["xy"][0].copy()
    for _ in range(5):
        w.step({0: (0.2, 0.0)})
    assert w.tick == 5 and w.time == pytest.approx(0.5)
    d = w.state()["xy"][0] - p0
    assert math.atan2(d[1], d[0]) == pytest.approx(h, abs=1e-6) or np.linalg.norm(d) < 0.1
    f = w.frames()[0]
    assert f.tick == 5 and f.time == pytest.approx(0.5)


def test_commands_accept_objects_and_ignore_unknown_ids() -> None:
    from swarm_msgs import Command

    w = World(ROOM, robot_ids=[0], seed=2)
    w.release(0)
    p0 = w.state()["xy"][0].copy()
    w.step({0: Command(0, 0, vx=-0.3, vy=0.0), 99: (1.0, 1.0)})
    w.step({})  # missing command = stop
    p1 = w.state()["xy"][0].copy()
    w.step({})
    assert np.linalg.norm(p1 - p0) > 0.01
    assert np.allclose(w.state()["xy"][0], p1)


def test_cluster_start() -> None:
    w = World(ROOM, robot_ids=list(range(12)), seed=4, initial="cluster")
    st = w.state()
    assert st["deployed"].all()
    d = np.linalg.norm(st["xy"] - np.array(ROOM.spots["source"]), axis=1)
    assert d.max() <= 1.0 + 1e-9
    gaps = np.linalg.norm(st["xy"][:, None] - st["xy"][None], axis=2) + np.eye(12)
    assert gaps.min() >= 0.1
    assert ROOM.contains(st["xy"]).all()
    assert all(f.deployed for f in w.frames().values())


def test_failed_robot_disappears_from_bearings_but_blocks() -> None:
    w = World(ROOM, robot_ids=[0, 1, 2], seed=5, initial="cluster")
    before = {j for j, _ in w.frames()[0].neighbours}
    assert 1 in before
    w.fail(1)
    f = w.frames()
    assert 1 not in f
    assert all(1 not in {j for j, _ in fr.neighbours} for fr in f.values())
    assert w.state()["failed"].tolist() == [False, True, False]


def test_same_seed_same_run_different_seed_different_run() -> None:
    def run(seed: int) -> tuple[np.ndarray, list]:
        w = World(ROOM, robot_ids=list(range(6)), seed=seed, initial="cluster")
        for t in range(20):
            fr = w.frames()
            w.step({r: (0.2 * math.cos(t + r), 0.1) for r in fr})
        return w.state()["xy"], [w.frames()[r].neighbours for r in range(6)]

    a, b, c = run(7), run(7), run(8)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    assert not np.array_equal(a[0], c[0])


def test_frames_are_stable_within_a_tick_and_encode() -> None:
    w = World(ROOM, robot_ids=[0, 1], seed=9, initial="cluster")
    f1 = w.frames()
    w._frames = w._detections = None  # recompute: the per-tick noise stream gives the same answer
    f2 = w.frames()
    assert f1 == f2
    for fr in f1.values():
        assert isinstance(fr, SensorFrame)
        assert decode(encode(fr), SensorFrame) == fr


def test_landmarks_and_compass() -> None:
    params = SensingParams(compass=True, landmark_range=1.0)
    w = World(CATALOGUE["quick-loop"][0](), robot_ids=[0], seed=3, sensing=params, landmark_delta=1 / math.sqrt(3))
    assert w.landmarks is not None and w.landmarks.dispersion <= 1 / math.sqrt(3) + 1e-9
    w.release(0)
    f = w.frames()[0]
    assert f.landmarks and f.compass == pytest.approx(w.state()["heading"][0])
    assert World(ROOM, robot_ids=[0], seed=3).frames()[0].compass is None


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="unique"):
        World(ROOM, robot_ids=[1, 1])
    with pytest.raises(ValueError, match=str(BASE_ID)):
        World(ROOM, robot_ids=[BASE_ID])
    with pytest.raises(ValueError, match="no spot"):
        World(WorldMap("x", ((0, 0), (1, 0), (1, 1)), (), {}), robot_ids=[0])
    with pytest.raises(ValueError, match="initial"):
        World(ROOM, robot_ids=[0], initial="everywhere")


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_every_built_in_map_runs(name: str) -> None:
    """Smoke test, seed 42: a cluster of robots wanders for 30 ticks and never leaves W."""
    m = CATALOGUE[name][0]()
    w = World(m, robot_ids=list(range(15)), seed=42, initial="cluster")
    rng = np.random.default_rng(42)
    for _ in range(30):
        frames = w.frames()
        assert len(frames) == 15
        w.step({r: tuple(rng.uniform(-0.3, 0.3, 2)) for r in frames})
    xy = w.state()["xy"]
    assert m.contains(xy).all()
    assert any(f.neighbours for f in w.frames().values())


def _reference_readings(w: World) -> dict[int, tuple[set[int], tuple[bool, ...]]]:
    """Brute force over every pair and wall piece: visible IDs and touch sectors per live robot."""
    import shapely

    ph, p = w.physics, w.params
    ids, xy, heading, deployed, failed = ph.state()
    boundary = w.world_map.polygon.boundary
    live = deployed & ~failed
    pts = [(int(ids[k]), xy[k]) for k in np.flatnonzero(live)] + [(BASE_ID, np.asarray(w.base_xy))]
    pieces = ph.walls.pieces
    out = {}
    for k in np.flatnonzero(live):
        seen = {
            j for j, q in pts
            if j != ids[k] and np.hypot(*(q - xy[k])) <= p.r_v
            and not shapely.intersects(shapely.LineString([xy[k], q]), boundary)
        }
        angles = []
        for x1, y1, x2, y2 in pieces:  # nearest point of every wall piece within reach
            a, e = np.array([x1, y1]), np.array([x2 - x1, y2 - y1])
            t = min(max(np.dot(xy[k] - a, e) / np.dot(e, e), 0.0), 1.0)
            v = a + t * e - xy[k]
            if np.hypot(*v) <= ph.radius + ph.touch_tolerance:
                angles.append(math.atan2(v[1], v[0]))
        for m in np.flatnonzero(deployed):  # every other body, live or failed
            v = xy[m] - xy[k]
            if m != k and np.hypot(*v) <= 2 * ph.radius + ph.touch_tolerance:
                angles.append(math.atan2(v[1], v[0]))
        flags = [False] * p.n_touch
        for a in angles:
            local = (a - heading[k] + math.pi) % (2 * math.pi)
            flags[min(int(local // (2 * math.pi / p.n_touch)), p.n_touch - 1)] = True
        out[int(ids[k])] = (seen, tuple(flags))
    return out


@pytest.mark.parametrize("n_failed", [0, 3])
def test_a_crowded_tick_matches_brute_force(n_failed: int) -> None:
    """Bearings and touch of a crowd pressed against walls and each other (the batched paths:
    body contacts from the sensing k-d tree, or their own tree once a robot has failed)."""
    m = CATALOGUE["structured"][0]()
    n = 80
    w = World(m, robot_ids=list(range(n)), sensing=SensingParams(sigma=0.0), seed=3, initial="scatter")
    rng = np.random.default_rng(3)
    x0, y0, _, _ = m.bounds
    for rid in range(30):  # a tight clump in a corner: many robot-robot and wall contacts
        w.physics.place(rid, (x0 + 0.06 + 0.105 * (rid % 6), y0 + 0.06 + 0.105 * (rid // 6)))
    w.physics.park(40)
    for rid in range(n_failed):
        w.fail(rid * 7)
    for _ in range(15):
        w.step({rid: tuple(rng.uniform(-0.3, 0.3, 2)) for rid in range(n)})
    got = w.readings()
    ref = _reference_readings(w)
    assert set(got) == set(ref)
    touching = sum(any(r.touch) for r in got.values())
    assert touching >= 10  # the case exercises contacts
    for rid, (seen, flags) in ref.items():
        assert {j for j, _ in got[rid].neighbours} == seen, rid
        assert got[rid].touch == flags, rid


def test_tuple_and_object_commands_drive_the_same_run() -> None:
    """The array fast path for {id: (vx, vy)} and the general path (objects, odd shapes,
    unknown IDs) give the same trajectories."""
    from swarm_msgs import Command

    runs = []
    for kind in ("tuple", "object", "mixed"):
        w = World(ROOM, robot_ids=[1, 2, 3], seed=4, initial="cluster")
        for t in range(5):
            cmd = {1: (0.1, 0.05 * t), 3: (-0.2, 0.1)}
            if kind == "object":
                cmd = {r: Command(r, t, vx, vy) for r, (vx, vy) in cmd.items()}
            elif kind == "mixed":
                cmd = {1: [0.1, 0.05 * t], 3: Command(3, t, -0.2, 0.1), 99: (1.0, 1.0)}
            w.step(cmd)
        runs.append(w.state()["xy"])
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[0], runs[2])
    assert not np.allclose(runs[0][0], World(ROOM, robot_ids=[1, 2, 3], seed=4, initial="cluster").state()["xy"][0])


def test_packing_pauses_the_collector_only_while_it_runs() -> None:
    import gc

    from world_server.readings import bulk_allocation

    assert gc.isenabled()
    with bulk_allocation():
        assert not gc.isenabled()
    assert gc.isenabled()
    with pytest.raises(RuntimeError):
        with bulk_allocation():
            raise RuntimeError("boom")
    assert gc.isenabled()
    gc.disable()
    try:
        with bulk_allocation():
            pass
        assert not gc.isenabled()  # a caller's choice is kept
    finally:
        gc.enable()


def test_the_scenario_brakes_reach_the_physics() -> None:
    from swarm_runtime.scenario import load_scenario
    from world_server.node import build_world

    world, _ = build_world(load_scenario("mapping-loop"))
    assert world.physics.rest_mass == 50.0
    world, _ = build_world(load_scenario("mapping-quick"))
    assert world.physics.rest_mass == 1.0
