"""Free robots that give way (mission ``yield_free``: a ``hold`` with ``yield`` = 1)."""

from __future__ import annotations

import math

import numpy as np

from coordinator.mapping.mission import MappingMission
from coordinator.mission import MissionOutput
from swarm_agents.behaviours.mapping import MappingBehaviour
from swarm_msgs import SensorFrame, Task

N_T = 8


def centre(k: int) -> float:
    return -math.pi + (k + 0.5) * 2 * math.pi / N_T


def behaviour(yield_: float) -> MappingBehaviour:
    cfg = {"mission": {}, "sensing": {"r_v": 1.0, "n_touch": N_T}, "robots": {"max_speed": 0.3}}
    beh = MappingBehaviour(0, cfg, np.random.default_rng(0))
    beh.on_task(Task(robot_id=0, seq=1, kind="hold", params={"yield": yield_}))
    return beh


def step(beh: MappingBehaviour, seen: dict[int, float], touched: set[int]) -> tuple[float, float, str]:
    f = SensorFrame(robot_id=0, tick=1, time=0.1, neighbours=tuple(sorted(seen.items())),
                    touch=tuple(k in touched for k in range(N_T)))
    a = beh.step(f, 0.1)
    return a.vx, a.vy, a.status


def test_a_touched_free_robot_moves_away_from_the_robot_touching_it() -> None:
    vx, vy, status = step(behaviour(1.0), {5: centre(2), 6: centre(6)}, {2})
    assert status == "idle"
    assert math.hypot(vx, vy) > 0.09
    assert abs(math.remainder(math.atan2(vy, vx) - (centre(2) + math.pi), 2 * math.pi)) < 1e-9


def test_a_plain_hold_stays_braked() -> None:
    vx, vy, status = step(behaviour(0.0), {5: centre(2)}, {2})
    assert (vx, vy, status) == (0.0, 0.0, "idle")


def test_untouched_or_surrounded_it_stays() -> None:
    assert step(behaviour(1.0), {5: centre(2)}, set())[:2] == (0.0, 0.0)
    ring = {10 + k: centre(k) for k in range(N_T)}
    assert step(behaviour(1.0), ring, set(range(N_T)))[:2] == (0.0, 0.0)


def test_it_slides_along_a_wall_and_never_into_it() -> None:
    """Pushed towards a wall (sector 6, no robot there) at 45° to it: it slides along."""
    vx, vy, _ = step(behaviour(1.0), {5: centre(1)}, {1, 6})
    wall = centre(6)
    assert vx * math.cos(wall) + vy * math.sin(wall) <= 1e-9
    assert math.hypot(vx, vy) > 0.05


def test_mission_lets_free_robots_yield_and_stops_map_robots_yielding() -> None:
    cfg = {"mission": {"yield_free": 1}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(10)), np.random.default_rng(0))
    out = MissionOutput()
    m._let_yield(out, {3, 4, 5})
    assert [(t.robot_id, t.kind, t.params.get("yield")) for t in out.tasks] == [(3, "hold", 1.0), (4, "hold", 1.0), (5, "hold", 1.0)]
    assert not m.waiting  # a hold is not waited for
    out = MissionOutput()
    m._stop_yield(out, {4, 7})
    assert [(t.robot_id, t.kind, t.params.get("yield")) for t in out.tasks] == [(4, "hold", None)]
    assert m.yielding == {3, 5}
