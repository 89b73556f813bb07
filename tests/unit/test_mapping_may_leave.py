"""Which free robot may leave the swarm (coordinator.mapping.history, ``_may_leave``), on a
hand-built case with known truth: a ring of eight robots round an obstacle they touched,
one of its links long, and two tails of robots hanging off the ring."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from coordinator.mapping.free_loops import PlacementHistory
from coordinator.mapping.history import PlaceHistoryMixin
from coordinator.mapping.mission import MappingMission


class _Probe(PlaceHistoryMixin):
    """The mixin with the attributes the mapping mission gives it, and nothing else."""

    _graph = staticmethod(MappingMission._graph)

    def __init__(self, places: PlacementHistory) -> None:
        self.places = places
        self.place: dict[int, int] = {}
        self.free_loops = True
        self.keep_loops = True
        self.touch_depth = 0.25
        self.fragile = 0.9
        self.fragile_top = 0
        self.fragile_near = True
        self.void = 0.0
        self.hold_points = 2
        self.covered_points = True
        self.map_loops = True
        self.weakest_link = True
        self.merge_rule = False
        self.loop_evidence = "layout"
        self.pocket_links = 0
        self._held = None
        self._evidence_key = None
        self._evidence_cache = None
        self._layout_key = None
        # every robot is a free robot that can still be sent out, unless a test says otherwise
        self.kept: dict[int, tuple[int, str]] = {}
        self.stage_set: set[int] | None = None
        self.free = set(range(30))
        self.failures: Counter[int] = Counter()
        self.max_failures = 3


def _case() -> tuple[_Probe, dict[int, set[int]]]:
    # ring 0..7 round the origin; the gap between 0 and 7 is the widest (its link is long)
    angles = [2 * math.pi * k / 8.6 for k in range(8)]
    xy = {k: (math.cos(a), math.sin(a)) for k, a in enumerate(angles)}
    # tail 10-11-12 off robot 3 (far from the long link), robot 20 off robot 0 (next to it)
    out3 = np.array(xy[3]) * 1.0
    xy[10], xy[11], xy[12] = (tuple(out3 * 1.7), tuple(out3 * 2.4), tuple(out3 * 3.1))
    xy[20] = tuple(np.array(xy[0]) * 1.7)
    links = [(k, k + 1) for k in range(7)] + [(7, 0), (3, 10), (10, 11), (11, 12), (0, 20)]
    whole: dict[int, set[int]] = {k: set() for k in xy}
    for a, b in links:
        whole[a].add(b)
        whole[b].add(a)
    rng = np.random.default_rng(0)
    rot = {k: float(rng.uniform(-math.pi, math.pi)) for k in xy}
    readings = {a: [(b, math.atan2(xy[b][1] - xy[a][1], xy[b][0] - xy[a][0]) - rot[a]) for b in whole[a]] for a in xy}
    # each ring robot touched the obstacle three times, towards the middle of the ring
    touch = {k: [math.atan2(-xy[k][1], -xy[k][0]) - rot[k] + d for d in (-0.15, 0.0, 0.15)] for k in range(8)}
    h = PlacementHistory()
    h.observe({k: 0 for k in xy}, readings, touch)
    return _Probe(h), whole


def test_the_case_has_one_long_link_on_the_ring() -> None:
    angles = [2 * math.pi * k / 8.6 for k in range(8)]
    chords = [2 * math.sin((angles[1] - angles[0]) / 2)] * 7 + [2 * math.sin((2 * math.pi - angles[7]) / 2)]
    assert chords[-1] > chords[0] / 0.9  # only the 7-0 link is fragile


def test_a_ring_robot_may_not_leave_and_the_far_tail_end_may() -> None:
    probe, whole = _case()
    assert not probe._may_leave(2, whole)  # opens the loop round the touch points
    assert probe._may_leave(12, whole)  # a tail end far from the long link


def test_a_robot_next_to_the_long_link_is_held_one_far_from_it_is_not() -> None:
    probe, whole = _case()
    # robot 20 stands next to robot 0, an end of the long link: its leaving may knock it
    assert not probe._may_leave(20, whole)
    # robot 10 is not a cut vertex once 11 and 12 are gone; on its own tail it is:
    assert not probe._may_leave(10, whole)  # it would split the swarm (11, 12 hang on it)
    whole2 = {k: set(v) for k, v in whole.items() if k not in (11, 12)}
    whole2[10] -= {11}
    probe2, _ = _case()
    assert probe2._may_leave(10, whole2)


def test_a_robot_given_up_does_not_hold_the_robot_it_hangs_on() -> None:
    probe, whole = _case()
    whole2 = {k: set(v) for k, v in whole.items() if k != 12}
    whole2[11] -= {12}
    probe.free -= {11}  # robot 11 failed its trips: no longer free, nor on the map
    probe.failures[11] = 3
    assert probe._may_leave(10, whole2)  # only 11 hangs on 10, and 11 no longer matters
    probe.kept[11] = (1, "gvg")  # ... but a map robot does
    assert not probe._may_leave(10, whole2)


def test_touch_points_inside_a_triangle_of_places_are_dropped() -> None:
    # three robots that stood together (a 2-simplex of the history); robot 0 "touched"
    # three times into the triangle (impossible: that floor was covered) and three times out
    xy = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.5, math.sqrt(3) / 2)}
    readings = {a: [(b, math.atan2(xy[b][1] - xy[a][1], xy[b][0] - xy[a][0])) for b in xy if b != a] for a in xy}
    inward, outward = math.pi / 6, math.pi + math.pi / 6
    touch = {0: [inward + d for d in (-0.1, 0.0, 0.1)] + [outward + d for d in (-0.1, 0.0, 0.1)]}
    for covered, expected in ((True, 3), (False, 6)):
        h = PlacementHistory()
        h.observe({k: 0 for k in xy}, readings, touch)
        probe = _Probe(h)
        probe.covered_points = covered
        ev = probe._evidence()
        assert ev is not None
        _, points, _ = ev
        assert len(points) == expected
        if covered:  # the ones left are those outside, on the far side of robot 0
            assert np.all(points[:, 0] < 0.0)


def _case_with_bypass() -> tuple[_Probe, dict[int, set[int]]]:
    """The ring, its long link 7-0 bypassed outside by the chain 7-30-31-32-0 of short links."""
    probe, whole = _case()
    angles = [2 * math.pi * k / 8.6 for k in range(8)]
    xy = {k: (math.cos(a), math.sin(a)) for k, a in enumerate(angles)}
    for k, a in zip((30, 31, 32), (5.3, 5.75, 6.2)):
        xy[k] = (1.5 * math.cos(a), 1.5 * math.sin(a))
    for k, p in ((10, 1.7), (11, 2.4), (12, 3.1)):
        xy[k] = tuple(np.array(xy[3]) * p)
    xy[20] = tuple(np.array(xy[0]) * 1.7)
    for a, b in ((7, 30), (30, 31), (31, 32), (32, 0)):
        whole.setdefault(a, set()).add(b)
        whole.setdefault(b, set()).add(a)
    readings = {a: [(b, math.atan2(xy[b][1] - xy[a][1], xy[b][0] - xy[a][0])) for b in whole[a]] for a in xy}
    touch = {k: [math.atan2(-xy[k][1], -xy[k][0]) + d for d in (-0.15, 0.0, 0.15)] for k in range(8)}
    h = PlacementHistory()
    h.observe({k: 0 for k in xy}, readings, touch)
    probe.places = h
    return probe, whole


def test_a_loop_the_map_holds_over_a_long_link_does_not_hold_a_free_robot() -> None:
    # robot 31 is on the only loop round the points that has no long link; without it the
    # loop hangs on 7-0. While the ring is free robots too, 31 is held; once the ring is
    # the map's, the map keeps that loop and 31 may go (it stands far from the long link)
    probe, whole = _case_with_bypass()
    assert not probe._may_leave(31, whole)
    probe.kept = {k: (1, "gvg") for k in range(8)}
    assert probe._may_leave(31, whole)
    probe.map_loops = False
    assert not probe._may_leave(31, whole)
    # a robot of the map's loop itself is still held, whatever the map holds
    probe.map_loops = True
    assert not probe._may_leave(3, whole)


def test_a_held_robot_brings_the_loop_it_holds() -> None:
    probe, whole = _case()
    assert probe._held_loop() == set()  # nothing held yet
    assert not probe._may_leave(2, whole)
    assert probe._held_loop() == set(range(8))  # the ring round the touch points, tails not
    assert probe._may_leave(12, whole)
    assert probe._held_loop() == set()

