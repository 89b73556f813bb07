"""One deployment cycle of dissertation §3.3 (Algorithm 1, lines 6–8) as a pure plan.

Given the 1-skeleton of the Rips complex, averaged bearings and the fence subcomplex, the
plan names the push path (:func:`.push.push_path`), the frontier side it expands, the
desired bearings of every robot on the path (each takes the place of the one ahead,
:func:`.push.mover_desired_bearings`; the frontier robot goes to the apex of Algorithm 4,
:func:`.placement.apex_placement`), the references of the frontier robot's scale correction,
the ID re-mapping, and whether a test drive comes first (§3.3.1 case iv: the frontier side
is next to an obstacle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Set

from .fence import Fence, HalfEdge
from .placement import apex_placement
from .push import mover_desired_bearings, push_path, rename_map

__all__ = ["PushPlan", "plan_push", "oriented"]

Bearings = Mapping[int, Mapping[int, float]]
Adjacency = Mapping[int, Set[int]]


@dataclass
class PushPlan:
    """Everything the mission sends for one push (all bearings in the receiver's frame).

    ``goto[mover]`` holds the frontier robot's references at the new place (its partner and
    triangulated static robots); ``odo_bearing`` is the desired bearing from there back to
    its start point, which it tracks by odometry while its old place is still empty;
    ``home`` are its current bearings, to come back to when the way is blocked.
    """

    path: list[int]
    side: HalfEdge
    mover: int
    partner: int
    goto: dict[int, dict[int, float]] = field(default_factory=dict)
    scale_refs: tuple[int, ...] = ()
    rename: dict[int, int | None] = field(default_factory=dict)
    test_dir: float | None = None
    new_robot: int | None = None
    apex_distance: float = 1.0
    odo_bearing: float = 0.0
    home: dict[int, float] = field(default_factory=dict)


def oriented(h: HalfEdge, v: int) -> tuple[int, float, float]:
    """(partner w, θ^v_{w,new}, θ^w_{v,new}) of the frontier side ``h`` seen from its end v."""
    d = h.deployment
    if h.i == v:
        return h.j, float(d.theta_i_new), float(d.theta_j_new)  # type: ignore[arg-type]
    return h.i, float(d.theta_j_new), float(d.theta_i_new)  # type: ignore[arg-type]


def plan_push(
    adj: Adjacency,
    bearings: Bearings,
    fence: Fence,
    sources: Iterable[int],
    new_robot: int | None,
    touch_dirs: Mapping[int, Iterable[float]] | None = None,
    w_o: float = 2.0,
    beacons: Set[int] = frozenset(),
    skip_sides: Set[tuple[int, int, int]] = frozenset(),
    test_near_obstacles: bool = True,
) -> PushPlan | None:
    """Plan the next push; None when no frontier side is reachable.

    Parameters
    ----------
    adj, bearings, fence
        Rips 1-skeleton, θ^a_b (rad, a's frame) and the output of Algorithm 3.
    sources : Iterable[int]
        Where the path may start: the source robot, or redundant robots (§3.3.3).
    new_robot : int or None
        The robot that enters at the source (when the path starts at the source robot).
    touch_dirs : Mapping[int, Iterable[float]]
        Remembered obstacle contact directions per robot (own frame).
    w_o : float
        Dijkstra cost of a 1-simplex of O (> 1).
    beacons : set[int]
        Static non-robot references (the base) usable by triangulation.
    skip_sides : set[tuple[int, int, int]]
        Frontier sides (``side_key``) not to expand this time.
    """
    touch_dirs = touch_dirs or {}
    sides = [h for h in fence.frontier_sides() if h.key not in skip_sides and h.deployment.theta_i_new is not None]
    targets = {v for h in sides for v in (h.i, h.j)}
    if not targets:
        return None
    path = push_path(adj, sources, targets, fence.obstacle_edges, w_o=w_o)
    if path is None:
        return None
    v = path[-1]
    best: tuple[float, int, HalfEdge] | None = None
    for h in sides:
        if v not in (h.i, h.j):
            continue
        w, tv, tw = oriented(h, v)
        if math.pi - abs(tv) - abs(tw) < 0.2:
            continue
        score = abs(tv) + abs(tw)
        if best is None or (score, w) < (best[0], best[1]):
            best = (score, w, h)
    if best is None:
        return None
    _, w, h = best
    _, tv, tw = oriented(h, v)
    rename = rename_map(path, new_robot)
    plan = PushPlan(path=path, side=h, mover=v, partner=w, rename=rename, new_robot=new_robot)
    for k in range(len(path) - 1):
        p, q = path[k], path[k + 1]
        plan.goto[p] = mover_desired_bearings(p, q, bearings, rename)
    on_path = set(path)
    extra = (set(adj.get(v, ())) | set(adj.get(w, ())) | set(beacons)) - on_path
    pl = apex_placement(v, w, tv, tw, bearings, extra=extra)
    holder = rename.get(v)
    plan.goto[v] = dict(pl.desired)
    plan.odo_bearing = pl.desired_old
    plan.home = dict(bearings.get(v, {}))
    plan.apex_distance = pl.distance
    plan.scale_refs = tuple(r for r in (w, holder) if r is not None)
    if test_near_obstacles and (touch_dirs.get(v) or touch_dirs.get(w) or v in fence.obstacle_vertices):
        plan.test_dir = math.remainder(bearings[v][w] + tv, 2 * math.pi)
    return plan
