"""Frontier identification (dissertation §5.2.1, Fig 5.3): inside/outside test and clearing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Point

from coordinator.exploration.frontier import (
    FrontierStatus,
    FrontierTable,
    inside_explored_polygon,
    largest_gap,
    relative_bearing,
    split_frontiers,
)


def bearings_from(p: np.ndarray, landmarks: dict[int, tuple[float, float]], rot: float = 0.0) -> dict[int, float]:
    return {k: math.atan2(y - p[1], x - p[0]) + rot for k, (x, y) in landmarks.items()}


TRIANGLE = {1: (0.0, 0.0), 2: (2.0, 0.0), 3: (1.0, 1.6)}


def test_fig_5_3_outside_clears_nothing_inside_clears_three() -> None:
    # (a)/(b): outside the triangle, below edge 1-2 -> largest gap > π, nothing cleared
    b_out = bearings_from(np.array([1.0, -0.5]), TRIANGLE)
    assert largest_gap(b_out.values()) > math.pi
    assert not inside_explored_polygon(b_out.values())
    cleared, undetermined = split_frontiers(b_out)
    assert cleared == set() and len(undetermined) == 6
    # (c): inside -> <1,2>, <2,3>, <3,1> cleared (1, 2, 3 counter-clockwise)
    b_in = bearings_from(np.array([1.0, 0.5]), TRIANGLE)
    assert inside_explored_polygon(b_in.values())
    cleared, undetermined = split_frontiers(b_in)
    assert cleared == {(1, 2), (2, 3), (3, 1)}
    assert undetermined == {(2, 1), (3, 2), (1, 3)}


def test_relative_bearing_uses_chapter_5_wrap() -> None:
    assert relative_bearing(0.0, -0.1) == pytest.approx(2 * math.pi - 0.1)
    assert 0.0 <= relative_bearing(1.0, 1.0) < 2 * math.pi


@settings(max_examples=200, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=3, max_size=8, unique=True),
    robot=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
    rot=st.floats(-math.pi, math.pi),
)
def test_inside_test_matches_convex_hull(pts, robot, rot) -> None:
    """Independent truth: shapely's convex hull of the landmark positions."""
    p = np.array(robot)
    lms = {i: q for i, q in enumerate(pts)}
    hull = MultiPoint(pts).convex_hull
    # avoid degenerate cases: robot on/near the hull boundary or at a landmark
    if hull.area < 1e-2 or hull.exterior.distance(Point(robot)) < 1e-3 or min(np.hypot(*(np.array(pts) - p).T)) < 1e-3:
        return
    inside = inside_explored_polygon(bearings_from(p, lms, rot).values())
    assert inside == hull.contains(Point(robot))


@settings(max_examples=100, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=3, max_size=6, unique=True),
    robot=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
)
def test_cleared_pairs_hold_the_robot_on_their_left(pts, robot) -> None:
    """A cleared <a,b> means the observer is on the left of a -> b (orientation convention)."""
    p = np.array(robot)
    P = np.array(pts)
    if min(np.hypot(*(P - p).T)) < 1e-3:
        return
    cleared, undetermined = split_frontiers(bearings_from(p, dict(enumerate(pts))))
    k = len(pts)
    assert len(cleared) in (0, k * (k - 1) // 2)
    assert len(cleared) + len(undetermined) == k * (k - 1)
    for a, b in cleared:
        cross = (P[b, 0] - P[a, 0]) * (p[1] - P[a, 1]) - (P[b, 1] - P[a, 1]) * (p[0] - P[a, 0])
        if abs(cross) > 1e-6:
            assert cross > 0


def test_table_lifecycle() -> None:
    t = FrontierTable()
    out = bearings_from(np.array([1.0, -0.5]), TRIANGLE)
    assert t.observe(out) == (0, 6)
    assert len(t) == 6
    assert t.observe(bearings_from(np.array([1.0, 0.5]), TRIANGLE)) == (3, 0)
    assert set(t.unexplored()) == {(2, 1), (3, 2), (1, 3)}
    # cleared is final: an outside observation does not reopen it
    t.observe(out)
    assert t.status[(1, 2)] is FrontierStatus.CLEARED
    # obstacle boundary (Fig 5.4a) and potential boundary (time limit)
    t.mark_obstacle((2, 1))
    t.mark_potential((3, 2))
    assert t.unexplored() == [(1, 3)]
    assert t.status[(2, 1)] is FrontierStatus.OBSTACLE
    t.mark_potential((2, 1))  # final status wins
    assert t.status[(2, 1)] is FrontierStatus.OBSTACLE
    # a potential boundary can still be cleared by a later observation, or reopened
    t.reopen((3, 2))
    assert t.is_open((3, 2))
    t.clear((3, 2))
    assert not t.is_open((3, 2))
    # utility numerator: unexplored frontiers sharing a landmark with <1,3> (itself included)
    t.observe({7: 0.0, 1: 0.3})  # adds <7,1> and <1,7>
    assert t.sharing((1, 3)) == 3
    assert t.counts() == {"unexplored": 3, "cleared": 4, "obstacle": 1, "potential": 0}


def test_two_landmarks_are_never_inside() -> None:
    assert not inside_explored_polygon([0.0, math.pi - 1e-6])
    with pytest.raises(ValueError):
        largest_gap([])
