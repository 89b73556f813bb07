"""The ``follow`` task of the mapping behaviour gives up early when wedged (``follow_stall``)."""

from __future__ import annotations

import math

import numpy as np

from swarm_agents.behaviours.mapping import MappingBehaviour
from swarm_msgs import SensorFrame, Task

N_T = 8


def wedged_frame(tick: int) -> SensorFrame:
    """Robot 0 in a pile: a robot touching it in every touch sector (ids 10..17), the first
    chain robot (1) in sight beyond robot 10."""
    nb = [(10 + k, -math.pi + (k + 0.5) * 2 * math.pi / N_T) for k in range(N_T)]
    nb.append((1, -math.pi + 0.5 * 2 * math.pi / N_T + 0.05))
    return SensorFrame(robot_id=0, tick=tick, time=tick * 0.1, neighbours=tuple(nb), touch=(True,) * N_T)


def free_frame(tick: int) -> SensorFrame:
    return SensorFrame(robot_id=0, tick=tick, time=tick * 0.1, neighbours=((1, 0.3),), touch=(False,) * N_T)


def run(follow_stall: float, frames, ticks: int) -> tuple[str, int]:
    cfg = {"mission": {"follow_stall": follow_stall}, "sensing": {"r_v": 1.0, "n_touch": N_T}, "robots": {"max_speed": 0.3}}
    beh = MappingBehaviour(0, cfg, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="follow", waypoints=(((1, 0.0),), ((2, 0.0),)), ids=(2, 3),
                     params={"n": 1.0, "min_refs": 2.0}))
    for t in range(ticks):
        act = beh.step(frames(t), 0.1)
        if act.status in ("arrived", "stuck"):
            return act.status, t
    return act.status, ticks


def test_a_wedged_robot_gives_up_after_follow_stall_seconds() -> None:
    status, t = run(20.0, wedged_frame, 3000)
    assert status == "stuck" and 195 <= t <= 205, (status, t)
    # off (the default): it waits the whole follow_timeout of 240 s
    status, t = run(0.0, wedged_frame, 3000)
    assert status == "stuck" and t >= 2399, (status, t)


def test_a_moving_robot_is_not_stopped_by_follow_stall() -> None:
    status, t = run(20.0, free_frame, 1000)
    assert status == "moving" and t == 1000, (status, t)
