"""Sampled medial axis of the free space (ground truth for the APGVG of dissertation ch. 4).

The medial axis of W is the set of centres of maximal discs in W, i.e. the points with two or
more nearest boundary points. The GVG that chapter 4 approximates with robots is made of these
points, so "its robots lie near the true medial axis" (DESIGN §9) is measured with
:func:`distance_to_medial_axis`.

Method: sample the walls every ``spacing`` metres, take the Voronoi diagram of the samples and
keep the Voronoi vertices that lie in free space and whose generating samples a, b are seen
from the vertex v under an angle ∠avb ≥ ``min_angle`` (the "object angle" filter, which drops
the spurious ridges between neighbouring samples of one wall). A ridge between two samples
far apart can be long with no vertex inside it: below a door in a thin wall the two jamb
corners are the nearest boundary points of every point on the door's centre line, and the
axis there is one ridge from the passage to the middle of the room. So each ridge is also
sampled every ``spacing`` along the part that passes the filter (the points of the bisector
of a, b within |ab|/2 · cot(min_angle/2) of their midpoint) and has at least ``spacing`` of
clearance. Points are then thinned to one per ``spacing``.

>>> from swarm_maps.catalogue import CATALOGUE
>>> ax = medial_axis(CATALOGUE["open-rect"][0](width=4.0, height=2.0), spacing=0.05)
>>> bool(np.all(np.abs(ax.points[(ax.points[:, 0] > 1.2) & (ax.points[:, 0] < 2.8), 1] - 1.0) < 0.03))
True
>>> ax.distance([[2.0, 1.0], [2.0, 0.5]]).round(1).tolist()
[0.0, 0.5]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import Voronoi, cKDTree

from swarm_maps.model import WorldMap

__all__ = ["MedialAxis", "medial_axis", "medial_axis_points", "distance_to_medial_axis"]


def _boundary_samples(world_map: WorldMap, spacing: float) -> NDArray[np.float64]:
    seg = world_map.segments()
    out = []
    for x1, y1, x2, y2 in seg:
        n = max(1, int(np.ceil(np.hypot(x2 - x1, y2 - y1) / spacing)))
        t = np.arange(n) / n
        out.append(np.column_stack([x1 + (x2 - x1) * t, y1 + (y2 - y1) * t]))
    return np.vstack(out)


@dataclass(frozen=True)
class MedialAxis:
    """Sampled medial-axis points ``points`` (K, 2) and their clearance ``radius`` (K,) in metres."""

    points: NDArray[np.float64]
    radius: NDArray[np.float64]

    def distance(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Distance in metres from each of the (N, 2) points ``xy`` to the nearest axis sample."""
        q = np.asarray(xy, dtype=float).reshape(-1, 2)
        if len(self.points) == 0:
            return np.full(len(q), np.inf)
        d, _ = cKDTree(self.points).query(q)
        return np.asarray(d, dtype=float)


def _ridge_points(v1: NDArray[np.float64], v2: NDArray[np.float64], a: NDArray[np.float64],
                  b: NDArray[np.float64], spacing: float, min_angle: float) -> NDArray[np.float64]:
    """Points every ``spacing`` along each Voronoi ridge v1–v2 of samples a, b, on the part
    where a and b are seen under at least ``min_angle`` (within |ab|/2·cot(min_angle/2) of
    the midpoint of ab along the bisector).

    >>> _ridge_points(np.array([[0.0, -5.0]]), np.array([[0.0, 5.0]]), np.array([[-1.0, 0.0]]),
    ...               np.array([[1.0, 0.0]]), 0.5, np.pi / 2)[:, 1].tolist()
    [-1.0, -0.5, 0.0, 0.5, 1.0]
    """
    mid = (a + b) / 2
    half = np.hypot(*(b - a).T) / 2 / np.tan(min_angle / 2)
    d = v2 - v1
    length = np.hypot(*d.T)
    ok = length > 1e-12
    u = np.zeros_like(d)
    u[ok] = d[ok] / length[ok, None]
    # the ridge runs along the bisector: its parameter s (from v1) of the midpoint
    s_mid = np.einsum("ij,ij->i", mid - v1, u)
    lo = np.maximum(0.0, s_mid - half)
    hi = np.minimum(length, s_mid + half)
    n = np.where(ok & (hi >= lo), np.floor((hi - lo) / spacing).astype(int) + 1, 0)
    n = np.minimum(n, 10_000)
    if not n.sum():
        return np.zeros((0, 2))
    ridge = np.repeat(np.arange(len(n)), n)
    step = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    t = lo[ridge] + spacing * step
    return v1[ridge] + t[:, None] * u[ridge]


def medial_axis(world_map: WorldMap, spacing: float = 0.05, min_angle: float = np.pi / 2) -> MedialAxis:
    """Sample the medial axis of ``world_map``'s free space (see module doc).

    Parameters
    ----------
    spacing : float
        Boundary sampling step and thinning distance in metres (default 0.05).
    min_angle : float
        Object-angle threshold in radians (default π/2).
    """
    samples = _boundary_samples(world_map, spacing)
    vor = Voronoi(samples)
    ridges = np.asarray(vor.ridge_points)
    verts = np.asarray(vor.ridge_vertices)
    finite = np.all(verts >= 0, axis=1)
    ridges, verts = ridges[finite], verts[finite]
    a, b = samples[ridges[:, 0]], samples[ridges[:, 1]]
    cand_v = np.concatenate([verts[:, 0], verts[:, 1]])
    cand_a = np.concatenate([a, a])
    cand_b = np.concatenate([b, b])
    v = vor.vertices[cand_v]
    ua, ub = cand_a - v, cand_b - v
    cosang = np.einsum("ij,ij->i", ua, ub) / np.maximum(np.hypot(*ua.T) * np.hypot(*ub.T), 1e-12)
    keep = cosang <= np.cos(min_angle)
    idx = np.unique(cand_v[keep])
    pts = vor.vertices[idx]
    pts = pts[world_map.contains(pts)]
    along = _ridge_points(vor.vertices[verts[:, 0]], vor.vertices[verts[:, 1]], a, b, spacing, min_angle)
    if len(along):
        along = along[world_map.contains(along)]
        along = along[world_map.clearance(along) >= spacing]
        pts = np.vstack([pts, along])
    if len(pts) == 0:
        return MedialAxis(np.zeros((0, 2)), np.zeros(0))
    # thin to one point per spacing (grid snapping keeps it deterministic)
    key = np.floor(pts / spacing).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    pts = pts[np.sort(first)]
    return MedialAxis(pts, world_map.clearance(pts))


def medial_axis_points(world_map: WorldMap, spacing: float = 0.05, min_angle: float = np.pi / 2) -> NDArray[np.float64]:
    """The (K, 2) sampled medial-axis points of :func:`medial_axis`."""
    return medial_axis(world_map, spacing, min_angle).points


def distance_to_medial_axis(world_map: WorldMap | MedialAxis, points: ArrayLike, spacing: float = 0.05) -> NDArray[np.float64]:
    """Distance (m) from each of the (N, 2) ``points`` to the medial axis of the free space."""
    axis = world_map if isinstance(world_map, MedialAxis) else medial_axis(world_map, spacing)
    return axis.distance(points)
