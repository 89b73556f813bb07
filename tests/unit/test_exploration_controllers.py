"""Random walk (§5.2.4) and unscaled-distance controller (§5.4.1) of the exploration agents."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarm_agents.controllers.random_walk import random_walk_step, reflect_heading
from swarm_agents.controllers.unscaled_distance import (
    equidistant_control,
    isosceles_score,
    midpoint_control,
    unscaled_distance,
    unscaled_vector,
)


def test_random_walk_is_seeded_and_unit() -> None:
    a = [random_walk_step(0.0, np.random.default_rng(3), 0.1)[0] for _ in range(2)]
    assert a[0] == a[1]
    h, d = random_walk_step(1.0, np.random.default_rng(0), 0.1, bias=np.array([0.0, 5.0]), bias_weight=1.0)
    assert np.hypot(*d) == pytest.approx(1.0)
    assert d[1] > 0.9  # the strong bias dominates
    assert -math.pi <= h < math.pi


def test_biased_walk_drifts_along_the_bias() -> None:
    rng = np.random.default_rng(1)
    h, x = 0.0, np.zeros(2)
    for _ in range(2000):
        h, d = random_walk_step(h, rng, 0.1, turn_sigma=2.0, bias=np.array([0.0, 1.0]), bias_weight=0.8)
        x += 0.03 * d
    assert x[1] > 20.0 and x[1] > 2 * abs(x[0])


def test_reflect_heading() -> None:
    assert reflect_heading(0.3, math.pi) == 0.3  # moving away from a contact behind
    r = reflect_heading(math.pi / 4, 0.0)  # wall ahead at +x
    assert math.cos(r) < 0 and math.isclose(math.sin(r), math.sin(math.pi / 4))


@settings(max_examples=100, deadline=None)
@given(st.floats(-3, 3), st.floats(0.5, 3), st.floats(-math.pi, math.pi), st.floats(0.05, 0.5))
def test_law_of_sines_gives_distance_over_travel(lx, ly, heading, travel) -> None:
    """Independent truth: true distance / travelled distance from positions."""
    p0 = np.zeros(2)
    L = np.array([lx, ly])
    v = travel * np.array([math.cos(heading), math.sin(heading)])
    p1 = p0 + v
    th0 = math.atan2(*(L - p0)[::-1])
    th1 = math.atan2(*(L - p1)[::-1])
    dth = math.remainder(th1 - th0, 2 * math.pi)
    if abs(math.sin(dth)) < 1e-3 or np.hypot(*(L - p1)) < 0.1:
        return
    d_true = float(np.hypot(*(L - p1))) / travel
    assert unscaled_distance(th0 - heading, dth) == pytest.approx(d_true, rel=1e-6)
    vec = unscaled_vector(th0, th0 + dth, heading)
    assert vec == pytest.approx((L - p1) / travel, rel=1e-6, abs=1e-9)


def test_unscaled_distance_unobservable() -> None:
    with pytest.raises(ValueError):
        unscaled_distance(0.3, 0.0)


def test_midpoint_field_vanishes_at_midpoint_only() -> None:
    A, B = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    assert np.allclose(midpoint_control(A - [1.0, 0.0], B - [1.0, 0.0]), 0.0)
    x = np.array([0.3, 1.0])
    u0 = midpoint_control(A - x, B - x)
    assert float(u0 @ (np.array([1.0, 0.0]) - x)) > 0  # points towards the midpoint


@pytest.mark.parametrize("scale", [1.0, 0.2, 7.0])
def test_equidistant_controller_drives_onto_bisector_and_along_it(scale: float) -> None:
    """Kinematic simulation: from random starts, the robot reaches the bisector of A, B and moves along +ĉ⊥."""
    rng = np.random.default_rng(4)
    A, B = np.array([-1.0, 0.0]), np.array([1.0, 0.0])
    for _ in range(8):
        x = rng.uniform([-1.5, -1.5], [1.5, -0.2])
        for _ in range(400):
            u = equidistant_control((A - x) / scale, (B - x) / scale, k=2.0)  # unknown scale C
            assert np.hypot(*u) == pytest.approx(1.0)
            x = x + 0.01 * u
        assert abs(x[0]) < 0.05  # on the equidistant line x = 0
        assert x[1] > 0.5  # moved in the ĉ⊥ = +y direction


def test_isosceles_score() -> None:
    a, b = np.array([-1.0, 1.0]), np.array([1.0, 1.0])
    assert isosceles_score(a, b, math.sqrt(2)) == pytest.approx(0.0)
    assert isosceles_score(np.array([-0.5, 1.0]), b, math.hypot(0.5, 1)) > 0.2  # off the bisector
    assert isosceles_score(a * 2, b * 2, math.sqrt(2)) == pytest.approx(1.0)  # not the nearest pair
    with pytest.raises(ValueError):
        isosceles_score(a, b, 0.0)
