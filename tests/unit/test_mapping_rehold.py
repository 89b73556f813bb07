"""A free robot held for a loop and then dropped by the map's clean-up is not held again
(the mapping mission's ``rehold = 0``; coordinator.mapping.history ``_drop_from_map``)."""

from __future__ import annotations

from collections import Counter

from coordinator.mapping.history import PlaceHistoryMixin


class _Probe(PlaceHistoryMixin):
    def __init__(self) -> None:
        self.kept = {1: (2, "gvg"), 2: (3, "link"), 3: (3, "link")}
        self.free: set[int] = {7}
        self.held = {2, 3}  # robots 2 and 3 were held for a loop in cycle 3
        self.unholdable: set[int] = set()
        self.map_drops: Counter[str] = Counter()


def test_a_dropped_held_robot_becomes_unholdable_and_the_others_do_not() -> None:
    p = _Probe()
    p._drop_from_map({1, 2}, "cycle 3: map thinned", "thinned")
    assert p.unholdable == {2}  # held, then dropped
    assert p.held == {3}  # still held, still on the map
    assert p.free == {1, 2, 7}
    assert sorted(p.kept) == [3]
    assert p.map_drops["thinned"] == 2
