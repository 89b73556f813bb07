"""A raster of free space that knows which cells observers see (shared by the truth metrics).

Cells are the squares of side ``resolution`` whose centres lie in free space. A cell is seen by
an observer at x when its centre is within radius r of x and the segment between them crosses
no wall (dissertation §3.2: visibility disks with line of sight; §6.1.1: sensor footprint
O(p) of a pursuer).

>>> from swarm_maps.catalogue import CATALOGUE
>>> vr = VisibilityRaster(CATALOGUE["quick-room"][0](), resolution=0.1)
>>> vr.n_cells
750
>>> int(vr.seen(np.array([[1.5, 1.25]]), 0.5).sum())   # ≈ π·0.5²/0.01 = 78.5
78
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from swarm_maps.model import WorldMap
from world_server.geometry import WallIndex

__all__ = ["VisibilityRaster"]


class VisibilityRaster:
    """Free-space cells of a map and a vectorised "who sees which cell" query.

    Parameters
    ----------
    world_map : WorldMap
        The environment.
    resolution : float
        Cell side in metres (default 0.05).
    """

    def __init__(self, world_map: WorldMap, resolution: float = 0.05) -> None:
        if not resolution > 0:
            raise ValueError(f"raster: resolution={resolution} must be positive (metres)")
        self.world_map = world_map
        self.resolution = float(resolution)
        xmin, ymin, xmax, ymax = world_map.bounds
        self.x0, self.y0 = xmin, ymin
        self.nx = max(1, int(np.ceil((xmax - xmin) / resolution)))
        self.ny = max(1, int(np.ceil((ymax - ymin) / resolution)))
        gx, gy = np.meshgrid(xmin + (np.arange(self.nx) + 0.5) * resolution, ymin + (np.arange(self.ny) + 0.5) * resolution)
        centres = np.column_stack([gx.ravel(), gy.ravel()])
        free = world_map.contains(centres)
        self.free_mask = free.reshape(self.ny, self.nx)
        self.cells = centres[free]
        self.flat_index = np.flatnonzero(free)  # raster index (row-major) of each free cell
        self.n_cells = len(self.cells)
        self.walls = WallIndex(world_map.segments(), cell=0.5)
        self._tree = cKDTree(self.cells) if self.n_cells else None
        self._cell_lb = self.walls.clearance_lb(self.cells)

    def seen(self, observers_xy: NDArray[np.float64], r: float) -> NDArray[np.bool_]:
        """Boolean mask over cells: seen by at least one observer within ``r`` (m), line of sight."""
        out = np.zeros(self.n_cells, dtype=bool)
        obs = np.asarray(observers_xy, dtype=float).reshape(-1, 2)
        if len(obs) == 0 or self._tree is None:
            return out
        sdm = cKDTree(obs).sparse_distance_matrix(self._tree, float(r), output_type="ndarray")
        if len(sdm) == 0:
            return out
        oi, ci = sdm["i"].astype(np.int64), sdm["j"].astype(np.int64)
        obs_lb = self.walls.clearance_lb(obs)
        clear = ~self.walls.blocked(obs[oi], self.cells[ci], obs_lb[oi], self._cell_lb[ci])
        out[ci[clear]] = True
        return out

    def to_grid(self, values: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """A per-cell mask as a (ny, nx) raster (row 0 at ``ymin``); non-free cells False."""
        grid = np.zeros(self.ny * self.nx, dtype=bool)
        grid[self.flat_index] = values
        return grid.reshape(self.ny, self.nx)
