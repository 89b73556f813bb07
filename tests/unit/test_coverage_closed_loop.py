"""Closed loop of CoverageMission + CoverageBehaviour on a small kinematic stand-in world.

The stand-in has the interface of ``world_server.world.World`` that the in-process runner
uses (frames / step / release / fail / state) but only an empty rectangle with point-like
disc robots, so the mission logic can be checked without the physics engine. Lockstep order
as in ``swarm_runtime.inproc``: frames of t -> behaviours -> observations -> mission ->
tasks and releases take effect for t + 1 -> world steps.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from coordinator.coverage.mission import CoverageMission
from swarm_agents.behaviours.coverage import CoverageBehaviour
from swarm_msgs import BASE_ID, Observation, SensorFrame


class RectWorld:
    """Empty W x H room, base beacon near the right wall, source spot next to it."""

    def __init__(self, ids, W=3.0, H=2.5, r_v=1.0, sigma=math.pi / 72, n_touch=8, radius=0.05,
                 vmax=0.3, dt=0.1, seed=0):
        self.W, self.H, self.r_v, self.sigma, self.nt, self.rad, self.vmax, self.dt = W, H, r_v, sigma, n_touch, radius, vmax, dt
        self.rng = np.random.default_rng(seed)
        self.ids = list(ids)
        self.xy = {r: np.array([np.nan, np.nan]) for r in ids}
        self.hd = {r: float(self.rng.uniform(-math.pi, math.pi)) for r in ids}
        self.deployed = {r: False for r in ids}
        self.failed = {r: False for r in ids}
        self.base_xy = np.array([W - 0.1, H / 2])
        self.source = np.array([W - 0.3, H / 2])
        self.tick = 0

    def release(self, r):
        self.deployed[r] = True
        self.xy[r] = self.source.copy()

    def fail(self, r):
        self.failed[r] = True

    def frames(self):
        out = {}
        live = [r for r in self.ids if self.deployed[r] and not self.failed[r]]
        bodies = [r for r in self.ids if self.deployed[r]]
        for r in self.ids:
            if not self.deployed[r]:
                out[r] = SensorFrame(robot_id=r, tick=self.tick, time=self.tick * self.dt, deployed=False,
                                     touch=(False,) * self.nt)
                continue
            p = self.xy[r]
            nb = []
            for q, qp in [(q, self.xy[q]) for q in live if q != r] + [(BASE_ID, self.base_xy)]:
                d = qp - p
                if np.hypot(*d) <= self.r_v:
                    b = math.atan2(d[1], d[0]) - self.hd[r] + self.rng.normal(0, self.sigma)
                    nb.append((q, math.remainder(b, 2 * math.pi)))
            dirs = []
            x, y = p
            for cond, ang in ((x - self.rad < 0.01, math.pi), (x + self.rad > self.W - 0.01, 0.0),
                              (y - self.rad < 0.01, -math.pi / 2), (y + self.rad > self.H - 0.01, math.pi / 2)):
                if cond:
                    dirs.append(ang)
            for q in bodies:
                if q != r and np.hypot(*(self.xy[q] - p)) < 2 * self.rad + 0.01:
                    dirs.append(math.atan2(*(self.xy[q] - p)[::-1]))
            touch = [False] * self.nt
            for a in dirs:
                loc = math.remainder(a - self.hd[r], 2 * math.pi)
                touch[int((loc + math.pi) / (2 * math.pi / self.nt)) % self.nt] = True
            out[r] = SensorFrame(robot_id=r, tick=self.tick, time=self.tick * self.dt, neighbours=tuple(nb),
                                 touch=tuple(touch), deployed=True)
        return out

    def step(self, cmds):
        for r, (vx, vy) in cmds.items():
            if not self.deployed[r] or self.failed[r]:
                continue
            n = math.hypot(vx, vy)
            if n > self.vmax:
                vx, vy = vx * self.vmax / n, vy * self.vmax / n
            c, s = math.cos(self.hd[r]), math.sin(self.hd[r])
            self.xy[r] = self.xy[r] + self.dt * np.array([c * vx - s * vy, s * vx + c * vy])
        bodies = [r for r in self.ids if self.deployed[r]]
        for _ in range(3):
            for a in bodies:
                for b in bodies:
                    if b <= a:
                        continue
                    d = self.xy[b] - self.xy[a]
                    n = np.hypot(*d)
                    if 1e-9 < n < 2 * self.rad:
                        push = (2 * self.rad - n) / 2 * d / n
                        if not self.failed[a]:
                            self.xy[a] = self.xy[a] - push
                        if not self.failed[b]:
                            self.xy[b] = self.xy[b] + push
            for r in bodies:
                self.xy[r] = np.clip(self.xy[r], [self.rad, self.rad], [self.W - self.rad, self.H - self.rad])
        self.tick += 1

    def coverage(self, res=0.05):
        live = np.array([self.xy[r] for r in self.ids if self.deployed[r] and not self.failed[r]])
        gx, gy = np.meshgrid(np.arange(res / 2, self.W, res), np.arange(res / 2, self.H, res))
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        d = np.min(np.linalg.norm(pts[:, None, :] - live[None, :, :], axis=2), axis=1)
        return float(np.mean(d <= self.r_v))


def run(world, mission, behaviours, max_ticks, kill_at=None, kill=()):
    seq: dict[int, int] = {}
    for _ in range(max_ticks):
        t = world.tick
        if kill_at is not None and t == kill_at:
            for r in kill:
                world.fail(r)
        frames = world.frames()
        cmds, obs = {}, {}
        for r, beh in behaviours.items():
            if world.failed[r]:
                continue
            act = beh.step(frames[r], world.dt)
            cmds[r] = (act.vx, act.vy)
            f = frames[r]
            obs[r] = Observation(robot_id=r, tick=t, neighbours=f.neighbours, touch=f.touch, status=act.status,
                                 task_seq=seq.get(r, 0), info=dict(act.info))
        out = mission.step(t, t * world.dt, obs)
        for task in out.tasks:
            seq[task.robot_id] = seq.get(task.robot_id, 0) + 1
            behaviours[task.robot_id].on_task(replace(task, seq=seq[task.robot_id]))
        world.step(cmds)
        for r in out.release:
            world.release(r)
        if out.done and (kill_at is None or t > kill_at + 10):
            return True
    return False


def _setup(n, seed, **world_kw):
    ids = list(range(n))
    cfg = {"mission": {}, "sensing": {"r_v": 1.0, "sigma": math.pi / 72, "n_touch": 8},
           "robots": {"max_speed": 0.3, "radius": 0.05}}
    world = RectWorld(ids, seed=seed, **world_kw)
    mission = CoverageMission(cfg, ids, np.random.default_rng(seed))
    behs = {r: CoverageBehaviour(r, cfg, np.random.default_rng(100 + r)) for r in ids}
    return world, mission, behs


def test_small_room_is_covered_and_the_mission_terminates():
    world, mission, behs = _setup(16, 1, W=2.2, H=1.6)
    assert run(world, mission, behs, 4000)
    assert world.coverage() >= 0.99
    summary = mission.summary()
    assert summary["done"] and summary["frontier_sides"] == 0
    assert summary["deployed"] == sum(world.deployed.values()) < 16


def test_a_failed_robot_opens_a_hole_that_is_refilled():
    world, mission, behs = _setup(20, 2, W=2.2, H=1.6)
    assert run(world, mission, behs, 4000)
    bearings = mission._bearings()
    _, adj = mission._complex(bearings)
    # A robot that is needed (not redundant, not the source): its loss opens the complex.
    cands = [r for r in adj if r not in mission.redundant and r != mission.source]
    victim = max(cands, key=lambda r: (len(adj[r]), r))
    before = mission.summary()
    assert run(world, mission, behs, 3000, kill_at=world.tick + 1, kill=[victim])
    after = mission.summary()
    assert victim in after["failed"]
    assert after["cycles"] > before["cycles"]
    assert after["done"] and world.coverage() >= 0.99


def test_a_failed_source_robot_is_replaced_from_the_depot():
    world, mission, behs = _setup(20, 3, W=2.2, H=1.6)
    assert run(world, mission, behs, 4000)
    src = mission.source
    used = sum(world.deployed.values())
    assert run(world, mission, behs, 3000, kill_at=world.tick + 1, kill=[src])
    after = mission.summary()
    assert src in after["failed"]
    assert mission.source is not None and mission.source != src
    assert sum(world.deployed.values()) > used  # a new robot entered at the source
    assert after["done"] and world.coverage() >= 0.99


def test_unknown_scale_mode_is_rejected_by_name():
    cfg = {"mission": {"scale_mode": "outwards"}, "sensing": {"r_v": 1.0}, "robots": {}}
    with pytest.raises(ValueError, match="mission.scale_mode"):
        CoverageMission(cfg, [0, 1], np.random.default_rng(0))
    cfg["mission"]["scale_mode"] = "all"
    assert CoverageMission(cfg, [0, 1], np.random.default_rng(0)).scale_mode == "all"
