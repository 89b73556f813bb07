"""Location for the next robot: the deployment angle of dissertation §3.3.1, Algorithm 4.

For a fence 1-simplex {i, j} whose side σ ∈ {+1, −1} (seen from i) is uncovered, the new
robot goes at 60° (π/3) from the segment ij into the free side, which builds a triangular
tessellation. When another neighbour k_i of i lies on the open side closer than 2π/3 to j,
the bisector of the angle j-i-k_i is used instead, θ^i_{j,new} = σ min(π/3, |θ^i_{j,k_i}|/2)
(reading note 2: the printed θ^2_{j,k_i} is θ^i_{j,k_i}); likewise at j with side −σ. When
the gap to k_i is smaller than π/3 − 2β (β = bearing error), j and k_i should see each other
but do not: an obstacle occludes them at a convex corner (§3.3.1 case ii, Fig 3.5c), and the
deployment is refused.

Bearings use the chapter-3 convention: θ^i_jk = wrap_[-π,π)(θ^i_k − θ^i_j).

>>> import math
>>> b = {1: {2: 0.0}, 2: {1: math.pi}}
>>> adj = {1: {2}, 2: {1}}
>>> d = deployment_angle(1, 2, +1, adj, b)
>>> round(d.theta_i_new, 6), round(d.theta_j_new, 6), d.corner
(1.047198, -1.047198, None)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Set

from swarm_agents.controllers.angles import relative_bearing_pi

__all__ = ["Deployment", "deployment_angle", "closest_on_side", "away_from_neighbours"]

Bearings = Mapping[int, Mapping[int, float]]
Adjacency = Mapping[int, Set[int]]


@dataclass(frozen=True)
class Deployment:
    """Result of :func:`deployment_angle` for the half-edge (i, j, σ).

    ``theta_i_new`` is θ^i_{j,new} (rad, relative to the bearing from i to j, sign σ) and
    ``theta_j_new`` is θ^j_{i,new} (sign −σ); both None when refused. ``k_i``/``k_j`` are the
    closest neighbours on the open side (None if none), ``gap_i``/``gap_j`` their absolute
    angles from j (resp. i). ``corner`` is the edge {i, k_i} or {j, k_j} found to be an
    obstacle simplex at a convex corner, else None.
    """

    i: int
    j: int
    sigma: int
    theta_i_new: float | None
    theta_j_new: float | None
    k_i: int | None
    k_j: int | None
    gap_i: float
    gap_j: float
    corner: frozenset[int] | None


def closest_on_side(
    i: int, j: int, sigma: int, adj: Adjacency, bearings: Bearings, exclude: Set[int] = frozenset()
) -> tuple[int | None, float]:
    """Lines 4–5 of Algorithm 4: argmin over l ∈ S_i of |θ^i_{j,l}|, S_i = neighbours on side σ.

    Returns (k_i, |θ^i_{j,k_i}|), or (None, inf) when no neighbour of i is on that side.
    """
    bi = bearings.get(i, {})
    if j not in bi:
        return None, math.inf
    best: int | None = None
    best_gap = math.inf
    for l in sorted(adj.get(i, ())):
        if l == j or l in exclude or l not in bi:
            continue
        rel = relative_bearing_pi(bi[j], bi[l])
        if rel == 0.0 or (rel > 0) != (sigma > 0):
            continue
        if abs(rel) < best_gap:
            best, best_gap = l, abs(rel)
    return best, best_gap


def deployment_angle(
    i: int,
    j: int,
    sigma: int,
    adj: Adjacency,
    bearings: Bearings,
    beta: float = 0.0,
    corner_rule: str = "text",
) -> Deployment:
    """Algorithm 4 (DeploymentAngle) for one uncovered side σ of {i, j}.

    Parameters
    ----------
    i, j : int
        The two ends of the fence 1-simplex.
    sigma : int
        +1 or −1: the uncovered side as seen from i (sign of θ^i_{j,·}).
    adj : Mapping[int, set[int]]
        1-skeleton of the Rips complex (mutual neighbours).
    bearings : Mapping[int, Mapping[int, float]]
        ``bearings[a][b]`` = θ^a_b, rad, in a's own frame.
    beta : float
        Bearing measurement error β (rad) used by the convex-corner rule.
    corner_rule : {"text", "algorithm"}
        "text" refuses when the gap is below π/3 − 2β (§3.3.1 case ii); "algorithm" uses π/3
        (Algorithm 4, line 8). Gaps between the threshold and π/3 use the bisector.

    Returns
    -------
    Deployment

    References
    ----------
    Dissertation §3.3.1, Algorithm 4, Fig 3.7.
    """
    if sigma not in (1, -1):
        raise ValueError(f"sigma must be +1 or -1, got {sigma!r}")
    limit = math.pi / 3 - (2.0 * beta if corner_rule == "text" else 0.0)
    k_i, gap_i = closest_on_side(i, j, sigma, adj, bearings)
    k_j, gap_j = closest_on_side(j, i, -sigma, adj, bearings)
    if k_i is not None and gap_i < limit:
        return Deployment(i, j, sigma, None, None, k_i, k_j, gap_i, gap_j, frozenset((i, k_i)))
    if k_j is not None and gap_j < limit:
        return Deployment(i, j, sigma, None, None, k_i, k_j, gap_i, gap_j, frozenset((j, k_j)))
    a_i = min(math.pi / 3, gap_i / 2.0)
    a_j = min(math.pi / 3, gap_j / 2.0)
    return Deployment(i, j, sigma, sigma * a_i, -sigma * a_j, k_i, k_j, gap_i, gap_j, None)


def away_from_neighbours(i: int, bearings: Bearings, ignore: Set[int] = frozenset()) -> tuple[float, float] | None:
    """Direction "away from the neighbours of i" (Algorithm 4, narrow passage case).

    Returns (bisector of the largest angular gap between neighbour bearings, that gap),
    both rad in i's own frame; None without neighbours. A single neighbour gives the
    opposite direction and a gap of 2π.

    >>> import math
    >>> d, g = away_from_neighbours(1, {1: {2: math.pi}})
    >>> round(d, 6), round(g, 6)
    (0.0, 6.283185)
    """
    bi = sorted(b for n, b in bearings.get(i, {}).items() if n not in ignore)
    if not bi:
        return None
    best_gap, best_dir = -1.0, 0.0
    for k, b in enumerate(bi):
        nxt = bi[(k + 1) % len(bi)]
        gap = (nxt - b) % (2 * math.pi) if len(bi) > 1 else 2 * math.pi
        if gap > best_gap:
            best_gap = gap
            best_dir = math.remainder(b + gap / 2.0, 2 * math.pi)
    return best_dir, best_gap
