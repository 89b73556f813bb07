"""Agent side of the topological-mapping mission (dissertation §4.2.2, Algorithm 6).

A robot of the mapping mission does everything a coverage robot does (``goto``,
``openloop``, ``scale``, ``hold``: :class:`~swarm_agents.behaviours.coverage.CoverageBehaviour`)
plus one task kind for the transport of redeployable robots to the new frontier:

``follow``
    Travel along a chain of robots (:mod:`swarm_agents.controllers.chain_follow`). The
    chain is ``[w[0][0] for w in task.waypoints]`` (each waypoint names one robot; its
    bearing is unused). The task ends ``arrived`` when at least ``min_refs`` (param,
    default 2) of the robots in ``task.ids`` are in sight — enough references for homing
    at the destination — or when the robot touches the last chain robot. With no chain
    robot in sight it drives back along its odometry to where it last saw one; after
    ``follow_timeout`` seconds (param, default 240) it ends ``stuck``, and after
    ``follow_stall`` seconds (param, 0 = off) with no motion commanded at all, too: a
    robot wedged among robots at rest on every side (mapping-office, cycle 2: free robots
    left in a pile where the depot released them) slides to a standstill and, with the
    brakes on, nothing round it gives way.

Bearings and velocities are in the robot's own frame; nothing else is known to it.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from swarm_agents.behaviours.base import Action
from swarm_agents.behaviours.coverage import CoverageBehaviour
from swarm_agents.controllers.chain_follow import chain_follow
from swarm_msgs import SensorFrame, Task

__all__ = ["MappingBehaviour"]


class MappingBehaviour(CoverageBehaviour):
    """Coverage primitives plus ``follow`` (see the module docstring).

    Extra mission parameters: ``follow_speed`` (m/s, default: the robot's max speed),
    ``follow_timeout`` (s, 240), ``follow_stall`` (s, 0 = off), ``detour_time`` (s, 1.5: how long a detour round a robot in
    the way is kept, rule 5 of :func:`~swarm_agents.controllers.chain_follow.chain_follow`).
    """

    def __init__(self, robot_id: int, config: Mapping[str, Any], rng: np.random.Generator) -> None:
        super().__init__(robot_id, config, rng)
        m = dict(config.get("mission", {}) or {})
        self.follow_speed = float(m.get("follow_speed", self.max_speed))
        self.follow_timeout = float(m.get("follow_timeout", 240.0))
        self.detour_time = float(m.get("detour_time", 1.5))
        self.follow_stall = float(m.get("follow_stall", 0.0))
        self.dt_last = 0.1
        self._reset_follow()

    def _reset_follow(self) -> None:
        self.chain_index = 0
        self.seen_odo = (0.0, 0.0)  # odometry where a chain robot was last in sight
        self.detour: tuple[int, int] | None = None  # rule 5 of chain_follow, kept a moment
        self.detour_left = 0.0
        self.still = 0.0  # seconds in a row with no motion commanded

    def on_task(self, task: Task) -> None:
        super().on_task(task)
        self._reset_follow()

    def step(self, frame: SensorFrame, dt: float) -> Action:
        task = self.task
        if task is None or task.kind != "follow" or not frame.deployed:
            return super().step(frame, dt)
        bearings = self._filter(frame)
        self.dt_last = dt
        v = (0.0, 0.0)
        if self.status not in ("arrived", "stuck"):
            self.t_task += dt
            v = self._follow(task, bearings, frame.touch)
            self.still = self.still + dt if math.hypot(*v) < 1e-3 else 0.0
            if self.follow_stall > 0.0 and self.still >= self.follow_stall and self.status not in ("arrived", "stuck"):
                v = self._finish("stuck")
        n = math.hypot(*v)
        if n > self.max_speed:
            v = (v[0] * self.max_speed / n, v[1] * self.max_speed / n)
        self.odo[0] += v[0] * dt
        self.odo[1] += v[1] * dt
        self.last_v = v
        info = self._info()
        info["chain_index"] = float(self.chain_index)
        return Action(vx=v[0], vy=v[1], status=self.status, info=info)

    def _follow(self, task: Task, bearings: dict[int, float], touch: tuple[bool, ...]) -> tuple[float, float]:
        chain = [w[0][0] for w in task.waypoints if w]
        need = int(task.params.get("min_refs", 2))
        if task.ids and sum(1 for r in task.ids if r in bearings) >= need:
            return self._finish("arrived")
        if not chain:
            return self._finish("arrived")
        if self.t_task > self.follow_timeout:
            return self._finish("stuck")
        speed = min(self.max_speed, float(task.params.get("speed", self.follow_speed)))
        orbit = -1 if task.params.get("orbit", 1.0) < 0 else 1
        s = chain_follow(bearings, chain, self.chain_index, touch, speed, orbit,
                         self.detour if self.detour_left > 0.0 else None)
        self.chain_index = s.index
        if s.detour is not None and s.detour != self.detour:
            self.detour, self.detour_left = s.detour, self.detour_time
        self.detour_left -= self.dt_last
        if self.detour_left <= 0.0:
            self.detour = None
        if s.at_end:
            return self._finish("arrived")
        if not s.lost:
            self.seen_odo = (self.odo[0], self.odo[1])
            return s.vx, s.vy
        back = (self.seen_odo[0] - self.odo[0], self.seen_odo[1] - self.odo[1])
        d = math.hypot(*back)
        if d < 0.02:
            return self._finish("stuck")  # back where a chain robot was seen, still none
        k = min(speed, 0.5 * d + 0.05) / d
        return back[0] * k, back[1] * k
