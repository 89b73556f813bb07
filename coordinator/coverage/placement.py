"""Desired bearings of the frontier robot at its new location (dissertation §3.3.2).

The frontier robot v of a frontier 1-simplex {v, w} moves to the location given by the
deployment angles of Algorithm 4: θ^v_{w,new} at v and θ^w_{v,new} at w. Without ranges
the location is known up to scale: in v's own frame, with v at the origin and |vw| = 1,
the apex N of the triangle (v, w, N) follows from the two angles (law of sines). Its
desired bearings to w and to v's old place (held by the next robot on the path after the
push) are the directions from N. Other robots n seen by both v and w are located by
intersecting the rays from v and w (w's bearing rotated into v's frame with the
reciprocal bearings, DESIGN §6) and become extra references when they are close to N.

>>> import math
>>> b = {1: {2: 0.0}, 2: {1: math.pi}}
>>> pl = apex_placement(1, 2, math.pi / 3, -math.pi / 3, b)
>>> [round(c, 6) for c in pl.apex], round(pl.desired[2], 6), round(pl.desired_old, 6)
([0.5, 0.866025], -1.047198, -2.094395)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Set

from swarm_agents.controllers.frame_alignment import heading_offset

__all__ = ["Placement", "apex_offset", "apex_placement", "triangulate"]

Bearings = Mapping[int, Mapping[int, float]]


@dataclass(frozen=True)
class Placement:
    """The new location N in v's frame (units of |vw|) and the desired bearings there.

    ``desired`` maps reference IDs (w and triangulated robots) to bearings (rad, v's frame);
    ``desired_old`` is the bearing from N to v's old place; ``distance`` is |vN|/|vw|.
    """

    apex: tuple[float, float]
    desired: dict[int, float] = field(default_factory=dict)
    desired_old: float = 0.0
    distance: float = 1.0
    located: dict[int, tuple[float, float]] = field(default_factory=dict)


def apex_offset(base: float, length: float, theta_v_new: float, theta_w_new: float) -> tuple[float, float]:
    """Apex N of the triangle (v, w, N) relative to v, with w at angle ``base`` and
    distance ``length`` from v and the deployment angles of Algorithm 4 (law of sines).

    >>> [round(c, 6) for c in apex_offset(0.0, 1.0, math.pi / 3, -math.pi / 3)]
    [0.5, 0.866025]
    """
    a, b = abs(theta_v_new), abs(theta_w_new)
    c = math.pi - a - b
    if c <= 1e-3:
        raise ValueError(f"deployment angles {theta_v_new:.3f}, {theta_w_new:.3f} do not meet in a triangle")
    dist = length * math.sin(b) / math.sin(c)
    ang = base + theta_v_new
    return dist * math.cos(ang), dist * math.sin(ang)


def triangulate(
    v: int, w: int, n: int, bearings: Bearings, min_angle: float = math.radians(15.0)
) -> tuple[float, float] | None:
    """Position of n in v's frame (v at the origin, |vw| = 1) from the rays from v and w.

    Returns None when a bearing is missing or the rays meet at less than ``min_angle``.
    """
    bv, bw = bearings.get(v, {}), bearings.get(w, {})
    if n not in bv or n not in bw or w not in bv or v not in bw:
        return None
    off = heading_offset(bv[w], bw[v])  # φ_w − φ_v
    a1 = bv[n]
    a2 = bw[n] + off
    wx, wy = math.cos(bv[w]), math.sin(bv[w])
    d1 = (math.cos(a1), math.sin(a1))
    d2 = (math.cos(a2), math.sin(a2))
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < math.sin(min_angle):
        return None
    s = (wx * d2[1] - wy * d2[0]) / den
    t = (wx * d1[1] - wy * d1[0]) / den
    if s <= 0.0 or t <= 0.0:
        return None
    return s * d1[0], s * d1[1]


def apex_placement(
    v: int,
    w: int,
    theta_v_new: float,
    theta_w_new: float,
    bearings: Bearings,
    extra: Set[int] = frozenset(),
    max_ref_distance: float = 1.0,
) -> Placement:
    """New location of the frontier robot v of the frontier 1-simplex {v, w}.

    Parameters
    ----------
    v, w : int
        Frontier robot (the mover) and its partner on the frontier 1-simplex.
    theta_v_new, theta_w_new : float
        θ^v_{w,new} and θ^w_{v,new} from Algorithm 4 (rad, opposite signs).
    bearings : Mapping[int, Mapping[int, float]]
        θ^a_b (rad, a's frame).
    extra : set[int]
        Static robots to locate by triangulation and use as references when within
        ``max_ref_distance`` (units of |vw|) of N.

    References
    ----------
    Dissertation §3.3.2 and Algorithm 4.
    """
    th_w = bearings[v][w]
    nx, ny = apex_offset(th_w, 1.0, theta_v_new, theta_w_new)
    wx, wy = math.cos(th_w), math.sin(th_w)
    desired = {w: math.atan2(wy - ny, wx - nx)}
    located: dict[int, tuple[float, float]] = {}
    for n in sorted(extra):
        if n in (v, w):
            continue
        pos = triangulate(v, w, n, bearings)
        if pos is None:
            continue
        located[n] = pos
        if math.hypot(pos[0] - nx, pos[1] - ny) <= max_ref_distance:
            desired[n] = math.atan2(pos[1] - ny, pos[0] - nx)
    return Placement((nx, ny), desired, math.atan2(-ny, -nx), math.hypot(nx, ny), located)
