"""Rough count of the robots needed to build the whole APGVG: n ≈ W + βL (dissertation
§4.2.3, eq. 4.1–4.3, Fig 4.8).

``W`` is the width of the environment across the main flow of the robots, ``L`` its length
along it, both in average robot separations κ·r_v, and β the average number of GVG
branches across the flow. This is a *planning estimate* printed by the launcher before a
run from the map it is given; no robot ever uses it.

How the map is read (the text leaves it informal):

* flow direction: from the source spot towards the centroid of the free space (the swarm
  enters at the source), or the long side of the bounding box when there is no source;
* ``L``: extent of the free space along the flow, divided by κ·r_v;
* ``W``: mean free length of the lines across the flow, divided by κ·r_v;
* β: mean number of free intervals on those lines (each corridor between obstacles carries
  one GVG branch; β = 1 for an obstacle-free room, Fig 4.8).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

__all__ = ["RobotEstimate", "estimate_robots"]


@dataclass(frozen=True)
class RobotEstimate:
    """The figures of §4.2.3 for one map.

    Attributes
    ----------
    n : float
        Estimated robot count W + βL.
    width, length : float
        W and L in robot separations.
    beta : float
        Mean number of GVG branches across the flow.
    separation : float
        κ·r_v (m).
    direction : tuple[float, float]
        Unit flow direction (world frame).
    """

    n: float
    width: float
    length: float
    beta: float
    separation: float
    direction: tuple[float, float]


def _pieces(geom: BaseGeometry) -> list[BaseGeometry]:
    if geom.is_empty:
        return []
    if hasattr(geom, "geoms"):
        return [g for g in geom.geoms if g.length > 0]
    return [geom] if geom.length > 0 else []


def estimate_robots(
    world_map: Any, r_v: float = 1.0, kappa: float = 0.9, samples: int = 200, source: str = "source"
) -> RobotEstimate:
    """Estimate n ≈ W + βL for a map (§4.2.3).

    Parameters
    ----------
    world_map : swarm_maps.model.WorldMap
        Anything with a shapely ``polygon`` (free space) and a ``spots`` mapping.
    r_v : float
        Visibility radius (m).
    kappa : float
        Average robot separation as a fraction of r_v (coverage places robots a little
        inside r_v).
    samples : int
        Number of cross lines for W and β.
    source : str
        Name of the spot the swarm enters from.

    Returns
    -------
    RobotEstimate

    Examples
    --------
    An obstacle-free 10 m × 4 m room entered from its short side (β = 1):

    >>> class M:
    ...     polygon = Polygon([(0, 0), (10, 0), (10, 4), (0, 4)])
    ...     spots = {"source": (0.2, 2.0)}
    >>> e = estimate_robots(M(), r_v=1.0, kappa=1.0)
    >>> round(e.width, 1), round(e.length, 1), round(e.beta, 2), round(e.n)
    (4.0, 10.0, 1.0, 14)
    """
    poly: Polygon = world_map.polygon
    spots = getattr(world_map, "spots", {}) or {}
    centroid = np.array(poly.centroid.coords[0])
    if source in spots:
        d = centroid - np.asarray(spots[source], dtype=float)
    else:
        xmin, ymin, xmax, ymax = poly.bounds
        d = np.array([1.0, 0.0]) if xmax - xmin >= ymax - ymin else np.array([0.0, 1.0])
    norm = float(np.hypot(*d))
    u = d / norm if norm > 1e-9 else np.array([1.0, 0.0])
    v = np.array([-u[1], u[0]])
    pts = np.asarray(poly.exterior.coords)
    along, across = pts @ u, pts @ v
    t0, t1 = float(along.min()), float(along.max())
    c0, c1 = float(across.min()) - 1.0, float(across.max()) + 1.0
    sep = kappa * r_v
    widths: list[float] = []
    branches: list[int] = []
    for t in np.linspace(t0, t1, samples + 2)[1:-1]:
        a, b = t * u + c0 * v, t * u + c1 * v
        pieces = _pieces(poly.intersection(LineString([tuple(a), tuple(b)])))
        if pieces:
            widths.append(sum(p.length for p in pieces))
            branches.append(len(pieces))
    width = float(np.mean(widths)) / sep if widths else 0.0
    beta = float(np.mean(branches)) if branches else 0.0
    length = (t1 - t0) / sep
    return RobotEstimate(width + beta * length, width, length, beta, sep, (float(u[0]), float(u[1])))
