"""Exploration mission + behaviour (Algorithm 7, §5.2.4) in a pure kinematic loop.

The loop does what the runtime does each lockstep tick: frames -> Behaviour.step ->
Observation -> Mission.step -> tasks -> world step; the world is the kinematic stand-in of
``test_exploration_support`` and the landmark complex its Algorithm-8 stand-in.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from coordinator.exploration.baseline import RandomWalkExplorationMission
from coordinator.exploration.exploitation import ExploitationMission, plan_route
from coordinator.exploration.metrics import completion
from coordinator.exploration.mission import ExplorationMission
from coordinator.exploration.store import complex_from_dict, complex_to_dict
from swarm_agents.behaviours.exploration import RESULTS, ExplorationBehaviour
from swarm_msgs import Observation, SensorFrame, Task
from tests.unit.test_exploration_support import KinematicWorld, StandInLandmarkComplex, jittered_grid

CONFIG = {
    "mission": {"publish_every": 0},
    "sensing": {"r_v": 1.0, "landmark_range": 1.0, "landmark_delta": 0.577, "compass": True},
    "robots": {"max_speed": 0.3, "radius": 0.05},
}


def run_loop(world: KinematicWorld, mission, config, max_ticks: int, seed: int = 0):
    ids = list(range(len(world.xy)))
    behs = {i: ExplorationBehaviour(i, config, np.random.default_rng([seed, i])) for i in ids}
    seq = {i: 0 for i in ids}
    out = None
    for t in range(max_ticks):
        frames = world.frames()
        obs, cmds = {}, {}
        for i in ids:
            act = behs[i].step(frames[i], world.dt)
            cmds[i] = (act.vx, act.vy)
            f = frames[i]
            info = dict(act.info)
            info["report"] = 1.0 if act.report else 0.0
            obs[i] = Observation(robot_id=i, tick=t, touch=f.touch, landmarks=f.landmarks, status=act.status,
                                 compass=f.compass, info=info)
        out = mission.step(t, t * world.dt, obs)
        for task in out.tasks:
            seq[task.robot_id] += 1
            behs[task.robot_id].on_task(replace(task, seq=seq[task.robot_id]))
        world.step(cmds)
        if out.done:
            return t, out, behs
    return max_ticks, out, behs


def sample_visible_sets(world: KinematicWorld, n: int, rng: np.random.Generator) -> list[list[int]]:
    xmin, ymin, xmax, ymax = world.free.bounds
    pts = []
    while len(pts) < n:
        p = rng.uniform([xmin, ymin], [xmax, ymax])
        if world.free.contains(__import__("shapely").Point(p)):
            pts.append(p)
    return [world.visible(p) for p in pts]


def test_behaviour_reports_only_on_change() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    f = SensorFrame(robot_id=0, tick=0, time=0.0, landmarks=((1, 0.0), (2, 2.0), (3, -2.0)), compass=0.0)
    assert beh.step(f, 0.1).report
    assert not beh.step(replace(f, tick=1, time=0.1), 0.1).report  # nothing new
    # same set, but the robot crossed the line 2-3 (sides changed) -> report
    g = replace(f, tick=2, time=0.2, landmarks=((1, 0.0), (2, 2.0), (3, 2.5)))
    assert beh.step(g, 0.1).report
    h = replace(f, tick=3, time=0.3, landmarks=((1, 0.0), (2, 2.0)))  # set changed
    assert beh.step(h, 0.1).report


def test_explore_task_approaches_then_clears_its_frontier() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    beh.on_task(Task(0, 1, "explore", ids=(1, 2), params={"job": 5.0, "time_limit": 30.0}))
    # a = 1 at (0,1), b = 2 at (1,1): the frontier <1,2> is the side y > 1 (left of a -> b).
    # The robot at (0.5, 0.5) is on the other side: it must head up, towards the segment.
    lm = {1: (0.0, 1.0), 2: (1.0, 1.0), 3: (0.5, 2.0)}

    def frame(p, t, ids=(1, 2)):
        return SensorFrame(robot_id=0, tick=t, time=0.1 * t, compass=0.0,
                           landmarks=tuple((k, math.atan2(lm[k][1] - p[1], lm[k][0] - p[0])) for k in ids))

    act = beh.step(frame((0.5, 0.5), 0), 0.1)
    act = beh.step(frame((0.5, 0.5), 1), 0.1)
    assert act.status == "exploring" and act.vy > 0
    # above the segment, seeing 1, 2 and 3 around it: inside the explored polygon -> cleared
    act = beh.step(frame((0.5, 1.3), 2, (1, 2, 3)), 0.1)
    assert act.status == "done" and act.info["result"] == RESULTS["cleared"] and act.info["job"] == 5.0
    assert (act.vx, act.vy) == (0.0, 0.0)


def test_explore_task_obstacle_right_after_crossing_and_timeout() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    beh.on_task(Task(0, 1, "explore", ids=(1, 2), params={"job": 1.0, "time_limit": 5.0}))
    below = ((1, math.atan2(0.5, -0.5)), (2, math.atan2(0.5, 0.5)))
    above = ((1, math.atan2(-0.1, -0.5)), (2, math.atan2(-0.1, 0.5)))
    touch = (False,) * 8
    bump = (False, False, False, False, False, False, True, False)  # contact ahead-left
    beh.step(SensorFrame(0, 0, 0.0, landmarks=below, compass=0.0, touch=touch), 0.1)
    beh.step(SensorFrame(0, 1, 0.1, landmarks=below, compass=0.0, touch=touch), 0.1)
    beh.step(SensorFrame(0, 2, 0.2, landmarks=above, compass=0.0, touch=touch), 0.1)  # crossed
    act = beh.step(SensorFrame(0, 3, 0.3, landmarks=above, compass=0.0, touch=bump), 0.1)
    assert act.info["result"] == RESULTS["obstacle"]
    beh.on_task(Task(0, 2, "explore", ids=(1, 2), params={"job": 2.0, "time_limit": 5.0}))
    for t in range(80):
        act = beh.step(SensorFrame(0, t, 0.1 * t, landmarks=above, compass=0.0, touch=touch), 0.1)
    assert act.info["result"] == RESULTS["timeout"] and act.info["job"] == 2.0


def test_follow_skips_ahead_when_next_landmarks_are_in_view() -> None:
    beh = ExplorationBehaviour(0, CONFIG, np.random.default_rng(0))
    wps = (((1, 0.0), (2, 1.0), (3, 2.0)), ((3, 0.0), (4, 1.0), (5, 2.0)), ((5, 0.0), (6, 1.0), (7, 2.0)))
    beh.on_task(Task(0, 1, "follow", waypoints=wps, ids=(6, 7), params={"job": 1.0}))
    beh.step(SensorFrame(0, 0, 0.0, landmarks=((1, 0.0), (5, 0.1), (6, 0.5)), compass=0.0), 0.1)
    assert beh.wp_i == 2  # 5 and 6 of the last target are in view
    act = beh.step(SensorFrame(0, 1, 0.1, landmarks=((6, 0.0), (7, 0.1)), compass=0.0), 0.1)
    assert act.info["result"] == RESULTS["arrived"]


@pytest.fixture(scope="module")
def open_square_run():
    rng = np.random.default_rng(7)
    lms = jittered_grid(3.0, 3.0, 1.0, rng)
    world = KinematicWorld(3.0, 3.0, lms, np.array([[1.4, 1.5], [1.5, 1.4], [1.6, 1.6]]), sigma=math.pi / 72, seed=1)
    mission = ExplorationMission(CONFIG, [0, 1, 2], np.random.default_rng(0), complex_factory=StandInLandmarkComplex)
    tick, out, _ = run_loop(world, mission, CONFIG, 6000)
    return world, mission, tick, out


def test_exploration_terminates_with_high_completion(open_square_run) -> None:
    world, mission, tick, out = open_square_run
    assert out.done, mission.summary()
    assert len(mission.frontiers) == 0
    assert "landmark_complex" in out.publish and out.publish["landmark_complex"]["final"]
    rho = completion(sample_visible_sets(world, 400, np.random.default_rng(3)),
                     out.publish["landmark_complex"]["free_simplices"])
    assert rho > 0.9, (rho, mission.summary())
    s = mission.summary()
    assert s["task_results"].get("cleared", 0) > 0


def test_saved_complex_round_trip_and_exploitation(open_square_run) -> None:
    world, mission, _, _ = open_square_run
    d = complex_to_dict(mission.lc)
    lc2 = complex_from_dict(d, StandInLandmarkComplex)
    assert set(lc2.free_simplices()) == set(mission.lc.free_simplices())
    nodes = sorted(lc2.free_simplices(), key=sorted)
    goal = nodes[len(nodes) // 2]
    g = lc2.navigation_graph()
    assert plan_route(g, goal, goal) == []
    # exploitation (Fig 5.12): fresh robots, scattered by a random walk first, reach the goal simplex
    cfg = dict(CONFIG, mission={"complex": d, "goal": sorted(goal), "scatter_time": 20.0})
    w2 = KinematicWorld(3.0, 3.0, world.lm, np.array([[0.4, 0.4], [2.6, 2.5], [1.5, 1.5]]), sigma=math.pi / 72, seed=5)
    exm = ExploitationMission(cfg, [0, 1, 2], np.random.default_rng(0), complex_factory=StandInLandmarkComplex)
    tick, out, _ = run_loop(w2, exm, cfg, 3000)
    assert out.done and out.success, exm.summary()
    s = exm.summary()
    assert s["arrived"] == 3 and all(s["start_tick"][k] < s["arrival_tick"][k] for k in s["start_tick"])
    for p in w2.xy:
        assert set(goal) <= set(w2.visible(p))


def test_random_walk_baseline_accumulates_the_complex() -> None:
    rng = np.random.default_rng(7)
    lms = jittered_grid(3.0, 3.0, 1.0, rng)
    world = KinematicWorld(3.0, 3.0, lms, np.array([[1.4, 1.5], [1.5, 1.4]]), seed=2)
    cfg = dict(CONFIG, mission={"target_ticks": 300, "publish_every": 0})
    m = RandomWalkExplorationMission(cfg, [0, 1], np.random.default_rng(0), complex_factory=StandInLandmarkComplex)
    tick, out, behs = run_loop(world, m, cfg, 1000)
    assert out.done and tick == 300
    assert len(m.lc.free_simplices()) > 5
    assert all(b.kind == "walk" for b in behs.values())
