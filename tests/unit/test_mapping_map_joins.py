"""The map stays one piece between APGVG cycles (dissertation §4.2.2, Algorithm 6 lines 5–6).

Two ways the kept robots of the mapping mission fell apart in seeded runs, each with a
hand-solved case here:

* the pieces of kept ∪ 𝒦^{i+1} were joined inside the stage's complex only, so a robot of Λ
  that linked the old map to the new stage left with the link (:meth:`_join_map`);
* a frontier robot test-driven before a cycle closes came back by odometry to a slightly
  different spot and lost a link near r_v (homing back after the test).
"""

from __future__ import annotations

import math

import numpy as np

from coordinator.coverage.fence import HalfEdge
from coordinator.mapping.mission import MappingMission
from swarm_msgs import Observation


def mission(n: int = 8) -> MappingMission:
    cfg = {"mission": {}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    return MappingMission(cfg, list(range(n)), np.random.default_rng(0))


def test_a_free_robot_that_links_the_map_is_kept():
    m = mission()
    # chain 0-1-2-3-4 plus a side branch 2-5-6; the old map is {0}, the new frontier {4}
    whole = {0: {1}, 1: {0, 2}, 2: {1, 3, 5}, 3: {2, 4}, 4: {3}, 5: {2, 6}, 6: {5}}
    m.kept = {0: (1, "gvg")}
    assert m._join_map(whole, {4}, {}) == {1, 2, 3}
    # already one piece: nothing added
    m.kept = {0: (1, "gvg"), 1: (1, "gvg"), 2: (2, "stitch"), 3: (2, "gvg")}
    assert m._join_map(whole, {4}, {}) == set()


def test_the_join_prefers_robots_far_from_the_obstacles():
    m = mission()
    # two routes from 0 to 3 of equal length: via 1 (g = 0, on a wall) or via 2 (g = 3)
    whole = {0: {1, 2}, 1: {0, 3}, 2: {0, 3}, 3: {1, 2}}
    m.kept = {0: (1, "gvg")}
    assert m._join_map(whole, {3}, {1: 0.0, 2: 3.0}) == {2}


def test_pieces_in_different_components_are_left_alone():
    m = mission()
    whole = {0: {1}, 1: {0}, 2: {3}, 3: {2}}
    m.kept = {0: (1, "gvg")}
    assert m._join_map(whole, {1, 3}, {}) == set()


def _obs(rid: int, nbrs: dict[int, float], n: int = 1, blocked: bool = False) -> Observation:
    return Observation(robot_id=rid, tick=0, neighbours=tuple(sorted(nbrs.items())), status="stuck" if blocked else "arrived",
                       info={"task_n": float(n), "blocked": 1.0 if blocked else 0.0})


def _side(i: int, j: int) -> HalfEdge:
    return HalfEdge(i, j, 1, None, "frontier", "frontier")  # type: ignore[arg-type]


def test_a_test_driven_frontier_robot_homes_back_only_when_it_drifted():
    m = mission()
    m.deployed = {0, 1, 2, 3}
    home = {1: 0.0, 2: math.pi / 2}
    m.close_home = {0: dict(home), 3: {1: 1.0, 2: 2.0}}
    m.close_testing = [(0, _side(0, 1)), (3, _side(3, 1))]
    m.obs = {0: _obs(0, {1: 0.5, 2: math.pi / 2}, 1), 3: _obs(3, {1: 1.01, 2: 1.99}, 1)}
    m.tick = 10
    out = type("Out", (), {"tasks": []})()
    m._phase_closetesting(10, out)
    # robot 0 is 0.5 rad off towards robot 1: it homes back onto its old bearings; robot 3
    # is within the tolerance and stays
    assert [t.robot_id for t in out.tasks] == [0]
    assert out.tasks[0].kind == "goto" and dict(out.tasks[0].waypoints[0]) == home
    assert m.phase == "closehoming"
    # a lost neighbour also sends it home
    m.waiting.clear()  # robot 0 is back
    m.close_testing = [(3, _side(3, 1))]
    m.obs[3] = _obs(3, {1: 1.0}, 1)
    out = type("Out", (), {"tasks": []})()
    m._phase_closetesting(11, out)
    assert [t.robot_id for t in out.tasks] == [3]


def test_a_side_goes_to_the_obstacles_only_when_both_ends_are_blocked():
    m = mission()
    m.deployed = {0, 1, 2, 3}
    side = _side(0, 1)
    # robot 0 bumped an obstacle corner beside the side: its partner 1 gets a turn
    m.close_tried = {side.key: {0}}
    m.close_testing = [(0, side)]
    m.obs = {0: _obs(0, {1: 0.0, 2: 1.0}, blocked=True)}
    m._phase_closetesting(10, type("Out", (), {"tasks": []})())
    assert side.key not in m.marks and side.key not in m.close_tested
    # robot 1 drives clear: the side stays frontier
    m.close_tried[side.key].add(1)
    m.close_testing = [(1, side)]
    m.obs = {1: _obs(1, {0: math.pi, 2: 2.0})}
    m._phase_closetesting(11, type("Out", (), {"tasks": []})())
    assert side.key not in m.marks and side.key in m.close_tested
    # both ends blocked: the side is an obstacle side
    other = _side(2, 3)
    m.close_tried = {other.key: {2, 3}}
    m.close_testing = [(3, other)]
    m.obs = {3: _obs(3, {2: 0.0, 1: 1.0}, blocked=True)}
    m._phase_closetesting(12, type("Out", (), {"tasks": []})())
    assert other.key in m.marks


def test_a_trip_whose_frontier_robot_lost_its_partner_is_dropped():
    m = mission()
    m.stage, m.phase, m.phase_tick = 2, "settle", 0
    m.deployed = {0, 1, 2}
    m.trips = [{"robot": 0, "v": 1, "w": 2, "side": _side(1, 2), "direct": False}]
    # t and v see each other, but v no longer sees its partner w
    m.obs = {0: _obs(0, {1: 0.0}), 1: _obs(1, {0: math.pi}), 2: _obs(2, {})}
    planned = []
    m._plan = lambda tick, out: planned.append(tick)  # type: ignore[method-assign]
    out = type("Out", (), {"tasks": []})()
    m._phase_settle(m.settle_ticks + 1, out)
    assert m.trips == [] and out.tasks == [] and planned == [m.settle_ticks + 1]


def test_a_side_blocked_at_one_end_whose_other_end_never_drove_is_marked_at_the_close():
    m = mission()
    side, open_side = _side(0, 1), _side(2, 3)
    m.close_tried = {side.key: {0}, open_side.key: {2}}
    m.close_tested = {open_side.key}  # robot 2 drove clear
    closed = []
    m._close = lambda tick, out: closed.append(tick)  # type: ignore[method-assign]
    m._test_or_close(5, type("Out", (), {"tasks": []})(), [], {})
    assert closed == [5] and side.key in m.marks and open_side.key not in m.marks
