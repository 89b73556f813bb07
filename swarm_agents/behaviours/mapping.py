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
    brakes on, nothing round it gives way. ``follow_progress`` seconds (param, 0 = off)
    without reaching a chain robot further on than before end it ``stuck`` as well: a
    robot wedged in such a pile still twitches now and then (each slide leaves a little
    speed for a tick), which resets the stall clock but gets it nowhere (mapping-office
    seed 1, cycle 2: 13 of 25 chain robots passed, then 100 s in one place).

    ``follow_recall`` seconds (param, 0 = off): when the chain robot furthest on goes
    out of sight, the robot keeps heading along its last bearing (the ``ghost`` of
    :func:`~swarm_agents.controllers.chain_follow.chain_follow`: sliding along what it
    touches, round a robot in the way) for that long before it falls back to a robot
    behind (rule 4). A chain robot standing
    in a doorway beside the jamb is seen from the room only along lines that graze the
    jamb's corner: heading for it the robot meets the wall below the corner and loses
    it, falls back, sees it again, and so on (mapping-office seed 1, cycle 2: 240 s in a
    0.2 m limit cycle under a door). Heading on along the bearing, the robot slides along
    the wall toward the doorway; where a robot stands at the jamb it is wedged between the
    two and rule 5 may pick the wrong robot to go round (two robots in one touch sector),
    so on mapping-office it still happens there (``follow_progress`` ends it).

``hold`` with the param ``yield`` = 1 (a free robot waiting for its trip, ``yield_free``
of the mission): at rest, but a robot touching it pushes it away at ``yield_speed`` (param,
m/s, default 0.1) from every touching robot, sliding along walls; surrounded on all sides
it stays. A braked robot at rest does not give way, so without it a pile of free robots
holds fast whoever is in it or runs into it.

Bearings and velocities are in the robot's own frame; nothing else is known to it.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from swarm_agents.behaviours.base import Action
from swarm_agents.behaviours.coverage import CoverageBehaviour
from swarm_agents.controllers.chain_follow import chain_follow, touched_directions
from swarm_agents.controllers.obstacle_slide import slide_velocity
from swarm_msgs import SensorFrame, Task

__all__ = ["MappingBehaviour"]


class MappingBehaviour(CoverageBehaviour):
    """Coverage primitives plus ``follow`` (see the module docstring).

    Extra mission parameters: ``follow_speed`` (m/s, default: the robot's max speed),
    ``follow_timeout`` (s, 240), ``follow_stall`` (s, 0 = off), ``follow_progress`` (s, 0 = off),
    ``follow_recall`` (s, 0 = off), ``detour_time`` (s, 1.5: how long a detour round a robot in
    the way is kept, rule 5 of :func:`~swarm_agents.controllers.chain_follow.chain_follow`).
    """

    def __init__(self, robot_id: int, config: Mapping[str, Any], rng: np.random.Generator) -> None:
        super().__init__(robot_id, config, rng)
        m = dict(config.get("mission", {}) or {})
        self.follow_speed = float(m.get("follow_speed", self.max_speed))
        self.follow_timeout = float(m.get("follow_timeout", 240.0))
        self.detour_time = float(m.get("detour_time", 1.5))
        self.follow_stall = float(m.get("follow_stall", 0.0))
        self.follow_progress = float(m.get("follow_progress", 0.0))
        self.follow_recall = float(m.get("follow_recall", 0.0))
        self.yield_speed = float(m.get("yield_speed", 0.1))
        self.dt_last = 0.1
        self._reset_follow()

    def _reset_follow(self) -> None:
        self.chain_index = 0
        self.seen_odo = (0.0, 0.0)  # odometry where a chain robot was last in sight
        self.detour: tuple[int, int] | None = None  # rule 5 of chain_follow, kept a moment
        self.detour_left = 0.0
        self.still = 0.0  # seconds in a row with no motion commanded
        self.chain_best = -1  # furthest chain index reached
        self.since_chain_best = 0.0  # seconds since it grew
        self.ahead: tuple[int, float] | None = None  # (index, bearing) of the furthest robot seen
        self.ahead_age = 0.0  # seconds since it was last in sight

    def on_task(self, task: Task) -> None:
        super().on_task(task)
        self._reset_follow()

    def step(self, frame: SensorFrame, dt: float) -> Action:
        task = self.task
        if task is not None and task.kind == "hold" and task.params.get("yield", 0.0) > 0.0 and frame.deployed:
            act = super().step(frame, dt)
            v = self._give_way(frame)
            self.odo[0] += v[0] * dt
            self.odo[1] += v[1] * dt
            self.last_v = v
            return Action(vx=v[0], vy=v[1], status=act.status, info=act.info)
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
        if self.follow_progress > 0.0 and self.since_chain_best > self.follow_progress:
            return self._finish("stuck")
        speed = min(self.max_speed, float(task.params.get("speed", self.follow_speed)))
        orbit = -1 if task.params.get("orbit", 1.0) < 0 else 1
        ghost = self.ahead if self.follow_recall > 0.0 and self.ahead_age <= self.follow_recall else None
        s = chain_follow(bearings, chain, self.chain_index, touch, speed, orbit,
                         self.detour if self.detour_left > 0.0 else None, ghost)
        self.since_chain_best += self.dt_last
        if s.index > self.chain_best:
            self.chain_best, self.since_chain_best = s.index, 0.0
        recalled = ghost is not None and s.index == ghost[0] and chain[ghost[0]] not in bearings
        if recalled:
            self.ahead_age += self.dt_last
        elif not s.lost and chain[s.index] in bearings:
            self.ahead, self.ahead_age = (s.index, bearings[chain[s.index]]), 0.0
        self.chain_index = s.index
        if s.detour is not None and s.detour != self.detour:
            self.detour, self.detour_left = s.detour, self.detour_time
        self.detour_left -= self.dt_last
        if self.detour_left <= 0.0:
            self.detour = None
        if s.at_end:
            return self._finish("arrived")
        if not s.lost:
            if not recalled:
                self.seen_odo = (self.odo[0], self.odo[1])
            return s.vx, s.vy
        back = (self.seen_odo[0] - self.odo[0], self.seen_odo[1] - self.odo[1])
        d = math.hypot(*back)
        if d < 0.02:
            return self._finish("stuck")  # back where a chain robot was seen, still none
        k = min(speed, 0.5 * d + 0.05) / d
        return back[0] * k, back[1] * k

    def _give_way(self, frame: SensorFrame) -> tuple[float, float]:
        """Away from every robot touching this one, along the walls (``hold`` with ``yield``)."""
        robots, walls = touched_directions(frame.touch, dict(frame.neighbours))
        if not robots:
            return 0.0, 0.0
        x = -sum(math.cos(b) for b in robots.values())
        y = -sum(math.sin(b) for b in robots.values())
        n = math.hypot(x, y)
        if n < 1e-6:
            return 0.0, 0.0
        v = (self.yield_speed * x / n, self.yield_speed * y / n)
        return slide_velocity(v, walls + list(robots.values()))
