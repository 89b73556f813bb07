"""Several free robots on their way to the frontier at once (``trips``, coordinator.mapping.trips).

Hand-built swarm: a frontier row 0-1-2-3-4-5-6 and three chains of free robots hanging off
it, 10-11-12 off robot 0, 20-21-22 off robot 6 and 30-31 off robot 3.
"""

from __future__ import annotations

import doctest
import math

import numpy as np

import coordinator.mapping.trips as trips_mod
from coordinator.coverage.fence import HalfEdge
from coordinator.mapping.mission import MappingMission
from swarm_msgs import Observation

ROW = list(range(7))


def swarm() -> dict[int, set[int]]:
    edges = [(a, a + 1) for a in ROW[:-1]] + [(0, 10), (10, 11), (11, 12), (6, 20), (20, 21), (21, 22), (3, 30), (30, 31)]
    whole: dict[int, set[int]] = {}
    for a, b in edges:
        whole.setdefault(a, set()).add(b)
        whole.setdefault(b, set()).add(a)
    return whole


def mission(trips: int) -> MappingMission:
    cfg = {"mission": {"trips": trips}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(40)), np.random.default_rng(0))
    m.stage = 2
    m._may_leave = lambda t, whole: True  # type: ignore[method-assign]
    return m


def _obs(rid: int, status: str = "idle", blocked: bool = False) -> Observation:
    return Observation(robot_id=rid, tick=1, status=status, info={"blocked": 1.0} if blocked else {})


def test_doctests():
    assert doctest.testmod(trips_mod).failed == 0


def test_trips_are_apart_and_off_each_others_paths():
    m = mission(3)
    whole = swarm()
    usable = {10, 11, 12, 20, 21, 22, 30, 31}
    first = m._farthest_path(whole, usable, set(ROW), set())
    assert first == [12, 11, 10, 0]  # farthest first, as with one trip at a time
    paths = m._more_trips(whole, usable, set(ROW), set(), first)
    assert paths == [[12, 11, 10, 0], [22, 21, 20, 6], [31, 30, 3]]
    robots = [p[0] for p in paths]
    for i, p in enumerate(paths):
        assert not set(robots) & set(p[1:])  # no travelling robot is a reference of a path
        for q in paths[i + 1:]:
            assert abs(p[-1] - q[-1]) > m.trip_gap  # frontier ends more than 2 links apart on the row


def test_one_trip_when_trips_is_one_and_no_more_than_asked():
    whole = swarm()
    usable = {10, 11, 12, 20, 21, 22, 30, 31}
    m = mission(2)
    first = m._farthest_path(whole, usable, set(ROW), set())
    assert len(m._more_trips(whole, usable, set(ROW), set(), first)) == 2
    assert mission(1).parallel == 1


def test_a_robot_that_may_not_leave_is_skipped_not_held():
    m = mission(3)
    m._may_leave = lambda t, whole: t != 22  # type: ignore[method-assign]
    whole = swarm()
    usable = {10, 11, 12, 20, 21, 22, 30, 31}
    paths = m._more_trips(whole, usable, set(ROW), set(), [12, 11, 10, 0])
    assert [p[0] for p in paths] == [12, 21, 31]
    assert 22 not in m.kept and 22 not in m.held


def test_travelling_and_visiting_settle_each_trip_on_its_own():
    m = mission(2)
    m.stage_set, m.free = {0, 6}, {12, 22}
    def side(i: int, j: int) -> HalfEdge:
        return HalfEdge(i, j, 1, None, "frontier", "frontier")  # type: ignore[arg-type] - not read here

    m.trips = [{"robot": 12, "v": 0, "w": 1, "side": side(0, 1), "direct": False},
               {"robot": 22, "v": 6, "w": 5, "side": side(5, 6), "direct": False}]
    m.phase, m.phase_tick, m.tick = "travelling", 0, 1
    m.obs = {12: _obs(12, "arrived"), 22: _obs(22, "stuck")}
    out = type("Out", (), {"tasks": []})()
    m._phase_travelling(1, out)
    assert [t["robot"] for t in m.trips] == [12] and m.failures[22] == 1 and m.failures[12] == 0
    # both placed at once: one lands, the other is blocked on its way and its side goes to O
    m.trips.append({"robot": 22, "v": 6, "w": 5, "side": side(5, 6), "direct": True})
    m.obs = {12: _obs(12, "arrived"), 22: _obs(22, "stuck", blocked=True)}
    before = m.deployments
    m._phase_visiting(2, out)
    assert m.trips == [] and m.deployments == before + 1
    assert 12 in m.stage_set and 12 not in m.free and 22 in m.free
    assert side(5, 6).key in m.marks and m.failures[22] == 2
    assert m.phase == "settle" and math.isfinite(m.phase_tick)


def test_a_frontier_robot_is_given_up_as_a_target_after_target_tries_failed_trips():
    m = mission(2)
    m.target_tries = 2
    m.stage_set, m.free = {0, 6}, {12, 22}
    for n in range(2):
        m.trips = [{"robot": 12, "v": 0, "w": 1, "side": None, "direct": False},
                   {"robot": 22, "v": 6, "w": 5, "side": None, "direct": False}]
        m.obs = {12: _obs(12, "stuck"), 22: _obs(22, "arrived")}
        m._phase_travelling(n, type("Out", (), {"tasks": []})())
    assert m.target_fail[0] == 2 and m.target_fail[6] == 0
    assert m._live_targets(set(ROW)) == set(ROW) - {0}
    # the farthest free robot now goes to the next frontier robot instead
    path = m._farthest_path(swarm(), {10, 11, 12}, m._live_targets(set(ROW)), set())
    assert path == [12, 11, 10, 0, 1]
    m.target_tries = 0  # the default: no frontier robot is ever given up
    assert m._live_targets(set(ROW)) == set(ROW)


def test_crowd_sends_the_path_round_a_pile():
    """Free robot 50 reaches frontier robot 0 either through robot 40, which sees a pile of
    twelve robots (41-52), or the long way through 60-61-62. Hop count takes the pile; with
    ``crowd`` = 4 the detour (4) costs less than the two links at the pile robot (2 × 2.25)."""
    whole = {0: {40, 62}, 40: {0, 50, *range(41, 53)}, 50: {40, 60}, 60: {50, 61}, 61: {60, 62}, 62: {61, 0}}
    for r in range(41, 53):
        whole.setdefault(r, set()).add(40)
    for name, crowd, path in (("hops", 0, [50, 40, 0]), ("crowd", 4, [50, 60, 61, 62, 0])):
        m = mission(1)
        m.crowd = crowd
        assert m._farthest_path(whole, {50}, {0}, set()) == path, name


def test_blocked_fails_off_marks_the_side_but_keeps_the_robot_in_play():
    def side(i: int, j: int) -> HalfEdge:
        return HalfEdge(i, j, 1, None, "frontier", "frontier")  # type: ignore[arg-type] - not read here

    out = type("Out", (), {"tasks": []})()
    for flag, failures in ((1, 1), (0, 0)):
        cfg = {"mission": {"trips": 1, "blocked_fails": flag}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
        m = MappingMission(cfg, list(range(40)), np.random.default_rng(0))
        m.stage, m.stage_set, m.free = 2, {0, 6}, {22}
        m.trips = [{"robot": 22, "v": 6, "w": 5, "side": side(5, 6), "direct": True}]
        m.phase, m.phase_tick, m.tick = "visiting", 0, 1
        m.obs = {22: _obs(22, "stuck", blocked=True)}
        m._phase_visiting(2, out)
        assert side(5, 6).key in m.marks and 22 in m.free and 22 not in m.stage_set
        assert m.failures[22] == failures


def test_forget_marks_drops_the_blocked_sides_of_a_robot_that_leaves_its_place():
    from coordinator.coverage.deployment_angle import Deployment

    dep = Deployment(5, 6, 1, math.pi / 3, -math.pi / 3, None, None, 0.0, 0.0, None)
    side = HalfEdge(5, 6, 1, dep, "frontier", "frontier")
    out = type("Out", (), {"tasks": []})()
    for flag in (0, 1):
        cfg = {"mission": {"forget_marks": flag}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
        m = MappingMission(cfg, list(range(40)), np.random.default_rng(0))
        m.stage, m.stage_set, m.free = 2, set(ROW), {22}
        m.marks = {(20, 22, 1), (21, 22, -1), (3, 4, 1)}  # 22's old sides, and one of others
        m._start_trips(1, out, [[22, 21, 20, 6]], [side], {}, swarm())
        assert m.phase == "travelling" and [t["robot"] for t in m.trips] == [22]
        expected = {(3, 4, 1)} if flag else {(20, 22, 1), (21, 22, -1), (3, 4, 1)}
        assert m.marks == expected
