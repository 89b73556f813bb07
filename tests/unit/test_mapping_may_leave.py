"""Which free robot may leave the swarm (coordinator.mapping.history, ``_may_leave``), on a
hand-built case with known truth: a ring of eight robots round an obstacle they touched,
one of its links long, and two tails of robots hanging off the ring."""

from __future__ import annotations

import math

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
        self.void = 0.0
        self._evidence_key = None
        self._evidence_cache = None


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
