"""Coordinator mission ``exploration``: swarm exploration with a landmark complex (Algorithm 7).

Dissertation §5.2 (global compass granted). Every tick:

1. what the agents report updates the landmark complex and its bearing lookup table
   (Algorithm 8, ``coordinator.topology.landmark_complex``; agents report only when their
   landmark set, or their side of a landmark pair, changes) and the frontier table (§5.2.1, :mod:`.frontier`);
2. task results close frontiers: "cleared", "obstacle" (obstacle boundary), "timeout"
   (potential obstacle boundary); a robot whose frontier another robot cleared is freed;
3. every free robot gets the frontier of maximal cost-utility (eq. 5.1–5.3, greedy,
   :mod:`.cost_utility`) as one ``explore`` task: the observation sequence to it (BLT bearing
   sets, world frame) for phase 1 and the frontier pair for phase 2 (§5.2.4). Assignment is
   asynchronous: a robot is given a new frontier when it finishes its task;
4. the mission ends when no unexplored frontier is left.

Robots that see no landmark, or reach no frontier, random-walk for ``walk_time`` s (with
``idle = "hold"``, a robot that sees landmarks waits instead); while frontiers wait for a
robot, walking robots are offered to the assignment every ``replan_every`` ticks.

Mission parameters (``[mission]``): ``beta`` (0.5, β of eq. 5.3; the cluttered §5.3.1 study scenarios use 5:
with β = 0.5 the utility swamps the cost and robots cross the map for far frontiers; the obstacle-free
one uses 1, since completion ρ there grows with the distance the team covers), ``time_factor`` (6: the
phase-2 time limit is ``time_factor · δ / v_max`` s, δ = ``sensing.landmark_delta``; 2 on the simple map),
``follow_time`` (30 s, per waypoint 4 s more: phase 1 gives up after that), ``walk_time`` (10 s), ``replan_every``
(20 ticks: the navigation graph is rebuilt at most this often), ``max_failures`` (2
unreached attempts mark a frontier potential), ``retry_potential`` (0 rounds of re-exploring
potential boundaries at the end), ``share`` (1: with more free robots than frontiers, up to
this many robots race to one frontier, :meth:`ExplorationMission._double_up`), ``near`` ("pair": eq. 5.2 as
written; "star": a robot also lowers the utility of frontiers round its own, see
:func:`.cost_utility.frontier_reach`), ``publish_every`` (50 ticks), ``release_every`` (5 ticks).
"""

from __future__ import annotations

import logging
import math
from typing import Any, Callable, Mapping

import numpy as np

from swarm_msgs import Observation, Task

from ..mission import Mission, MissionOutput
from .cost_utility import NavigationIndex, frontier_costs, frontier_reach, greedy_assignment
from .frontier import FrontierTable
from .store import complex_to_dict, free_simplices

__all__ = ["ExplorationMission", "LandmarkComplexBuilder", "RESULT_CODES", "world_bearings"]

logger = logging.getLogger(__name__)

RESULT_CODES: dict[float, str] = {
    1.0: "cleared", 2.0: "obstacle", 3.0: "timeout", 4.0: "arrived",
    5.0: "stuck", 6.0: "blind", 7.0: "walked",
}
"""``info["result"]`` codes of ``swarm_agents.behaviours.exploration.RESULTS``."""


def world_bearings(obs: Observation) -> dict[int, float]:
    """Landmark bearings of an observation rotated into the world frame by its compass.

    >>> o = Observation(robot_id=1, tick=0, landmarks=((4, 0.5),), compass=3.0)
    >>> round(world_bearings(o)[4], 4)
    -2.7832
    """
    c = obs.compass if obs.compass is not None else 0.0
    return {int(lid): (b + c + math.pi) % (2 * math.pi) - math.pi for lid, b in obs.landmarks}


def _default_factory() -> Any:
    from coordinator.topology.landmark_complex import LandmarkComplex

    return LandmarkComplex()


class LandmarkComplexBuilder(Mission):
    """Common part of the exploration missions: fold reports into complex + frontiers."""

    def __init__(
        self,
        config: Mapping[str, Any],
        robot_ids: list[int],
        rng: np.random.Generator,
        complex_factory: Callable[[], Any] | None = None,
    ) -> None:
        super().__init__(config, robot_ids, rng)
        self.params = dict(config.get("mission", {}) or {})
        sensing = dict(config.get("sensing", {}) or {})
        robots = dict(config.get("robots", {}) or {})
        self.r = float(sensing.get("landmark_range", sensing.get("r_v", 1.0)))
        self.delta = float(sensing.get("landmark_delta") or self.r / math.sqrt(3.0))
        self.v_max = float(robots.get("max_speed", 0.3))
        self.lc = (complex_factory or _default_factory)()
        self.frontiers = FrontierTable()
        self.current: dict[int, frozenset] = {}
        self.status: dict[int, str] = {}
        self.version = 0
        self._seen_sets: set[frozenset] = set()
        self.n_reports = 0
        self.done_tick: int | None = None
        self._released: set[int] = set()
        self._last_release = -10**9

    def ingest(self, obs: Mapping[int, Observation]) -> None:
        """Algorithm 8 update and frontier identification for every report of this tick."""
        for rid in sorted(obs):
            o = obs[rid]
            self.status[rid] = o.status
            if o.status == "depot":
                continue
            if o.info.get("report", 1.0) == 0.0 or (not o.landmarks and "n_landmarks" not in o.info):
                continue  # heartbeat: nothing new was observed
            bear = world_bearings(o)
            s = frozenset(bear)
            self.n_reports += 1
            if s:  # Algorithm 8; repeated sightings refine the BLT row (it averages them)
                self.lc.add_observation(bear, robot=rid)
                if s not in self._seen_sets:
                    self._seen_sets.add(s)
                    self.version += 1
            self.current[rid] = s
            if len(s) >= 2:
                self.frontiers.observe(bear)

    def releases(self, tick: int) -> list[int]:
        """Robots to take out of the depot, one every ``release_every`` ticks."""
        every = int(self.params.get("release_every", 5))
        waiting = [r for r in sorted(self.status) if self.status[r] == "depot" and r not in self._released]
        if waiting and tick - self._last_release >= every:
            self._released.add(waiting[0])
            self._last_release = tick
            return [waiting[0]]
        return []

    def published(self, tick: int, final: bool = False) -> dict[str, Any]:
        """The ``landmark_complex`` state: free simplices, unexplored frontiers (and BLT when final)."""
        d: dict[str, Any] = {
            "tick": tick,
            "free_simplices": [sorted(s) for s in free_simplices(self.lc)],
            "frontiers": [list(p) for p in self.frontiers.unexplored()],
            "frontier_counts": self.frontiers.counts(),
            "final": final,
        }
        if final:
            d.update(complex_to_dict(self.lc))
        return d


class ExplorationMission(LandmarkComplexBuilder):
    """Algorithm 7 with the greedy cost-utility assignment (see the module docstring)."""

    def __init__(
        self,
        config: Mapping[str, Any],
        robot_ids: list[int],
        rng: np.random.Generator,
        complex_factory: Callable[[], Any] | None = None,
    ) -> None:
        super().__init__(config, robot_ids, rng, complex_factory)
        p = self.params
        self.beta = float(p.get("beta", 0.5))
        self.time_limit = float(p.get("time_limit", float(p.get("time_factor", 6.0)) * self.delta / self.v_max))
        self.follow_time = float(p.get("follow_time", 30.0))
        self.walk_time = float(p.get("walk_time", 10.0))
        self.idle_hold = str(p.get("idle", "walk")) == "hold"
        self.max_failures = int(p.get("max_failures", 2))
        self.retry_rounds = int(p.get("retry_potential", 0))
        self.share = int(p.get("share", 1))
        self.near = str(p.get("near", "pair"))
        if self.near not in ("pair", "star"):
            raise ValueError(f"mission.near must be 'pair' or 'star', got {self.near!r}")
        self.publish_every = int(p.get("publish_every", 50))
        self.assigned: dict[int, tuple[int, int]] = {}  # table A
        self.job_of: dict[int, float] = {}
        self.kind_of: dict[int, str] = {}
        self.failures: dict[tuple[int, int], int] = {}
        self.results: dict[str, int] = {}
        self._job = 0
        self._graph: Any = None
        self._graph_version = -1
        self._graph_tick = -10**9
        self.replan_every = int(p.get("replan_every", 20))
        self._index: NavigationIndex | None = None

    # ------------------------------------------------------------------ results
    def _finish(self, rid: int, code: str) -> None:
        pair = self.assigned.pop(rid, None)
        self.job_of.pop(rid, None)
        self.kind_of.pop(rid, None)
        self.results[code] = self.results.get(code, 0) + 1
        if pair is None:
            return
        if code == "cleared":
            self.frontiers.clear(pair)
        elif code == "obstacle":
            self.frontiers.mark_obstacle(pair)
        elif code == "timeout":
            self.frontiers.mark_potential(pair)
        elif code in ("stuck", "blind"):
            self.failures[pair] = self.failures.get(pair, 0) + 1
            if self.failures[pair] >= self.max_failures:
                self.frontiers.mark_potential(pair)

    def _collect_results(self, obs: Mapping[int, Observation]) -> None:
        for rid in sorted(obs):
            info = obs[rid].info
            if "result" in info and rid in self.job_of and info.get("job") == self.job_of[rid]:
                self._finish(rid, RESULT_CODES.get(float(info["result"]), "stuck"))
        for rid, pair in list(self.assigned.items()):  # cleared by someone else: free the robot
            if not self.frontiers.is_open(pair):
                self.assigned.pop(rid)
                self.job_of.pop(rid, None)
                self.kind_of.pop(rid, None)

    # ------------------------------------------------------------------ assignment
    def _navigation(self, tick: int) -> tuple[Any, NavigationIndex]:
        """The navigation graph, rebuilt when the complex grew, at most every ``replan_every`` ticks.

        A slightly stale graph only delays the use of the newest observations; a robot whose
        current observation is not in it starts from the nodes sharing most landmarks.
        """
        stale = self._graph_version != self.version and tick - self._graph_tick >= self.replan_every
        if self._graph is None or stale:
            self._graph = self.lc.navigation_graph(n_l=2)
            self._index = NavigationIndex(self._graph)
            self._graph_version = self.version
            self._graph_tick = tick
        assert self._index is not None
        return self._graph, self._index

    def _new_job(self, rid: int, kind: str) -> float:
        self._job += 1
        self.job_of[rid] = float(self._job)
        self.kind_of[rid] = kind
        return float(self._job)

    def _waypoints(self, path: list[frozenset]) -> tuple[tuple[tuple[int, float], ...], ...]:
        """BLT bearing sets of a node sequence (from the graph's node attribute when it has one)."""
        nodes = self._graph.nodes if self._graph is not None else {}
        blt = None
        wps = []
        for node in path[-1024:]:
            b = nodes[node].get("bearings") if node in nodes else None
            if b is None:
                blt = self.lc.blt if blt is None else blt
                b = blt.get(node)
            if b:
                wps.append(tuple((int(k), float((v + math.pi) % (2 * math.pi) - math.pi)) for k, v in sorted(b.items())))
        return tuple(wps)

    def _has_untaken(self) -> bool:
        """Some unexplored frontier has fewer robots than it may get (1, or ``share`` when doubling up)."""
        n: dict[tuple[int, int], int] = {}
        for pair in self.assigned.values():
            n[pair] = n.get(pair, 0) + 1
        cap = max(1, self.share)
        return any(n.get(f, 0) < cap for f in self.frontiers.unexplored())

    def _assign(self, tick: int, free: list[int]) -> list[Task]:
        tasks: list[Task] = []
        taken = set(self.assigned.values())
        all_open = self.frontiers.unexplored()
        open_f = [f for f in all_open if f not in taken]
        seeing = [r for r in free if self.current.get(r)]
        costmaps = {}
        chosen: list[tuple[int, tuple[int, int], float]] = []
        if all_open and seeing:
            graph, index = self._navigation(tick)
            for r in seeing:
                costmaps[r] = frontier_costs(graph, index, self.current[r], all_open)
        if open_f and seeing:
            sharing = {f: self.frontiers.sharing(f) for f in open_f}
            reach = None
            if self.near == "star":  # ``index`` is the navigation graph's, built above
                reach = {f: frontier_reach(f, index) for f in set(open_f) | set(self.assigned.values())}
            chosen = greedy_assignment(
                seeing, open_f, {r: cm.costs for r, cm in costmaps.items()}, sharing, self.assigned, self.beta, reach
            )
        left = [r for r in seeing if r not in {c[0] for c in chosen}]
        if self.share > 1 and left and all_open:
            chosen += self._double_up(left, all_open, costmaps, chosen)
        for rid, pair, _cu in chosen:
            path = costmaps[rid].path(pair)
            job = self._new_job(rid, "explore")
            self.assigned[rid] = pair
            params = {
                "job": job, "world_frame": 1.0, "time_limit": self.time_limit,
                "follow_time": self.follow_time + 4.0 * len(path),
            }
            tasks.append(Task(rid, 1, "explore", waypoints=self._waypoints(path), ids=pair, params=params))
        for rid in free:  # nothing to do: walk (or wait, when it sees landmarks and idle = "hold")
            if rid not in self.job_of:
                job = self._new_job(rid, "walk")
                speed = 0.0 if self.idle_hold and self.current.get(rid) else 1.0
                tasks.append(Task(rid, 1, "walk", params={"job": job, "duration": self.walk_time, "speed": speed}))
        return tasks

    def _double_up(
        self, robots: list[int], frontiers: list[tuple[int, int]], costmaps: Mapping[int, Any],
        chosen: list[tuple[int, tuple[int, int], float]],
    ) -> list[tuple[int, tuple[int, int], float]]:
        """Robots the greedy pass left without a frontier join taken ones (at most ``share`` each).

        Eq. 5.2 already lets several robots work near one frontier (its utility drops with
        every robot assigned); when there are fewer frontiers than robots, an idle robot is
        better spent racing to the cheapest frontier than walking: whichever robot identifies
        it first frees the others. Greedy on the lowest cost C, robots in ID order on ties.
        """
        n: dict[tuple[int, int], int] = {}
        for pair in list(self.assigned.values()) + [c[1] for c in chosen]:
            n[pair] = n.get(pair, 0) + 1
        cand = sorted(
            (c, r, f) for r in robots for f, c in costmaps[r].costs.items() if f in set(frontiers)
        )
        out: list[tuple[int, tuple[int, int], float]] = []
        done: set[int] = set()
        for c, r, f in cand:
            if r in done or n.get(f, 0) >= self.share:
                continue
            out.append((r, f, -self.beta * c))
            done.add(r)
            n[f] = n.get(f, 0) + 1
        return out

    # ------------------------------------------------------------------ step
    def step(self, tick: int, time: float, obs: Mapping[int, Observation]) -> MissionOutput:
        out = MissionOutput()
        self.ingest(obs)
        self._collect_results(obs)
        out.release = self.releases(tick)
        have_pairs = bool(self.frontiers.status)
        if have_pairs and len(self.frontiers) == 0 and not any(k == "explore" for k in self.kind_of.values()):
            potentials = [p for p, s in self.frontiers.status.items() if s.value == "potential"]
            if self.retry_rounds > 0 and potentials:
                self.retry_rounds -= 1
                for p in potentials:
                    self.frontiers.reopen(p)
            else:
                self.done_tick = tick
                out.done = True
                out.progress = 1.0
                out.publish["landmark_complex"] = self.published(tick, final=True)
                return out
        # a walking robot is free too, every replan_every ticks, while frontiers wait for a robot
        waiting = self.replan_every > 0 and tick % self.replan_every == 0 and self._has_untaken()
        free = [
            r for r in sorted(obs)
            if obs[r].status not in ("depot", "failed") and r in self.status and obs[r].info.get("result") != 6.0
            and (r not in self.job_of or (waiting and self.kind_of.get(r) == "walk"))
        ]
        if free:
            out.tasks = self._assign(tick, free)
        if self.publish_every > 0 and tick % self.publish_every == 0:
            out.publish["landmark_complex"] = self.published(tick)
        total = len(self.frontiers.status)
        out.progress = (total - len(self.frontiers)) / total if total else 0.0
        return out

    def summary(self) -> dict[str, Any]:
        return {
            "done_tick": self.done_tick,
            "landmarks_seen": len({lid for s in free_simplices(self.lc) for lid in s}),
            "free_simplices": len(free_simplices(self.lc)),
            "frontiers": self.frontiers.counts(),
            "task_results": dict(self.results),
            "reports": self.n_reports,
        }
