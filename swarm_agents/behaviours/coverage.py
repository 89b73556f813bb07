"""Agent side of the coverage mission (dissertation §3.3): bearing-only motion primitives.

A robot knows only its own sensor frame: bearings to visible robots (and to the base
beacon, :data:`swarm_msgs.BASE_ID`) in its own frame, and touch sectors. The coordinator
(:mod:`coordinator.coverage.mission`) sends one task at a time:

``goto``
    Visual homing (eq. 2.6, :mod:`swarm_agents.controllers.visual_homing`) to the desired
    bearings ``waypoints[-1]`` (``(reference_id, bearing)`` pairs in this robot's frame).
    Only references in sight are used, so references that move (robots pushed along the
    same path, §3.3.2) or appear/disappear along the way are handled; ``ids`` are robots
    never to reference (the frontier robot moving into the unknown). With one reference
    left the law still acts on that one; with none the robot drives back along its
    odometry until a reference is seen again (single-file passages).
    With ``params['odo_bearing']`` the start point of the task, tracked by odometry, is
    one more reference (the desired bearing from the goal back to the start point).
``openloop``
    Drive ``dist`` metres in direction ``dir`` (own frame; relative to the bearing of
    ``ids[0]`` at the start when ``rel`` = 1) by odometry. ``test`` = 1 makes it the test
    drive of §3.3.1 case iv: go, come back, report ``blocked``. ``back_on_loss`` = 1 drives
    back when the single visual link to ``ids[0]`` is lost until it returns. ``until`` =
    a robot ID: the drive ends ``arrived`` ``scale_eps`` past the point where that robot
    comes into sight, and if it has not by ``dist`` the robot drives back to its start and
    ends ``stuck`` (the nudge that mends a link lost by millimetres,
    :func:`coordinator.mapping.repair.pick_nudges`).
``scale``
    Scale correction (§3.3.2): move away from the references ``ids`` (opposite to their
    mean bearing) until a link breaks, then back until every link has returned, plus a
    margin ``eps`` (m). With ``all_refs`` = 1 every robot in sight at the start is a
    reference; = 2 skips the move when a robot other than ``ids`` is in sight within ±60°
    of the way out (a gap between robots, not the frontier); with ``min_resultant`` = ρ
    the move is skipped when the mean resultant length of the reference bearings is below
    ρ (references all around).
``hold`` / ``release``
    Stand still.

Every velocity passes through the touch projection of §3.3.2 (Fig 3.9b,
:mod:`swarm_agents.controllers.obstacle_slide`), so a robot touching an obstacle slides
along it. Status: ``depot`` (not deployed), ``idle``, ``moving``, ``arrived``, ``stuck``;
``info`` echoes the task number ``task_n`` (``params['n']``), ``blocked``, the odometry
distance ``odo`` (m) from the start of the task, and the touch sectors felt near the end of
the task as a bit mask ``touch_mask`` (obstacle contacts only).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from swarm_agents.behaviours.base import Action, Behaviour
from swarm_agents.controllers.obstacle_slide import obstacle_sectors, sector_centres, slide_velocity
from swarm_agents.controllers.visual_homing import homing_velocity, rms_bearing_error
from swarm_msgs import SensorFrame, Task

__all__ = ["CoverageBehaviour"]

_DONE = ("arrived", "stuck")
_START = -1  # pseudo reference ID: the point where the current task started (odometry)


def _resultant(angles: list[float]) -> tuple[float, float]:
    """Sum of the unit vectors of ``angles`` (rad): the scale move goes against it (§3.3.2)."""
    return sum(math.cos(b) for b in angles), sum(math.sin(b) for b in angles)


class CoverageBehaviour(Behaviour):
    """Bearing-only motion primitives of the coverage mission (see the module docstring).

    Mission parameters read from ``config["mission"]`` (all optional): ``homing_gain``
    (1/s, default 1.5), ``arrive_tol`` (rad, 0.03), ``arrive_ticks`` (6), ``stall_ticks``
    (50), ``goto_timeout`` (s, 90), ``bearing_filter`` (EMA weight of a new bearing, 0.5),
    ``scale_speed`` (m/s, 0.08), ``scale_eps`` (m, 0.03), ``scale_max`` (m, 0.8),
    ``arrive_noise`` (0: off; c > 0 raises ``arrive_tol`` to at least c times the noise floor
    of the filtered bearings, see :meth:`noise_floor`), ``scale_eps_sigma`` (0: off; c > 0
    raises ``scale_eps`` to at least c σ r_v).
    """

    def __init__(self, robot_id: int, config: Mapping[str, Any], rng: np.random.Generator) -> None:
        super().__init__(robot_id, config, rng)
        m = dict(config.get("mission", {}) or {})
        self.max_speed = float((config.get("robots", {}) or {}).get("max_speed", 0.3))
        self.gain = float(m.get("homing_gain", 1.5))
        self.tol = float(m.get("arrive_tol", 0.03))
        self.arrive_ticks = int(m.get("arrive_ticks", 6))
        self.stall_ticks = int(m.get("stall_ticks", 50))
        self.goto_timeout = float(m.get("goto_timeout", 90.0))
        self.alpha = float(m.get("bearing_filter", 0.5))
        self.scale_speed = float(m.get("scale_speed", 0.08))
        self.scale_eps = float(m.get("scale_eps", 0.03))
        self.scale_max = float(m.get("scale_max", 0.8))
        sigma = float((config.get("sensing", {}) or {}).get("sigma", 0.0))
        c_noise = float(m.get("arrive_noise", 0.0))
        if c_noise > 0.0:
            # With σ = π/36 the filtered bearings scatter by ~0.033 rad at rest, more than the
            # 0.03 rad tolerance: "arrived" then waits for the stall rules (≥ 2.5 s more per
            # goto, and a push waits for its slowest robot). A tolerance below the noise
            # floor buys no accuracy, so it is raised to c times that floor.
            self.tol = max(self.tol, c_noise * self.noise_floor(sigma, 0.5 * self.alpha))
        c_eps = float(m.get("scale_eps_sigma", 0.0))
        if c_eps > 0.0:
            # Scale correction (§3.3.2) margin: every later push re-places this robot from
            # bearings of noise σ over distances ≈ r_v, i.e. with position errors of order σ r_v
            # (measured 4-7 cm at σ = π/36). A link left only 3 cm inside r_v then breaks after
            # a push or two, the Rips complex gets a hole and a robot is spent on refilling it;
            # a margin of c σ r_v keeps the link.
            r_v = float((config.get("sensing", {}) or {}).get("r_v", 1.0))
            self.scale_eps = max(self.scale_eps, c_eps * sigma * r_v)
        self._filt: dict[int, tuple[float, float]] = {}
        self._reset_task_state()

    @staticmethod
    def noise_floor(sigma: float, a: float) -> float:
        """Standard deviation (rad) of a bearing of noise σ after the EMA filter of weight a.

        A stationary EMA y ← (1 − a) y + a x of white noise of variance σ² has variance
        σ² a / (2 − a); :meth:`_filter` uses a/2 near the goal.

        >>> round(CoverageBehaviour.noise_floor(0.1, 0.25), 4)
        0.0378
        """
        return sigma * math.sqrt(a / (2.0 - a)) if 0.0 < a < 2.0 else sigma

    # ------------------------------------------------------------------ bookkeeping
    def _reset_task_state(self) -> None:
        self.status = "idle"
        self.phase = "start"
        self.past_from = 0.0  # openloop ``until``: progress (m) where the robot came into sight
        self.t_task = 0.0
        self.odo = [0.0, 0.0]
        self.good = 0
        self.best = math.inf
        self.since_best = 0
        self.blocked = 0
        self.block_ticks = 0
        self.dir = 0.0
        self.refs: tuple[int, ...] = ()
        self.touch_mask = 0
        self.touch_hist: list[int] = []
        self.last_v = (0.0, 0.0)

    def on_task(self, task: Task) -> None:
        super().on_task(task)
        self._reset_task_state()
        self.status = "idle" if task.kind in ("hold", "release") else "moving"

    def _filter(self, frame: SensorFrame) -> dict[int, float]:
        seen = dict(frame.neighbours)
        # Lighter filtering while moving fast (less lag), heavier near the goal (less noise).
        a = self.alpha if math.hypot(*self.last_v) > 0.1 else 0.5 * self.alpha
        new: dict[int, tuple[float, float]] = {}
        for rid, b in seen.items():
            c, s = math.cos(b), math.sin(b)
            old = self._filt.get(rid)
            if old is not None:
                c, s = (1 - a) * old[0] + a * c, (1 - a) * old[1] + a * s
            new[rid] = (c, s)
        self._filt = new
        return {rid: math.atan2(s, c) for rid, (c, s) in new.items()}

    def _info(self) -> dict[str, float]:
        n = float(self.task.params.get("n", 0.0)) if self.task is not None else 0.0
        return {"task_n": n, "blocked": float(self.blocked), "touch_mask": float(self.touch_mask),
                "odo": math.hypot(*self.odo)}

    def _finish(self, status: str) -> tuple[float, float]:
        self.status = status
        self.touch_mask = 0
        for m in self.touch_hist[-10:]:
            self.touch_mask |= m
        return 0.0, 0.0

    # ------------------------------------------------------------------ step
    def step(self, frame: SensorFrame, dt: float) -> Action:
        if not frame.deployed:
            self._filt = {}
            return Action(status="depot", info=self._info())
        bearings = self._filter(frame)
        sectors = obstacle_sectors(frame.touch, [b for _, b in frame.neighbours])
        centres = sector_centres(len(frame.touch)) if frame.touch else ()
        contacts = [centres[k] for k in sectors]
        if frame.touch:
            mask = 0
            for k in sectors:
                mask |= 1 << k
            self.touch_hist.append(mask)
            del self.touch_hist[:-20]
        task = self.task
        v = (0.0, 0.0)
        if task is not None and self.status not in _DONE and task.kind not in ("hold", "release"):
            self.t_task += dt
            if task.kind == "goto":
                v = self._goto(task, bearings, contacts)
            elif task.kind == "openloop":
                v = self._openloop(task, bearings, contacts)
            elif task.kind == "scale":
                v = self._scale(task, bearings, contacts)
            else:
                v = self._finish("arrived")
        if v != (0.0, 0.0):
            v = slide_velocity(v, contacts)
            n = math.hypot(*v)
            if n > self.max_speed:
                v = (v[0] * self.max_speed / n, v[1] * self.max_speed / n)
        self.odo[0] += v[0] * dt
        self.odo[1] += v[1] * dt
        self.last_v = v
        status = self.status
        if task is None or task.kind in ("hold", "release"):
            status = "idle"
        return Action(vx=v[0], vy=v[1], status=status, info=self._info())

    # ------------------------------------------------------------------ primitives
    def _blocked_towards(self, want: tuple[float, float], contacts: list[float]) -> bool:
        """Touch in the way: the slide keeps < 30 % of the wanted speed (for 5 ticks)."""
        n = math.hypot(*want)
        if n < 1e-6 or not contacts:
            self.block_ticks = 0
            return False
        u = slide_velocity(want, contacts)
        along = (u[0] * want[0] + u[1] * want[1]) / n
        self.block_ticks = self.block_ticks + 1 if along < 0.3 * n else 0
        return self.block_ticks >= 5

    def _goto(self, task: Task, bearings: dict[int, float], contacts: list[float]) -> tuple[float, float]:
        desired = {rid: b for rid, b in (task.waypoints[-1] if task.waypoints else ()) if rid not in task.ids}
        seen = {rid: bearings[rid] for rid in desired if rid in bearings}
        if "odo_bearing" in task.params:
            # The start point as a reference, located by odometry (open-loop part, §3.3.2).
            desired[_START] = float(task.params["odo_bearing"])
            n = math.hypot(*self.odo)
            seen[_START] = math.atan2(-self.odo[1], -self.odo[0]) if n > 0.02 else desired[_START] + math.pi
        if not desired:
            return self._finish("arrived")
        if not seen:
            # Lost every reference: drive back along the odometry until one returns.
            if self.t_task > self.goto_timeout:
                return self._finish("stuck")
            if math.hypot(*self.odo) < 0.02:
                # Nothing to go back to: wait a little for a (moving) reference to show up.
                return self._finish("stuck") if self.t_task > 3.0 else (0.0, 0.0)
            back = (-self.odo[0], -self.odo[1])
            n = math.hypot(*back)
            s = min(self.max_speed, 0.5 * n + 0.05)
            return back[0] / n * s, back[1] / n * s
        err = rms_bearing_error(seen, desired)
        v = homing_velocity(seen, desired, gain=self.gain, max_speed=self.max_speed)
        tol = self.tol * (1.0 if len(seen) > 1 else 0.5)
        self.good = self.good + 1 if err < tol else 0
        if self.good >= self.arrive_ticks:
            return self._finish("arrived")
        if err < self.best - 0.002:
            self.best, self.since_best = err, 0
        else:
            self.since_best += 1
        if self.since_best > 25 and err < 2 * tol:
            return self._finish("arrived")
        if (self._blocked_towards(v, contacts) or contacts) and self.since_best > 15:
            self.blocked = 1
            return self._finish("stuck")
        if self.since_best > self.stall_ticks:
            return self._finish("arrived" if err < 3 * self.tol else "stuck")
        if self.t_task > self.goto_timeout:
            return self._finish("stuck")
        return v

    def _openloop(self, task: Task, bearings: dict[int, float], contacts: list[float]) -> tuple[float, float]:
        p = task.params
        speed = min(self.max_speed, float(p.get("speed", self.max_speed)))
        dist = float(p.get("dist", 0.3))
        ref = task.ids[0] if task.ids else None
        if self.phase == "start":
            d = float(p.get("dir", 0.0))
            if p.get("rel", 0.0) and ref is not None and ref in bearings:
                d += bearings[ref]
            self.dir = d
            self.phase = "out"
        ux, uy = math.cos(self.dir), math.sin(self.dir)
        progress = self.odo[0] * ux + self.odo[1] * uy
        until = int(p["until"]) if "until" in p else None
        if self.phase == "out" and until is not None and until in bearings:
            self.phase = "past"
            self.past_from = progress
        if self.phase == "past":
            if progress - self.past_from >= self.scale_eps:
                return self._finish("arrived")
            return ux * speed, uy * speed
        if self.phase == "out":
            if p.get("back_on_loss", 0.0) and ref is not None and ref not in bearings:
                self.phase = "regain"
            elif until is not None and progress >= dist:
                self.phase = "back"
            elif self._blocked_towards((ux, uy), contacts):
                self.blocked = 1
                if p.get("test", 0.0):
                    self.phase = "back"
                else:
                    return self._finish("stuck")
            elif progress >= dist:
                if p.get("test", 0.0):
                    self.phase = "back"
                else:
                    return self._finish("arrived")
            else:
                return ux * speed, uy * speed
        if self.phase == "regain":
            if ref in bearings:
                self.phase = "margin"
                self.odo = [0.0, 0.0]
            elif progress < -dist:
                return self._finish("stuck")
            else:
                return -ux * speed, -uy * speed
        if self.phase == "margin":
            if -(self.odo[0] * ux + self.odo[1] * uy) >= self.scale_eps:
                return self._finish("arrived")
            return -ux * speed, -uy * speed
        if self.phase == "back":
            if progress <= 0.0 or self.t_task > self.goto_timeout:
                return self._finish("stuck" if until is not None else "arrived")
            return -ux * speed, -uy * speed
        return self._finish("arrived")

    def _robot_ahead(self, bearings: dict[int, float]) -> bool:
        """Is a robot other than the references within ±60° of the way out of the scale move?"""
        mx, my = _resultant([bearings[r] for r in self.refs])
        if math.hypot(mx, my) < 1e-6:
            return True
        out = math.atan2(-my, -mx)
        return any(abs(math.remainder(b - out, 2 * math.pi)) < math.pi / 3
                   for r, b in bearings.items() if r not in self.refs)

    def _scale(self, task: Task, bearings: dict[int, float], contacts: list[float]) -> tuple[float, float]:
        p = task.params
        if self.phase == "start":
            self.refs = tuple(r for r in task.ids if r in bearings)
            if not self.refs:
                return self._finish("arrived")
            mode = float(p.get("all_refs", 0.0))
            if mode == 2.0 and self._robot_ahead(bearings):
                # A robot ahead: this is a gap between robots, not the frontier into the
                # unknown that §3.3.2 has in mind; moving out would only close in on it.
                return self._finish("arrived")
            if mode == 1.0:
                # Every robot in sight is a reference: the way out is away from all of them,
                # and no link of the new place may break.
                self.refs = tuple(sorted(bearings))
            pull = math.hypot(*_resultant([bearings[r] for r in self.refs]))
            if pull < float(p.get("min_resultant", 0.0)) * len(self.refs):
                # References all around: no way out that keeps them behind.
                return self._finish("arrived")
            self.phase = "out"
        speed = min(self.max_speed, float(task.params.get("speed", self.scale_speed)))
        seen = [bearings[r] for r in self.refs if r in bearings]
        if self.phase == "out":
            if len(seen) < len(self.refs):
                self.phase = "back"
            else:
                mx, my = _resultant(seen)
                n = math.hypot(mx, my)
                if n < 1e-6:
                    return self._finish("arrived")
                want = (-mx / n, -my / n)
                self.dir = math.atan2(want[1], want[0])
                if self._blocked_towards(want, contacts) or math.hypot(*self.odo) > self.scale_max:
                    return self._finish("arrived")
                return want[0] * speed, want[1] * speed
        back = (-math.cos(self.dir) * speed, -math.sin(self.dir) * speed)
        if self.phase == "back":
            # Reverse the way out until every link has returned.
            if len(seen) == len(self.refs):
                self.phase = "margin"
                self.odo = [0.0, 0.0]
            elif self.t_task > self.goto_timeout:
                return self._finish("stuck")
            else:
                return back
        if self.phase == "margin":
            if math.hypot(*self.odo) >= self.scale_eps:
                return self._finish("arrived")
            return back
        return self._finish("arrived")
