"""Bio-inspired bearing controller eq. 2.8 (dissertation §2.2.2): homing from random starts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarm_agents.controllers.bio_inspired import bearing_error, bio_inspired_control, saturate


def bearings(p: np.ndarray, lms: np.ndarray) -> dict[int, float]:
    d = lms - p
    return {i: math.atan2(v[1], v[0]) for i, v in enumerate(d)}


def simulate(start: np.ndarray, home: np.ndarray, lms: np.ndarray, steps: int = 3000, dt: float = 0.1,
             v_max: float = 0.3) -> np.ndarray:
    """Pure kinematic point robot driven by eq. 2.8, speed-saturated as the agent does."""
    target = bearings(home, lms)
    x = start.astype(float).copy()
    for _ in range(steps):
        x = x + dt * saturate(bio_inspired_control(bearings(x, lms), target), v_max)
    return x


@pytest.mark.parametrize("seed", range(6))
def test_converges_to_home_from_random_starts(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 7))
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    lms = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.6, 1.2, (n, 1))
    home = rng.uniform(-0.2, 0.2, 2)
    for _ in range(5):
        start = rng.uniform(-2.5, 2.5, 2)
        if min(np.hypot(*(lms - start).T)) < 0.1:
            continue
        end = simulate(start, home, lms)
        assert np.hypot(*(end - home)) < 0.02, (start, end, home)


def test_home_is_an_equilibrium_and_direction_is_right() -> None:
    lms = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, -0.5]])
    home = np.array([0.1, -0.1])
    b = bearings(home, lms)
    assert np.allclose(bio_inspired_control(b, b), 0.0)
    # a small displacement: the field points back (negative inner product with displacement)
    for dx in ([0.05, 0.0], [0.0, 0.05], [-0.04, 0.03]):
        u = bio_inspired_control(bearings(home + dx, lms), b)
        assert float(u @ np.array(dx)) < 0


def test_only_shared_landmarks_count() -> None:
    assert np.allclose(bio_inspired_control({1: 0.3}, {2: 0.1}), 0.0)
    assert bearing_error({1: 0.3}, {2: 0.1}) == math.inf


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.integers(0, 20), st.floats(-math.pi, math.pi), min_size=0, max_size=12),
       st.dictionaries(st.integers(0, 20), st.floats(-math.pi, math.pi), min_size=0, max_size=12))
def test_output_bounded(cur, des) -> None:
    u = bio_inspired_control(cur, des)
    assert np.all(np.isfinite(u))
    assert np.hypot(*u) <= len(set(cur) & set(des)) + 1e-9
    assert np.hypot(*saturate(u, 0.3)) <= 0.3 + 1e-12
