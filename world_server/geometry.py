"""Batched segment–wall geometry on a uniform grid (line of sight, contacts, tunnelling).

:class:`WallIndex` splits the map's wall segments into pieces no longer than one grid cell and
files each piece under the cells its bounding box touches (a CSR table). A batch of query
segments is expanded, with numpy only, into (query, piece) candidates from the cells each
query's bounding box touches, and the candidates get an exact orientation test. Nothing loops
over pairs in Python.

Most queries never reach the exact test: a raster of the walls at resolution h gives, through
a Euclidean distance transform, a lower bound lb(x) on every point's distance to the nearest
wall (the distance to a set is 1-Lipschitz, so lb = EDT − 2h is safe). A segment p→q with
lb(p) + lb(q) > |pq| is covered by two wall-free discs and cannot meet a wall.

>>> import numpy as np
>>> walls = np.array([[1.0, -1.0, 1.0, 1.0]])          # a wall on x = 1
>>> idx = WallIndex(walls, cell=0.5)
>>> idx.blocked(np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([[2.0, 0.0], [0.5, 0.5]])).tolist()
[True, False]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import distance_transform_edt

__all__ = ["WallIndex", "wrap_angle"]

F = NDArray[np.float64]
I = NDArray[np.int64]


def wrap_angle(a: F | float) -> F:
    """Wrap angles (radians) to [-π, π); the convention of dissertation §3.1 (reading note 1).

    >>> wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi / 2])).round(4).tolist()
    [-3.1416, -3.1416, -1.5708]
    """
    w = np.mod(np.asarray(a, dtype=float) + np.pi, 2 * np.pi) - np.pi
    return np.where(w >= np.pi, w - 2 * np.pi, w)


def _expand(counts: I) -> tuple[I, I]:
    """For counts c_i return (owner, rank) arrays: owner repeats i c_i times, rank 0..c_i-1."""
    owner = np.repeat(np.arange(len(counts)), counts)
    if len(owner) == 0:
        return owner, owner
    starts = np.cumsum(counts) - counts
    rank = np.arange(len(owner)) - np.repeat(starts, counts)
    return owner, rank


class WallIndex:
    """Uniform-grid index of wall segments.

    Parameters
    ----------
    segments : (M, 4) array
        Wall segments ``x1, y1, x2, y2`` in metres.
    cell : float
        Grid cell size in metres (about half the sensing radius works well).
    """

    def __init__(self, segments: F, cell: float = 0.5, clearance_step: float | None = None) -> None:
        seg = np.asarray(segments, dtype=float).reshape(-1, 4)
        self.segments = seg
        self.cell = float(cell)
        lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
        n = np.maximum(1, np.ceil(lengths / self.cell).astype(np.int64))
        owner, rank = _expand(n)
        t0 = (rank / n[owner])[:, None]
        t1 = ((rank + 1) / n[owner])[:, None]
        a, b = seg[owner, :2], seg[owner, 2:]
        self.pieces = np.hstack([a + (b - a) * t0, a + (b - a) * t1])
        self._px1, self._py1, self._px2, self._py2 = (np.ascontiguousarray(c) for c in self.pieces.T)
        self.piece_owner = owner
        pts = np.vstack([seg[:, :2], seg[:, 2:]]) if len(seg) else np.zeros((1, 2))
        pad = self.cell
        self.x0, self.y0 = pts.min(axis=0) - pad
        hi = pts.max(axis=0) + pad
        self.nx = int(np.ceil((hi[0] - self.x0) / self.cell)) + 1
        self.ny = int(np.ceil((hi[1] - self.y0) / self.cell)) + 1
        cx0, cy0, cx1, cy1 = self._cell_box(self.pieces[:, :2], self.pieces[:, 2:], 0.0)
        cells, piece = self._cells_of(cx0, cy0, cx1, cy1)
        order = np.argsort(cells, kind="stable")
        self._piece_of = piece[order]
        counts = np.bincount(cells, minlength=self.nx * self.ny)
        self._start = np.concatenate([[0], np.cumsum(counts)])
        # 2 x 2 blocks: pieces of cells (cx..cx+1, cy..cy+1) under block (cx, cy), so a query
        # whose bounding box spans at most 2 x 2 cells needs a single lookup
        cx, cy = cells % self.nx, cells // self.nx
        bx = np.concatenate([cx, cx - 1, cx, cx - 1])
        by = np.concatenate([cy, cy, cy - 1, cy - 1])
        bp = np.tile(piece, 4)
        ok = (bx >= 0) & (by >= 0)
        key = np.unique((by[ok] * self.nx + bx[ok]) * max(1, len(self.pieces)) + bp[ok])
        blocks = key // max(1, len(self.pieces))
        self._block_piece = key % max(1, len(self.pieces))
        self._block_start = np.concatenate([[0], np.cumsum(np.bincount(blocks, minlength=self.nx * self.ny))])
        self._build_clearance(clearance_step)

    def _build_clearance(self, step: float | None) -> None:
        """Raster of lower bounds of the distance to the nearest wall (see module doc)."""
        w, h = self.nx * self.cell, self.ny * self.cell
        if step is None:
            step = max(0.025, float(np.sqrt(w * h / 4.0e6)))
        self._h = float(step)
        gw, gh = int(np.ceil(w / self._h)) + 1, int(np.ceil(h / self._h)) + 1
        seg = self.segments
        walls = np.zeros((gh, gw), dtype=bool)
        if len(seg):
            lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
            n = np.maximum(1, np.ceil(lengths / (self._h / 2)).astype(np.int64)) + 1
            owner, rank = _expand(n)
            t = (rank / (n[owner] - 1))[:, None]
            pts = seg[owner, :2] + (seg[owner, 2:] - seg[owner, :2]) * t
            ix = np.clip(((pts[:, 0] - self.x0) / self._h).astype(np.int64), 0, gw - 1)
            iy = np.clip(((pts[:, 1] - self.y0) / self._h).astype(np.int64), 0, gh - 1)
            walls[iy, ix] = True
            edt = distance_transform_edt(~walls) * self._h
        else:
            edt = np.full((gh, gw), np.inf)
        # sample spacing h/2 puts every wall point within h/4 of a sample, a sample within
        # h/√2 of its cell centre, and a query within h/√2 of its cell centre: 1.67 h < 2 h
        self._lb = np.maximum(edt - 2.0 * self._h, 0.0).astype(np.float32)
        # flat float64 copy with a ring of zeros (points off the raster land on it), already
        # scaled by (1 − 1e-6): float32 rounding must not raise the bound
        padded = np.zeros((gh + 2, gw + 2))
        padded[1:-1, 1:-1] = self._lb.astype(np.float64) * (1.0 - 1e-6)
        self._lb_flat = padded.ravel()
        self._lb_lo = np.array([self.x0 - self._h, self.y0 - self._h])
        self._lb_max = np.array([gw + 1, gh + 1], dtype=np.int64)

    def clearance_lb(self, points: F) -> F:
        """A lower bound (m) on the distance from each of the (N, 2) ``points`` to any wall."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        g = np.floor((pts - self._lb_lo) / self._h)
        np.fmax(g, 0, out=g)  # fmax/fmin also send NaN to the zero ring
        np.fmin(g, self._lb_max, out=g)
        cell = g.astype(np.int64)
        return self._lb_flat[cell[:, 1] * (self._lb_max[0] + 1) + cell[:, 0]]

    # ---------------------------------------------------------------- grid helpers
    def _cell_box(self, p: F, q: F, margin: float) -> tuple[I, I, I, I]:
        org = np.array([self.x0, self.y0])
        top = np.array([self.nx - 1, self.ny - 1])
        lo = np.floor((np.minimum(p, q) - margin - org) / self.cell)
        hi = np.floor((np.maximum(p, q) + margin - org) / self.cell)
        for b in (lo, hi):
            np.maximum(b, 0, out=b)
            np.minimum(b, top, out=b)
        lo, hi = lo.astype(np.int64), hi.astype(np.int64)
        return lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1]

    def _cells_of(self, cx0: I, cy0: I, cx1: I, cy1: I) -> tuple[I, I]:
        """All (cell, owner) pairs of the boxes [cx0..cx1] × [cy0..cy1]."""
        w = cx1 - cx0 + 1
        h = cy1 - cy0 + 1
        owner, rank = _expand(w * h)
        cx = cx0[owner] + rank % w[owner]
        cy = cy0[owner] + rank // w[owner]
        return cy * self.nx + cx, owner

    def candidates(self, p: F, q: F, margin: float = 0.0) -> tuple[I, I]:
        """Distinct (query, piece) pairs whose grid cells meet the bounding box of p→q (+ margin)."""
        if len(p) == 0 or len(self.pieces) == 0:
            e = np.zeros(0, dtype=np.int64)
            return e, e
        cx0, cy0, cx1, cy1 = self._cell_box(p, q, margin)
        small = (cx1 - cx0 <= 1) & (cy1 - cy0 <= 1)
        # fast path: one 2 x 2 block per query
        qs = np.flatnonzero(small)
        blk = cy0[qs] * self.nx + cx0[qs]
        counts = self._block_start[blk + 1] - self._block_start[blk]
        row, rank = _expand(counts)
        piece_s = self._block_piece[self._block_start[blk[row]] + rank]
        query_s = qs[row]
        if small.all():
            return query_s, piece_s
        big = np.flatnonzero(~small)
        cells, owner = self._cells_of(cx0[big], cy0[big], cx1[big], cy1[big])
        counts = self._start[cells + 1] - self._start[cells]
        row, rank = _expand(counts)
        piece_b = self._piece_of[self._start[cells[row]] + rank]
        # a piece spanning several cells of one long query appears once per cell: dedupe
        key = np.unique(big[owner[row]] * len(self.pieces) + piece_b)
        return np.concatenate([query_s, key // len(self.pieces)]), np.concatenate([piece_s, key % len(self.pieces)])

    # ---------------------------------------------------------------- queries
    def blocked(self, p: F, q: F, lb_p: F | None = None, lb_q: F | None = None) -> NDArray[np.bool_]:
        """Which of the segments p[i]→q[i] ((N, 2) arrays) meet a wall (touching counts).

        ``lb_p``, ``lb_q`` are optional known lower bounds of the endpoints' wall clearance
        (default: :meth:`clearance_lb`).
        """
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        q = np.asarray(q, dtype=float).reshape(-1, 2)
        out = np.zeros(len(p), dtype=bool)
        lp = self.clearance_lb(p) if lb_p is None else lb_p
        lq = self.clearance_lb(q) if lb_q is None else lb_q
        dx, dy = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]
        todo = np.flatnonzero(lp + lq <= np.sqrt(dx * dx + dy * dy))  # a filter: exact test follows
        if len(todo) == 0:
            return out
        p, q = p[todo], q[todo]
        qi, pi = self.candidates(p, q)
        if len(qi) == 0:
            return out
        ax, ay, bx, by = self._px1[pi], self._py1[pi], self._px2[pi], self._py2[pi]
        px, py = p[:, 0][qi], p[:, 1][qi]
        dx, dy = q[:, 0][qi] - px, q[:, 1][qi] - py
        ex, ey = bx - ax, by - ay
        apx, apy = ax - px, ay - py
        o1 = dx * apy - dy * apx
        o2 = dx * (by - py) - dy * (bx - px)
        o3 = ey * apx - ex * apy  # = e × (p − a)
        o4 = o3 + ex * dy - ey * dx  # = e × (q − a)
        hit = (o1 * o2 <= 0) & (o3 * o4 <= 0)
        collinear = (o1 == 0) & (o2 == 0)
        if collinear.any():  # overlap of the projections on the query's direction
            dd = dx * dx + dy * dy
            dd = np.where(dd > 0, dd, 1.0)
            ta = -(apx * dx + apy * dy) / dd
            tb = ((bx - px) * dx + (by - py) * dy) / dd
            overlap = (np.maximum(ta, tb) >= 0) & (np.minimum(ta, tb) <= 1)
            hit = np.where(collinear, overlap, hit)
        out[todo[qi[hit]]] = True
        return out

    def near(self, points: F, radius: float, lb: F | None = None) -> tuple[I, F, F]:
        """Walls within ``radius`` of each point: (point index, distance, world angle to wall).

        One row per (point, wall piece) within reach; the angle points from the point to the
        nearest point of that piece. ``lb``: the points' :meth:`clearance_lb`, if known.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        todo = np.flatnonzero((self.clearance_lb(pts) if lb is None else lb) <= radius)
        qi, pi = self.candidates(pts[todo], pts[todo], margin=radius)
        if len(qi) == 0:
            return qi, np.zeros(0), np.zeros(0)
        qi = todo[qi]
        a, b = self.pieces[pi, :2], self.pieces[pi, 2:]
        x = pts[qi]
        e = b - a
        ee = np.einsum("ij,ij->i", e, e)
        t = np.clip(np.einsum("ij,ij->i", x - a, e) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
        c = a + e * t[:, None]
        v = c - x
        dist = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])
        keep = dist <= radius
        return qi[keep], dist[keep], np.arctan2(v[keep, 1], v[keep, 0])
