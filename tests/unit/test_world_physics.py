"""world_server.physics: holonomic discs in pymunk — walls hold, robots collide, depot, failure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_maps.model import WorldMap
from world_server.physics import Physics

ROOM = WorldMap("room", ((0, 0), (4, 0), (4, 3), (0, 3)), (((1.8, 1.0), (2.2, 1.0), (2.2, 2.0), (1.8, 2.0)),), {})


def run(ph: Physics, ticks: int) -> None:
    for _ in range(ticks):
        ph.step()


def xy_of(ph: Physics, rid: int) -> np.ndarray:
    ids, xy, *_ = ph.state()
    return xy[list(ids).index(rid)]


def test_command_is_rotated_by_the_hidden_heading_and_clipped() -> None:
    ph = Physics(ROOM, max_speed=0.3, dt=0.1)
    ph.add_robot(7, (0.5, 0.5), heading=math.pi / 2)
    ph.set_velocity_local(7, 1.0, 0.0)  # forward, 1 m/s -> clipped to 0.3 m/s, world +y
    run(ph, 10)
    p = xy_of(ph, 7)
    assert p[0] == pytest.approx(0.5, abs=1e-9)
    assert 0.5 + 0.28 < p[1] <= 0.5 + 0.3 + 1e-9
    ph.set_velocity_local(7, 0.0, 0.1)  # left of a robot facing +y is world -x
    run(ph, 10)
    assert xy_of(ph, 7)[0] < 0.5 - 0.09


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, math.pi, -math.pi / 2, 0.7])
def test_no_tunnelling_through_walls_at_max_speed(heading: float) -> None:
    """Drive straight at the outer wall or the obstacle at full speed for 40 s."""
    ph = Physics(ROOM, robot_radius=0.05, max_speed=0.3, dt=0.1)
    ph.add_robot(0, (1.0, 1.5), heading=heading)
    ph.set_velocity_local(0, 0.3, 0.0)
    for _ in range(400):
        ph.step()
        p = xy_of(ph, 0)
        assert ROOM.contains(p[None])[0]
        # a contact is found after the substep that made it: overlap at most one substep of motion
        assert ROOM.clearance(p[None])[0] >= 0.05 - 0.3 * ph.dt / ph.substeps - 1e-3
    assert ph.contacts()[0]  # it ends pressed against a wall


def test_fast_robot_with_big_dt_still_held() -> None:
    ph = Physics(ROOM, robot_radius=0.05, max_speed=2.0, dt=0.5)  # 1 m per tick
    assert ph.substeps >= 40
    ph.add_robot(0, (0.5, 1.5), heading=0.0)
    ph.set_velocity_local(0, 2.0, 0.0)
    run(ph, 5)
    assert xy_of(ph, 0)[0] < 1.8  # stopped by the obstacle at x = 1.8


def test_robots_collide_and_do_not_overlap() -> None:
    ph = Physics(ROOM)
    ph.add_robot(1, (0.5, 0.5), heading=0.0)
    ph.add_robot(2, (1.5, 0.5), heading=math.pi)
    ph.set_velocity_local(1, 0.3, 0.0)
    ph.set_velocity_local(2, 0.3, 0.0)
    run(ph, 40)
    d = np.linalg.norm(xy_of(ph, 1) - xy_of(ph, 2))
    assert 0.1 - 0.003 <= d < 0.11
    c = ph.contacts()
    assert c[1] == [pytest.approx(0.0, abs=1e-6)]  # 2 is straight ahead (world +x) of 1
    assert c[2] == [pytest.approx(math.pi, abs=1e-6)]


def test_park_and_place() -> None:
    ph = Physics(ROOM)
    ph.add_robot(1, (0.5, 0.5), heading=0.0, deployed=False)
    ph.add_robot(2, (0.5, 0.5), heading=0.0)  # same spot: 1 is in the depot, no collision
    run(ph, 5)
    ids, xy, heading, deployed, failed = ph.state()
    assert deployed.tolist() == [False, True] and failed.tolist() == [False, False]
    assert xy[1] == pytest.approx([0.5, 0.5])
    assert 1 not in ph.contacts()
    ph.place(1, (1.0, 0.5))
    assert ph.state()[3].tolist() == [True, True]
    ph.park(2)
    ph.set_velocity_local(1, 0.3, 0.0)
    run(ph, 1)
    assert len(ph.space.bodies) == 1


def test_failed_robot_is_an_inert_obstacle() -> None:
    ph = Physics(ROOM)
    ph.add_robot(1, (0.5, 0.5), heading=0.0)
    ph.add_robot(2, (1.0, 0.5), heading=math.pi)
    ph.fail(1)
    ph.set_velocity_local(1, 0.3, 0.0)  # ignored
    ph.set_velocity_local(2, 0.3, 0.0)  # drives into 1
    run(ph, 40)
    assert xy_of(ph, 1) == pytest.approx([0.5, 0.5])  # not pushed, not moving
    assert np.linalg.norm(xy_of(ph, 2) - xy_of(ph, 1)) == pytest.approx(0.1, abs=0.003)
    c = ph.contacts()
    assert 1 not in c  # a failed robot senses nothing
    assert c[2] == [pytest.approx(math.pi, abs=1e-6)]  # but is felt
    assert ph.state()[4].tolist() == [True, False]


def test_vectorised_commands_match_single_ones() -> None:
    a, b = Physics(ROOM), Physics(ROOM)
    rng = np.random.default_rng(3)
    for ph in (a, b):
        for k in range(5):
            ph.add_robot(k, (0.4 + 0.3 * k, 0.4), heading=float(k))
    vel = rng.uniform(-0.4, 0.4, (5, 2))
    for k in range(5):
        a.set_velocity_local(k, *vel[k])
    b.set_velocities_local(list(range(5)), vel)
    assert np.allclose(a._cmd, b._cmd)


def test_deterministic() -> None:
    def trajectory() -> np.ndarray:
        ph = Physics(ROOM)
        rng = np.random.default_rng(0)
        for k in range(20):
            ph.add_robot(k, (0.3 + 0.17 * k, 0.3 + 0.11 * (k % 5)), heading=float(rng.uniform(-3, 3)))
        for _ in range(50):
            ph.set_velocities_local(None, rng.uniform(-0.3, 0.3, (20, 2)))
            ph.step()
        return ph.state()[1]

    assert np.array_equal(trajectory(), trajectory())


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="robot_radius"):
        Physics(ROOM, robot_radius=0.0)
    ph = Physics(ROOM)
    ph.add_robot(1, (0.5, 0.5), 0.0)
    with pytest.raises(ValueError, match="already"):
        ph.add_robot(1, (0.5, 0.5), 0.0)
    with pytest.raises(KeyError):
        ph.park(99)
    ph.set_velocity_local(1, math.nan, 0.0)  # non-finite command = stop
    assert np.all(ph._cmd == 0)


def test_free_robot_moves_at_the_commanded_velocity_every_substep() -> None:
    """Velocity control (force m v_cmd / h, no damping): a robot in free space covers exactly
    v · (dt − one substep) in its first tick and v · dt in each later one."""
    ph = Physics(ROOM, dt=0.1, substeps=4)
    ph.add_robot(0, (1.0, 1.0), heading=0.0)
    ph.set_velocity_local(0, 0.2, -0.1)
    x0 = ph.state()[1][0].copy()
    ph.step()
    x1 = ph.state()[1][0].copy()
    ph.step()
    x2 = ph.state()[1][0]
    assert x1 - x0 == pytest.approx([0.2 * 0.075, -0.1 * 0.075], abs=1e-12)
    assert x2 - x1 == pytest.approx([0.2 * 0.1, -0.1 * 0.1], abs=1e-12)
    ph.set_velocity_local(0, 0.0, 0.0)  # zero command: stops after one substep, no drift
    ph.step()
    x3 = ph.state()[1][0].copy()
    ph.step()
    assert ph.state()[1][0] == pytest.approx(x3, abs=1e-15)


def test_a_body_that_does_not_move_is_never_put_back(caplog: pytest.LogCaptureFixture) -> None:
    """The tunnelling guard looks only at robots that moved farther than their clearance; an
    inert body resting on a wall line (clearance 0, motion 0) is left alone."""
    ph = Physics(ROOM, dt=0.1)
    ph.add_robot(0, (1.0, 1.0), heading=0.0)
    ph.fail(0)
    ph.place(0, (1.0, 0.0))  # on the outer wall y = 0
    with caplog.at_level("WARNING", logger="world_server.physics"):
        run(ph, 3)
    assert not [r for r in caplog.records if "crossed a wall" in r.getMessage()]
    assert xy_of(ph, 0).tolist() == [1.0, 0.0]


def _shove(rest_mass: float, offset: float) -> tuple[float, float]:
    """Robot 1 drives 3 s at 0.2 m/s past (or into) robot 0 at rest; how far each one got."""
    ph = Physics(ROOM, robot_radius=0.05, max_speed=0.3, dt=0.1, rest_mass=rest_mass)
    ph.add_robot(0, (1.0, 2.5), heading=0.0)
    ph.add_robot(1, (0.6, 2.5 + offset), heading=0.0)
    ph.set_velocity_local(1, 0.2, 0.0)
    run(ph, 30)
    return float(np.hypot(*(xy_of(ph, 0) - (1.0, 2.5)))), float(xy_of(ph, 1)[0] - 0.6)


def test_brakes_keep_a_robot_at_rest_in_place() -> None:
    free_head_on, _ = _shove(1.0, 0.0)
    braked_head_on, _ = _shove(50.0, 0.0)
    assert free_head_on > 0.1  # without brakes the driver carries the resting robot along
    assert braked_head_on < free_head_on / 20
    # a driver off the centre line slides round a braked robot and goes on
    free_side, _ = _shove(1.0, 0.04)
    braked_side, driven = _shove(50.0, 0.04)
    assert braked_side < free_side / 5 and braked_side < 0.02
    assert driven > 0.4
    with pytest.raises(ValueError, match="rest_mass"):
        Physics(ROOM, rest_mass=0.5)


def test_pickled_physics_goes_on_from_the_same_state() -> None:
    """A checkpoint (pickle) keeps every body where it was and steps on: a lone robot,
    which nothing touches, moves exactly as in the run it was taken from."""
    import pickle

    ph = Physics(ROOM, max_speed=0.3, dt=0.1)
    ph.add_robot(1, (0.5, 0.5), heading=0.3)
    ph.add_robot(2, (3.5, 2.5), heading=-1.0)
    ph.park(2)
    ph.set_velocity_local(1, 0.2, 0.05)
    run(ph, 5)
    copy = pickle.loads(pickle.dumps(ph))
    assert np.array_equal(xy_of(copy, 1), xy_of(ph, 1))
    for p in (ph, copy):
        p.set_velocity_local(1, 0.2, 0.05)
        run(p, 20)
    assert np.allclose(xy_of(copy, 1), xy_of(ph, 1), atol=1e-12)
    assert xy_of(copy, 1)[0] > xy_of(ph, 1)[0] - 1e-12 > 0.5
    copy.place(2, (3.0, 2.0))
    assert np.allclose(xy_of(copy, 2), (3.0, 2.0))
