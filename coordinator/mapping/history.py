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

from coordinator.mapping.free_loops import (betti, cluster_points, crossing_cochains, embed_places, enclosed_points,
                                           in_triangles, obstacle_points, open_free_loops, void_points)
from coordinator.mapping.retract import prune_dead_ends

__all__ = ["PlaceHistoryMixin"]

logger = logging.getLogger(__name__)


class PlaceHistoryMixin:
    """Placement history, departures that keep the swarm's loops, final map clean-up.

    Expects the attributes the mapping mission sets up (``places``, ``place``, ``kept``,
    ``free``, ``tips``, ``g_all``, the parameters ``free_loops``, ``keep_loops``,
    ``touch_depth``, ``fragile``, ``history_every``) and the coverage mission's bookkeeping.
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

        A loop that would then hang on a link that is long in the layout counts as opened,
        also when it hung on such a link before t left. (Only a loop that t's leaving opens or
        leaves on such a link would be the fairer test; it let mapping-simple seed 1 go on
        past a loop that held every free robot, but mapping-quick lost its loop in 13 of
        seeds 1–20 instead of 18.)
        """
        if not self.keep_loops:
            return True
        graph = self._graph(whole)
        rest = graph.subgraph(set(graph) - {t})
        if nx.number_connected_components(rest) > nx.number_connected_components(graph):
            logger.debug("robot %d may not leave: it would split the swarm", t)
            return False
        ev = self._evidence()
        if ev is None:
            return betti(rest)[1] >= betti(graph)[1]
        xy, points, _ = ev
        where = {r: (r, self.place.get(r, 0)) for r in graph if (r, self.place.get(r, 0)) in xy}
        sub = nx.relabel_nodes(graph.subgraph(where), where, copy=True)
        cochain = crossing_cochains(sub.edges(), xy, points)
        mask = ~in_triangles(sub, cochain)
        before = enclosed_points(sub, cochain, mask)
        # without t, and without the links that are long in the layout: a loop that hangs
        # on a link near r_v once t has gone breaks at the first nudge (mapping-quick seed
        # 10: a 0.96 m link went when the departing robot brushed past)
        longest = max((math.dist(xy[a], xy[b]) for a, b in sub.edges()), default=0.0)
        rest_sub = nx.Graph(sub.subgraph(set(sub) - {where.get(t)}))
        rest_sub.remove_edges_from([(a, b) for a, b in rest_sub.edges()
                                    if math.dist(xy[a], xy[b]) > self.fragile * longest])
        lost_points = before & ~enclosed_points(rest_sub, cochain, mask)
        lost = lost_points.bit_count()
        if lost >= 2:
            logger.debug("robot %d may not leave: %d of %d enclosed obstacle points would be lost", t, lost, before.bit_count())
        return lost < 2

    def _evidence(self) -> tuple[dict, Any, list[int]] | None:
        """Layout of every place, obstacle points and their groups (None before any touch)."""
        if not self.free_loops:
            return None
        key = self.places.size()
        if self._evidence_key != key:
            history = self.places.graph()
            xy = embed_places(self.places, history)
            points = obstacle_points(self.places, xy, history, offset=self.touch_depth)
            # a point in a group of fewer than three is a stray bump, not an obstacle; each
            # remaining point counts on its own (a majority vote per group failed where an
            # obstacle's points chained onto a nearby wall's: the loop round it held only part)
            groups = cluster_points(points)
            inside = [i for i in range(len(points)) if any(c >> i & 1 for c in groups)]
            points = points[inside]
            if self.void:
                # and the parts of the layout no robot ever stood near: obstacles it never touched
                voids = void_points(xy, history, clearance=self.void)
                groups = groups + [((1 << len(voids)) - 1) << len(points)] if len(voids) else groups
                points = np.vstack([points, voids])
            self._evidence_cache = (xy, points, groups) if len(points) else None
            self._evidence_key = key
        return self._evidence_cache

    def _prune_dead_ends(self, whole: Mapping[int, set[int]], frontier: set[int]) -> None:
        """Drop the map's dead ends (:func:`coordinator.mapping.retract.prune_dead_ends`):
        chains that end at neither a tip (GVG robot on 𝒪) nor the last frontier."""
        members = set(self.kept) | set(frontier)
        self._drop_from_map(set(self.kept) - prune_dead_ends(self._graph(whole), members, self.tips | frontier),
                            "final map: robots on dead ends dropped", "dead_ends")

    def _drop_from_map(self, dropped: set[int], what: str, kind: str) -> None:
        """Robots leave the map and become free; ``what`` heads the log line, ``kind`` is
        the summary's count (``map_drops``)."""
        self.map_drops[kind] += len(dropped)
        if dropped:
            logger.info("%s (%d): %s", what, len(dropped), sorted(dropped))
        for r in dropped:
            del self.kept[r]
        self.free |= dropped

    def _open_free_loops(self, whole: Mapping[int, set[int]], frontier: set[int] = frozenset()) -> None:
        """Drop map robots on loops round free space (:mod:`coordinator.mapping.free_loops`);
        the ``frontier`` robots count as part of the map and stay."""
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
        left = open_free_loops(sub, set(where.values()), cochain, g, protected={where[r] for r in frontier if r in where})
        logger.info("map: %d obstacle points in %d groups from %d places", len(points), len(clusters), len(xy))
        self._drop_from_map({r for r, p in where.items() if p not in left and r in self.kept},
                            "map: robots on loops round free space dropped", "free_loops")
