"""Action on touching an obstacle: project the velocity into the free sector.

Dissertation §3.3.2 ("Action on Touching an Obstacle", Fig 3.9b): a robot touching an
obstacle at bearing θ_o ± τ (τ = π/N_T) cannot progress in the directions
(θ_o − π/2 + τ, θ_o + π/2 − τ). Here the contact is taken at the sector centre θ_o and the
whole open half-plane of directions with a positive component along θ_o is blocked. The
commanded velocity v is replaced by its best (Euclidean) projection u onto the allowed set:
for one contact, the component parallel to the obstacle; for several contacts, the
projection onto the intersection of the free half-planes, so the robot slides along the
obstacle, or stops in a corner.

Touch sectors follow the sensing contract: sector k covers local bearings
[-π + 2πk/N_T, -π + 2π(k+1)/N_T); its centre is the contact direction used here.

>>> ux, uy = slide_velocity((1.0, 1.0), [0.0])   # wall straight ahead: keep the y part
>>> round(ux, 9), round(uy, 9)
(0.0, 1.0)
>>> slide_velocity((-1.0, 0.0), [0.0])           # moving away from the contact is free
(-1.0, 0.0)
"""

from __future__ import annotations

import functools
import math
from typing import Iterable, Sequence

__all__ = ["sector_centres", "obstacle_sectors", "obstacle_directions", "slide_velocity"]


@functools.lru_cache(maxsize=16)
def sector_centres(n_touch: int) -> tuple[float, ...]:
    """Centre bearing (rad, own frame) of each of the ``n_touch`` touch sectors.

    Cached: every robot asks for them at every tick (about a sixth of an agent's step on
    a 270-robot map before).
    """
    return tuple(-math.pi + 2.0 * math.pi * (k + 0.5) / n_touch for k in range(n_touch))


def obstacle_directions(
    touch: Sequence[bool],
    neighbour_bearings: Iterable[float] = (),
    exclude_robots: bool = True,
) -> list[float]:
    """Contact directions (rad, own frame) of the active touch sectors.

    With ``exclude_robots`` a sector in which a neighbour robot is visible is taken as a
    contact with that robot, not with an obstacle (dissertation §3.3.1, case i: "there are
    no robots visible in the direction of the activated touch sensor").
    """
    centres = sector_centres(len(touch)) if touch else ()
    return [centres[k] for k in obstacle_sectors(touch, neighbour_bearings, exclude_robots)]


def obstacle_sectors(
    touch: Sequence[bool],
    neighbour_bearings: Iterable[float] = (),
    exclude_robots: bool = True,
) -> list[int]:
    """Indices of the touch sectors :func:`obstacle_directions` takes as obstacle contacts.

    >>> obstacle_sectors([True, False, True, False], [math.pi / 2 + 0.1])
    [0]
    """
    n = len(touch)
    if n == 0:
        return []
    width = 2.0 * math.pi / n
    seen = [0] * n
    if exclude_robots:
        for b in neighbour_bearings:
            k = int(math.floor((math.remainder(b, 2 * math.pi) + math.pi) / width)) % n
            seen[k] = 1
    return [k for k in range(n) if touch[k] and not seen[k]]


def slide_velocity(v: tuple[float, float], contacts: Sequence[float], max_iter: int = 20) -> tuple[float, float]:
    """Best projection of ``v`` into the set of directions free of every contact.

    Parameters
    ----------
    v : tuple[float, float]
        Commanded velocity (m/s, own frame).
    contacts : Sequence[float]
        Contact directions θ_o (rad, own frame); each forbids velocities with a positive
        component along (cos θ_o, sin θ_o).

    Returns
    -------
    tuple[float, float]
        The Euclidean projection of ``v`` onto the cone {u : uᵀn_o ≤ 0 for every contact},
        computed by cyclic projections onto the half-planes (Dykstra's algorithm, exact
        for this convex cone); (0, 0) in a corner that blocks every component.

    References
    ----------
    Dissertation §3.3.2, Fig 3.9b.
    """
    normals = [(math.cos(a), math.sin(a)) for a in contacts]
    if not normals:
        return float(v[0]), float(v[1])
    x = [float(v[0]), float(v[1])]
    incr = [[0.0, 0.0] for _ in normals]
    for _ in range(max_iter):
        changed = False
        for k, (nx, ny) in enumerate(normals):
            yx, yy = x[0] + incr[k][0], x[1] + incr[k][1]
            d = yx * nx + yy * ny
            px, py = (yx - d * nx, yy - d * ny) if d > 0.0 else (yx, yy)
            incr[k] = [yx - px, yy - py]
            if abs(px - x[0]) + abs(py - x[1]) > 1e-12:
                changed = True
            x = [px, py]
        if not changed:
            break
    # Numerical safety: never return a component into any contact.
    for nx, ny in normals:
        if x[0] * nx + x[1] * ny > 1e-9:
            return 0.0, 0.0
    return x[0], x[1]
