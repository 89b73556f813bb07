"""Agent side of landmark-based exploration: task execution of dissertation §5.2.4.

Tasks (from ``coordinator.exploration``; bearings in the world frame — the scenario grants
a compass, §5.2 — with ``params["world_frame"] = 1``):

* ``follow`` — phase 1: go through the observation sequence ``waypoints`` (bearing sets of
  the bearing lookup table) with the bio-inspired controller (eq. 2.8), skipping ahead as soon
  as ``n_l = 2`` landmarks of a later target are in view; done ("arrived") when every landmark
  of ``ids`` (default: of the last waypoint) is in view.
* ``explore`` — phase 1 with ``waypoints`` until both frontier landmarks ``ids = (a, b)`` are
  in view, then phase 2: approach the region on the left of a → b (the frontier, see
  ``coordinator.exploration.frontier``), then a biased random walk that keeps a and b in view,
  until the frontier is identified (inside the explored polygon on its side: "cleared"), an
  obstacle is met right after crossing a → b ("obstacle", Fig 5.4a) or the time limit
  ``params["time_limit"]`` (s) runs out ("timeout").
* ``walk`` — plain random walk for ``params["duration"]`` s (0: forever) at
  ``params["speed"]`` times the top speed (default 1; 0 holds still for the duration); the
  baseline.

Touching an obstacle slides along it (``controllers.obstacle_slide``); in phase 1 the robot
keeps sliding the same way while in contact, so it rounds obstacle corners between homes. Observations are
reported only when what they tell the coordinator changes: the landmark set, or which side
of each landmark pair the robot is on while inside its explored polygon (Algorithm 8 needs
only set changes; frontier clearing needs the sides) — and on status events.

``info`` keys: ``job`` (the task's ``params["job"]``), ``n_landmarks``, and on completion
``result`` (one of :data:`RESULTS`). With ``mission.stop_when_blind`` a robot that sees no
landmark ends its mission (reading note 8, §5.3.2 benchmarking).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from swarm_msgs import BASE_ID, SensorFrame, Task

from ..controllers.bio_inspired import bearing_error, bio_inspired_control, saturate
from ..controllers.obstacle_slide import obstacle_directions, slide_velocity
from ..controllers.random_walk import random_walk_step, reflect_heading
from .base import Action, Behaviour

__all__ = ["ExplorationBehaviour", "RESULTS", "frontier_side", "explored_inside"]

RESULTS: dict[str, float] = {
    "cleared": 1.0, "obstacle": 2.0, "timeout": 3.0, "arrived": 4.0,
    "stuck": 5.0, "blind": 6.0, "walked": 7.0,
}
"""Result codes in ``info["result"]`` (mirrored by ``coordinator.exploration.mission``)."""

TWO_PI = 2.0 * math.pi


def explored_inside(bearings: Mapping[int, float]) -> bool:
    """Inside the explored polygon: ≥ 3 landmarks and largest bearing gap < π (Fig 5.3)."""
    th = sorted(b % TWO_PI for b in bearings.values())
    if len(th) < 3:
        return False
    gaps = [th[i + 1] - th[i] for i in range(len(th) - 1)] + [th[0] + TWO_PI - th[-1]]
    return max(gaps) < math.pi


def frontier_side(bearings: Mapping[int, float], a: int, b: int) -> float:
    """θ_ab = (θ_b − θ_a) mod 2π ∈ [0, 2π); < π on the frontier side (left of a → b)."""
    return (bearings[b] - bearings[a]) % TWO_PI


def _unit(th: float) -> np.ndarray:
    return np.array([math.cos(th), math.sin(th)])


def _norm(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 1e-12 else np.zeros(2)


class ExplorationBehaviour(Behaviour):
    """Phase 1/phase 2 executor (§5.2.4). Mission parameters (all optional):

    ``turn_sigma`` (rad/√s, 1.0), ``bias_weight`` (1.0), ``side_target`` (rad, π/2: preferred
    θ_ab inside the frontier region), ``obstacle_window`` (s, default 1.5 δ / v_max with δ =
    ``sensing.landmark_delta``: after crossing a → b the robot drives straight into the
    frontier this long, and a touch meanwhile marks an obstacle boundary; a task may override
    it with ``params["obstacle_window"]``), ``line_eps`` (rad, 0.3: touch with |θ_ab − π| below it →
    obstacle boundary), ``lost_limit`` (s, 10: phase 1 with no landmark of the target or of an earlier one in view →
    stuck), ``stall_time`` (s, 15: phase 1 without bearing-error progress → back to the
    previous target, without skipping ahead for that long), ``home_eps`` (rad, 0.15: bearing
    error at which a target counts as reached: on to the next one, or phase 2 at the last
    target of an ``explore`` task even if a frontier landmark is not in view yet),
    ``advance_limit`` (s, 20: phase 1 of ``explore`` reaching no later target for this long gives up →
    stuck, and the coordinator plans a new route from where the robot is), ``pair_lost_limit``
    (s, 5: phase 2 without both frontier landmarks in view for this long → stuck),
    ``stop_when_blind`` (false).
    """

    def __init__(self, robot_id: int, config: Mapping[str, Any], rng: np.random.Generator) -> None:
        super().__init__(robot_id, config, rng)
        m = dict(config.get("mission", {}) or {})
        self.max_speed = float((config.get("robots", {}) or {}).get("max_speed", 0.3))
        self.turn_sigma = float(m.get("turn_sigma", 1.0))
        self.bias_weight = float(m.get("bias_weight", 1.0))
        self.side_target = float(m.get("side_target", math.pi / 2))
        sensing = dict(config.get("sensing", {}) or {})
        delta = float(sensing.get("landmark_delta") or float(sensing.get("landmark_range", 1.0)) / math.sqrt(3.0))
        self.obstacle_window = float(m.get("obstacle_window", 1.5 * delta / self.max_speed))
        self.line_eps = float(m.get("line_eps", 0.3))
        self.lost_limit = float(m.get("lost_limit", 10.0))
        self.stall_time = float(m.get("stall_time", 15.0))
        self.home_eps = float(m.get("home_eps", 0.15))
        self.advance_limit = float(m.get("advance_limit", 20.0))
        self.pair_lost_limit = float(m.get("pair_lost_limit", 5.0))
        self.slide_memory = float(m.get("slide_memory", 3.0))
        self.slide_sign = 1.0
        self.t_contact = -math.inf
        self.t_blocked: float | None = None
        self.stop_when_blind = bool(m.get("stop_when_blind", False))
        self.heading = float(rng.uniform(-math.pi, math.pi))
        self._signature: Any = None
        self._last_status = ""
        self._blind = False
        self._reset(None)

    # ------------------------------------------------------------------ tasks
    def _reset(self, task: Task | None) -> None:
        self.job = float(task.params.get("job", task.seq)) if task is not None else -1.0
        self.kind = task.kind if task is not None else "hold"
        self.waypoints = [dict(w) for w in task.waypoints] if task is not None else []
        self.goal = set(task.ids) if task is not None else set()
        ids = tuple(int(i) for i in task.ids) if task is not None else ()
        self.pair = (ids[0], ids[1]) if len(ids) >= 2 else (-1, -1)
        self.params = dict(task.params) if task is not None else {}
        self.wp_i = 0
        self.phase = {"follow": "follow", "explore": "follow", "walk": "walk"}.get(self.kind, "hold")
        self.t0 = None  # start of the current phase (sim time)
        self.t_task = None
        self.t_cross = -math.inf
        self.t_pair = -math.inf
        self.was_left: bool | None = None
        self.memory: dict[int, float] = {}
        self.lost_since: float | None = None
        self.result: str | None = None
        self.no_skip_until = -math.inf
        self.wp_best, self.t_advance = 0, math.inf if task is None else -math.inf
        self.best_err = math.inf
        self.t_progress = -math.inf

    def _set_target(self, k: int, t: float) -> None:
        """Aim at waypoint k; restart the progress monitor."""
        self.wp_i = k
        self.best_err = math.inf
        self.t_progress = t

    def on_task(self, task: Task) -> None:
        super().on_task(task)
        self._reset(task)

    # ------------------------------------------------------------------ step
    def step(self, frame: SensorFrame, dt: float) -> Action:
        if not frame.deployed:
            return Action(status="depot", info={"job": self.job})
        comp = frame.compass if frame.compass is not None else 0.0
        world = {lid: (b + comp + math.pi) % TWO_PI - math.pi for lid, b in frame.landmarks}
        t = frame.time
        if self.t_task is None:
            self.t_task = t
            self.t_advance = t
        if self.t0 is None:
            self.t0 = t
        if self.stop_when_blind and not world:
            self._blind = True
        u = np.zeros(2)
        if self._blind:
            status = "done"
            self.result = self.result or "blind"
        elif self.result is not None or self.phase == "hold":
            status = "done" if self.result is not None else "idle"
        elif self.phase == "walk":
            u = self._walk(world, frame, dt, t)
            status = "exploring" if self.result is None else "done"
        elif self.phase == "follow":
            u = self._follow(world, t)
            status = "moving" if self.result is None else "done"
        else:  # phase 2
            u = self._explore(world, frame, dt, t)
            status = "exploring" if self.result is None else "done"
        if self.result is not None:
            u = np.zeros(2)
        v_world = saturate(u, self.max_speed) if self.phase == "follow" else u * self.max_speed
        c, s = math.cos(-comp), math.sin(-comp)
        vx, vy = c * v_world[0] - s * v_world[1], s * v_world[0] + c * v_world[1]
        contacts = self._contacts(frame)
        if contacts and self.phase == "follow" and self.result is None and (vx or vy):
            vx, vy = self._wall_follow(vx, vy, contacts, t, self._robot_contacts(frame))
        elif contacts:
            vx, vy = slide_velocity((vx, vy), contacts)
        info: dict[str, float] = {"job": self.job, "n_landmarks": float(len(world))}
        if self.result is not None:
            info["result"] = RESULTS[self.result]
        sig = self._observation_signature(world)
        report = sig != self._signature or status != self._last_status
        self._signature, self._last_status = sig, status
        return Action(vx=float(vx), vy=float(vy), status=status, info=info, report=report)

    # ------------------------------------------------------------------ internals
    @staticmethod
    def _contacts(frame: SensorFrame) -> list[float]:
        robots = [b for j, b in frame.neighbours if j != BASE_ID]
        return obstacle_directions(frame.touch, robots)

    @staticmethod
    def _observation_signature(world: Mapping[int, float]) -> Any:
        ids = frozenset(world)
        if not explored_inside(world):
            return (ids, False)
        srt = sorted(world)
        sides = tuple((world[b] - world[a]) % TWO_PI < math.pi for i, a in enumerate(srt) for b in srt[i + 1 :])
        return (ids, True, sides)

    @staticmethod
    def _robot_contacts(frame: SensorFrame) -> list[tuple[float, int]]:
        """(sector centre, robot ID) of touch sectors in which a neighbour robot is seen (local frame)."""
        n = len(frame.touch)
        if n == 0:
            return []
        width = TWO_PI / n
        out = []
        for j, b in frame.neighbours:
            k = int(math.floor((math.remainder(b, TWO_PI) + math.pi) / width)) % n
            if j != BASE_ID and frame.touch[k]:
                out.append((-math.pi + width * (k + 0.5), int(j)))
        return out

    def _wall_follow(
        self, vx: float, vy: float, contacts: list[float], t: float, robots: list[tuple[float, int]] = ()
    ) -> tuple[float, float]:
        """Slide along an obstacle in a remembered direction (local frame), phase 1 only.

        The side is chosen at the first contact from the controller's tangential component and
        kept while the contact lasts (and ``slide_memory`` s after), so the robot rounds an
        obstacle corner between two homes instead of stalling where the tangential component
        of eq. 2.8 changes sign; it flips when the chosen way is blocked too (a concave corner).
        Two robots sliding into each other along a wall would push forever: the one with the
        larger ID turns back at once, the other after ``slide_memory`` s of being blocked.
        """
        speed = math.hypot(vx, vy)
        n = _norm(sum((_unit(c) for c in contacts), np.zeros(2)))
        if n @ np.array([vx, vy]) < 0.0:  # the controller leads away from the obstacle: leave it
            return slide_velocity((vx, vy), contacts)
        tangent = np.array([-n[1], n[0]])
        if t - self.t_contact > self.slide_memory:
            self.slide_sign = 1.0 if tangent @ np.array([vx, vy]) >= 0 else -1.0
            self.t_blocked = None
        self.t_contact = t
        blocker = [j for c, j in robots if self.slide_sign * (tangent @ _unit(c)) > 0.5]
        if blocker:
            self.t_blocked = t if self.t_blocked is None else self.t_blocked
            if self.robot_id > min(blocker) or t - self.t_blocked > self.slide_memory:
                self.slide_sign, self.t_blocked = -self.slide_sign, None
        else:
            self.t_blocked = None
        for _ in range(2):
            v = self.slide_sign * speed * tangent
            ux, uy = slide_velocity((float(v[0]), float(v[1])), contacts)
            if math.hypot(ux, uy) > 0.2 * speed:
                return ux, uy
            self.slide_sign = -self.slide_sign
        return slide_velocity((vx, vy), contacts)

    def _world_contacts(self, frame: SensorFrame) -> list[float]:
        comp = frame.compass if frame.compass is not None else 0.0
        return [c + comp for c in self._contacts(frame)]

    def _walk(self, world: Mapping[int, float], frame: SensorFrame, dt: float, t: float) -> np.ndarray:
        duration = float(self.params.get("duration", 0.0))
        if duration > 0 and t - self.t0 >= duration:
            self.result = "walked"
            return np.zeros(2)
        for c in self._world_contacts(frame):
            self.heading = reflect_heading(self.heading, c)
        self.heading, d = random_walk_step(self.heading, self.rng, dt, self.turn_sigma)
        return d * float(self.params.get("speed", 1.0))

    def _need(self, k: int) -> int:
        """Landmarks of waypoint k that must be in view to steer to it: n_l = 2 (§5.2.2)."""
        return min(2, len(self.waypoints[k]))

    def _follow(self, world: Mapping[int, float], t: float) -> np.ndarray:
        vis = set(world)
        goal = self.goal if self.goal else (set(self.waypoints[-1]) if self.waypoints else set())
        if self.kind == "explore" and len(self.goal) == 2:
            if self.goal <= vis:
                self.phase, self.t0 = "explore", t
                return np.zeros(2)
        elif goal and goal <= vis:
            self.result = "arrived"
            return np.zeros(2)
        if not self.waypoints:
            if self.kind == "explore":  # no guidance: search for the pair right away
                self.phase, self.t0 = "explore", t
                return np.zeros(2)
            self.result = "stuck"
            return np.zeros(2)
        # skip ahead (§5.2.4), except for a while after falling back to an earlier target: the
        # robot then homes on the fallback until it is reached (the advance rule below). Allowing
        # even one step ahead there chattered at obstacle corners: the next target's landmarks come
        # into view two ticks after the fallback, the robot turns into the corner, loses them,
        # falls back, ... (seen for 200 ticks on the structured map).
        reach = len(self.waypoints) - 1 if t >= self.no_skip_until else self.wp_i
        for k in range(reach, self.wp_i, -1):
            if len(vis & self.waypoints[k].keys()) >= self._need(k):
                self._set_target(k, t)
                break
        follow_time = float(self.params.get("follow_time", 0.0))
        if self.wp_i > self.wp_best:
            self.wp_best, self.t_advance = self.wp_i, t
        if (follow_time > 0 and t - self.t_task > follow_time) or (
            self.kind == "explore" and t - self.t_advance > self.advance_limit
        ):
            self.result = "stuck"  # the coordinator plans again from where the robot is now
            return np.zeros(2)
        if len(vis & self.waypoints[self.wp_i].keys()) < self._need(self.wp_i):
            # too few of the target's landmarks in view for eq. 2.8 (one landmark only turns the
            # robot round it, often into the obstacle it just rounded): fall back to the latest
            # earlier target with enough landmarks in view, else with any
            back = [k for k in range(self.wp_i - 1, -1, -1) if len(vis & self.waypoints[k].keys()) >= self._need(k)]
            back = back or [k for k in range(self.wp_i - 1, -1, -1) if vis & self.waypoints[k].keys()]
            if back:
                self._set_target(back[0], t)
                self.no_skip_until = t + self.stall_time
        target = self.waypoints[self.wp_i]
        if not vis & target.keys():
            self.lost_since = t if self.lost_since is None else self.lost_since
            if t - self.lost_since > self.lost_limit:
                self.result = "stuck"
                return np.zeros(2)
            known = [self.memory[k] for k in target if k in self.memory]
            return _norm(sum((_unit(x) for x in known), np.zeros(2))) if known else np.zeros(2)
        for k in target:
            if k in world:
                self.memory[k] = world[k]
        err = bearing_error(world, target)
        last = self.wp_i == len(self.waypoints) - 1
        stalled = t - self.t_progress > self.stall_time
        if self.kind == "explore" and last and (err < self.home_eps or stalled):
            # at the frontier's last home (or as near as it gets) without both frontier
            # landmarks in view: phase 2 starts here, steering first towards the BLT bearings
            # of the missing landmark (a home a little off the BLT row can miss one at range r)
            for lid in self.pair:
                if lid in target:
                    self.memory.setdefault(lid, target[lid])
            self.phase, self.t0 = "explore", t
            return np.zeros(2)
        if err < self.home_eps and not last and vis & self.waypoints[self.wp_i + 1].keys():
            self._set_target(self.wp_i + 1, t)  # at this home: on to the next target
            target = self.waypoints[self.wp_i]
            err = bearing_error(world, target)
        if err < self.best_err - 0.02:
            self.best_err, self.t_progress = err, t
        elif stalled and self.wp_i > 0:
            # no progress (blocked by an obstacle?): back to the previous target, no skipping for a while
            self._set_target(self.wp_i - 1, t)
            self.no_skip_until = t + self.stall_time
        self.lost_since = None
        last = self.wp_i == len(self.waypoints) - 1
        if last and self.kind == "follow" and bearing_error(world, target) < 0.05 and target.keys() <= vis:
            self.result = "arrived"
            return np.zeros(2)
        return bio_inspired_control(world, target)

    def _explore(self, world: Mapping[int, float], frame: SensorFrame, dt: float, t: float) -> np.ndarray:
        a, b = self.pair
        limit = float(self.params.get("time_limit", 60.0))
        window = float(self.params.get("obstacle_window", self.obstacle_window))
        if t - self.t0 > limit:
            self.result = "timeout"
            return np.zeros(2)
        for lid in (a, b):
            if lid in world:
                self.memory[lid] = world[lid]
        contacts = self._world_contacts(frame)
        if a in world and b in world:
            self.t_pair = t
            th = frontier_side(world, a, b)
            left = th < math.pi
            if left and explored_inside(world):
                self.result = "cleared"
                return np.zeros(2)
            if left and self.was_left is not True:  # crossed a -> b (or started on its left)
                self.t_cross = t
            self.was_left = left
            if contacts and (t - self.t_cross <= window or abs(th - math.pi) < self.line_eps):
                self.result = "obstacle"
                return np.zeros(2)
            ua, ub = _unit(world[a]), _unit(world[b])
            towards = _norm(ua + ub)
            if not left:  # approach the segment and cross it onto the left of a -> b
                nrm = _norm(ub - ua)
                return _norm(towards + np.array([-nrm[1], nrm[0]]))
            if t - self.t_cross <= window:  # test drive straight into the frontier
                nrm = _norm(ub - ua)
                return _norm(np.array([-nrm[1], nrm[0]]) - towards)
            for c in contacts:
                self.heading = reflect_heading(self.heading, c)
            bias = -(th - self.side_target) * towards
            self.heading, d = random_walk_step(self.heading, self.rng, dt, self.turn_sigma, bias, self.bias_weight)
            return d
        if t - max(self.t0, self.t_pair) > self.pair_lost_limit:
            self.result = "stuck"  # the pair is out of view too long: plan again from here
            return np.zeros(2)
        # steer towards where the missing landmark(s) of the pair were last seen (or their
        # BLT bearings). With one landmark in view, only the missing one counts: the pair is
        # seen together in the lens of their two sensing discs, which for |ab| near 2r is a
        # thin strip across the segment a-b, and a robot there sees a and b in nearly opposite
        # directions, so the sum of both unit vectors would be a short, sideways vector that
        # leads out of the lens instead of into it.
        known = [self.memory[lid] for lid in (a, b) if lid not in world and lid in self.memory]
        if known:
            return _norm(sum((_unit(x) for x in known), np.zeros(2)))
        self.heading, d = random_walk_step(self.heading, self.rng, dt, self.turn_sigma)
        return d
