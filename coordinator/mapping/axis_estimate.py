"""The coordinator's own estimate of the free space's medial axis, from the placement
history (extends dissertation §4.2: used after Algorithm 6 ends, :mod:`coordinator.mapping.tighten`).

Algorithm 6 computes each cycle's GVG on that cycle's robots only. With a finite swarm
the later cycles are bands one or two rows deep along the frontier, and their wavefronts
see only the walls the band touched: the finished map keeps loops that run along walls
(mapping-simple: robots 0.5 m from a wall where the medial axis is 1.5 m out). The
coordinator has more than the last complex, though: every place where a robot ever stood,
laid out in one frame from bearings alone (:func:`coordinator.mapping.free_loops.embed_places`;
on mapping-simple seed 1 the layout of the final places fits the truth to 6 cm median,
12 cm at worst, after a similarity). The floor the swarm covered is the union of the
history's triangles (three places that saw each other), and its boundary is where the
walls and obstacles are. This module

1. rasterises that covered floor in the layout frame, with the history's links (a corridor
   one robot wide holds a chain and no triangle), and grows it by ``grow`` links (robots
   stand a few decimetres off the walls they were blocked by);
2. takes the medial axis of the raster with the feature transform: a cell is on the axis
   when it and a neighbouring cell have nearest boundary cells that lie apart and on
   opposite sides of it (angle ≥ π/2, the object-angle filter of the ground truth's
   sampled axis), and its clearance is at least ``min_clearance`` links (the ragged edge
   of the raster makes short spurious ridges near the boundary).

Lengths are in units of the layout's median link (the layout is only defined up to scale).
On mapping-simple seed 1 the estimated axis points lie 0.11 m from the true axis (median,
0.46 m at the 90th percentile), and the estimated distance of the 82 kept robots to it
correlates 0.95 with the true one; every kept robot truly beyond r_v is estimated beyond
0.8 links. Bearings and touch only: the coordinator still never sees a position.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["AxisEstimate", "estimate_axis", "covered_mask"]

XY = Mapping[Hashable, tuple[float, float]]


@dataclass(frozen=True)
class AxisEstimate:
    """Estimated medial-axis points ``points`` (K, 2) in the layout frame, the layout's
    median link ``link``, and the covered-floor raster (``mask``, cell ``cell``, lower-left
    corner ``origin``)."""

    points: NDArray[np.float64]
    link: float
    mask: NDArray[np.bool_]
    cell: float
    origin: NDArray[np.float64]

    def distance(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Distance, in links, from each of the (N, 2) layout points to the nearest axis point."""
        from scipy.spatial import cKDTree

        q = np.asarray(xy, dtype=float).reshape(-1, 2)
        if not len(self.points):
            return np.full(len(q), np.inf)
        d, _ = cKDTree(self.points).query(q)
        return np.asarray(d, dtype=float) / self.link

    def covered(self, xy: ArrayLike) -> NDArray[np.bool_]:
        """Whether each of the (N, 2) layout points lies in the grown covered floor."""
        q = np.asarray(xy, dtype=float).reshape(-1, 2)
        ij = np.floor((q - self.origin) / self.cell).astype(int)
        ok = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < self.mask.shape[0]) & (ij[:, 1] < self.mask.shape[1])
        out = np.zeros(len(q), dtype=bool)
        out[ok] = self.mask[ij[ok, 0], ij[ok, 1]]
        return out


def covered_mask(triangles: NDArray[np.float64], origin: NDArray[np.float64], shape: tuple[int, int],
                 cell: float) -> NDArray[np.bool_]:
    """Raster (``shape``, cells of side ``cell`` from ``origin``) of the union of the (T, 3, 2)
    ``triangles``: a cell is in when its centre is inside one (or on its edge).

    >>> tri = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]])
    >>> m = covered_mask(tri, np.zeros(2), (4, 4), 0.25)
    >>> int(m.sum()), bool(m[0, 0]), bool(m[3, 3])
    (10, True, False)
    """
    mask = np.zeros(shape, dtype=bool)
    for tri in np.asarray(triangles, dtype=float).reshape(-1, 3, 2):
        lo = np.maximum(np.floor((tri.min(0) - origin) / cell).astype(int), 0)
        hi = np.minimum(np.ceil((tri.max(0) - origin) / cell).astype(int), np.array(shape))
        if np.any(hi <= lo):
            continue
        ii, jj = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
        px = origin[0] + cell * (ii + 0.5)
        py = origin[1] + cell * (jj + 0.5)
        a, b, c = tri
        d1 = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])
        d2 = (c[0] - b[0]) * (py - b[1]) - (c[1] - b[1]) * (px - b[0])
        d3 = (a[0] - c[0]) * (py - c[1]) - (a[1] - c[1]) * (px - c[0])
        inside = ((d1 >= 0) & (d2 >= 0) & (d3 >= 0)) | ((d1 <= 0) & (d2 <= 0) & (d3 <= 0))
        mask[ii[inside], jj[inside]] = True
    return mask


def estimate_axis(xy: XY, edges: Iterable[tuple[Hashable, Hashable]], triangles: Iterable[tuple[Hashable, ...]],
                  grow: float = 0.35, min_clearance: float = 0.3, cell: float = 0.05,
                  max_side: float = 1.6, min_apart: float = 1.0) -> AxisEstimate:
    """Medial axis of the covered floor of a placement history (see the module docstring).

    Parameters
    ----------
    xy : Mapping
        Layout position of every place.
    edges : iterable of pairs
        The history's links (places that saw each other): covered floor too, and their
        median length is the unit.
    triangles : iterable of triples
        The history's 3-cliques: covered floor. Triangles with a side longer than
        ``max_side`` links are left out (a layout error, not floor).
    grow, min_clearance, cell : float
        In links: how far the covered floor is grown, the least clearance of an axis cell,
        the raster's cell.

    Returns
    -------
    AxisEstimate

    Examples
    --------
    A corridor three links wide covered by a triangulated strip: the axis is its middle line.

    >>> pts = {(i, j): (1.0 * i, 1.0 * j) for i in range(21) for j in range(4)}
    >>> edges = [((i, j), (i + 1, j)) for i in range(20) for j in range(4)]
    >>> edges += [((i, j), (i, j + 1)) for i in range(21) for j in range(3)]
    >>> tris = [((i, j), (i + 1, j), (i, j + 1)) for i in range(20) for j in range(3)]
    >>> tris += [((i + 1, j), (i + 1, j + 1), (i, j + 1)) for i in range(20) for j in range(3)]
    >>> ax = estimate_axis(pts, edges, tris, grow=0.0)
    >>> mid = ax.points[(ax.points[:, 0] > 5) & (ax.points[:, 0] < 15)]
    >>> bool(len(mid) > 0 and np.all(np.abs(mid[:, 1] - 1.5) < 0.1))
    True
    >>> [round(float(d), 1) for d in ax.distance([[10.0, 1.5], [10.0, 0.0]]) * ax.link]
    [0.0, 1.5]
    """
    from scipy import ndimage

    pos = {k: np.asarray(v, dtype=float) for k, v in xy.items()}
    lengths = [float(np.hypot(*(pos[a] - pos[b]))) for a, b in edges if a in pos and b in pos]
    link = float(np.median(lengths)) if lengths else 1.0
    tri = [t for t in triangles if all(v in pos for v in t)]
    T = np.array([[pos[v] for v in t] for t in tri], dtype=float).reshape(-1, 3, 2)
    if len(T):
        side = np.max(np.hypot(*(T - np.roll(T, 1, axis=1)).transpose(2, 0, 1)), axis=1)
        T = T[side <= max_side * link]
    size = cell * link
    if not len(T):
        return AxisEstimate(np.zeros((0, 2)), link, np.zeros((1, 1), dtype=bool), size, np.zeros(2))
    margin = (grow + 2.0) * link
    origin = T.reshape(-1, 2).min(0) - margin
    shape = tuple(int(n) for n in np.ceil((T.reshape(-1, 2).max(0) + margin - origin) / size))
    mask = covered_mask(T, origin, shape, size)
    # and the links themselves: a corridor one robot wide holds a chain and no triangle
    for a, b in edges:
        if a in pos and b in pos and np.hypot(*(pos[a] - pos[b])) <= max_side * link:
            n = int(np.ceil(np.hypot(*(pos[a] - pos[b])) / size)) + 1
            seg = pos[a] + np.linspace(0.0, 1.0, n)[:, None] * (pos[b] - pos[a])
            ij = np.floor((seg - origin) / size).astype(int)
            mask[ij[:, 0], ij[:, 1]] = True
    if grow > 0:
        mask = ndimage.binary_dilation(mask, iterations=max(1, int(round(grow / cell))))
    clearance, (bx, by) = ndimage.distance_transform_edt(mask, return_indices=True)
    ci, cj = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    axis = np.zeros(shape, dtype=bool)
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        sx = np.roll(bx, (-dx, -dy), (0, 1))
        sy = np.roll(by, (-dx, -dy), (0, 1))
        apart = np.hypot(bx - sx, by - sy) * cell >= min_apart
        ux, uy, vx, vy = bx - ci, by - cj, sx - ci, sy - cj
        opposite = ux * vx + uy * vy <= 0
        axis |= mask & apart & opposite & (clearance * cell >= min_clearance)
    pts = np.column_stack([origin[0] + size * (ci[axis] + 0.5), origin[1] + size * (cj[axis] + 0.5)])
    return AxisEstimate(pts, link, mask, size, origin)
