"""Visual homing (eq. 2.6), touch projection (Fig 3.9b), frame alignment, angle wraps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarm_agents.controllers.angles import relative_bearing_2pi, relative_bearing_pi, wrap_2pi, wrap_pi
from swarm_agents.controllers.frame_alignment import heading_offset, rotate_bearings
from swarm_agents.controllers.obstacle_slide import obstacle_directions, sector_centres, slide_velocity
from swarm_agents.controllers.visual_homing import bearing_error, homing_velocity


def bearings_at(x: np.ndarray, heading: float, refs: dict[int, np.ndarray]) -> dict[int, float]:
    return {k: math.remainder(math.atan2(*(p - x)[::-1]) - heading, 2 * math.pi) for k, p in refs.items()}


def simulate(start, goal, heading, refs, steps=800, dt=0.1, vmax=0.3, gain=1.5, noise=0.0, rng=None, move=None):
    """Pure kinematics: the robot sees bearings computed from true positions (own frame)."""
    x = np.array(start, float)
    desired = bearings_at(np.array(goal, float), heading, refs)
    c, s = math.cos(heading), math.sin(heading)
    for t in range(steps):
        cur_refs = move(t, refs) if move else refs
        if move:
            desired = bearings_at(np.array(goal, float), heading, move(steps, refs))
        b = bearings_at(x, heading, cur_refs)
        if noise:
            b = {k: v + rng.normal(0, noise) for k, v in b.items()}
        vx, vy = homing_velocity(b, desired, gain=gain, max_speed=vmax)
        x += dt * np.array([c * vx - s * vy, s * vx + c * vy])
    return x


@pytest.mark.parametrize("seed", range(8))
def test_homing_converges_from_random_starts(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 6))
    refs = {k: rng.uniform(-1.0, 1.0, 2) for k in range(n)}
    goal = rng.uniform(-0.3, 0.3, 2)
    while min(np.linalg.norm(goal - p) for p in refs.values()) < 0.2:
        goal = rng.uniform(-0.3, 0.3, 2)
    start = goal + rng.uniform(-0.5, 0.5, 2)
    x = simulate(start, goal, float(rng.uniform(-math.pi, math.pi)), refs)
    assert np.linalg.norm(x - goal) < 0.01


def test_homing_with_noise_stays_near_goal():
    rng = np.random.default_rng(3)
    refs = {0: np.array([1.0, 0.0]), 1: np.array([-0.5, 0.85]), 2: np.array([-0.5, -0.85])}
    x = simulate([0.4, -0.3], [0.0, 0.0], 1.0, refs, noise=math.pi / 72, rng=rng)
    assert np.linalg.norm(x) < 0.08


def test_homing_with_moving_references():
    # Two references slide into their final places while the robot homes (§3.3.2).
    final = {0: np.array([1.0, 0.0]), 1: np.array([0.0, 1.0]), 2: np.array([-0.8, -0.6])}

    def move(t, refs):
        a = min(1.0, t / 200.0)
        out = dict(final)
        out[0] = final[0] + (1 - a) * np.array([0.5, -0.5])
        out[1] = final[1] + (1 - a) * np.array([-0.4, 0.3])
        return out

    x = simulate([0.5, 0.5], [0.1, 0.1], -2.0, final, move=move, steps=900)
    assert np.linalg.norm(x - np.array([0.1, 0.1])) < 0.01


def test_homing_output_and_error_basics():
    assert homing_velocity({}, {1: 0.0}) == (0.0, 0.0)
    assert bearing_error({}, {1: 0.0}) == math.inf
    v = homing_velocity({1: 0.0, 2: 1.0}, {1: 2.0, 2: -2.0}, gain=10.0, max_speed=0.3)
    assert math.hypot(*v) == pytest.approx(0.3)
    assert bearing_error({1: 3.1, 2: 0.0}, {1: -3.1, 2: 0.05}) == pytest.approx(2 * math.pi - 6.2)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=8),
       st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=8))
def test_homing_output_is_bounded(cur, des):
    c = dict(enumerate(cur))
    d = dict(enumerate(des))
    vx, vy = homing_velocity(c, d, gain=1.0)
    assert math.hypot(vx, vy) <= 2 * min(len(c), len(d)) + 1e-9


def _brute_projection(v, contacts):
    best, arg = math.inf, (0.0, 0.0)
    for r in np.linspace(0, 1.5, 151):
        for a in np.linspace(-math.pi, math.pi, 721):
            u = (r * math.cos(a), r * math.sin(a))
            if all(u[0] * math.cos(c) + u[1] * math.sin(c) <= 1e-12 for c in contacts):
                d = math.hypot(u[0] - v[0], u[1] - v[1])
                if d < best:
                    best, arg = d, u
    return arg, best


@pytest.mark.parametrize("v, contacts", [
    ((0.3, 0.1), [0.0]),                        # Fig 3.9b: wall ahead, keep the parallel part
    ((0.2, 0.2), [math.pi / 4]),                # pushing straight into the wall: stop
    ((0.3, 0.25), [0.0, math.pi / 2]),          # corner
    ((0.1, -0.3), [-math.pi / 3, math.pi / 3]),
])
def test_fig39b_projection_into_the_free_sector(v, contacts):
    u = slide_velocity(v, contacts)
    for c in contacts:
        assert u[0] * math.cos(c) + u[1] * math.sin(c) <= 1e-9
    _, dist = _brute_projection(v, contacts)
    assert math.hypot(u[0] - v[0], u[1] - v[1]) <= dist + 0.01


def test_slide_leaves_free_motion_alone_and_slides_along_wall():
    assert slide_velocity((-0.2, 0.1), [0.0]) == (-0.2, 0.1)
    ux, uy = slide_velocity((0.2, 0.1), [0.0])
    assert ux == pytest.approx(0.0) and uy == pytest.approx(0.1)


def test_touch_sectors_ignore_sectors_with_a_visible_robot():
    n = 8
    touch = [False] * n
    touch[4] = touch[6] = True  # sectors around 0 and +pi/2 (centres pi/8, 5pi/8)
    c = sector_centres(n)
    assert obstacle_directions(touch, [0.1]) == [c[6]]
    assert obstacle_directions(touch, []) == [c[4], c[6]]
    assert obstacle_directions(touch, [0.1], exclude_robots=False) == [c[4], c[6]]


@settings(max_examples=50, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))
def test_frame_alignment_from_reciprocal_bearings(phi_i, phi_j, world_angle):
    # i sees j at world angle a, j sees i at a + pi.
    a = world_angle
    th_ij = wrap_pi(a - phi_i)
    th_ji = wrap_pi(a + math.pi - phi_j)
    off = heading_offset(th_ij, th_ji)
    assert math.remainder(off - (phi_j - phi_i), 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    # A bearing seen by j, rotated into i's frame, points the same world way.
    b = rotate_bearings({7: 0.3}, off)[7]
    assert math.remainder((b + phi_i) - (0.3 + phi_j), 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_wrap_conventions():
    assert wrap_pi(math.pi) == -math.pi
    assert relative_bearing_pi(0.2, 0.2) == 0.0  # "same direction" is 0, not -pi (reading note 1)
    assert relative_bearing_pi(3.0, -3.0) == pytest.approx(2 * math.pi - 6.0)
    assert relative_bearing_2pi(0.5, 0.0) == pytest.approx(2 * math.pi - 0.5)
    assert 0.0 <= wrap_2pi(-1e-18) < 2 * math.pi
