"""Frontier sides that face floor the swarm covered before are not frontier.

In a cycle after the first, the complex holds only 𝒦^i and the robots placed since; the
floor behind 𝒦^i that the free robots left looks uncovered. The placement history knows it
was covered (:meth:`~coordinator.mapping.history.PlaceHistoryMixin._covered_before`). Hand-
solved case: a unit hexagon patch where one robot has left.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordinator.coverage.deployment_angle import Deployment
from coordinator.coverage.fence import HalfEdge
from coordinator.mapping.mission import MappingMission

POS = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.5, math.sqrt(3) / 2), 3: (0.5, -math.sqrt(3) / 2)}


def _bearing(a: int, b: int) -> float:
    return math.atan2(POS[b][1] - POS[a][1], POS[b][0] - POS[a][0])


def _side(i: int, j: int) -> HalfEdge:
    """The side of (i, j) whose new robot is at 60° from i→j (counter-clockwise)."""
    d = Deployment(i, j, 1, math.pi / 3, -math.pi / 3, None, None, 0.0, 0.0, None)
    return HalfEdge(i, j, 1, d, "frontier", "frontier")


def _mission(covered_back: int, since: str = "any") -> MappingMission:
    cfg = {"mission": {"covered_back": covered_back, "covered_since": since},
           "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(4)), np.random.default_rng(0))
    # all four stood together (robots 0, 1, 2 above the edge 0-1, robot 3 below) ...
    links = {0: [1, 2, 3], 1: [0, 2, 3], 2: [0, 1], 3: [0, 1]}
    m.places.observe({r: 0 for r in POS}, {a: [(b, _bearing(a, b)) for b in nb] for a, nb in links.items()})
    # ... then robot 2 went off as a free robot; the stage is 0, 1, 3
    m.place = {0: 0, 1: 0, 2: 1, 3: 0}
    m.stage, m.stage_set = 2, {0, 1, 3}
    return m


def test_the_side_towards_the_left_robot_is_dropped_and_the_outer_side_stays():
    m = _mission(1)
    up, out = _side(0, 1), _side(1, 3)
    assert [h.key for h in m._drop_covered_before([up, out])] == [out.key]
    # switched off: both stay
    assert len(_mission(0)._drop_covered_before([up, out])) == 2


def test_covered_since_earlier_counts_only_the_places_of_earlier_cycles():
    # robot 2's place was recorded before the cycle began: its triangle still drops the side
    m = _mission(1, "earlier")
    m.places_at_start = m.places.places()
    up, out = _side(0, 1), _side(1, 3)
    assert [h.key for h in m._drop_covered_before([up, out])] == [out.key]
    # robot 2 stood there only during this cycle (a blocked placement, then it left): the
    # side beside it is frontier again
    m = _mission(1, "earlier")
    m.places_at_start = m.places.places() - {(2, 0)}
    assert [h.key for h in m._drop_covered_before([up, out])] == [up.key, out.key]
    # "any" (the default) counts it
    m = _mission(1)
    m.places_at_start = m.places.places() - {(2, 0)}
    assert [h.key for h in m._drop_covered_before([up, out])] == [out.key]


def test_covered_since_names_the_field_when_bad():
    with pytest.raises(ValueError, match="mission.covered_since"):
        _mission(1, "later")
