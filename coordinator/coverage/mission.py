"""The coverage mission of dissertation §3.3 (Algorithm 1) as a pure coordinator state machine.

It sees only what agents publish — IDs and bearings of visible robots in each robot's own
frame, touch sectors, status — never a position. One deployment cycle:

1. wait until no robot moves, then a few ticks to average the bearings of robots at rest;
2. Rips complex from the neighbour lists (Algorithm 2, :mod:`coordinator.topology.rips`);
3. fence, frontier K and obstacle O subcomplexes (Algorithm 3, :mod:`.fence`);
4. every few cycles, redundant robots from a relative 2-cycle of (R, F) (§3.3.3,
   :func:`coordinator.topology.relative.sufficient_set`);
5. a push path from the source robot — or from a redundant robot — to the nearest vertex
   of K (§3.3.2, :mod:`.planner`), a test drive first next to obstacles (case iv), then
   the push (``goto`` tasks), a new robot released at the source, and the scale correction
   (``scale``) of the frontier robot;
6. ID re-mapping of the remembered state (touch, blocked sides, redundant robots).

The run is done when K is empty (§3.4.1, termination); the mission keeps checking, so a
hole opened later (failed robots) turns into frontier again and is refilled.
"""

from __future__ import annotations

import logging
import math
from typing import Any, Mapping

import numpy as np

from coordinator.mission import Mission, MissionOutput
from swarm_agents.controllers.frame_alignment import heading_offset
from swarm_agents.controllers.obstacle_slide import obstacle_directions, sector_centres
from swarm_msgs import BASE_ID, Observation, Task

from .fence import Fence, fence_subcomplex, side_key
from .planner import PushPlan, plan_push
from .push import remap_sides, remap_vertices
from .redundancy import filled_complex, greedy_redundant

__all__ = ["CoverageMission"]

# scale_mode -> the scale task's ``all_refs`` parameter (swarm_agents.behaviours.coverage)
_SCALE_MODES = {"refs": 0.0, "all": 1.0, "auto": 2.0}

logger = logging.getLogger(__name__)

_DONE = ("arrived", "stuck")


class CoverageMission(Mission):
    """Coordinator of the coverage mission (dissertation §3.3, Algorithm 1).

    ``config["mission"]`` parameters (all optional): ``w_o`` (Dijkstra cost of O edges, 2.0),
    ``settle_ticks`` (4), ``release_delay`` (ticks after the source robot starts, 10),
    ``redundancy_every`` (cycles, 5; 0 = never), ``phase_timeout`` (ticks, 900),
    ``recheck_ticks`` (after done, 25), ``beta`` (bearing error of the corner rule, rad;
    default 2σ), ``touch_rule`` ("both"), ``test_drive`` (0: the frontier robot's own move
    is the test drive; 1: a separate short drive first near obstacles), ``test_dist``
    (m, 0.35), ``keep_dist`` (fraction of r_v: a frontier robot blocked before this comes
    back and the side goes to O, 0.8), ``scale`` (1: scale correction after each push),
    ``scale_mode`` ("auto": no scale move when the frontier robot sees another robot ahead,
    i.e. it filled a gap between robots rather than pushed into the unknown; "refs": always,
    away from the side's two robots; "all": always, away from every robot in sight),
    ``scale_min_resultant`` (0.3: no scale move with references all around),
    ``redundancy_h2`` (1), ``redundancy_greedy`` (1), ``max_hole`` (small convex holes of
    up to this many robots count as covered, 5; 0 = the dissertation's plain test),
    ``final_max_hole`` (the same bound for the redundancy pass at termination, default
    ``max_hole``; up to 6 is safe, see :func:`.fence.closed_by_small_hole`),
    ``redundancy_max_hole`` (the same for the periodic passes, default ``max_hole``),
    ``final_shape`` (false; true: the redundancy pass at termination reconstructs the swarm's
    shape up to scale from the bearings and keeps the enclosed region covered, see
    :mod:`.shape`; a departure for maps whose interior robots see no obstacle),
    ``shape_margin`` (0.08 r_v of that test), ``touch_persist`` (1: a touch direction of a
    robot at rest counts as an obstacle at once; n: once it has lasted n observations in a
    row, see :meth:`_lasting`).
    """

    def __init__(self, config: Mapping[str, Any], robot_ids: list[int], rng: np.random.Generator) -> None:
        super().__init__(config, robot_ids, rng)
        m = dict(config.get("mission", {}) or {})
        sens = dict(config.get("sensing", {}) or {})
        self.n_touch = int(sens.get("n_touch", 8))
        sigma = float(sens.get("sigma", math.pi / 72))
        self.beta = float(m.get("beta", 2.0 * sigma))
        self.w_o = float(m.get("w_o", 2.0))
        self.settle_ticks = int(m.get("settle_ticks", 4))
        self.release_delay = int(m.get("release_delay", 10))
        self.redundancy_every = int(m.get("redundancy_every", 5))
        self.phase_timeout = int(m.get("phase_timeout", 900))
        self.recheck_ticks = int(m.get("recheck_ticks", 25))
        self.touch_rule = str(m.get("touch_rule", "both"))
        self.test_drive = bool(m.get("test_drive", 0))
        self.test_dist = float(m.get("test_dist", 0.35))
        self.do_scale = bool(m.get("scale", 1))
        self.scale_mode = str(m.get("scale_mode", "auto"))
        if self.scale_mode not in _SCALE_MODES:
            raise ValueError(f"mission.scale_mode: {self.scale_mode!r} is not one of {', '.join(_SCALE_MODES)}")
        self.scale_min_resultant = float(m.get("scale_min_resultant", 0.3))
        self.use_h2 = bool(m.get("redundancy_h2", 1))
        self.max_hole = int(m.get("max_hole", 5))
        self.final_max_hole = int(m.get("final_max_hole", self.max_hole))
        self.redundancy_max_hole = int(m.get("redundancy_max_hole", self.max_hole))
        self.use_greedy = bool(m.get("redundancy_greedy", 1))
        self.final_shape = bool(m.get("final_shape", False))
        self.shape_margin = float(m.get("shape_margin", 0.08))
        r_v = float(sens.get("r_v", 1.0))
        self.keep_dist = float(m.get("keep_dist", 0.8)) * r_v
        self.depot: list[int] = sorted(robot_ids)
        self.deployed: set[int] = set()
        self.failed: set[int] = set()
        self.obs: dict[int, Observation] = {}
        self.last_seen: dict[int, int] = {}
        self.acc: dict[int, dict[int, list[float]]] = {}
        self.touch: dict[int, list[float]] = {}
        self.touch_persist = int(m.get("touch_persist", 1))
        self._touch_runs: dict[int, dict[float, int]] = {}  # robot -> touch direction -> observations in a row
        self.marks: set[tuple[int, int, int]] = set()
        self.redundant: set[int] = set()
        self.task_n: dict[int, int] = {}
        self.waiting: dict[int, int] = {}
        self.source: int | None = None
        self.phase = "boot"
        self.phase_tick = 0
        self.plan: PushPlan | None = None
        self.pending_release: tuple[int, int] | None = None
        self.cycles = 0
        self.reallocations = 0
        self.returns = 0
        self._plan_bearings: dict[int, dict[int, float]] = {}
        self.pushes_from_source = 0
        self.fence: Fence | None = None
        self.done = False
        self.tick = 0
        self._tested: set[tuple[int, int, int]] = set()
        self._dirty = False

    # ------------------------------------------------------------------ bookkeeping
    def _task(self, rid: int, kind: str, *, waypoints: tuple = (), ids: tuple[int, ...] = (),
              **params: float) -> Task:
        n = self.task_n.get(rid, 0) + 1
        self.task_n[rid] = n
        if kind not in ("hold", "release"):
            self.waiting[rid] = n
            self.touch[rid] = []
            self._reset_acc(rid)
        params["n"] = float(n)
        return Task(robot_id=rid, seq=1, kind=kind, waypoints=waypoints, ids=ids, params=params)

    def _reset_acc(self, rid: int) -> None:
        self.acc.pop(rid, None)
        for row in self.acc.values():
            row.pop(rid, None)

    def _ingest(self, tick: int, obs: Mapping[int, Observation]) -> None:
        for rid, o in obs.items():
            self.obs[rid] = o
            self.last_seen[rid] = tick
            if o.status == "depot":
                continue
            if rid in self.depot:
                self.depot.remove(rid)
            if rid not in self.failed:
                self.deployed.add(rid)
            if rid in self.waiting and int(o.info.get("task_n", -1)) == self.waiting[rid] and o.status in _DONE:
                del self.waiting[rid]
                self.touch[rid] = self._mask_dirs(int(o.info.get("touch_mask", 0)))
                self._touch_runs.pop(rid, None)
        for rid in list(self.deployed):
            if tick - self.last_seen.get(rid, tick) > 2:
                logger.info("robot %d is silent: treated as failed", rid)
                self.deployed.discard(rid)
                self.failed.add(rid)
                self.waiting.pop(rid, None)
                self.redundant.discard(rid)
                self._reset_acc(rid)
                if rid == self.source:
                    self.source = None
                self._dirty = True
        moving = set(self.waiting)
        for rid in self.deployed:
            o = self.obs.get(rid)
            if o is None or o.tick != tick or rid in moving:
                continue
            row = self.acc.setdefault(rid, {})
            for nid, b in o.neighbours:
                if nid in moving:
                    row.pop(nid, None)
                    continue
                a = row.setdefault(nid, [0.0, 0.0, 0.0])
                a[0] = 0.97 * a[0] + math.cos(b)
                a[1] = 0.97 * a[1] + math.sin(b)
                a[2] += 1.0
            seen = {nid for nid, _ in o.neighbours}
            for nid in list(row):
                if nid not in seen:
                    del row[nid]
            if rid not in self.waiting:
                dirs = self._lasting(rid, obstacle_directions(o.touch, [b for _, b in o.neighbours]))
                known = self.touch.setdefault(rid, [])
                for d in dirs:
                    if all(abs(math.remainder(d - k, 2 * math.pi)) > 1e-6 for k in known):
                        known.append(d)

    def _lasting(self, rid: int, dirs: list[float]) -> list[float]:
        """The touch directions of a robot at rest that have lasted ``touch_persist``
        observations in a row (1: every one, the dissertation's rule).

        A wall stays where it is; a robot driving past brushes a resting one for a few
        ticks, often in a touch sector next to the one its bearing falls in, so the
        §3.3.1 rule (no robot visible in that direction) takes it for an obstacle.
        """
        if self.touch_persist <= 1:
            return dirs
        old = self._touch_runs.get(rid, {})
        runs = {round(d, 6): old.get(round(d, 6), 0) + 1 for d in dirs}
        self._touch_runs[rid] = runs
        return [d for d in dirs if runs[round(d, 6)] >= self.touch_persist]

    def _mask_dirs(self, mask: int) -> list[float]:
        centres = sector_centres(self.n_touch)
        return [c for k, c in enumerate(centres) if mask >> k & 1]

    def _bearings(self) -> dict[int, dict[int, float]]:
        out: dict[int, dict[int, float]] = {}
        for rid in self.deployed:
            row = self.acc.get(rid, {})
            o = self.obs.get(rid)
            cur = dict(o.neighbours) if o is not None else {}
            b: dict[int, float] = {}
            for nid, th in cur.items():
                a = row.get(nid)
                b[nid] = math.atan2(a[1], a[0]) if a is not None and a[2] > 0 else th
            out[rid] = b
        return out

    def _complex(self, bearings: Mapping[int, Mapping[int, float]]) -> tuple[Any, dict[int, set[int]]]:
        from coordinator.topology.rips import rips_from_neighbours

        live = self.deployed
        nbrs = {r: [n for n in bearings.get(r, {}) if n in live] for r in live}
        R = rips_from_neighbours(nbrs, max_dim=2, mutual=True)
        adj: dict[int, set[int]] = {int(v): set() for v in R.vertices()}
        for e in R.edges():
            a, b = tuple(e)
            adj[a].add(b)
            adj[b].add(a)
        return R, adj

    # ------------------------------------------------------------------ step
    def step(self, tick: int, time: float, obs: Mapping[int, Observation]) -> MissionOutput:
        self.tick = tick
        self._ingest(tick, obs)
        out = MissionOutput()
        if self.pending_release is not None and tick >= self.pending_release[1]:
            rid = self.pending_release[0]
            out.release.append(rid)
            self.source = rid
            self.pending_release = None
        getattr(self, "_phase_" + self.phase)(tick, out)
        out.done = self.done
        out.progress = 1.0 if self.done else min(0.99, len(self.deployed) / max(1, len(self.robot_ids)))
        return out

    def _goto_phase(self, name: str) -> None:
        self.phase = name
        self.phase_tick = self.tick

    def _busy(self) -> bool:
        if self.tick - self.phase_tick > self.phase_timeout and self.waiting:
            logger.warning("phase %s timed out waiting for %s", self.phase, sorted(self.waiting))
            self.waiting.clear()
        return bool(self.waiting) or self.pending_release is not None

    def _phase_boot(self, tick: int, out: MissionOutput) -> None:
        if not self.depot:
            return
        first = self.depot[0]
        out.release.append(first)
        self.source = first
        self._goto_phase("boot_out")

    def _phase_boot_out(self, tick: int, out: MissionOutput) -> None:
        first = self.source
        o = self.obs.get(first) if first is not None else None
        if o is None or o.status == "depot" or tick - self.phase_tick < 2:
            return
        # Algorithm 1, line 1: robot 1 moves out keeping visual contact with the base.
        out.tasks.append(self._task(first, "scale", ids=(BASE_ID,), speed=0.15))
        self._goto_phase("boot_wait")

    def _phase_boot_wait(self, tick: int, out: MissionOutput) -> None:
        if self._busy():
            return
        if self.depot:
            self.pending_release = (self.depot[0], tick + 1)
        self._goto_phase("settle")

    def _phase_settle(self, tick: int, out: MissionOutput) -> None:
        if self._busy() or tick - self.phase_tick < self.settle_ticks:
            return
        self._plan(tick, out)

    def _phase_done(self, tick: int, out: MissionOutput) -> None:
        if self._dirty or tick - self.phase_tick >= self.recheck_ticks:
            self._dirty = False
            self.phase_tick = tick
            self._plan(tick, out)

    def _plan(self, tick: int, out: MissionOutput) -> None:
        bearings = self._bearings()
        R, adj = self._complex(bearings)
        fence = fence_subcomplex(adj, bearings, self.touch, beta=self.beta, marked=self.marks,
                                 touch_rule=self.touch_rule, max_hole=self.max_hole)
        self.fence = fence
        out.publish["complex"] = {
            "cycle": self.cycles,
            "vertices": sorted(adj),
            "edges": sorted(sorted(e) for e in R.edges()),
            "frontier": sorted(sorted(e) for e in fence.frontier_edges),
            "obstacle": sorted(sorted(e) for e in fence.obstacle_edges),
            "redundant": sorted(self.redundant),
        }
        if not fence.frontier_sides():
            if not self.done:
                # §3.3.3 at termination: the robots the final coverage does not need. A hole
                # of up to ``final_max_hole`` robots is covered (closed_by_small_hole).
                self._update_redundant(R, adj, bearings, fence, max_hole=self.final_max_hole, final=True)
                logger.info("coverage done after %d cycles, %d robots", self.cycles, len(self.deployed))
            self.done = True
            self._goto_phase("done")
            return
        self.done = False
        if self.redundancy_every > 0 and self.cycles % self.redundancy_every == 0:
            self._update_redundant(R, adj, bearings, fence, max_hole=self.redundancy_max_hole)
        if self.redundant:
            # Re-check the remembered redundant robots on the current complex: pushes since
            # they were found may have made some of them necessary.
            touching = {v for v, d in self.touch.items() if d}
            self.redundant = greedy_redundant(
                adj, bearings, fence.frontier_vertices | fence.obstacle_vertices, {self.source} | set(self.waiting),
                candidates=sorted(self.redundant & set(adj)), max_hole=self.redundancy_max_hole, no_hole=touching)
        sources = sorted(self.redundant & set(adj) - {self.source})
        new_robot: int | None = None
        if not sources:
            if self.source is None and self.depot and self.pending_release is None:
                # The source robot failed: the next robot from the depot takes its place.
                logger.info("source robot lost: releasing %d at the source", self.depot[0])
                self.pending_release = (self.depot[0], tick + 1)
                self._goto_phase("settle")
                return
            if self.source is None or self.source not in adj or not self.depot:
                # Nothing to push with: wait (a redundant robot may show up) and re-check.
                self._goto_phase("done")
                return
            sources = [self.source]
            new_robot = self.depot[0]
        plan = plan_push(adj, bearings, fence, sources, new_robot, self.touch, w_o=self.w_o,
                         beacons={BASE_ID}, test_near_obstacles=self.test_drive)
        if plan is None:
            self._goto_phase("done")
            return
        self.plan = plan
        self._plan_bearings = bearings
        if plan.test_dir is not None and plan.side.key not in self._tested:
            out.tasks.append(self._task(plan.mover, "openloop", dir=plan.test_dir, dist=self.test_dist,
                                        test=1.0, speed=0.15))
            self._tested = {plan.side.key}
            self._goto_phase("testing")
            return
        self._start_push(tick, out, plan)

    def _phase_testing(self, tick: int, out: MissionOutput) -> None:
        if self._busy():
            return
        plan = self.plan
        assert plan is not None
        o = self.obs.get(plan.mover)
        if o is None or o.info.get("blocked", 0.0) > 0.0:
            self.marks.add(plan.side.key)
            logger.info("test drive of %d blocked: side %s is an obstacle", plan.mover, plan.side.key)
        self._goto_phase("settle")

    def _start_push(self, tick: int, out: MissionOutput, plan: PushPlan) -> None:
        """The frontier robot goes first (it is also the test drive of case iv)."""
        self._tested = set()
        self.cycles += 1
        v = plan.mover
        desired = tuple(sorted(plan.goto[v].items()))
        out.tasks.append(self._task(v, "goto", waypoints=(desired,), odo_bearing=plan.odo_bearing))
        self._goto_phase("frontier")

    def _phase_frontier(self, tick: int, out: MissionOutput) -> None:
        if self._busy():
            return
        plan = self.plan
        assert plan is not None
        v = plan.mover
        o = self.obs.get(v)
        if v not in self.deployed:
            self._goto_phase("settle")
            return
        blocked = o is not None and o.status == "stuck" and o.info.get("blocked", 0.0) > 0.0
        if blocked and o is not None and o.info.get("odo", 0.0) < self.keep_dist:
            # Blocked early: the side is next to an obstacle; come back, no deployment.
            self.marks.add(plan.side.key)
            logger.info("robot %d blocked %.2f m out: side %s is an obstacle", v, o.info.get("odo", 0.0),
                        plan.side.key)
            home = tuple(sorted((r, b) for r, b in plan.home.items() if r in self.deployed or r == BASE_ID))
            out.tasks.append(self._task(v, "goto", waypoints=(home,)))
            self.cycles -= 1
            self.returns += 1
            self._goto_phase("settle")
            return
        # The frontier robot is out: push the path into the places ahead (§3.3.2).
        start = plan.path[0]
        if plan.new_robot is not None:
            self.pushes_from_source += 1
            delay = self.release_delay if len(plan.path) > 1 else 0
            self.pending_release = (plan.new_robot, tick + delay)
        else:
            self.reallocations += 1
        bearings = self._plan_bearings
        for rid in plan.path[:-1]:
            desired = tuple(sorted(plan.goto[rid].items()))
            out.tasks.append(self._task(rid, "goto", waypoints=(desired,), ids=(v,)))
        self._remap(plan, bearings)
        self.redundant.discard(start)
        self._goto_phase("pushing")

    def _remap(self, plan: PushPlan, bearings: Mapping[int, Mapping[int, float]]) -> None:
        """ID re-mapping (§3.3.2) of what is remembered per place: touch, blocked sides."""
        rename = plan.rename
        touch: dict[int, list[float]] = {}
        for k in range(len(plan.path) - 1):
            p, q = plan.path[k], plan.path[k + 1]
            off = heading_offset(bearings[p][q], bearings[q][p])
            touch[p] = [math.remainder(d + off, 2 * math.pi) for d in self.touch.get(q, [])]
        self.touch.update(touch)
        self.touch[plan.mover] = []
        if plan.new_robot is not None:
            self.touch[plan.new_robot] = []
        self.marks = remap_sides(self.marks, rename)
        self.redundant = remap_vertices(self.redundant - {plan.path[0]}, rename)

    def _phase_pushing(self, tick: int, out: MissionOutput) -> None:
        if self._busy():
            return
        plan = self.plan
        assert plan is not None
        if self.do_scale and plan.mover in self.deployed and plan.scale_refs:
            mode = _SCALE_MODES[self.scale_mode]
            params = {"all_refs": mode, "min_resultant": self.scale_min_resultant} if mode else {}
            out.tasks.append(self._task(plan.mover, "scale", ids=plan.scale_refs, **params))
        self._goto_phase("settle")

    def _update_redundant(self, R: Any, adj: Mapping[int, set[int]], bearings: Mapping[int, Mapping[int, float]],
                          fence: Fence, max_hole: int, final: bool = False) -> None:
        """Redundant robots (§3.3.3): relative H2 first, then the fence-preserving greedy pass.

        ``max_hole`` is the small-hole bound of the greedy pass (``final_max_hole`` at
        termination, ``redundancy_max_hole`` during the run). At termination with
        ``final_shape``, the shape-based test of :mod:`.shape` decides instead, when the
        swarm's shape is determined by its bearings.
        """
        protected = {self.source} | set(self.waiting)
        if final and self.final_shape:
            from .shape import geometric_redundant

            geo = geometric_redundant(adj, bearings, fence.frontier_vertices | fence.obstacle_vertices, protected,
                                      margin=self.shape_margin)
            if geo is not None:
                self.redundant = geo
                return
            logger.warning("final_shape: the bearings do not determine the swarm's shape; ring test instead")
        red: set[int] = set()
        # A fence of fewer than three edges bounds nothing (the first cycles): H2(R, F) has no
        # fundamental class there and would keep every robot anyway, with a warning.
        if self.use_h2 and len(fence.fence_edges) >= 3:
            try:
                from coordinator.topology.relative import sufficient_set

                kept = set(sufficient_set(filled_complex(R, fence), fence.fence_edges))
                red = {int(v) for v in R.vertices()} - kept - protected
            except Exception as exc:  # noqa: BLE001 - a failed optimisation must not end the mission
                logger.warning("sufficient_set failed (%s): greedy pass only", exc)
        if self.use_greedy:
            sub = {v: set(n) - red for v, n in adj.items() if v not in red}
            touching = {v for v, d in self.touch.items() if d}
            red |= greedy_redundant(sub, bearings, fence.frontier_vertices | fence.obstacle_vertices, protected,
                                    max_hole=max_hole, no_hole=touching)
        self.redundant = red

    def summary(self) -> dict[str, Any]:
        return {
            "cycles": self.cycles,
            "deployed": len(self.deployed),
            "redundant": sorted(self.redundant),
            "reallocations": self.reallocations,
            "blocked_returns": self.returns,
            "pushes_from_source": self.pushes_from_source,
            "failed": sorted(self.failed),
            "frontier_sides": len(self.fence.frontier_sides()) if self.fence is not None else -1,
            "done": self.done,
        }
