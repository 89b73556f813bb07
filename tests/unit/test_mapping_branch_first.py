"""``branch_first``: a later cycle's trips go where the map's branches meet the frontier
(coordinator.mapping.mission.MappingMission._near_branches).

Hand-built swarm: a frontier row 0-1-…-8 (𝒦^i); the map's branch comes in at robot 1
(map robot 20 next to it); free robots hang off robot 8.
"""

from __future__ import annotations

import doctest

import numpy as np

import coordinator.mapping.mission as mission_mod
from coordinator.mapping.mission import MappingMission

ROW = list(range(9))


def swarm() -> dict[int, set[int]]:
    edges = [(a, a + 1) for a in ROW[:-1]] + [(1, 20), (8, 30), (30, 31)]
    whole: dict[int, set[int]] = {}
    for a, b in edges:
        whole.setdefault(a, set()).add(b)
        whole.setdefault(b, set()).add(a)
    return whole


def mission(branch_first: int) -> MappingMission:
    cfg = {"mission": {"branch_first": branch_first}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(40)), np.random.default_rng(0))
    m.stage = 2
    m.stage_set = set(ROW)
    m.frontier_start = set(ROW)
    m.branch_ends = {1}
    return m


def test_targets_near_the_branch_end_only():
    m = mission(2)
    assert m._near_branches(swarm(), set(ROW)) == {0, 1, 2, 3}


def test_the_cycles_new_robots_are_anchors_too():
    """Robot 40 was placed beyond robot 6 in this cycle: the targets round it count."""
    m = mission(1)
    whole = swarm()
    whole[6].add(40)
    whole[40] = {6}
    m.stage_set |= {40}
    assert m._near_branches(whole, set(ROW) | {40}) == {0, 1, 2, 6, 40}


def test_no_anchor_no_narrowing():
    """Without a branch end on the frontier the set is empty, and _plan keeps every target."""
    m = mission(2)
    m.branch_ends = set()
    assert m._near_branches(swarm(), set(ROW)) == set()


def test_off_by_default():
    cfg = {"mission": {}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    assert MappingMission(cfg, list(range(4)), np.random.default_rng(0)).branch_first == 0


def test_branch_ends_are_the_frontier_robots_on_or_next_to_the_map():
    ends = MappingMission._branch_ends(set(ROW), {20, 5}, swarm())
    assert ends == {1, 4, 5, 6}


def test_doctests():
    assert doctest.testmod(mission_mod).failed == 0
