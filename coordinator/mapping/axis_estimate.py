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
0.8 links. On mapping-office the plain growth closes over the 0.2 m walls between the
rooms and the corridor (robots stand close on both sides) and the correlation is 0.46;
with the growth cut between places more than 3 links apart in the history
(``cut_hops``, :func:`grown_floor`) it is 0.70. Bearings and touch only: the coordinator
still never sees a position.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["AxisEstimate", "estimate_axis", "covered_mask", "touched_cells", "grown_floor"]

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


def touched_cells(walls: NDArray[np.float64], origin: NDArray[np.float64], shape: tuple[int, int],
                  cell: float, radius: float) -> NDArray[np.bool_]:
    """Raster (as :func:`covered_mask`) of the cells whose centre lies within ``radius`` of
    one of the (P, 2) points ``walls``.

    >>> m = touched_cells(np.array([[0.5, 0.5]]), np.zeros(2), (4, 4), 0.25, 0.2)
    >>> int(m.sum()), bool(m[1, 1]), bool(m[0, 0])
    (4, True, False)
    """
    from scipy.spatial import cKDTree

    ci, cj = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    centres = np.column_stack([origin[0] + cell * (ci.ravel() + 0.5), origin[1] + cell * (cj.ravel() + 0.5)])
    d, _ = cKDTree(walls).query(centres, distance_upper_bound=radius)
    return (d <= radius).reshape(shape)


def grown_floor(mask: NDArray[np.bool_], cells: float, pos: Mapping[Hashable, NDArray[np.float64]],
                edges: Iterable[tuple[Hashable, Hashable]], origin: NDArray[np.float64], cell: float,
                cut_hops: int) -> NDArray[np.bool_]:
    """``mask`` grown by ``cells`` cells, except along the middle of a gap whose two sides
    are floor near places more than ``cut_hops`` links apart in the history.

    A wall thinner than twice the growth (the office's 0.2 m walls between a room and the
    corridor, robots standing close on both sides) vanishes from a plainly grown raster, and
    the axis of the merged floor runs along the wall. The two sides' places never saw each
    other, though: the way from one to the other goes round through a door. A grown cell
    whose nearest floor cell and a neighbour's nearest floor cell lie on opposite sides of
    it, near places more than ``cut_hops`` links apart, is left out, so the raster keeps a
    wall of one or two cells there.

    Two strips of floor 0.6 apart, grown by 0.35 each, with a row of places on each:

    >>> pos = {(i, s): np.array([0.25 * i, 0.6 * s]) for i in range(9) for s in (-1, 1)}
    >>> edges = [((i, s), (i + 1, s)) for i in range(8) for s in (-1, 1)]
    >>> m = np.zeros((40, 40), bool); m[:, :14] = True; m[:, 26:] = True  # two strips, 0.6 apart
    >>> origin = np.array([0.0, -1.0]); cell = 0.05
    >>> seen = edges + [((i, -1), (i, 1)) for i in range(9)]  # the two rows saw each other
    >>> plain = grown_floor(m, 7, pos, seen, origin, cell, 3)
    >>> cut = grown_floor(m, 7, pos, edges, origin, cell, 3)
    >>> bool(plain[:, 14:26].all()), bool(cut[20, 14:26].all()), int((~cut[20, 14:26]).sum()) <= 2
    (True, False, True)
    """
    from scipy import ndimage
    from scipy.spatial import cKDTree

    import networkx as nx

    dist, (bx, by) = ndimage.distance_transform_edt(~mask, return_indices=True)
    grown = mask | (dist <= cells)
    keys = list(pos)
    tree = cKDTree(np.array([pos[k] for k in keys]).reshape(-1, 2))
    graph = nx.Graph()
    graph.add_nodes_from(keys)
    graph.add_edges_from((a, b) for a, b in edges if a in pos and b in pos)
    near: dict[int, set[int]] = {}
    index = {k: i for i, k in enumerate(keys)}

    def within(i: int) -> set[int]:
        if i not in near:
            near[i] = {index[k] for k in nx.single_source_shortest_path_length(graph, keys[i], cutoff=cut_hops)}
        return near[i]

    ci, cj = np.meshgrid(np.arange(mask.shape[0]), np.arange(mask.shape[1]), indexing="ij")
    cut = np.zeros_like(mask)
    band = grown & ~mask
    for dx, dy in ((1, 0), (0, 1)):
        sx = np.roll(bx, (-dx, -dy), (0, 1))
        sy = np.roll(by, (-dx, -dy), (0, 1))
        nb = np.roll(band, (-dx, -dy), (0, 1))
        opposite = (bx - ci) * (sx - ci) + (by - cj) * (sy - cj) <= 0
        cand = band & nb & opposite & ((bx != sx) | (by != sy))
        if not cand.any():
            continue
        a = np.column_stack([origin[0] + cell * (bx[cand] + 0.5), origin[1] + cell * (by[cand] + 0.5)])
        b = np.column_stack([origin[0] + cell * (sx[cand] + 0.5), origin[1] + cell * (sy[cand] + 0.5)])
        _, pa = tree.query(a)
        _, pb = tree.query(b)
        far = np.array([q not in within(p) for p, q in zip(pa.tolist(), pb.tolist())], dtype=bool)
        cut[ci[cand][far], cj[cand][far]] = True
    return grown & ~cut


def estimate_axis(xy: XY, edges: Iterable[tuple[Hashable, Hashable]], triangles: Iterable[tuple[Hashable, ...]],
                  grow: float = 0.35, min_clearance: float = 0.3, cell: float = 0.05,
                  max_side: float = 1.6, min_apart: float = 1.0, walls: ArrayLike | None = None,
                  wall_radius: float = 0.2, cut_hops: int = 0) -> AxisEstimate:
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
    cut_hops : int
        0 = off. Else the growth does not bridge a gap between floor near two places more
        than this many links apart in the history (:func:`grown_floor`).
    walls : array_like, optional
        (P, 2) touch points in the layout frame (a little way into the wall a robot
        touched, :func:`coordinator.mapping.free_loops.obstacle_points`): a disc of
        ``wall_radius`` links round each is taken out of the covered floor.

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
    if grow > 0 and cut_hops > 0:
        mask = grown_floor(mask, grow / cell, pos, edges, origin, size, cut_hops)
    elif grow > 0:
        mask = ndimage.binary_dilation(mask, iterations=max(1, int(round(grow / cell))))
    if walls is not None and wall_radius > 0 and len(np.asarray(walls)):
        mask &= ~touched_cells(np.asarray(walls, dtype=float).reshape(-1, 2), origin, shape, size, wall_radius * link)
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
