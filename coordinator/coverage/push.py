"""Pushing robots along a shortest path of the 1-skeleton: dissertation §3.3.2, Fig 3.8.

Each deployment cycle keeps the complex fixed: a shortest path from the source robot (the
one next to the base) — or from a redundant robot (§3.3.3) — to the nearest vertex of the
frontier subcomplex K is found with Dijkstra's algorithm, cost 1 per 1-simplex and
w_O > 1 on 1-simplices of the obstacle subcomplex O. Every robot on the path moves into the
place of the one ahead of it, the frontier robot at the end moves to the new location, and
a new robot enters at the source. IDs are then re-mapped in R, K and O: the place held by
``path[k]`` is now held by ``path[k-1]``.

A robot p taking q's place gets as desired bearings q's current bearings to its
neighbours, rotated into p's frame with the reciprocal bearings of the edge {p, q}
(DESIGN §6: φ_q − φ_p = θ^p_q − θ^q_p + π) and re-labelled with the robot that will hold
each neighbour's place after the push.

>>> adj = {1: {2}, 2: {1, 3}, 3: {2, 4}, 4: {3}}
>>> push_path(adj, sources=[1], targets={4})
[1, 2, 3, 4]
>>> sorted(rename_map([1, 2, 3, 4], new_robot=9).items())
[(1, 9), (2, 1), (3, 2), (4, 3)]
"""

from __future__ import annotations

import heapq
from typing import Hashable, Iterable, Mapping, Set, TypeVar

from swarm_agents.controllers.frame_alignment import heading_offset, rotate_bearing

__all__ = [
    "push_path",
    "rename_map",
    "remap_vertices",
    "remap_edges",
    "remap_sides",
    "mover_desired_bearings",
]

Bearings = Mapping[int, Mapping[int, float]]
Adjacency = Mapping[int, Set[int]]
H = TypeVar("H", bound=Hashable)


def push_path(
    adj: Adjacency,
    sources: Iterable[int],
    targets: Set[int],
    obstacle_edges: Set[frozenset[int]] = frozenset(),
    w_o: float = 2.0,
    avoid: Set[int] = frozenset(),
) -> list[int] | None:
    """Dijkstra from ``sources`` to the closest vertex of ``targets`` (§3.3.2).

    Parameters
    ----------
    adj : Mapping[int, set[int]]
        1-skeleton of the Rips complex.
    sources : Iterable[int]
        Start vertices (the open list is initialised with all of them, cost 0).
    targets : set[int]
        Vertices of K.
    obstacle_edges : set[frozenset[int]]
        1-simplices of O, cost ``w_o``; every other edge costs 1.
    w_o : float
        Cost of an obstacle 1-simplex, > 1.
    avoid : set[int]
        Vertices the path may not pass through (they may still be a source).

    Returns
    -------
    list[int] or None
        Vertices from a source to a target (ties broken by the smaller ID), or None.
    """
    if w_o < 1.0:
        raise ValueError(f"w_o must be >= 1, got {w_o}")
    dist: dict[int, float] = {}
    prev: dict[int, int | None] = {}
    heap: list[tuple[float, int, int, int | None]] = []
    for s in sorted(set(sources)):
        if s in adj or s in targets:
            heapq.heappush(heap, (0.0, 0, s, None))
    while heap:
        d, hops, v, p = heapq.heappop(heap)
        if v in dist:
            continue
        dist[v], prev[v] = d, p
        if v in targets:
            path = [v]
            while prev[path[-1]] is not None:
                path.append(prev[path[-1]])  # type: ignore[arg-type]
            return path[::-1]
        for u in sorted(adj.get(v, ())):
            if u in dist or (u in avoid and u not in targets):
                continue
            c = w_o if frozenset((u, v)) in obstacle_edges else 1.0
            heapq.heappush(heap, (d + c, hops + 1, u, v))
    return None


def rename_map(path: list[int], new_robot: int | None) -> dict[int, int | None]:
    """Who holds each place after the push: ``path[k]``'s place goes to ``path[k-1]``.

    ``path[0]``'s place goes to ``new_robot`` (a robot entering at the source) or to
    nobody (None) when the path starts at a redundant robot. The frontier robot
    ``path[-1]`` itself ends at a new place, which is not in the map.
    """
    out: dict[int, int | None] = {path[0]: new_robot}
    for k in range(1, len(path)):
        out[path[k]] = path[k - 1]
    return out


def remap_vertices(vertices: Iterable[H], rename: Mapping[H, H | None]) -> set[H]:
    """Apply a simultaneous re-labelling to a vertex set; places held by nobody vanish."""
    out: set[H] = set()
    for v in vertices:
        w = rename.get(v, v)
        if w is not None:
            out.add(w)
    return out


def remap_edges(edges: Iterable[frozenset[H]], rename: Mapping[H, H | None]) -> set[frozenset[H]]:
    """Re-label 1-simplices (ID re-mapping in K and O); edges losing a vertex vanish."""
    out: set[frozenset[H]] = set()
    for e in edges:
        new = [rename.get(v, v) for v in e]
        if all(v is not None for v in new) and len(set(new)) == len(e):
            out.add(frozenset(new))  # type: ignore[arg-type]
    return out


def remap_sides(keys: Iterable[tuple[int, int, int]], rename: Mapping[int, int | None]) -> set[tuple[int, int, int]]:
    """Re-label side keys (i, j, σ) (σ seen from i); orientation is frame independent."""
    out: set[tuple[int, int, int]] = set()
    for i, j, s in keys:
        a, b = rename.get(i, i), rename.get(j, j)
        if a is None or b is None or a == b:
            continue
        out.add((a, b, s) if a < b else (b, a, -s))
    return out


def mover_desired_bearings(
    p: int,
    q: int,
    bearings: Bearings,
    rename: Mapping[int, int | None],
    exclude: Set[int] = frozenset(),
) -> dict[int, float]:
    """Desired bearings (rad, p's own frame) for robot p taking robot q's place.

    q's bearing to each neighbour n becomes p's desired bearing to the robot holding n's
    place after the push, ``rename.get(n, n)``. Requires the reciprocal bearings θ^p_q and
    θ^q_p (p and q see each other: {p, q} is an edge of the path).

    >>> import math
    >>> b = {1: {2: 0.0}, 2: {1: 0.0, 7: math.pi / 2}}   # 2 is rotated by π w.r.t. 1
    >>> {k: round(v, 6) for k, v in mover_desired_bearings(1, 2, b, {2: 1}).items()}
    {7: -1.570796}
    """
    offset = heading_offset(bearings[p][q], bearings[q][p])
    out: dict[int, float] = {}
    for n, b in bearings[q].items():
        holder = rename.get(n, n)
        if holder is None or holder == p or holder in exclude or n in exclude:
            continue
        out[holder] = rotate_bearing(b, offset)
    return out
