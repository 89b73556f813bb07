"""Bringing free robots Λ to the frontier 𝒦 (dissertation §4.2.2, Algorithm 6 line 2), one
trip or several at once.

A trip takes a free robot ``t`` along its shortest path through the swarm's 1-skeleton to a
frontier robot ``v`` (``follow`` task along the chain, when ``t`` is not already next to
``v``), then to the apex of Algorithm 4 on one of ``v``'s frontier sides (``goto``), and a
scale correction. The dissertation moves one robot at a time. With ``trips`` = k > 1 the
mission starts up to k trips together, which is what a large floor needs: on mapping-office
a trip took about 136 s of simulated time, and some 190 of them are left after the first
cycle. The extra trips are chosen so that they cannot disturb each other:

- no trip's robot stands on another trip's path (a robot that travels is no reference for a
  robot that follows the chain through it), and each later path avoids the robots already
  sent;
- their frontier robots are more than ``trip_gap`` links apart (2: the two new triangles do
  not share a robot, and neither apex lands beside the other side's robots);
- each later robot may leave the swarm with the earlier ones gone (:meth:`_may_leave` on the
  1-skeleton without them); one that may not is skipped, never held for a loop (only the
  first trip's selection holds robots, as with one trip at a time).

With ``trips`` = 1 (the default) the run is the one-at-a-time run of before.
"""

from __future__ import annotations

import logging
from collections import Counter
from typing import Any, Mapping

import networkx as nx

from coordinator.coverage.fence import HalfEdge
from coordinator.coverage.placement import apex_placement
from coordinator.coverage.planner import oriented
from coordinator.mapping.retract import map_needs
from swarm_agents.controllers.frame_alignment import heading_offset, rotate_bearing

__all__ = ["TripsMixin", "spread_targets"]

logger = logging.getLogger(__name__)


def spread_targets(graph: nx.Graph, targets: set[int], taken: list[int], gap: int) -> set[int]:
    """The frontier robots of ``targets`` more than ``gap`` links from every robot of ``taken``.

    >>> G = nx.path_graph(8)
    >>> sorted(spread_targets(G, set(range(8)), [0], 2))
    [3, 4, 5, 6, 7]
    >>> sorted(spread_targets(G, {1, 2, 6}, [0, 7], 2))
    []
    """
    near: set[int] = set()
    for v in taken:
        if v in graph:
            near |= set(nx.single_source_shortest_path_length(graph, v, cutoff=gap))
    return set(targets) - near


class TripsMixin:
    """The trips of the mapping mission's later cycles (see the module docstring)."""

    trips: list[dict[str, Any]]
    trip_batches: Counter[int]  # trips started together -> how often
    target_fail: Counter[int]  # frontier robot -> failed trips toward it in this cycle

    def _more_trips(self: Any, whole: Mapping[int, set[int]], usable: set[int], targets: set[int],
                    obstacle_edges: set[frozenset[int]], first: list[int]) -> list[list[int]]:
        """``first`` and up to ``trips`` − 1 further paths (free robot first, frontier robot
        last) that can run at the same time."""
        paths = [first]
        gone = {first[0]}
        on_path = set(first)
        usable = set(usable) - on_path
        graph = self._graph(whole)
        misses = 0
        while len(paths) < self.parallel and misses < 3 and usable:
            rest = {a: nb - gone for a, nb in whole.items() if a not in gone}
            apart = spread_targets(graph, targets, [p[-1] for p in paths], self.trip_gap)
            path = self._farthest_path(rest, usable, apart, obstacle_edges)
            if path is None:
                break
            t = path[0]
            usable.discard(t)
            if not self._may_leave(t, rest) and (
                    self.hold_rule != "map" or map_needs(self._graph(rest), self._map_robots(), t)):
                misses += 1  # it holds a loop with the others gone: it waits for a later pass
                continue
            paths.append(path)
            gone.add(t)
            on_path |= set(path)
            usable -= on_path
        if len(paths) > 1:
            logger.info("cycle %d: %d trips at once: %s", self.stage, len(paths),
                        [(p[0], p[-1]) for p in paths])
        return paths

    def _start_trips(self: Any, tick: int, out: Any, paths: list[list[int]], sides: list[HalfEdge],
                     bearings: Mapping[int, Mapping[int, float]], adj: Mapping[int, set[int]]) -> None:
        """Send each path's robot along its chain (``follow``), or straight to its visit."""
        self.trips = []
        self.trip_batches[len(paths)] += 1
        travelling = False
        for path in paths:
            t, v = path[0], path[-1]
            side = min((h for h in sides if v in (h.i, h.j)),
                       key=lambda h: (abs(oriented(h, v)[1]) + abs(oriented(h, v)[2]), h.key))
            w = oriented(side, v)[0]
            self.trips.append({"robot": t, "v": v, "w": w, "side": side, "direct": len(path) <= 2})
            self.unholdable.discard(t)  # it leaves for a new place
            if self.forget_marks:
                # the blocked sides it made with its old neighbours belong to its old place;
                # keyed by robot IDs they would wall off its new one (structured seed 1 with
                # 90 robots: a side blocked in cycle 1 in the bottom-right corner closed the
                # west corridor in cycle 2, where the same two robots stood side by side)
                self.marks = {k for k in self.marks if t not in k[:2]}
            self.yielding.discard(t)  # its trip's task replaces the hold
            if len(path) > 2:
                chain = tuple(((r, 0.0),) for r in path[1:])
                out.tasks.append(self._task(t, "follow", waypoints=chain, ids=(v, w), min_refs=float(self.min_refs)))
                self.follows += 1
                travelling = True
        if travelling:
            self._goto_phase("travelling")
            return
        self._visit(tick, out, bearings, adj)

    def _visit(self: Any, tick: int, out: Any, bearings: Mapping[int, Mapping[int, float]],
               adj: Mapping[int, set[int]]) -> None:
        """Send each trip's robot to the new location of its frontier side."""
        going = []
        for trip in self.trips:
            t, v, w, side = trip["robot"], trip["v"], trip["w"], trip["side"]
            _, tv, tw = oriented(side, v)
            extra = (set(adj.get(v, ())) | set(adj.get(w, ()))) - {t, v, w}
            try:
                pl = apex_placement(v, w, tv, tw, bearings, extra=extra)
            except ValueError as exc:
                logger.info("side %s has no placement (%s): marked", side.key, exc)
                self.marks.add(side.key)
                continue
            off = heading_offset(bearings[t][v], bearings[v][t])  # φ_v − φ_t
            desired = {r: rotate_bearing(b, off) for r, b in pl.desired.items()}
            desired[v] = rotate_bearing(pl.desired_old, off)
            out.tasks.append(self._task(t, "goto", waypoints=(tuple(sorted(desired.items())),)))
            going.append(trip)
        if not going:  # the trips stay: the next settle tries again with fresh bearings
            self._goto_phase("settle")
            return
        self.trips = going
        self._goto_phase("visiting")

    def _phase_travelling(self: Any, tick: int, out: Any) -> None:
        if self._busy():
            return
        arrived = []
        failed = set()
        for trip in self.trips:
            t = trip["robot"]
            o = self.obs.get(t)
            if not trip["direct"] and (o is None or o.status != "arrived"):
                self.failures[t] += 1
                self.target_fail[trip["v"]] += 1
                logger.info("trip of robot %d toward %d failed (%d)", t, trip["v"], self.failures[t])
                failed.add(t)
                continue
            arrived.append(trip)
        self.trips = arrived
        if self.yield_free and failed:
            self._let_yield(out, failed)
        self._goto_phase("settle")

    def _phase_settle(self: Any, tick: int, out: Any) -> None:
        if (self.repair_links and self.stage > 1 and not self.trips and not self._busy()
                and tick - self.phase_tick >= self.settle_ticks and self._repair_links(out)):
            self._goto_phase("repairing")
            return
        if self.trips and self.stage > 1 and not self._busy() and tick - self.phase_tick >= self.settle_ticks:
            bearings = self._bearings()
            # the placement needs v's bearing to its partner w too (mapping-quick seed 1:
            # v lost sight of w while t travelled, and the placement raised KeyError)
            self.trips = [trip for trip in self.trips
                          if trip["v"] in bearings.get(trip["robot"], {}) and trip["robot"] in bearings.get(trip["v"], {})
                          and trip["w"] in bearings.get(trip["v"], {})]
            if self.trips:
                _, adj = self._complex(bearings)
                self._visit(tick, out, bearings, adj)
                return
        super()._phase_settle(tick, out)

    def _phase_visiting(self: Any, tick: int, out: Any) -> None:
        if self._busy():
            return
        trips, self.trips = self.trips, []
        for trip in trips:
            t, v, w, side = trip["robot"], trip["v"], trip["w"], trip["side"]
            o = self.obs.get(t)
            if o is not None and o.status == "stuck" and o.info.get("blocked", 0.0) > 0.0:
                self.marks.add(side.key)
                if self.blocked_fails:  # the side goes to 𝒪 either way; the robot is unhurt
                    self.failures[t] += 1
                continue
            assert self.stage_set is not None
            self.stage_set.add(t)
            self.free.discard(t)
            self.deployments += 1
            if self.do_scale:
                out.tasks.append(self._task(t, "scale", ids=(v, w)))
        self._goto_phase("settle")
