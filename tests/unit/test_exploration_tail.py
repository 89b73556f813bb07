"""Phase-1 robustness and idle-robot assignment of landmark exploration (§5.2.3–5.2.4).

Hand-built cases, each with the answer worked out by hand:

* phase 1 falls back to an earlier target when fewer than n_l = 2 landmarks of the current
  one are in view (eq. 2.8 on one landmark only circles it);
* a robot at the last home of an ``explore`` task starts phase 2 even if one frontier
  landmark is just out of range, heading along that landmark's BLT bearing alone (also in
  the thin lens of two landmarks almost 2r apart);
* phase 2 without both frontier landmarks in view gives up ("stuck") after ``pair_lost_limit``;
* phase 1 that reaches no later target for ``advance_limit`` gives up ("stuck");
* two robots sliding into each other along a wall: the larger ID turns back;
* with more free robots than frontiers, ``share`` lets idle robots join the cheapest taken
  frontier, never more than ``share`` per frontier.
"""

from __future__ import annotations

import math

import numpy as np

from coordinator.exploration.mission import ExplorationMission
from swarm_agents.behaviours.exploration import RESULTS, ExplorationBehaviour
from swarm_msgs import SensorFrame, Task

CONFIG = {
    "mission": {"publish_every": 0},
    "sensing": {"r_v": 1.0, "landmark_range": 1.0, "landmark_delta": 0.577, "compass": True},
    "robots": {"max_speed": 0.3, "radius": 0.05},
}


def frame(t: int, landmarks, touch=(False,) * 8, neighbours=()) -> SensorFrame:
    return SensorFrame(0, t, 0.1 * t, landmarks=tuple(landmarks), compass=0.0, touch=touch, neighbours=tuple(neighbours))


def test_follow_falls_back_when_one_landmark_of_the_target_is_left() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    wps = (((1, 0.0), (2, 1.0), (3, 2.0)), ((3, 0.0), (4, 1.0), (5, 2.0)), ((5, 0.0), (6, 1.0), (7, 2.0)))
    beh.on_task(Task(0, 1, "follow", waypoints=wps, ids=(6, 7), params={"job": 1.0}))
    beh.step(frame(0, ((3, 0.3), (4, 1.2), (5, 2.1))), 0.1)
    assert beh.wp_i == 1  # 3, 4, 5 of target 1 in view; only 5 of target 2
    beh.step(frame(1, ((3, 0.3), (4, 1.2), (5, 2.1), (6, 1.1))), 0.1)
    assert beh.wp_i == 2  # 5 and 6 of the last target: skip ahead
    beh.step(frame(2, ((3, 0.3), (4, 1.2), (5, 2.1))), 0.1)
    assert beh.wp_i == 1  # back to one landmark (5) of target 2: fall back to target 1 (three in view)



def test_after_a_fallback_the_robot_homes_on_it_instead_of_chattering() -> None:
    # the corner livelock seen on the structured map: the next target's landmarks come back into
    # view right after a fallback; the robot stays on the fallback target until it is reached
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    wps = (((1, 0.0), (2, 1.0), (3, 2.0)), ((3, 0.0), (4, 1.0), (5, 2.0)), ((5, 0.0), (6, 1.0), (7, 2.0)))
    beh.on_task(Task(0, 1, "follow", waypoints=wps, ids=(6, 7), params={"job": 1.0}))
    beh.step(frame(0, ((3, 0.3), (4, 1.2), (5, 2.1), (6, 1.1))), 0.1)
    assert beh.wp_i == 2
    beh.step(frame(1, ((3, 0.3), (4, 1.2), (5, 2.1))), 0.1)
    assert beh.wp_i == 1  # fell back
    for t in range(2, 6):  # 5 and 6 in view again, away from target 1's home: no skip ahead
        beh.step(frame(t, ((3, 0.3), (4, 1.2), (5, 2.1), (6, 1.1))), 0.1)
        assert beh.wp_i == 1
    beh.step(frame(6, ((3, 0.01), (4, 1.01), (5, 2.01), (6, 1.1))), 0.1)
    assert beh.wp_i == 2  # at target 1's home (error < home_eps) with target 2 in view: on to it
    # the no-skip window is stall_time (15 s) long; after it the robot skips ahead again
    beh2 = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    beh2.on_task(Task(0, 1, "follow", waypoints=wps, ids=(6, 7), params={"job": 1.0}))
    beh2.step(frame(0, ((3, 0.3), (4, 1.2), (5, 2.1), (6, 1.1))), 0.1)
    beh2.step(frame(1, ((3, 0.3), (4, 1.2), (5, 2.1))), 0.1)
    beh2.step(frame(200, ((3, 0.3), (4, 1.2), (5, 2.1), (6, 1.1))), 0.1)
    assert beh2.wp_i == 2

def test_explore_starts_phase_two_at_the_last_home_and_heads_for_the_missing_landmark() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    home = ((1, 0.0), (2, 1.5), (3, 3.0))
    beh.on_task(Task(0, 1, "explore", waypoints=(home,), ids=(2, 3), params={"job": 1.0, "time_limit": 30.0}))
    act = beh.step(frame(0, ((1, 0.02), (2, 1.52))), 0.1)  # at the home, landmark 3 just out of range
    assert beh.phase == "explore"
    act = beh.step(frame(1, ((1, 0.02), (2, 1.52))), 0.1)
    # steering towards the missing landmark 3 alone, along its BLT bearing 3.0 (not the
    # bisector with the landmark 2 in view, which would lead out of a thin lens)
    assert math.isclose(math.atan2(act.vy, act.vx), 3.0, abs_tol=1e-6)


def test_phase_two_heads_into_a_thin_lens_for_the_missing_landmark() -> None:
    # a at (-0.95, 0), b at (0.95, 0), r = 1: both are seen only within 0.31 of the origin.
    # The robot at (0.1, 0.2) sees b (bearing of (0.85, -0.2)) but not a (1.07 away); its
    # memory of a points along the BLT bearing pi. Steering must head for a, i.e. west.
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    beh.on_task(Task(0, 1, "explore", waypoints=(((1, math.pi), (2, 0.0)),), ids=(1, 2),
                     params={"job": 1.0, "time_limit": 30.0}))
    beh.step(frame(0, ((2, math.atan2(-0.2, 0.85)),)), 0.1)
    assert beh.phase == "explore"
    act = beh.step(frame(1, ((2, math.atan2(-0.2, 0.85)),)), 0.1)
    assert act.vx < -0.9 * 0.3 and abs(act.vy) < 0.1 * 0.3


def test_phase_two_gives_up_when_the_pair_stays_out_of_view() -> None:
    beh = ExplorationBehaviour(0, {**CONFIG, "mission": {"pair_lost_limit": 2.0}}, np.random.default_rng(0))
    beh.on_task(Task(0, 1, "explore", ids=(1, 2), params={"job": 3.0, "time_limit": 60.0}))
    act = None
    for t in range(19):
        act = beh.step(frame(t, ((1, 0.0),)), 0.1)  # phase 2 at once (no waypoints), b never seen
        assert "result" not in act.info, t
    for t in range(19, 25):
        act = beh.step(frame(t, ((1, 0.0),)), 0.1)
    assert act.info["result"] == RESULTS["stuck"] and act.info["job"] == 3.0


def test_phase_one_gives_up_without_advancing() -> None:
    beh = ExplorationBehaviour(0, {**CONFIG, "mission": {"advance_limit": 3.0, "stall_time": 100.0}},
                               np.random.default_rng(0))
    wps = (((1, 0.0), (2, 1.0)), ((3, 0.0), (4, 1.0)))
    beh.on_task(Task(0, 1, "explore", waypoints=wps, ids=(3, 4), params={"job": 2.0, "time_limit": 60.0}))
    results = []
    for t in range(40):  # the robot keeps seeing target 0 far off its home: never reaches target 1
        act = beh.step(frame(t, ((1, 2.0), (2, -2.0))), 0.1)
        results.append(act.info.get("result"))
    assert results[25] is None and results[-1] == RESULTS["stuck"]


def test_wall_follow_larger_id_turns_back_for_a_robot_in_the_way() -> None:
    wall_north = 0.5 * math.pi  # contact straight up (+y); sliding along x
    robot_east = 0.0
    for rid, other, turns in ((5, 3, True), (3, 5, False)):
        beh = ExplorationBehaviour(rid, CONFIG, np.random.default_rng(0))
        # commanded velocity up and slightly east: slide east along the wall
        vx, vy = beh._wall_follow(0.05, 0.3, [wall_north], 0.0)
        assert vx > 0 and abs(vy) < 1e-9
        vx, vy = beh._wall_follow(0.05, 0.3, [wall_north], 0.1, [(robot_east, other)])
        assert (vx < 0) == turns, (rid, vx)


def test_walls_are_left_when_the_controller_points_away() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    vx, vy = beh._wall_follow(0.1, -0.3, [0.5 * math.pi], 0.0)  # wall up, controller down
    assert (vx, vy) == (0.1, -0.3)


def test_idle_robots_double_up_on_the_cheapest_frontier() -> None:
    m = ExplorationMission({**CONFIG, "mission": {"share": 2}}, [0, 1, 2, 3], np.random.default_rng(0),
                           complex_factory=lambda: None)
    m.assigned = {0: (1, 2)}

    class CM:
        def __init__(self, costs):
            self.costs = costs

    costmaps = {1: CM({(1, 2): 3.0, (5, 6): 1.0}), 2: CM({(1, 2): 0.5, (5, 6): 2.0}), 3: CM({(1, 2): 0.2})}
    out = m._double_up([1, 2, 3], [(1, 2), (5, 6)], costmaps, [])
    # by cost: 3 -> (1,2) @0.2 fills it (robot 0 + 3 = share 2); 2 -> (5,6) @2.0; 1 -> (5,6) @1.0 first
    got = {r: f for r, f, _ in out}
    assert got == {3: (1, 2), 1: (5, 6), 2: (5, 6)}
    counts = {}
    for f in list(m.assigned.values()) + list(got.values()):
        counts[f] = counts.get(f, 0) + 1
    assert max(counts.values()) <= 2


def test_mission_near_names_the_bad_value() -> None:
    import pytest

    with pytest.raises(ValueError, match="mission.near must be 'pair' or 'star', got 'ring'"):
        ExplorationMission({**CONFIG, "mission": {"near": "ring"}}, [0], np.random.default_rng(0))
    m = ExplorationMission({**CONFIG, "mission": {"near": "star"}}, [0], np.random.default_rng(0))
    assert m.near == "star"
