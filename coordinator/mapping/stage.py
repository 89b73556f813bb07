"""Closing one APGVG computation cycle (dissertation §4.2.2, Algorithm 6 lines 3–6).

At the end of APGVGCC^{i+1} the coordinator holds the stage's Rips complex ℛ^{i+1} (the
robots deployed in this cycle plus the old frontier 𝒦^i), its fence (Algorithm 3) and the
old cycle's results. This module turns them into

* APGVG^{i+1} (:func:`coordinator.mapping.apgvg.compute_apgvg`),
* the new frontier 𝒦^{i+1}, the stitch 𝒮^i (:func:`coordinator.mapping.stitching.stitch`),
* Λ^{i+1}, the robots free for the next cycle (after :func:`connect` has joined the
  stage's kept robots where the wavefront left them in pieces),
* and what the next cycle needs to tell *its* frontier from the region behind it: the
  *back sides* (sides of 1-simplices among 𝒦^{i+1} robots that are not frontier sides) and,
  per 𝒦^{i+1} robot, its *back arc*, the arc of its own bearings that holds the robots of
  this cycle. The robots behind 𝒦^{i+1} leave for the next cycle, so there the complex is
  built only from 𝒦^{i+1} and the new robots, and without these marks every side of 𝒦^{i+1}
  facing back would look like frontier again. A robot's back arc is in its own frame and
  stays valid because frontier robots are never moved (the mission routes around them).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import networkx as nx

from coordinator.mapping.apgvg import StageGVG, compute_apgvg
from coordinator.mapping.corners import GAMMA
from coordinator.mapping.stitching import redeployable, stitch

__all__ = ["StageClose", "close_stage", "connect", "back_arc", "in_arc", "touch_sectors"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class StageClose:
    """Results of one APGVGCC (Algorithm 6, lines 3–6)."""

    gvg: StageGVG
    frontier: frozenset[int]
    frontier_edges: frozenset[frozenset[int]]
    stitch: frozenset[int]
    free: frozenset[int]
    back_sides: frozenset[tuple[int, int, int]]
    back_arcs: dict[int, tuple[float, float]] = field(default_factory=dict)
    links: frozenset[int] = frozenset()


def back_arc(directions: Iterable[float]) -> tuple[float, float] | None:
    """Smallest arc (start, width), rad CCW, holding all ``directions``.

    >>> a = back_arc([0.1, -0.2, 0.5])
    >>> round(a[0], 3), round(a[1], 3)
    (-0.2, 0.7)
    """
    ds = sorted(d % _TWO_PI for d in directions)
    if not ds:
        return None
    if len(ds) == 1:
        return math.remainder(ds[0], _TWO_PI), 0.0
    gaps = [((ds[(k + 1) % len(ds)] - ds[k]) % _TWO_PI, k) for k in range(len(ds))]
    widest, k = max(gaps)
    start = ds[(k + 1) % len(ds)]
    return math.remainder(start, _TWO_PI), _TWO_PI - widest


def in_arc(direction: float, arc: tuple[float, float], margin: float = 0.0) -> bool:
    """Whether ``direction`` lies in ``arc`` widened by ``margin`` on both sides.

    >>> in_arc(0.0, (-0.2, 0.7)), in_arc(1.0, (-0.2, 0.7)), in_arc(0.6, (-0.2, 0.7), 0.2)
    (True, False, True)
    """
    start, width = arc
    return (direction - (start - margin)) % _TWO_PI <= width + 2.0 * margin


def touch_sectors(directions: Iterable[float], n_touch: int) -> tuple[bool, ...]:
    """Touch sectors (sector k spans [-π + 2πk/N_T, -π + 2π(k+1)/N_T)) holding ``directions``.

    >>> touch_sectors([0.1, -3.0], 4)
    (True, False, True, False)
    """
    out = [False] * n_touch
    for d in directions:
        out[int(math.floor((math.remainder(d, _TWO_PI) + math.pi) / (_TWO_PI / n_touch))) % n_touch] = True
    return tuple(out)


def close_stage(
    adj: Mapping[int, Collection[int]],
    triangles: Iterable[Collection[int]],
    bearings: Mapping[int, Mapping[int, float]],
    obstacle_edges: Iterable[Collection[int]],
    frontier_sides: Sequence[tuple[int, int, int]],
    old_frontier_edges: Iterable[Collection[int]] = (),
    apgvg_old: Collection[int] = (),
    touch_dirs: Mapping[int, Iterable[float]] | None = None,
    n_touch: int = 8,
    gamma: float = GAMMA,
    context_adj: Mapping[int, Collection[int]] | None = None,
    minimal_stitch: bool = False,
    stitch_to_frontier: bool = False,
    seeds: Mapping[int, tuple[float, int]] | None = None,
) -> StageClose:
    """APGVG^{i+1}, 𝒦^{i+1}, 𝒮^i and Λ^{i+1} of one cycle (Algorithm 6, lines 3–6).

    Parameters
    ----------
    adj : Mapping[int, Collection[int]]
        𝒢^{i+1}: 1-skeleton of the stage complex (its keys are the stage's robots).
    triangles : Iterable[Collection[int]]
        2-simplices of the stage complex.
    bearings : Mapping[int, Mapping[int, float]]
        θ^a_b, rad, a's own frame.
    obstacle_edges : Iterable[Collection[int]]
        1-simplices of 𝒪^{i+1}.
    frontier_sides : Sequence[tuple[int, int, int]]
        Open frontier sides ``(i, j, σ)`` of the stage (back sides already removed).
    old_frontier_edges : Iterable[Collection[int]]
        1-simplices of 𝒦^i (empty in the first cycle).
    apgvg_old : Collection[int]
        APGVG^i — or every robot kept so far, so that 𝒮^i also holds the old map's links.
    context_adj : Mapping[int, Collection[int]], optional
        1-skeleton of the whole swarm, to see which old-frontier robots touch the old map.
    touch_dirs : Mapping[int, Iterable[float]], optional
        Remembered obstacle contact directions (rad, own frame).
    n_touch : int
        Number of touch sectors.
    gamma : float
        Corner threshold of §4.2.1.
    minimal_stitch : bool
        𝒮^i as the least joins (``minimal`` of :func:`~coordinator.mapping.stitching.stitch`).
    stitch_to_frontier : bool
        The least joins (as ``minimal_stitch``) with 𝒦^{i+1} counted as a new branch, so each
        component of 𝒦^i joins the old map to the new frontier by its least paths and not
        by the whole chain that touches the old map. A stage without a GVG of its own (a
        band one or two rows deep along a wide frontier) then keeps one path of 𝒦^i, not
        all of 𝒦^i (``stitch = "frontier"`` of the mission).
    seeds : Mapping[int, tuple[float, int]], optional
        ``(g, label)`` of 𝒦^i's robots in the cycle before, for the wavefront
        (:func:`~coordinator.mapping.apgvg.compute_apgvg`).

    Returns
    -------
    StageClose
    """
    graph = nx.Graph()
    graph.add_nodes_from(adj)
    graph.add_edges_from((a, b) for a, nb in adj.items() for b in nb if b in adj)
    frontier_edges = frozenset(frozenset((i, j)) for i, j, _ in frontier_sides)
    frontier = frozenset(v for e in frontier_edges for v in e)
    old_edges = [tuple(e) for e in old_frontier_edges if all(v in adj for v in e)]
    old_graph = nx.Graph(old_edges)
    touch = {r: touch_sectors(d, n_touch) for r, d in (touch_dirs or {}).items() if r in adj}
    local = {r: {n: b for n, b in bearings.get(r, {}).items() if n in adj} for r in adj}
    gvg = compute_apgvg(
        graph,
        [tuple(e) for e in obstacle_edges],
        local,
        triangles=[tuple(t) for t in triangles],
        touch=touch,
        gamma=gamma,
        frontier=set(frontier) | set(old_graph.nodes),
        seeds={r: s for r, s in (seeds or {}).items() if r in adj},
    )
    context = graph.copy()
    for a, nb in (context_adj or {}).items():
        context.add_edges_from((a, b) for b in nb)
    new_side = set(gvg.vertices) | (set(frontier) if stitch_to_frontier else set())
    stitched = stitch(old_graph, apgvg_old, new_side, context, minimal_stitch or stitch_to_frontier) if old_edges else set()
    links = connect(set(gvg.vertices) | set(frontier) | set(stitched), graph, gvg.wavefront.g)
    free = redeployable(graph.nodes, set(gvg.vertices) | links, frontier, stitched)
    open_keys = {(min(i, j), max(i, j), s if i < j else -s) for i, j, s in frontier_sides}
    back: set[tuple[int, int, int]] = set()
    for a, b in graph.subgraph(frontier).edges():
        lo, hi = min(a, b), max(a, b)
        back |= {(lo, hi, s) for s in (1, -1) if (lo, hi, s) not in open_keys}
    arcs: dict[int, tuple[float, float]] = {}
    for r in frontier:
        behind = [b for n, b in local[r].items() if n not in frontier]
        arc = back_arc(behind)
        if arc is not None:
            arcs[r] = arc
    return StageClose(
        gvg,
        frontier,
        frontier_edges,
        frozenset(stitched),
        frozenset(free),
        frozenset(back),
        arcs,
        frozenset(links),
    )


def connect(kept: set[int], graph: nx.Graph, g: Mapping[int, float]) -> set[int]:
    """Robots to add so that the kept robots of each piece of ``graph`` are connected.

    The wavefront's GVG reaches the frontier "by the virtue of its construction" (§4.2.2)
    only when 𝒪 is well segmented; with few obstacle simplices known (walls not yet
    touched) a stage's APGVG ∪ 𝒦 ∪ 𝒮 can fall apart. Pieces are joined one at a time by
    the cheapest path, entering a robot costing 1 + 1/(1 + g) so that paths keep away from
    the obstacles, like the GVG itself.

    >>> G = nx.path_graph(6)
    >>> sorted(connect({0, 5}, G, {v: 0.0 for v in G}))
    [1, 2, 3, 4]
    """
    added: set[int] = set()
    for comp in nx.connected_components(graph):
        inside = kept & comp
        while inside:
            pieces = sorted((set(c) for c in nx.connected_components(graph.subgraph(inside))), key=lambda c: (-len(c), min(c)))
            if len(pieces) < 2:
                break
            base, rest = pieces[0], set().union(*pieces[1:])

            def cost(u: int, w: int, _: dict) -> float:
                return 1.0 + 1.0 / (1.0 + float(g.get(w, 0.0)))

            dist, paths = nx.multi_source_dijkstra(graph.subgraph(comp), base, weight=cost)
            reach = [v for v in rest if v in dist]
            if not reach:
                break
            target = min(reach, key=lambda v: (dist[v], v))
            new = set(paths[target]) - inside
            added |= new
            inside |= new | {target}
    return added
