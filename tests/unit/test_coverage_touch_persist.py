"""A robot at rest takes a touch for an obstacle only once it has lasted (``touch_persist``).

Hand-built case: robot 0 stands still, robot 1 in sight at bearing 0. A passer brushes
robot 0 for three ticks in the sector at 3π/8 (no robot visible there); a wall touches it
for good in the sector at -5π/8. With ``touch_persist`` = 1 (the dissertation's rule,
§3.3.1 case i) both become obstacle directions; with 5 only the wall does.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordinator.coverage.mission import CoverageMission
from swarm_msgs import Observation
from swarm_agents.controllers.obstacle_slide import sector_centres

N_T = 8


def _mission(persist: int) -> CoverageMission:
    cfg = {"mission": {"touch_persist": persist}, "sensing": {"r_v": 1.0, "sigma": 0.0, "n_touch": N_T}}
    m = CoverageMission(cfg, [0, 1], np.random.default_rng(0))
    m.depot = []
    return m


def _touch(*sectors: int) -> tuple[bool, ...]:
    return tuple(k in sectors for k in range(N_T))


def _run(m: CoverageMission, ticks: int) -> None:
    centres = sector_centres(N_T)
    brush = min(range(N_T), key=lambda k: abs(math.remainder(centres[k] - 3 * math.pi / 8, 2 * math.pi)))
    wall = min(range(N_T), key=lambda k: abs(math.remainder(centres[k] + 5 * math.pi / 8, 2 * math.pi)))
    for t in range(ticks):
        touched = (wall, brush) if 2 <= t < 5 else (wall,)
        m._ingest(t, {
            0: Observation(robot_id=0, tick=t, neighbours=((1, 0.0),), touch=_touch(*touched), status="idle"),
            1: Observation(robot_id=1, tick=t, neighbours=((0, math.pi),), status="idle"),
        })


@pytest.mark.parametrize("persist, expected", [(1, 2), (5, 1)])
def test_a_passing_brush_is_an_obstacle_only_without_persistence(persist: int, expected: int) -> None:
    m = _mission(persist)
    _run(m, 12)
    dirs = m.touch.get(0, [])
    assert len(dirs) == expected, dirs
    # the lasting one is the wall's, at -5π/8 (sector centre within half a sector)
    assert any(abs(math.remainder(d + 5 * math.pi / 8, 2 * math.pi)) <= math.pi / N_T for d in dirs)
    assert m.touch.get(1, []) == []  # nothing touched robot 1


def test_a_wall_touch_shorter_than_the_persistence_does_not_count() -> None:
    m = _mission(20)
    _run(m, 12)
    assert m.touch.get(0, []) == []
