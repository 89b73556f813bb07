"""Deployment angle (Algorithm 4, Fig 3.7) and the apex placement of the frontier robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordinator.coverage.deployment_angle import away_from_neighbours, deployment_angle
from coordinator.coverage.placement import apex_placement, triangulate
from tests.unit.coverage_oracle import sense





def test_fig37_sixty_degrees_without_neighbours():
    b, adj = sense({1: (0.0, 0.0), 2: (0.9, 0.0)}, headings={1: 0.3, 2: -1.0})
    for sigma in (1, -1):
        d = deployment_angle(1, 2, sigma, adj, b)
        assert d.theta_i_new == pytest.approx(sigma * math.pi / 3)
        assert d.theta_j_new == pytest.approx(-sigma * math.pi / 3)
        assert d.corner is None


@pytest.mark.parametrize("deg, expected", [(90.0, 45.0), (110.0, 55.0), (150.0, 60.0), (200.0, 60.0)])
def test_fig37b_bisector_when_a_neighbour_is_close(deg, expected):
    # k on the open side of {i, j} at `deg` from j, seen only by i.
    a = math.radians(deg)
    pos = {1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.9 * math.cos(a), 0.9 * math.sin(a))}
    b, adj = sense(pos, headings={1: 2.0, 2: 0.5, 3: -2.5})
    # for 200 degrees k is on the other side: sigma=+1 has no neighbour
    d = deployment_angle(1, 2, 1, adj, b)
    assert d.theta_i_new == pytest.approx(math.radians(expected), abs=1e-9)
    assert d.theta_j_new == pytest.approx(-math.pi / 3)


def test_corner_refused_below_threshold_and_algorithm_variant():
    beta = math.pi / 72
    a = math.pi / 3 - beta  # between pi/3 - 2 beta and pi/3
    pos = {1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.9 * math.cos(a), 0.9 * math.sin(a))}
    b, adj = sense(pos, blocked={frozenset((2, 3))})
    text = deployment_angle(1, 2, 1, adj, b, beta=beta, corner_rule="text")
    algo = deployment_angle(1, 2, 1, adj, b, beta=beta, corner_rule="algorithm")
    assert text.corner is None and text.theta_i_new == pytest.approx(a / 2)
    assert algo.corner == frozenset((1, 3)) and algo.theta_i_new is None


def test_away_from_neighbours_in_a_single_file():
    b, _ = sense({1: (0.0, 0.0), 2: (-0.9, 0.05), 3: (-0.8, -0.1)}, headings={1: 1.0})
    d, gap = away_from_neighbours(1, b)
    # away from both neighbours, i.e. world +x, which is -1.0 rad in robot 1's frame
    assert math.remainder(d - (-1.0), 2 * math.pi) == pytest.approx(0.0, abs=0.1)
    assert gap > math.pi


@pytest.mark.parametrize("seed", range(5))
def test_apex_bearings_match_true_geometry(seed):
    rng = np.random.default_rng(seed)
    hd = {n: float(rng.uniform(-math.pi, math.pi)) for n in range(1, 5)}
    pos = {1: (0.0, 0.0), 2: (0.9, 0.1), 3: (0.5, -0.7), 4: (0.8, -0.55)}
    b, adj = sense(pos, headings=hd)
    tv, tw = math.radians(50), -math.radians(60)
    pl = apex_placement(1, 2, tv, tw, b, extra={3, 4}, max_ref_distance=5.0)
    # True apex: ray from 1 at (bearing to 2) + 50 deg, ray from 2 at (bearing to 1) - 60 deg.
    v, w = np.array(pos[1]), np.array(pos[2])
    a1 = math.atan2(*(w - v)[::-1]) + tv
    a2 = math.atan2(*(v - w)[::-1]) + tw
    d1, d2 = np.array([math.cos(a1), math.sin(a1)]), np.array([math.cos(a2), math.sin(a2)])
    s, _ = np.linalg.solve(np.column_stack([d1, -d2]), w - v)
    apex = v + s * d1
    assert pl.distance == pytest.approx(s / np.linalg.norm(w - v))
    for n in (2, 3, 4):
        true = math.atan2(*(np.array(pos[n]) - apex)[::-1]) - hd[1]
        assert math.remainder(pl.desired[n] - true, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    true_old = math.atan2(*(v - apex)[::-1]) - hd[1]
    assert math.remainder(pl.desired_old - true_old, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_triangulation_refuses_nearly_parallel_rays():
    b, _ = sense({1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.45, 0.001)})
    assert triangulate(1, 2, 3, b) is None
    b, _ = sense({1: (0.0, 0.0), 2: (0.9, 0.0), 3: (0.45, 0.6)})
    x, y = triangulate(1, 2, 3, b)
    assert (x * 0.9, y * 0.9) == pytest.approx((0.45, 0.6))
