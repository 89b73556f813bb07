"""Sliding map robots toward the estimated medial axis (after the axis phase's trips).

The axis phase (:mod:`coordinator.mapping.tighten`) moves a chain by placing free robots
beside it and letting the chain's robots go; it stops when no free robot can go. What is
left can often move by itself: a robot of a chain along a wall, 0.8 links from the
estimated axis, can step a fraction of a link toward it and keep every map link, because
its links are not all at full length. So once no trip can go, each map robot the
estimate puts more than ``slide_tol`` links off the axis steps toward the nearest
estimated axis point by at most ``slide_step`` links, no farther than keeps each of its
map links no longer than it is now or than ``stretch`` times the map's longest link
(both in the layout, from bearings alone), and never out of the covered floor. No two
map neighbours move in the same round (each target is planned against neighbours that
stand). The robot gets there by visual homing on its map neighbours (§2.2.1): its
desired bearings are the layout's directions from the target to them, turned into its own
frame by the mean offset between its measured bearings and the layout's directions.

A slide that breaks a map link changes the map's β in the coordinator's complex, and the
link repair sends the robot home onto its recorded bearings; one that keeps β is
recorded as the robot's new home. Each robot slides at most ``slide_rounds`` times.

Not in the dissertation. The coordinator never sees a position: the layout is its own
reconstruction from bearings (:mod:`coordinator.mapping.history`).
"""

from __future__ import annotations

import math
from typing import Collection, Mapping

import networkx as nx
import numpy as np

from coordinator.mapping.axis_estimate import AxisEstimate

__all__ = ["slide_targets", "slide_bearings"]


def slide_targets(graph: nx.Graph, members: Collection[int], xy: Mapping[int, tuple[float, float]],
                  axis: AxisEstimate, dist: Mapping[int, float], tol: float = 0.5, step: float = 0.25,
                  stretch: float = 0.85, min_step: float = 0.04,
                  skip: Collection[int] = ()) -> dict[int, tuple[float, float]]:
    """Map robots to slide this round, each with its target (layout frame).

    Parameters
    ----------
    graph : networkx.Graph
        Robots and links (mutual bearings); the map is ``members``.
    xy : Mapping
        Layout position of each robot's current place (a robot without one, or with a map
        neighbour without one, does not move: a robot placed a moment ago is not in the
        layout yet).
    axis : AxisEstimate
        The estimated medial axis (its ``link`` is the layout's unit).
    dist : Mapping[int, float]
        Each map robot's estimated distance to the axis (links).
    tol, step, stretch, min_step : float
        Robots farther than ``tol`` links move, by at most ``step`` links, keeping each map
        link no longer than now or than ``stretch`` times the map's longest link; a move
        shorter than ``min_step`` links is not made.
    skip : Collection[int]
        Robots not to move.

    Returns
    -------
    dict[int, tuple[float, float]]
        robot -> target; no two of them are linked or have a map neighbour in common.

    Examples
    --------
    A chain along the bottom wall of a corridor three links wide, links 0.8 of the longest
    map link (1.0, far away): its middle robots step toward the middle line, no two
    neighbours at once.

    >>> from coordinator.mapping.axis_estimate import estimate_axis
    >>> pts = {(i, j): (1.0 * i, 1.0 * j) for i in range(21) for j in range(4)}
    >>> edges = [((i, j), (i + 1, j)) for i in range(20) for j in range(4)]
    >>> tris = [((i, j), (i + 1, j), (i, j + 1)) for i in range(20) for j in range(3)]
    >>> tris += [((i + 1, j), (i + 1, j + 1), (i, j + 1)) for i in range(20) for j in range(3)]
    >>> ax = estimate_axis(pts, edges, tris, grow=0.0)
    >>> xy = {k: (8.0 + 0.8 * k, 0.2) for k in range(5)}
    >>> xy[9] = (0.0, 1.5); xy[10] = (1.0, 1.5)
    >>> g = nx.Graph([(k, k + 1) for k in range(4)] + [(9, 10)])
    >>> d = dict(zip(range(5), ax.distance([xy[k] for k in range(5)])))
    >>> out = slide_targets(g, set(range(5)) | {9, 10}, xy, ax, d)
    >>> [round(out[k][1], 2) for k in sorted(out)], any(g.has_edge(a, b) for a in out for b in out)
    ([0.45, 0.45], False)
    """
    members = set(members) - set(skip)
    sub = graph.subgraph(set(graph) & (members | set(skip)))
    lengths = [math.dist(xy[a], xy[b]) for a, b in sub.edges() if a in xy and b in xy]
    if not lengths or not len(axis.points):
        return {}
    cap = stretch * max(lengths)
    from scipy.spatial import cKDTree

    tree = cKDTree(axis.points)
    moving: dict[int, tuple[float, float]] = {}
    held: set[int] = set()  # the map neighbours of the robots that move
    for v in sorted((r for r in members if r in xy and dist.get(r, 0.0) > tol), key=lambda r: (-dist[r], r)):
        nbrs = list(sub.neighbors(v)) if v in sub else []
        if not nbrs or any(n in moving or n in held or n not in xy for n in nbrs):
            # a neighbour moves, shares a link with one that moves, or stands where the
            # layout has not placed it yet
            continue
        p = np.asarray(xy[v], dtype=float)
        _, k = tree.query(p)
        to = axis.points[int(k)] - p
        if float(np.hypot(*to)) < 1e-9:
            continue
        u = to / float(np.hypot(*to))
        delta = min(step, dist[v] - tol) * axis.link
        while delta >= min_step * axis.link:
            q = p + delta * u
            if axis.covered(q)[0] and all(
                    math.dist(q, xy[n]) <= max(math.dist(p, xy[n]), cap) for n in nbrs):
                moving[v] = (float(q[0]), float(q[1]))
                held |= set(nbrs)
                break
            delta *= 0.75
    return moving


def slide_bearings(v: int, target: tuple[float, float], xy: Mapping[int, tuple[float, float]],
                   bearings: Mapping[int, float], refs: Collection[int]) -> dict[int, float]:
    """Desired bearings (rad, ``v``'s own frame) from ``target`` to the references in sight.

    The layout's frame is turned against the robot's by the circular mean of
    ``bearings[n] - direction(xy[v] -> xy[n])`` over the references.

    >>> xy = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.0, 1.0)}
    >>> turn = 0.5  # the robot's frame is turned by -0.5 rad against the layout's
    >>> b = {1: 0.0 + turn, 2: math.pi / 2 + turn}
    >>> out = slide_bearings(0, (0.0, 0.2), xy, b, [1, 2])
    >>> round(out[1] - turn, 4), round(out[2] - turn, 4)
    (-0.1974, 1.5708)
    """
    refs = [n for n in refs if n in bearings and n in xy and n != v]
    if not refs:
        return {}
    off = [bearings[n] - math.atan2(xy[n][1] - xy[v][1], xy[n][0] - xy[v][0]) for n in refs]
    turn = math.atan2(sum(math.sin(a) for a in off), sum(math.cos(a) for a in off))
    return {n: math.remainder(math.atan2(xy[n][1] - target[1], xy[n][0] - target[0]) + turn, 2.0 * math.pi)
            for n in refs}
