"""Sampled medial axis of the free space (ground truth for the APGVG of dissertation ch. 4).

The medial axis of W is the set of centres of maximal discs in W, i.e. the points with two or
more nearest boundary points. The GVG that chapter 4 approximates with robots is made of these
points, so "its robots lie near the true medial axis" (DESIGN §9) is measured with
:func:`distance_to_medial_axis`.

Method: sample the walls every ``spacing`` metres, take the Voronoi diagram of the samples and
keep the Voronoi vertices that lie in free space and whose generating samples a, b are seen
from the vertex v under an angle ∠avb ≥ ``min_angle`` (the "object angle" filter, which drops
the spurious ridges between neighbouring samples of one wall). Vertices are then thinned to one
per ``spacing``.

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
