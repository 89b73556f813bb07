"""The mapping mission's use of the placement history (:mod:`coordinator.mapping.free_loops`):
recording every place a robot stood still at, deciding whether a free robot may leave,
and cleaning the finished map (loops round free space, dead ends).

A mixin of :class:`coordinator.mapping.mission.MappingMission`, kept apart so that the
mission module stays the state machine of Algorithm 6.
"""

from __future__ import annotations

import logging
import math
from typing import Any, Mapping

import networkx as nx
import numpy as np

from coordinator.mapping.covered_loops import CoveredFloor, pocket_loops
from coordinator.mapping.free_loops import (betti, heavy_loss, loop_parities, cluster_points, crossing_cochains, embed_places, enclosed_points, graph_triangles,
                                           in_triangles, obstacle_points, open_free_loops, void_points)
from coordinator.mapping.retract import prune_dead_ends

__all__ = ["PlaceHistoryMixin"]

logger = logging.getLogger(__name__)


class PlaceHistoryMixin:
    """Placement history, departures that keep the swarm's loops, final map clean-up.

    Expects the attributes the mapping mission sets up (``places``, ``place``, ``kept``,
    ``free``, ``held``, ``unholdable``, ``tips``, ``g_all``, the parameters ``free_loops``,
    ``keep_loops``, ``touch_depth``, ``fragile``, ``history_every``) and the coverage
    mission's bookkeeping.
    """

    # ------------------------------------------------------------------ history
    def _task(self, rid: int, kind: str, **kw: Any) -> Any:
        """Every task but ``hold`` moves the robot: it will stand at a new place."""
        if kind != "hold":
            self.place[rid] = self.place.get(rid, 0) + 1
        return super()._task(rid, kind, **kw)

    def _ingest(self, tick: int, obs: Mapping[int, Any]) -> None:
        """Record the robots standing still (no task running) every ``history_every`` ticks."""
        super()._ingest(tick, obs)
        if not self.free_loops or tick % self.history_every:
            return
        still = {r: self.place.get(r, 0) for r in self.deployed
                 if r not in self.waiting and r in obs and self.obs[r].tick == tick}
        self.places.observe(still, {r: self.obs[r].neighbours for r in still},
                            {r: self.touch.get(r, []) for r in still})

    def _may_leave(self, t: int, whole: Mapping[int, set[int]]) -> bool:
        """Whether robot ``t`` can leave without splitting the swarm or opening a loop of it
        round an obstacle (the touch points of :mod:`coordinator.mapping.free_loops`; without
        them, any loop: β1 may not drop).

        A loop that would then hang on a link that is long in the layout counts as opened;
        for a robot next to such a link, also when the loop hung on it before t left. (That
        for every robot stalled mapping-simple seed 1; for none, mapping-quick lost its loop
        in 7 of seeds 1–20 instead of 2.)
        """
        if not self.keep_loops:
            return True
        graph = self._graph(whole)
        if self._would_split(t, graph):
            logger.debug("robot %d may not leave: it would split the swarm", t)
            return False
        self._held = None
        if self.loop_evidence != "layout":
            sub, floor = self._on_floor(graph)
            where = (t, self.place.get(t, 0))
            rest = sub.subgraph(set(sub) - {where})
            if floor.loop_rank(rest) < floor.loop_rank(sub):
                logger.debug("robot %d may not leave: a loop round floor the swarm never covered would open", t)
                return False
            if self.loop_evidence == "history":
                return True
        ev = self._evidence()
        if ev is None:
            return betti(graph.subgraph(set(graph) - {t}))[1] >= betti(graph)[1]
        xy, points, _ = ev
        where = {r: (r, self.place.get(r, 0)) for r in graph if (r, self.place.get(r, 0)) in xy}
        sub = nx.relabel_nodes(graph.subgraph(where), where, copy=True)
        cochain = crossing_cochains(sub.edges(), xy, points)
        mask = ~in_triangles(sub, cochain)
        before = enclosed_points(sub, cochain, mask)
        # without t, and without the links that are long in the layout: a loop that hangs
        # on a link near r_v once t has gone breaks at the first nudge (mapping-quick seed
        # 10: a 0.96 m link went when the departing robot brushed past). A robot that does
        # not stand next to such a link of the loop is not held by a loop that hung on one
        # before it left (mapping-simple seed 1: one loop over a long link held every free
        # robot of cycle 3 in place, and half the room was never mapped)
        longest = max((math.dist(xy[a], xy[b]) for a, b in sub.edges()), default=0.0)
        fragile = [(a, b) for a, b in sub.edges() if math.dist(xy[a], xy[b]) > self.fragile * longest]
        if self.fragile_top and len(fragile) > self.fragile_top:
            # the layout pulls every link towards one length, so in a large swarm dozens pass
            # the ratio and every free robot stands next to one (mapping-simple seed 1: all
            # free robots held from cycle 4 on): only the longest few count
            fragile = sorted(fragile, key=lambda e: (-math.dist(xy[e[0]], xy[e[1]]), repr(e)))[:self.fragile_top]
        rest_sub = nx.Graph(sub.subgraph(set(sub) - {where.get(t)}))
        rest_sturdy = rest_sub.copy()
        rest_sturdy.remove_edges_from(fragile)
        lost_points = before & ~enclosed_points(rest_sturdy, cochain, mask)
        # a robot next to a long link of a loop is held whatever it holds itself: the nudge of
        # its leaving may break the link (``fragile_near`` 0: only the loops it holds count)
        near = ({where.get(t)} | (set(sub[where[t]]) if where.get(t) in sub else set())) if self.fragile_near else set()
        length = ({frozenset(e): math.dist(xy[e[0]], xy[e[1]]) for e in fragile}
                  if lost_points and self.weakest_link else None)
        if lost_points and not near & self._loop_long_links(sub, cochain, mask & lost_points, fragile, length):
            sturdy = nx.Graph(sub)
            sturdy.remove_edges_from(fragile)
            # ... and a loop the map itself already holds, even over a long link, does not
            # hold it either: the map's clean-up at the cycle's close keeps that loop and
            # drops the robots held for it, which were held again in the next cycle
            # (mapping-simple seed 1: ten free robots, cycle after cycle)
            members = {where[r] for r in self._map_robots() - {t} if r in where}
            mapped = enclosed_points(nx.Graph(sub.subgraph(members)), cochain, mask) if self.map_loops else 0
            lost_points = ((before & ~enclosed_points(rest_sub, cochain, mask))
                           | (enclosed_points(sturdy, cochain, mask) & lost_points & ~mapped))
        lost = lost_points.bit_count()
        if lost < self.hold_points and self.merge_rule and heavy_loss(
                loop_parities(sub, cochain, mask), loop_parities(rest_sub, cochain, mask), self.hold_points):
            # t stands between two obstacles: without it their loops merge into one
            logger.debug("robot %d may not leave: two loops round different obstacles would merge", t)
            self._held = None
            return False
        if lost >= self.hold_points:
            logger.debug("robot %d may not leave: %d of %d enclosed obstacle points would be lost",
                         t, lost, before.bit_count())
            self._held = (t, lost_points, where, sub, cochain)
        return lost < self.hold_points

    def _on_floor(self, graph: nx.Graph) -> tuple[nx.Graph, CoveredFloor]:
        """``graph`` (robots) relabelled to the robots' current places, and the covered
        floor of the history (:class:`~coordinator.mapping.covered_loops.CoveredFloor`),
        cached until the history grows."""
        where = {r: (r, self.place.get(r, 0)) for r in graph}
        return nx.relabel_nodes(graph, where, copy=True), self._floor()

    def _floor(self) -> CoveredFloor:
        """The history's covered floor, its pockets of up to ``pocket_links`` links filled,
        cached until the history grows."""
        key = self.places.size()
        if self._floor_key != key:
            history = self.places.graph()
            fills = pocket_loops(history, self.places.bearing, self.places.touch, self.pocket_links)
            self._floor_cache = CoveredFloor(history, fills)
            self._floor_key = key
        return self._floor_cache

    def _held_loop(self) -> set[int]:
        """The robots of the shortest loop through the robot :meth:`_may_leave` last held
        that goes round the points its leaving would lose (empty if none was held).

        Holding that robot alone does not keep the loop: the loop's other free robots are
        not on the map, so the clean-up at the cycle's close drops the held robot as a dead
        end, and in the next cycle it is held again (mapping-simple seed 1: the loop round
        the right-hand obstacle held four to six robots each cycle and never reached the
        map). Paths run through the map's robots where they can (a link into a free robot
        costs 3, into a map robot 1).
        """
        if self._held is None:
            return set()
        t, lost, where, sub, cochain = self._held
        home = where[t]
        on_map = {where[r] for r in self._map_robots() if r in where}
        rest = nx.Graph(sub.subgraph(set(sub) - {home}))
        for a, b in rest.edges():
            rest[a][b]["w"] = (1.0 if a in on_map else 3.0) + (1.0 if b in on_map else 3.0)
        best: tuple[float, list] | None = None
        nbrs = sorted(sub.neighbors(home))
        for i, a in enumerate(nbrs):
            if a not in rest:
                continue
            dist, paths = nx.single_source_dijkstra(rest, a, weight="w")
            for b in nbrs[i + 1:]:
                if b not in dist:
                    continue
                cycle = [home, *paths[b]]
                v = 0
                for x, y in zip(cycle, cycle[1:] + cycle[:1]):
                    v ^= cochain[frozenset((x, y))]
                if (v & lost).bit_count() >= self.hold_points and (best is None or dist[b] < best[0]):
                    best = (dist[b], cycle)
        return set() if best is None else {r for r, _ in best[1]}

    def _would_split(self, t: int, graph: nx.Graph) -> bool:
        """Whether robot ``t`` leaving cuts robots that matter (:meth:`_pieces`) off the rest
        of the swarm's 1-skeleton ``graph``."""
        return self._pieces(graph.subgraph(set(graph) - {t})) > self._pieces(graph)

    def _map_robots(self) -> set[int]:
        """The map's robots: those kept so far and the stage's frontier."""
        return set(self.kept) | set(self.stage_set or ())

    def _pieces(self, graph: nx.Graph) -> int:
        """Pieces of ``graph`` that hold a robot that matters: a map robot (kept or of the
        stage's frontier) or a free robot that can still be sent out. A robot given up
        after failed trips does not hold the robot it hangs on (mapping-simple seed 1: one
        such robot held its neighbour as a link in eight cycles running)."""
        matters = self._map_robots() | {
            r for r in self.free if self.failures[r] < self.max_failures}
        return sum(1 for piece in nx.connected_components(graph) if piece & matters)

    @staticmethod
    def _loop_long_links(sub: nx.Graph, cochain: Mapping[frozenset, int], points: int,
                         fragile: list[tuple[Any, Any]], length: Mapping[frozenset, float] | None = None) -> set[Any]:
        """Ends of the long links on the loops (of a cycle basis) that go round ``points``;
        with ``length`` (of each link, in the layout), of the longest one per loop only.

        A large loop has many links near r_v (mapping-simple seed 1, cycle 5: 21 robots at
        the ends of long links on the loop round one obstacle, and every free robot next to
        one of them was held, ten in all); its weakest link is the one a passing robot is
        likeliest to break.

        >>> from coordinator.mapping.free_loops import crossing_cochains
        >>> xy = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1), 4: (3, 0), 5: (5, 0)}
        >>> g = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 0), (1, 4), (4, 5)])
        >>> c = crossing_cochains(g.edges(), xy, np.array([[0.5, 0.5]]))
        >>> sorted(PlaceHistoryMixin._loop_long_links(g, c, 1, [(1, 2), (4, 5)]))
        [1, 2]
        >>> long = [(0, 1), (1, 2)]
        >>> sorted(PlaceHistoryMixin._loop_long_links(g, c, 1, long)), sorted(PlaceHistoryMixin._loop_long_links(
        ...     g, c, 1, long, {frozenset((0, 1)): 1.0, frozenset((1, 2)): 1.1}))
        ([0, 1, 2], [1, 2])
        """
        long = {frozenset(e) for e in fragile}
        ends: set[Any] = set()
        for cycle in nx.cycle_basis(sub):
            links = [frozenset(e) for e in zip(cycle, cycle[1:] + cycle[:1])]
            v = 0
            for e in links:
                v ^= cochain[e]
            if v & points:
                weak = [e for e in links if e in long]
                if length is not None and weak:
                    weak = [max(weak, key=lambda e: (length[e], sorted(map(repr, e))))]
                ends |= {x for e in weak for x in e}
        return ends

    def _layout(self) -> tuple[nx.Graph, dict]:
        """The history graph of places and their layout (:func:`embed_places`), cached
        until the history grows."""
        key = self.places.size()
        if self._layout_key != key:
            history = self.places.graph()
            self._layout_cache = (history, embed_places(self.places, history))
            self._layout_key = key
            self._triangle_cache = None
        return self._layout_cache

    def _covered_before(self, probes: Mapping[Any, tuple[float, float]], among: set | None = None) -> set[Any]:
        """The keys of the layout points in ``probes`` that lie inside a triangle of places
        that all saw each other: floor the swarm has covered at some time. With ``among``,
        only triangles whose three places are in it count (the places of earlier cycles).

        >>> import math
        >>> from coordinator.mapping.free_loops import PlacementHistory
        >>> class M(PlaceHistoryMixin):
        ...     def __init__(self):
        ...         self.places, self._layout_key = PlacementHistory(), None
        >>> m = M()
        >>> pos = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.5, 0.9)}
        >>> bear = lambda a, c: math.atan2(pos[c][1] - pos[a][1], pos[c][0] - pos[a][0])
        >>> m.places.observe({r: 0 for r in pos}, {a: [(c, bear(a, c)) for c in pos if c != a] for a in pos})
        >>> _, xy = m._layout()
        >>> inside = tuple(sum(xy[(r, 0)][k] for r in pos) / 3 for k in (0, 1))
        >>> outside = (2 * xy[(1, 0)][0] - inside[0], 2 * xy[(1, 0)][1] - inside[1])
        >>> sorted(m._covered_before({"in": inside, "out": outside}))
        ['in']
        >>> sorted(m._covered_before({"in": inside}, among={(0, 0), (1, 0)}))
        []
        """
        history, xy = self._layout()
        if self._triangle_cache is None:
            tri = [t for t in graph_triangles(history) if all(v in xy for v in t)]
            self._triangle_cache = np.array([[xy[v] for v in t] for t in tri], dtype=float).reshape(-1, 3, 2)
            self._triangle_places = tri
        T = self._triangle_cache
        if among is not None and len(T):
            T = T[np.array([all(v in among for v in t) for t in self._triangle_places], dtype=bool)]
        if not len(T) or not probes:
            return set()
        a, b, c = T[:, 0], T[:, 1], T[:, 2]

        def cross(o: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
            return (u[:, 0] - o[:, 0]) * (p[1] - o[:, 1]) - (u[:, 1] - o[:, 1]) * (p[0] - o[:, 0])

        out = set()
        for key, p in probes.items():
            d1, d2, d3 = cross(a, b, p), cross(b, c, p), cross(c, a, p)
            inside = ((d1 > 0) & (d2 > 0) & (d3 > 0)) | ((d1 < 0) & (d2 < 0) & (d3 < 0))
            if inside.any():
                out.add(key)
        return out

    def _evidence(self) -> tuple[dict, Any, list[int]] | None:
        """Layout of every place, obstacle points and their groups (None before any touch)."""
        if not self.free_loops:
            return None
        key = self.places.size()
        if self._evidence_key != key:
            history, xy = self._layout()
            points = obstacle_points(self.places, xy, history, offset=self.touch_depth)
            # a point in a group of fewer than three is a stray bump, not an obstacle; each
            # remaining point counts on its own (a majority vote per group failed where an
            # obstacle's points chained onto a nearby wall's: the loop round it held only part)
            if self.covered_points and len(points):
                # a point inside a triangle of places that stood together lies in covered
                # floor: a layout error (mapping-simple seed 1: loops of the old, dense part
                # of the swarm held free robots on two such points, cycle after cycle)
                covered = in_triangles(history, crossing_cochains(history.edges(), xy, points))
                points = points[[i for i in range(len(points)) if not covered >> i & 1]]
            groups = cluster_points(points)
            inside = [i for i in range(len(points)) if any(c >> i & 1 for c in groups)]
            points = points[inside]
            if self.void:
                # and the parts of the layout no robot ever stood near: obstacles it never touched
                points = np.vstack([points, void_points(xy, history, clearance=self.void)])
            self._evidence_cache = (xy, points, groups) if len(points) else None
            self._evidence_key = key
        return self._evidence_cache

    def _prune_dead_ends(self, whole: Mapping[int, set[int]], frontier: set[int],
                         keep: set[int] = frozenset(), tips: bool = True) -> None:
        """Drop the map's dead ends (:func:`coordinator.mapping.retract.prune_dead_ends`):
        chains that end at neither a tip (GVG robot on 𝒪; not with ``tips=False``) nor the
        last frontier (nor a robot of ``keep``)."""
        members = set(self.kept) | set(frontier)
        protected = (self.tips if tips else set()) | frontier | keep
        self._drop_from_map(set(self.kept) - prune_dead_ends(self._graph(whole), members, protected),
                            "map: robots on dead ends dropped", "dead_ends")

    def _drop_from_map(self, dropped: set[int], what: str, kind: str) -> None:
        """Robots leave the map and become free; ``what`` heads the log line, ``kind`` is
        the summary's count (``map_drops``)."""
        self.map_drops[kind] += len(dropped)
        if dropped:
            logger.info("%s (%d): %s", what, len(dropped), sorted(dropped))
        for r in dropped:
            del self.kept[r]
        self.free |= dropped
        self.unholdable |= dropped & self.held
        self.held -= dropped

    def _open_free_loops(self, whole: Mapping[int, set[int]], frontier: set[int] = frozenset(),
                         keep: set[int] | None = None, evidence: str = "") -> None:
        """Drop map robots on loops round free space (:mod:`coordinator.mapping.free_loops`);
        the ``frontier`` robots count as part of the map and stay (``keep``: see
        :meth:`_open_covered_loops`; ``evidence``: instead of ``loop_evidence``)."""
        evidence = evidence or self.loop_evidence
        if evidence == "history":
            self._open_covered_loops(whole, frontier, keep)
            return
        ev = self._evidence()
        if ev is None:
            logger.info("map: no touch recorded, loops left as they are")
            return
        xy, points, clusters = ev
        where = {r: (r, self.place.get(r, 0)) for r in set(self.kept) | set(frontier) if (r, self.place.get(r, 0)) in xy}
        sub = nx.Graph()
        sub.add_nodes_from(where.values())
        sub.add_edges_from((where[a], where[b]) for a in where for b in whole.get(a, ()) if b in where)
        cochain = crossing_cochains(sub.edges(), xy, points)
        g = {p: self.g_all.get(r, 0.0) for r, p in where.items()}
        allow = None
        if evidence == "both":
            # and the covered floor agrees: the loop a removal opens went round floor the swarm covered
            floor = self._floor()
            rank = floor.loop_rank(sub)
            allow = lambda trial: floor.loop_rank(trial) >= rank  # noqa: E731
        left = open_free_loops(sub, set(where.values()), cochain, g, protected={where[r] for r in frontier if r in where},
                               merge_rule=self.merge_rule, allow=allow)
        logger.info("map: %d obstacle points in %d groups from %d places", len(points), len(clusters), len(xy))
        self._drop_from_map({r for r, p in where.items() if p not in left and r in self.kept},
                            "map: robots on loops round free space dropped", "free_loops")

    def _open_covered_loops(self, whole: Mapping[int, set[int]], frontier: set[int] = frozenset(),
                            keep: set[int] | None = None) -> None:
        """Drop map robots, lowest ``g`` first, while each drop keeps the map's β0, lowers
        its β1 and keeps the rank of its loops in the covered floor's H1
        (:mod:`coordinator.mapping.covered_loops`); the ``frontier`` robots stay.

        With ``keep`` (the finished map's clean-up, ``final_cut``): a drop that splits
        pieces off the map is taken too when no split-off piece holds a robot of ``keep``
        or of the frontier; those pieces go with it. Such a piece is a dead end the final
        prune would take anyway (``final_tips = "corners"``: no concave corner at its end),
        and a floor loop whose every robot carries one could not be opened one robot at a
        time (mapping-office seed 1: two robots on a pocket at the corridor's corner, each
        with a one-robot spur to the wall).
        """
        members = set(self.kept) | set(frontier)
        sub, floor = self._on_floor(self._graph(whole).subgraph(members))
        where = {(r, self.place.get(r, 0)): r for r in members}
        current = set(sub)
        beta0, beta1 = betti(sub)
        rank = floor.loop_rank(sub)
        frozen = {p for p, r in where.items() if r in frontier}
        anchors = frozen | {p for p, r in where.items() if keep is not None and r in keep}
        changed = True
        while changed and beta1 > rank:
            changed = False
            for p in sorted(current - frozen, key=lambda q: (self.g_all.get(where[q], 0.0), q)):
                gone = {p}
                trial = sub.subgraph(current - gone)
                b0, b1 = betti(trial)
                if b0 != beta0 and keep is not None:
                    gone |= self._spurs(sub.subgraph(current), p, anchors)
                    trial = sub.subgraph(current - gone)
                    b0, b1 = betti(trial)
                if b0 != beta0 or b1 >= beta1 or floor.loop_rank(trial) < rank:
                    continue
                current, beta1, changed = current - gone, b1, True
                break
        logger.info("map: %d loops of the map, %d round floor the swarm never covered", betti(sub)[1], rank)
        self._drop_from_map({where[p] for p in set(sub) - current if where[p] in self.kept},
                            "map: robots on loops round covered floor dropped", "free_loops")

    @staticmethod
    def _spurs(graph: nx.Graph, p: Any, anchors: set) -> set:
        """The pieces that removing ``p`` splits off ``graph``'s piece round it (all but the
        largest), if none of them holds an anchor; else nothing.

        >>> g = nx.Graph([(0, 1), (1, 2), (2, 0), (2, 3)])  # a triangle with a spur at 2
        >>> sorted(PlaceHistoryMixin._spurs(g, 2, set())), PlaceHistoryMixin._spurs(g, 2, {3})
        ([3], set())
        """
        around = nx.node_connected_component(graph, p) - {p}
        pieces = sorted(nx.connected_components(graph.subgraph(around)), key=lambda c: (-len(c), min(map(repr, c))))
        off = pieces[1:]
        if any(c & anchors for c in off):
            return set()
        return set().union(*off) if off else set()
