"""Moving the finished map onto the medial axis (extends dissertation §4.2; after Algorithm 6).

Algorithm 6 keeps whatever each cycle's wavefront made the GVG of that cycle's robots, and
with a finite swarm the later cycles are thin bands: the finished map has the right loops,
but some of them run along walls (mapping-simple seed 1: 18 of 82 kept robots beyond r_v of
the true medial axis, up to 1.97 r_v, on chains 0.5–0.9 m from the outer walls and along
the bottom obstacle). The coordinator can see which ones, from bearings alone
(:mod:`coordinator.mapping.axis_estimate`), so when Algorithm 6 stops the mission shifts
those chains toward the estimated axis, one robot at a time:

1. a kept robot ``v`` is *far* when the estimate puts it more than ``axis_tol`` links from
   the axis;
2. for each far robot, of the two sides of each of its map links ``{v, w}``, the one whose
   Algorithm 4 apex (deployment angles on the map's own links, :func:`deployment_angle`)
   lies in the covered floor, away from every robot and at least ``min_gain`` links nearer
   the axis than ``v`` (:func:`shift_sides`), an apex that joins two pieces of ``v``'s
   link first (the next apex along a chain, not one on the last apex's own side);
3. a free robot travels there (the trip of the later cycles: ``follow`` along the chain,
   ``goto`` the apex, scale correction) and joins the map if that keeps the map's β0 and
   β1 in the coordinator's complex, or if one map robot near it can go and restore them
   (a shortcut across a corner of the map, :func:`adopt`); otherwise it stays free;
4. far robots leave the map, farthest first, whenever leaving is an elementary collapse of
   the map's complex (one map neighbour, or a connected link without a cycle that does not
   bound: the Fig 4.6 test), so β0 and β1 stay; they are free robots for the next trips.

Which trip goes: a free robot already standing at an apex first; then the nearest free robot
to the sides within two links of the last trip's side, so that a chain is shifted from one
end to the other and each far robot dropped on the way makes the next trip. A side is tried
once per pair of places of its ends (robot IDs come back at new places), a far robot gets
two trips per place of its own, robots given up in the cycles get one more try, and when no
side is left every side may be tried again while the last pass placed a robot (three passes
at most).

A wall chain ``v_1 … v_k`` thus gets a parallel chain of apexes one triangle height
(≈ 0.7 links) toward the axis, and once two neighbouring apexes stand, the wall robot
between them is a collapse and goes. When no trip can go and ``axis_slide`` > 0, the far
map robots slide toward the axis themselves, keeping their map links
(:mod:`coordinator.mapping.slide`), and the trips go on from the new places. It ends
when no robot is far, no side is left, no free robot can go and nothing slides, or after
``axis_shift`` trips, with the finished map's clean-up (loops
round free floor, dead ends) once more: a robot bumped by a trip can open a triangle.
When the map's β in the coordinator's complex is no longer that of the phase's start, a map
robot that lost one of the map's links first homes back onto its bearings of the phase's
start (:mod:`coordinator.mapping.repair`, whatever ``repair_links`` says), and a link
lost with neither robot moved (a link left a hair inside r_v) is mended by a nudge of one
of its robots toward the other (at most ``nudge_max``, 0.08 m; open-rect seed 2).
Not in the dissertation (its map is what the cycles leave); the coordinator still never
sees a position. On mapping-simple seed 1 it ends with every kept robot within r_v of the
true axis (0.87 r_v at most, 47 trips, 88 robots kept, β1 = 3 round the three holes). It needs free robots that can reach the map:
seeds that end Algorithm 6 with few of them, or with them cut off in a corner, shift little.
"""

from __future__ import annotations

import itertools
import logging
import math
from collections import Counter
from typing import Any, Mapping

import networkx as nx
import numpy as np

from coordinator.coverage.deployment_angle import deployment_angle
from coordinator.coverage.fence import HalfEdge, side_key
from coordinator.coverage.placement import apex_offset
from coordinator.mapping.axis_estimate import AxisEstimate, estimate_axis
from coordinator.mapping.free_loops import betti, graph_triangles
from coordinator.mapping.redundant import is_redundant
from coordinator.mapping.slide import slide_bearings, slide_targets

__all__ = ["shift_sides", "collapse_far", "adopt", "AxisTightenMixin"]

logger = logging.getLogger(__name__)


def shift_sides(map_graph: nx.Graph, xy: Mapping[int, tuple[float, float]], axis: AxisEstimate,
                far: Mapping[int, float], bearings: Mapping[int, Mapping[int, float]],
                occupied: np.ndarray, beta: float = 0.0, tried: set[tuple[int, int, int]] = frozenset(),
                min_gain: float = 0.3, clearance: float = 0.5, prefer_join: bool = True,
                reach: float = 1.1) -> list[tuple[float, HalfEdge, np.ndarray]]:
    """Best side per far robot to place a robot at, with its gain in links and its apex
    (layout frame), best first.

    Parameters
    ----------
    map_graph : networkx.Graph
        The map's complex (kept robots; links = mutual bearings).
    xy : Mapping[int, tuple[float, float]]
        Layout position of each robot's current place (robots without one are skipped).
    axis : AxisEstimate
        The estimated medial axis.
    far : Mapping[int, float]
        Far robots → their estimated distance to the axis (links).
    bearings : Mapping[int, Mapping[int, float]]
        θ^a_b (rad, a's frame), for Algorithm 4's angles on the map's links.
    occupied : numpy.ndarray
        (N, 2) layout positions of every robot: an apex nearer than ``clearance`` links to
        one of them is no place for a new robot.
    tried : set
        Side keys not to offer again.
    prefer_join : bool
        Of a far robot's sides, prefer one whose apex lies within ``reach`` links (layout)
        of robots in two pieces of the robot's link (its map neighbours and their links),
        then the largest gain: the apex then brings the robot nearer to leaving by a
        collapse (mapping-simple seed 2: the second apex of a chain robot went on the first
        apex's own side, and the robot could not go). False: the largest gain only.

    Examples
    --------
    Two robots on the bottom wall of a 3-link-wide corridor: the side toward its middle.

    >>> pts = {(i, j): (1.0 * i, 1.0 * j) for i in range(21) for j in range(4)}
    >>> edges = [((i, j), (i + 1, j)) for i in range(20) for j in range(4)]
    >>> tris = [((i, j), (i + 1, j), (i, j + 1)) for i in range(20) for j in range(3)]
    >>> tris += [((i + 1, j), (i + 1, j + 1), (i, j + 1)) for i in range(20) for j in range(3)]
    >>> ax = estimate_axis(pts, edges, tris, grow=0.0)
    >>> g = nx.Graph([(1, 2)])
    >>> xy = {1: (10.0, 0.1), 2: (11.0, 0.1)}
    >>> b = {1: {2: 0.4}, 2: {1: 0.4 + math.pi}}
    >>> [(round(gain, 1), h.i, h.j, h.sigma, apex.round(2).tolist())
    ...  for gain, h, apex in shift_sides(g, xy, ax, {1: 1.4}, b, np.array(list(xy.values())))]
    [(0.9, 1, 2, 1, [10.5, 0.97])]
    """
    adj = {v: set(map_graph.neighbors(v)) for v in map_graph}
    best: dict[int, tuple[float, HalfEdge, np.ndarray]] = {}
    for v, dv in far.items():
        if v not in map_graph or v not in xy:
            continue
        pv = np.asarray(xy[v], dtype=float)
        lk = [u for u in map_graph.neighbors(v) if u in xy]
        pieces = [set(c) for c in nx.connected_components(map_graph.subgraph(lk))]
        for w in sorted(map_graph.neighbors(v)):
            if w not in xy or w not in bearings.get(v, {}) or v not in bearings.get(w, {}):
                continue
            pw = np.asarray(xy[w], dtype=float)
            base, length = math.atan2(pw[1] - pv[1], pw[0] - pv[0]), float(np.hypot(*(pw - pv)))
            for sigma in (1, -1):
                if side_key(v, w, sigma) in tried:
                    continue
                d = deployment_angle(v, w, sigma, adj, bearings, beta)
                if d.theta_i_new is None or d.theta_j_new is None:
                    continue
                try:
                    dx, dy = apex_offset(base, length, d.theta_i_new, d.theta_j_new)
                except ValueError:
                    continue
                apex = pv + (dx, dy)
                if not axis.covered(apex)[0]:
                    continue
                if len(occupied) and float(np.min(np.hypot(*(occupied - apex).T))) < clearance * axis.link:
                    continue
                gain = dv - float(axis.distance(apex)[0])
                if gain < min_gain:
                    continue
                # which pieces of v's link the new robot would touch: one that joins
                # two of them brings v nearer to a collapse (a chain v1-v2-v3 with an
                # apex on v1v2 wants the next on v2v3, not on the apex's own side)
                near = {u for u in lk if float(np.hypot(*(np.asarray(xy[u], dtype=float) - apex))) <= reach * axis.link}
                joins = sum(1 for c in pieces if c & (near | {w}))
                score = (min(joins, 2) if prefer_join else 0, gain)
                if v not in best or score > best[v][0]:
                    best[v] = (score, HalfEdge(v, w, sigma, d, "frontier", "axis"), apex)
    return sorted(((sc[1], h, a) for sc, h, a in best.values()), key=lambda t: (-t[0], t[1].key))


def collapse_far(graph: nx.Graph, members: set[int], far: Mapping[int, float]) -> set[int]:
    """The robots of ``far`` (robot → distance to the axis) that leave ``members``,
    farthest first, each while leaving is an elementary collapse of the clique complex
    (one neighbour left, or the Fig 4.6 test).

    >>> G = nx.Graph([(0, 1), (1, 2), (0, 3), (3, 2), (1, 3)])
    >>> sorted(collapse_far(G, {0, 1, 2, 3}, {1: 1.5, 0: 0.9})), sorted(collapse_far(nx.cycle_graph(4), set(range(4)), {1: 2.0}))
    ([0, 1], [])
    """
    current = set(members) & set(graph)

    def has_triangle(a: int, b: int, c: int) -> bool:
        return graph.has_edge(a, b) and graph.has_edge(b, c) and graph.has_edge(a, c)

    gone: set[int] = set()
    for v in sorted(far, key=lambda r: (-far[r], r)):
        if v not in current:
            continue
        n = sum(1 for u in graph.neighbors(v) if u in current and u != v)
        if n == 1 or (n >= 2 and is_redundant(v, current, graph, has_triangle)):
            current.discard(v)
            gone.add(v)
    return gone


def adopt(graph: nx.Graph, members: set[int], t: int, protected: set[int] = frozenset(),
          dist: Mapping[int, float] | None = None, hops: int = 5) -> tuple[bool, set[int]]:
    """Whether a robot ``t`` placed beside the map ``members`` joins it, and which map robot
    goes with it.

    ``t`` joins when the map with it has the same β0, β1 (clique complex of ``graph``).
    Otherwise it closed a new loop: a shortcut across a corner of the map, say, with the
    old way round through robots that stay. Then a map robot on the short way (at most
    ``hops`` links) between two of ``t``'s map neighbours (not ``protected``; farthest from
    the axis first, by ``dist``) whose leaving restores β0, β1 goes, and ``t`` joins; if
    none does, ``t`` stays free.

    >>> ring = nx.cycle_graph(6)                     # a hexagon round a hole
    >>> ring.add_edges_from([(6, 0), (6, 2)])  # t = 6 cuts across robot 1's corner
    >>> adopt(ring, set(range(6)), 6)
    (True, {1})
    >>> adopt(ring, set(range(6)), 6, protected={1})
    (False, set())
    """
    before = betti(graph.subgraph(members))
    after = betti(graph.subgraph(members | {t}))
    if after == before:
        return True, set()
    # the robots the new loop goes round: inside the short way between two of t's map
    # neighbours (a robot on the far side of an old loop would restore β too, but leave
    # the new, wrong loop)
    sub = graph.subgraph(members)
    nbrs = sorted(u for u in graph.neighbors(t) if u in members)
    inner: set[int] = set()
    for a, b in itertools.combinations(nbrs, 2):
        if sub.has_edge(a, b):
            continue
        try:
            path = nx.shortest_path(sub, a, b)
        except nx.NetworkXNoPath:
            continue
        if len(path) - 1 <= hops:
            inner |= set(path[1:-1])
    order = dist or {}
    for c in sorted(inner - set(protected), key=lambda r: (-order.get(r, 0.0), r)):
        if betti(graph.subgraph((members | {t}) - {c})) == before:
            return True, {c}
    return False, set()


class AxisTightenMixin:
    """The mapping mission's last phase (see the module docstring)."""

    def _start_tighten(self: Any) -> bool:
        """Begin the phase after Algorithm 6's last close; False when it is off."""
        if self.axis_shift <= 0:
            return False
        self.tightening = True
        self.stage_set = set(self.kept)
        # robots given up in the cycles (wedged at a wall or a door) get one more trip
        for r in self.free:
            self.failures[r] = min(self.failures[r], self.max_failures - 1)
        self.back_sides, self.back_arcs = set(), {}
        # the map's links as the phase begins: when a trip bumps a map robot off one of
        # them and the map's β changes, it homes back (:mod:`coordinator.mapping.repair`)
        self._record_homes(self._bearings())
        self._goto_phase("settle")
        logger.info("Algorithm 6 done: moving the map onto the estimated medial axis (up to %d trips)", self.axis_shift)
        return True

    def _axis(self: Any) -> tuple[AxisEstimate, dict]:
        key = self.places.size()
        if self._axis_key != key:
            history, lay = self._layout()
            ev = self._evidence() if self.axis_walls > 0 else None
            walls = ev[1] if ev is not None else None
            self._axis_cache = (estimate_axis(lay, history.edges(), graph_triangles(history), walls=walls,
                                              wall_radius=self.axis_walls, cut_hops=self.axis_cut), lay)
            self._axis_key = key
        return self._axis_cache

    def _axis_xy(self: Any, robots: set[int], lay: Mapping) -> dict[int, tuple[float, float]]:
        return {r: lay[(r, self.place.get(r, 0))] for r in robots if (r, self.place.get(r, 0)) in lay}

    def _adopt_placed(self: Any, graph: nx.Graph, dist: Mapping[int, float]) -> None:
        """Robots placed by the last trips join the map (:func:`adopt`)."""
        for t in sorted(self.axis_pending):
            if t in self.free or t not in self.stage_set:
                continue  # the trip failed: still free
            ok, swap = adopt(graph, set(self.kept), t, self._final_keep(), dist)
            if ok:
                self.kept[t] = (self.stage, "axis")
                self.axis_placed += 1
                self._drop_from_map(swap, f"axis: robot {t} cut a corner of the map, and this robot goes", "axis")
                self.stage_set -= swap
            else:
                logger.info("axis: robot %d would change the map's β: stays free", t)
                self.stage_set.discard(t)
                self.free.add(t)
        self.axis_pending = set()

    def _plan_tighten(self: Any, tick: int, out: Any) -> None:
        bearings = self._bearings()
        _, whole = self._whole(bearings)
        graph = self._graph(whole)
        axis, lay = self._axis()
        xy = self._axis_xy(set(whole), lay)
        known = [r for r in sorted(set(self.kept) | self.axis_pending) if r in xy]
        dist = {r: float(d) for r, d in zip(known, axis.distance([xy[r] for r in known]) if known else [])}
        self._adopt_placed(graph, dist)
        if self.axis_sliding and self._settle_slides(bearings, out):
            self._goto_phase("settle")
            return
        self._record_homes(bearings)  # the new robots' links, as first seen
        beta = betti(graph.subgraph(set(self.kept)))
        if self.axis_beta is None:
            self.axis_beta = beta
        elif beta != self.axis_beta_now:
            # no step of the phase changes β; robots bumped by the trips can (the clean-up
            # at the end opens a loop round floor)
            if beta != self.axis_beta:
                logger.warning("axis: the map's β is %s, was %s at the start of the phase", beta, self.axis_beta)
            else:
                logger.info("axis: the map's β is back to %s", beta)
        self.axis_beta_now = beta
        if beta == self.axis_beta:
            self.axis_good_links = {frozenset(e) for e in graph.subgraph(set(self.kept)).edges()}
        elif self._repair_links(out, nudge=True, links=self.axis_good_links):
            # a map robot that lost one of the map's links homes back onto them first
            # (open-rect seed 2 split in two: β0 = 2)
            self._goto_phase("repairing")
            return
        far = {r: d for r, d in dist.items() if r in self.kept and d > self.axis_tol}
        # far robots whose leaving is a collapse go, farthest first (once the chain beside
        # them stands); with ``axis_thin`` < ``axis_tol`` the robots beyond ``axis_thin``
        # links too. Not every map robot whose leaving is a collapse: that thinned the map
        # to single links, and mapping-simple seed 1 lost a loop in truth (β1 2 of 3)
        keep = self._final_keep()
        thin = {r: d for r, d in dist.items() if r in self.kept and d > min(self.axis_thin, self.axis_tol)
                and (r in far or r not in keep)}
        gone = collapse_far(graph, set(self.kept), thin)
        self._drop_from_map(gone, "axis: far robots dropped from the map", "axis")
        self.stage_set -= gone
        far = {r: d for r, d in far.items() if r not in gone}
        usable = {r for r in self.free if r in self.deployed and self.failures[r] < self.max_failures}
        start, side, path, sides = self._pick_trip(graph, bearings, axis, xy, far, usable)
        if start is None and self._slide(graph, bearings, axis, xy, dist, out):
            self._goto_phase("settle")
            return
        if start is None:
            logger.info("axis: done after %d trips, %d placed; %d kept robots still far: %s (free robots that may "
                        "go: %s, sides to shift: %d)", self.axis_trips, self.axis_placed, len(far), sorted(far),
                        sorted(usable), sides)
            self._finish_tighten(whole, out)
            return
        assert side is not None
        self.axis_last = (side.i, side.j)
        self.axis_served[(side.i, self.place.get(side.i, 0))] += 1
        self.axis_tried.add((side.key, self.place.get(side.key[0], 0), self.place.get(side.key[1], 0)))
        self.axis_trips += 1
        self.axis_pending.add(start)
        _, adj = self._complex(bearings)
        logger.info("axis: robot %d to the side %s of far robot %d (%.2f links from the axis)", start, side.key,
                    side.i, far[side.i])
        self._start_trips(tick, out, [path], [side], bearings, adj)

    def _slide(self: Any, graph: nx.Graph, bearings: Mapping[int, Mapping[int, float]], axis: AxisEstimate,
               xy: Mapping[int, tuple[float, float]], dist: Mapping[int, float], out: Any) -> bool:
        """Map robots far off the axis step toward it (:mod:`coordinator.mapping.slide`);
        True when any went."""
        if self.axis_slide <= 0:
            return False
        skip = {r for r in self.kept if self.axis_slid[r] >= self.axis_slide}
        targets = slide_targets(graph, set(self.kept), xy, axis, dist, tol=self.slide_tol, step=self.slide_step,
                                skip=skip)
        for v, target in sorted(targets.items()):
            refs = [n for n in graph.neighbors(v) if n in self.kept]
            desired = slide_bearings(v, target, xy, bearings.get(v, {}), refs)
            if len(desired) < 2:
                continue
            self.axis_slide_refs[v] = tuple(sorted(desired))  # its map links as it goes
            out.tasks.append(self._task(v, "goto", waypoints=(tuple(sorted(desired.items())),)))
            self.axis_slid[v] += 1
            self.axis_slides += 1
            self.axis_sliding.add(v)
        if self.axis_sliding:
            logger.info("axis: %d map robots slide toward the axis: %s", len(self.axis_sliding), sorted(self.axis_sliding))
        return bool(self.axis_sliding)

    def _settle_slides(self: Any, bearings: Mapping[int, Mapping[int, float]], out: Any) -> bool:
        """After a round of slides: a robot that kept every map link has a new home; one
        that lost one goes back onto its recorded bearings and slides no more. True when
        any goes back."""
        members = set(self.kept)
        back = False
        for v in sorted(self.axis_sliding & members):
            home = self.link_homes.get(v, {})
            seen = bearings.get(v, {})
            lost = sorted(n for n in self.axis_slide_refs.get(v, ()) if n in members and n not in seen
                          and v not in bearings.get(n, {}))
            if not lost:
                self._rehome({v}, bearings)
                continue
            self.axis_slid[v] = max(self.axis_slid[v], self.axis_slide)
            self.axis_unslid += 1
            desired = {k: b for k, b in home.items() if k in seen}
            logger.info("axis: robot %d lost map robots %s sliding: back", v, lost)
            if len(desired) >= 2:
                out.tasks.append(self._task(v, "goto", waypoints=(tuple(sorted(desired.items())),)))
                back = True
        self.axis_sliding = set()
        return back

    def _rehome(self: Any, robots: set[int], bearings: Mapping[int, Mapping[int, float]]) -> None:
        """Forget the recorded links of ``robots`` and record them anew where they stand."""
        self._forget_homes(robots)
        self._record_homes(bearings)

    def _pick_trip(self: Any, graph: nx.Graph, bearings: Mapping[int, Mapping[int, float]], axis: AxisEstimate,
                   xy: Mapping[int, tuple[float, float]], far: Mapping[int, float],
                   usable: set[int]) -> tuple[int | None, HalfEdge | None, list[int], int]:
        """The next trip of the phase: (free robot, side, its path to the side's far robot,
        sides offered); the robot is None when no trip can go (see the module docstring)."""
        path: list[int] = []
        sides: list = []
        if far and usable and self.axis_trips < self.axis_shift:
            # a free robot that may go is no obstacle: it can be the one that goes there
            # (one whose placement the map refused stands at the apex it was sent to)
            stand = sorted(r for r in xy if r not in usable)
            occupied = np.array([xy[r] for r in stand], dtype=float).reshape(-1, 2)
            # a side is tried once per pair of places: robot IDs come back at new places
            tried = {k for k, pi, pj in self.axis_tried if (self.place.get(k[0], 0), self.place.get(k[1], 0)) == (pi, pj)}
            # and a far robot gets two trips per place of its own (its two sides along the
            # chain): robots sent round one that never goes are robots lost to the rest
            served = {v for v, n in self.axis_served.items() if n >= 2 and self.place.get(v[0], 0) == v[1]}
            ask = {r: d for r, d in far.items() if (r, self.place.get(r, 0)) not in served}
            sides = shift_sides(graph.subgraph(set(self.kept)), xy, axis, ask, bearings, occupied,
                                beta=self.beta, tried=tried)
            if not sides and self.axis_tried and self.axis_passes < 3 and self.axis_placed > self.axis_pass_start:
                # the map has changed since those sides were tried: once more from the start,
                # while the last pass placed a robot (three passes at most)
                self.axis_passes += 1
                self.axis_pass_start = self.axis_placed
                self.axis_tried, self.axis_served = set(), Counter()
                logger.info("axis: no side left to shift, %d far robots: pass %d, every side may be tried again",
                            len(far), self.axis_passes + 1)
                sides = shift_sides(graph.subgraph(set(self.kept)), xy, axis, far, bearings, occupied, beta=self.beta)
        start, side = None, None
        for _, h, apex in sides:  # a free robot already at an apex goes there
            there = [r for r in sorted(usable) if r in xy and float(np.hypot(*(np.asarray(xy[r]) - apex))) < 0.5 * axis.link]
            if there and nx.has_path(graph, there[0], h.i):
                start, side = there[0], h
                path = nx.shortest_path(graph, start, h.i)
                break
        if start is None and sides:
            occupied = np.array([xy[r] for r in sorted(xy) if r in usable], dtype=float).reshape(-1, 2)
            open_sides = [(g_, h) for g_, h, apex in sides
                          if not len(occupied) or float(np.min(np.hypot(*(occupied - apex).T))) >= 0.5 * axis.link]
            # the chain the last trip shifted goes on first: a far robot goes only when both
            # its sides have their apexes, and the robot it frees makes the next trip there
            last = [r for r in self.axis_last if r in graph]
            if last and open_sides:
                hops = nx.multi_source_dijkstra_path_length(graph.subgraph(set(self.kept)), set(last) & set(self.kept)) \
                    if set(last) & set(self.kept) else {}
                near = [(g_, h) for g_, h in open_sides if hops.get(h.i, 99) <= 2]
                open_sides = near or open_sides
            reach = nx.multi_source_dijkstra_path(graph, {h.i for _, h in open_sides}) if open_sides else {}
            start = min((r for r in usable if r in reach), key=lambda r: (len(reach[r]), r), default=None)
            if start is not None:
                path = list(reversed(reach[start]))
                side = next(h for _, h in open_sides if h.i == path[-1])
        return start, side, path, len(sides)

    def _finish_tighten(self: Any, whole: Mapping[int, set[int]], out: Any) -> None:
        """End of the phase: the finished map's clean-up once more, and the mission's end."""
        if self.free_loops:
            # a robot bumped by a trip can open a triangle, and the map hold a loop round
            # floor (mapping-simple seed 1: β1 4)
            self._final_free_loops(whole)
        self._prune_dead_ends(whole, set(), self._final_keep(), tips=False)
        self.tightening = False
        self.final = True
        self.done = True
        self._goto_phase("final")
        self.last_edges = sorted(sorted((a, b)) for a in whole for b in whole[a] if a < b)
        out.publish["apgvg"] = self._apgvg_blob()
