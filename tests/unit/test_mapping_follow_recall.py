"""The ``follow`` task's ``follow_recall`` (head on toward a chain robot just lost) and
``follow_progress`` (give up when no chain robot further on is reached)."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from swarm_agents.behaviours.base import Action
from swarm_agents.behaviours.mapping import MappingBehaviour
from swarm_msgs import SensorFrame, Task

N_T = 8
UP_LEFT = 2.0  # bearing (rad, own frame) of chain robot 2, seen beyond robot 1
BACK = -0.8  # bearing of chain robot 1, behind


def behaviour(**mission: float) -> MappingBehaviour:
    cfg = {"mission": dict(mission), "sensing": {"r_v": 1.0, "n_touch": N_T}, "robots": {"max_speed": 0.3}}
    beh = MappingBehaviour(0, cfg, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="follow", waypoints=(((1, 0.0),), ((2, 0.0),), ((3, 0.0),)),
                     ids=(3, 4), params={"min_refs": 2.0}))
    return beh


def frame(tick: int, seen: dict[int, float], touch: tuple[bool, ...] = (False,) * N_T) -> SensorFrame:
    return SensorFrame(robot_id=0, tick=tick, time=tick * 0.1, neighbours=tuple(sorted(seen.items())), touch=touch)


def heading(act: Action) -> float:
    return math.atan2(act.vy, act.vx)


def flicker(beh: MappingBehaviour, lost_ticks: int) -> list[Action]:
    """Robot 2 in sight for a tick, then out of sight (only robot 1 behind) for ``lost_ticks``."""
    beh.step(frame(0, {1: BACK, 2: UP_LEFT}), 0.1)
    return [beh.step(frame(1 + t, {1: BACK}), 0.1) for t in range(lost_ticks)]


def test_without_recall_the_robot_falls_back_at_once() -> None:
    acts = flicker(behaviour(), 5)
    assert all(abs(math.remainder(heading(a) - BACK, 2 * math.pi)) < 0.3 for a in acts)


def test_with_recall_it_heads_on_along_the_lost_bearing_then_falls_back() -> None:
    acts = flicker(behaviour(follow_recall=2.0), 40)
    # the bearing filter smooths what the robot saw, so the remembered one is near UP_LEFT
    early, late = acts[:19], acts[21:]
    assert all(abs(math.remainder(heading(a) - UP_LEFT, 2 * math.pi)) < 0.5 for a in early)
    assert all(abs(math.remainder(heading(a) - BACK, 2 * math.pi)) < 0.5 for a in late)
    assert all(a.status == "moving" for a in acts)


def test_recall_slides_along_the_wall_it_meets() -> None:
    """A wall in touch sector 5 (centre 67.5°, the jamb's face): the recalled heading
    (114.6°) keeps only its component along the wall, to the left (157.5°)."""
    beh = behaviour(follow_recall=2.0)
    beh.step(frame(0, {1: BACK, 2: UP_LEFT}), 0.1)
    act = beh.step(frame(1, {1: BACK}, tuple(k == 5 for k in range(N_T))), 0.1)
    normal = -math.pi + 5.5 * 2 * math.pi / N_T
    assert abs(act.vx * math.cos(normal) + act.vy * math.sin(normal)) < 1e-9
    assert abs(math.remainder(heading(act) - (normal + math.pi / 2), 2 * math.pi)) < 1e-6
    assert math.hypot(act.vx, act.vy) > 0.2


def run(beh: MappingBehaviour, frames: Callable[[int], SensorFrame], ticks: int) -> tuple[str, int]:
    act = Action()
    for t in range(ticks):
        act = beh.step(frames(t), 0.1)
        if act.status in ("arrived", "stuck"):
            return act.status, t
    return act.status, ticks


def test_no_progress_along_the_chain_ends_the_trip() -> None:
    """Twitching in place (motion commanded, chain robot 1 always the furthest seen) ends
    ``stuck`` after ``follow_progress`` s; off, only the 240 s timeout ends it."""
    status, t = run(behaviour(follow_progress=30.0), lambda t: frame(t, {1: 0.3}), 3000)
    assert status == "stuck" and 295 <= t <= 305, (status, t)
    status, t = run(behaviour(), lambda t: frame(t, {1: 0.3}), 3000)
    assert status == "stuck" and t >= 2399, (status, t)


def test_progress_along_the_chain_keeps_it_going() -> None:
    """A new chain robot every 25 s is progress under a 30 s ``follow_progress``."""
    def frames(t: int) -> SensorFrame:
        k = 1 + min(t // 250, 2)
        return frame(t, {k: 0.3} if k < 3 else {3: 0.3})
    status, t = run(behaviour(follow_progress=30.0), frames, 700)
    assert status == "moving" and t == 700, (status, t)


def test_a_ghost_wedged_between_a_wall_and_a_robot_goes_round_the_robot() -> None:
    """Under a door: the wall above (sector 5, centre 67.5°), a robot at the jamb touching
    on the left (bearing 170°), the chain robot in the doorway out of sight up-left. Sliding
    alone leaves nothing; rule 5 orbits the robot at the jamb, away from the wall."""
    from swarm_agents.controllers.chain_follow import chain_follow

    touch = tuple(k in (5, 7) for k in range(N_T))
    jamb = math.radians(170.0)
    s = chain_follow({1: BACK, 9: jamb}, [1, 2, 3], 1, touch, 0.3, ghost=(1, UP_LEFT))
    assert s.index == 1 and not s.lost and s.detour is not None and s.detour[0] == 9
    assert math.hypot(s.vx, s.vy) > 0.1
    normal = -math.pi + 5.5 * 2 * math.pi / N_T
    assert s.vx * math.cos(normal) + s.vy * math.sin(normal) <= 1e-9  # not into the wall
    assert s.vx * math.cos(jamb) + s.vy * math.sin(jamb) <= 1e-9  # not into the robot
    # without the ghost it falls back to robot 1, behind
    s = chain_follow({1: BACK, 9: jamb}, [1, 2, 3], 1, touch, 0.3)
    assert s.index == 0 and abs(math.remainder(math.atan2(s.vy, s.vx) - BACK, 2 * math.pi)) < 0.3


def test_coverage_primitives_are_untouched_by_the_follow_state() -> None:
    """A ``goto`` of the mapping behaviour is the coverage behaviour's, tick for tick (the
    follow state once reused the names of the goto's stall counters and ended gotos early)."""
    from swarm_agents.behaviours.coverage import CoverageBehaviour

    cfg = {"mission": {"follow_progress": 30.0, "follow_recall": 2.0}, "sensing": {"r_v": 1.0, "n_touch": N_T},
           "robots": {"max_speed": 0.3}}
    task = Task(robot_id=0, seq=1, kind="goto", waypoints=(((1, 0.4), (2, 2.0)),))
    runs = []
    for cls in (CoverageBehaviour, MappingBehaviour):
        beh = cls(0, cfg, np.random.default_rng(0))
        beh.on_task(task)
        runs.append([(a.vx, a.vy, a.status) for a in
                     (beh.step(frame(t, {1: 0.4 + 0.3 * math.exp(-t / 40), 2: 2.0 - 0.2 * math.exp(-t / 40)}), 0.1)
                      for t in range(300))])
    assert runs[0] == runs[1]
    assert any(s != "moving" for _, _, s in runs[0])  # the goto ends within the run: its stall rule counts
