"""CoverageBehaviour primitives on a pure kinematic simulation (bearings from true positions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_agents.behaviours.coverage import CoverageBehaviour
from swarm_msgs import SensorFrame, Task

CFG = {"mission": {}, "sensing": {"r_v": 1.0, "n_touch": 8}, "robots": {"max_speed": 0.3}}


def frame(x, heading, refs, r_v=1.0, wall_x=None, rng=None, sigma=0.0, tick=0):
    nb = []
    for k, p in refs.items():
        d = np.asarray(p) - x
        if np.hypot(*d) <= r_v:
            b = math.atan2(d[1], d[0]) - heading + (rng.normal(0, sigma) if sigma else 0.0)
            nb.append((k, math.remainder(b, 2 * math.pi)))
    touch = [False] * 8
    if wall_x is not None and x[0] >= wall_x - 0.051:
        loc = math.remainder(0.0 - heading, 2 * math.pi)
        touch[int((loc + math.pi) / (math.pi / 4)) % 8] = True
    return SensorFrame(robot_id=0, tick=tick, time=0.0, neighbours=tuple(nb), touch=tuple(touch))


def simulate(beh, x, heading, refs, steps, wall_x=None, sigma=0.0, seed=0):
    rng = np.random.default_rng(seed)
    x = np.array(x, float)
    c, s = math.cos(heading), math.sin(heading)
    act = None
    for t in range(steps):
        act = beh.step(frame(x, heading, refs, wall_x=wall_x, rng=rng, sigma=sigma, tick=t), 0.1)
        x = x + 0.1 * np.array([c * act.vx - s * act.vy, s * act.vx + c * act.vy])
        if wall_x is not None:
            x[0] = min(x[0], wall_x - 0.05)
        if act.status in ("arrived", "stuck"):
            break
    return x, act


def desired_at(goal, heading, refs):
    return tuple((k, math.remainder(math.atan2(p[1] - goal[1], p[0] - goal[0]) - heading, 2 * math.pi))
                 for k, p in refs.items())


@pytest.mark.parametrize("seed", range(4))
def test_goto_arrives_at_the_desired_bearings_with_noise(seed):
    rng = np.random.default_rng(seed)
    refs = {1: (0.0, 0.0), 2: (0.8, 0.0), 3: (-0.3, 0.5)}
    goal = (0.4, 0.6)
    heading = float(rng.uniform(-math.pi, math.pi))
    beh = CoverageBehaviour(0, CFG, rng)
    beh.on_task(Task(robot_id=0, seq=1, kind="goto", waypoints=(desired_at(goal, heading, refs),), params={"n": 1.0}))
    x, act = simulate(beh, goal + rng.uniform(-0.15, 0.15, 2), heading, refs, 600, sigma=math.pi / 72, seed=seed)
    assert act.status == "arrived" and act.info["task_n"] == 1.0
    assert np.hypot(*(x - goal)) < 0.06


def test_goto_with_odometry_reference_reaches_the_apex():
    # Only one robot reference (w); the start point is the second one, by odometry.
    refs = {2: (0.9, 0.0)}
    start, goal = np.array([0.0, 0.0]), np.array([0.45, 0.78])
    heading = 0.7
    des = desired_at(goal, heading, refs)
    odo_b = math.remainder(math.atan2(*(start - goal)[::-1]) - heading, 2 * math.pi)
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="goto", waypoints=(des,), params={"n": 1.0, "odo_bearing": odo_b}))
    x, act = simulate(beh, start, heading, refs, 600)
    assert act.status == "arrived"
    assert np.hypot(*(x - goal)) < 0.03
    assert act.info["odo"] == pytest.approx(np.hypot(*(goal - start)), abs=0.03)


def test_goto_into_a_wall_slides_and_reports_blocked():
    refs = {1: (0.0, 0.5), 2: (0.0, -0.5)}
    goal = (1.2, 0.0)  # behind the wall at x = 0.6
    heading = -0.4
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="goto", waypoints=(desired_at(goal, heading, refs),), params={"n": 2.0}))
    x, act = simulate(beh, (0.3, 0.0), heading, refs, 800, wall_x=0.6)
    assert act.status == "stuck" and act.info["blocked"] == 1.0
    assert x[0] == pytest.approx(0.55, abs=1e-6)
    assert act.info["touch_mask"] > 0


def test_scale_correction_ends_just_inside_the_visibility_radius():
    refs = {1: (0.0, 0.0), 2: (0.8, 0.0)}
    heading = 2.0
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="scale", ids=(1, 2), params={"n": 3.0}))
    x, act = simulate(beh, (0.4, 0.5), heading, refs, 600)
    assert act.status == "arrived"
    d = max(np.hypot(*(x - np.asarray(p))) for p in refs.values())
    assert 0.93 < d <= 1.0


def test_scale_auto_moves_out_at_the_frontier_but_not_towards_a_robot_ahead():
    # At the frontier (nothing ahead) the auto mode is the plain scale correction.
    refs = {1: (0.0, 0.0), 2: (0.8, 0.0)}
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="scale", ids=(1, 2), params={"n": 1.0, "all_refs": 2.0}))
    x, act = simulate(beh, (0.4, 0.5), 0.7, refs, 600)
    assert act.status == "arrived"
    assert 0.93 < max(np.hypot(*(x - np.asarray(p))) for p in refs.values()) <= 1.0
    # In a gap with robot 3 ahead, the plain move would end 0.38 m from it; auto stays put.
    gap = {**refs, 3: (0.4, 1.3)}
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="scale", ids=(1, 2), params={"n": 1.0}))
    x_plain, _ = simulate(beh, (0.4, 0.5), 0.7, gap, 600)
    assert np.hypot(*(x_plain - np.asarray(gap[3]))) < 0.45
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="scale", ids=(1, 2), params={"n": 1.0, "all_refs": 2.0}))
    x_auto, act = simulate(beh, (0.4, 0.5), 0.7, gap, 600)
    assert act.status == "arrived"
    assert np.allclose(x_auto, (0.4, 0.5))


def test_openloop_test_drive_comes_back_and_reports_the_obstacle():
    heading = 0.3
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="openloop", params={"n": 1.0, "dir": -heading, "dist": 0.5, "test": 1.0}))
    x, act = simulate(beh, (0.0, 0.0), heading, {}, 400, wall_x=0.3)
    assert act.status == "arrived" and act.info["blocked"] == 1.0
    assert np.hypot(*x) < 0.06  # odometry counts the commanded overshoot into the wall
    beh.on_task(Task(robot_id=0, seq=2, kind="openloop", params={"n": 2.0, "dir": -heading, "dist": 0.5, "test": 1.0}))
    x, act = simulate(beh, (0.0, 0.0), heading, {}, 400, wall_x=None)
    assert act.status == "arrived" and act.info["blocked"] == 0.0


def test_depot_and_hold():
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    a = beh.step(SensorFrame(robot_id=0, tick=0, time=0.0, deployed=False), 0.1)
    assert a.status == "depot" and (a.vx, a.vy) == (0.0, 0.0)
    beh.on_task(Task(robot_id=0, seq=1, kind="hold"))
    a = beh.step(SensorFrame(robot_id=0, tick=1, time=0.1, neighbours=((5, 0.0),)), 0.1)
    assert a.status == "idle" and (a.vx, a.vy) == (0.0, 0.0)


def test_goto_without_any_reference_in_sight_gives_up():
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="goto", waypoints=(((7, 0.0), (8, 1.0)),), params={"n": 1.0}))
    x, act = simulate(beh, (0.0, 0.0), 0.0, {7: (5.0, 0.0), 8: (0.0, 5.0)}, 100)
    assert act.status == "stuck" and np.hypot(*x) == 0.0


def test_noise_aware_tolerance_and_scale_margin_are_opt_in():
    # Defaults (other callers, e.g. the mapping behaviour) are unchanged by σ.
    noisy = {**CFG, "sensing": {"r_v": 1.0, "n_touch": 8, "sigma": math.pi / 36}}
    plain = CoverageBehaviour(0, noisy, np.random.default_rng(0))
    assert plain.tol == pytest.approx(0.03) and plain.scale_eps == pytest.approx(0.03)
    cfg = {**noisy, "mission": {"arrive_noise": 1.5, "scale_eps_sigma": 1.15}}
    beh = CoverageBehaviour(0, cfg, np.random.default_rng(0))
    floor = CoverageBehaviour.noise_floor(math.pi / 36, 0.25)
    assert beh.tol == pytest.approx(1.5 * floor) and beh.tol > 0.03
    assert beh.scale_eps == pytest.approx(1.15 * math.pi / 36)
    # At σ = 0 both rules leave the configured values alone.
    calm = CoverageBehaviour(0, {**cfg, "sensing": {"r_v": 1.0, "sigma": 0.0}}, np.random.default_rng(0))
    assert calm.tol == pytest.approx(0.03) and calm.scale_eps == pytest.approx(0.03)


def test_noise_floor_matches_the_filtered_scatter():
    # The EMA of white noise of σ = π/36 at rest scatters by noise_floor(σ, a).
    rng = np.random.default_rng(3)
    a, y, ys = 0.25, 0.0, []
    for x in rng.normal(0.0, math.pi / 36, 20000):
        y = (1 - a) * y + a * x
        ys.append(y)
    assert np.std(ys[100:]) == pytest.approx(CoverageBehaviour.noise_floor(math.pi / 36, a), rel=0.05)


def test_goto_with_noise_aware_tolerance_arrives_sooner_at_sigma_pi_36():
    refs = {1: (0.0, 0.0), 2: (0.8, 0.0), 3: (-0.3, 0.5)}
    goal = np.array((0.4, 0.6))
    noisy = {**CFG, "sensing": {"r_v": 1.0, "n_touch": 8, "sigma": math.pi / 36}}
    times, errs = {}, {}
    for c in (0.0, 1.5):
        t_all, e_all = [], []
        for seed in range(6):
            cfg = {**noisy, "mission": {"arrive_noise": c}}
            beh = CoverageBehaviour(0, cfg, np.random.default_rng(seed))
            beh.on_task(Task(robot_id=0, seq=1, kind="goto", waypoints=(desired_at(goal, 0.3, refs),),
                             params={"n": 1.0}))
            x, act = simulate(beh, goal + np.array([0.12, -0.1]), 0.3, refs, 900, sigma=math.pi / 36, seed=seed)
            assert act.status == "arrived"
            t_all.append(beh.t_task)
            e_all.append(np.hypot(*(x - goal)))
        times[c], errs[c] = np.mean(t_all), np.mean(e_all)
    assert times[1.5] < times[0.0]
    assert errs[1.5] < 0.06


def test_openloop_until_stops_just_past_the_robot_coming_into_sight_or_comes_back():
    heading = -0.7  # the robot's frame is turned; the drive is along its own bearing
    beh = CoverageBehaviour(0, CFG, np.random.default_rng(0))
    target = (1.03 * math.cos(0.4), 1.03 * math.sin(0.4))  # 3 cm out of sight along 0.4 rad
    beh.on_task(Task(robot_id=0, seq=1, kind="openloop", params={"n": 1.0, "dir": 0.4 - heading, "until": 7.0, "dist": 0.08}))
    x, act = simulate(beh, (0.0, 0.0), heading, {7: target}, 200)
    assert act.status == "arrived"
    # in sight again (within r_v) and about scale_eps (0.03 m) past the point where it came in
    assert 1.0 - 0.03 - 0.012 < np.hypot(*(np.asarray(target) - x)) <= 1.0 - 0.03 + 0.001
    assert abs(math.atan2(x[1], x[0]) - 0.4) < 1e-6  # straight along the bearing
    far = (1.2 * math.cos(0.4), 1.2 * math.sin(0.4))  # 20 cm out: not in sight within 8 cm
    beh.on_task(Task(robot_id=0, seq=2, kind="openloop", params={"n": 2.0, "dir": 0.4 - heading, "until": 7.0, "dist": 0.08}))
    x, act = simulate(beh, (0.0, 0.0), heading, {7: far}, 200)
    assert act.status == "stuck" and np.hypot(*x) < 0.031  # back where it started
