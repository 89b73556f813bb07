"""Worst-case contamination of the free space during pursuit–evasion (dissertation §6.1.1).

Every point of W starts contaminated (an evader could be there). At each update the cells a
pursuer sees (within radius r, line of sight) become clear; then every unseen clear cell that
is connected to a contaminated cell through unseen cells becomes contaminated again, because
an arbitrarily fast evader can reach it (the evader space ℰ = W \\ ∪ O(p_i) and its paths τ).
A strategy is correct only if the contaminated fraction reaches zero (DESIGN §9).

Connectivity: free cells are joined to their 4 neighbours (left, right, up, down) unless the
segment between their centres crosses a wall, so thin walls never leak contamination;
diagonal neighbours are not joined.

>>> from swarm_maps.model import WorldMap
>>> corridor = WorldMap("c", ((0, 0), (6, 0), (6, 1), (0, 1)), (), {"source": (0.5, 0.5)})
>>> tr = ContaminationTracker(corridor, resolution=0.1, r=1.0)
>>> round(tr.update([[0.5, 0.5]]), 2)      # sees x < 1.5 of the 6 m corridor
0.76
>>> for x in np.arange(0.5, 5.6, 0.1):
...     f = tr.update([[x, 0.5]])
>>> f
0.0
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from swarm_maps.model import WorldMap
from world_server.truth.raster import VisibilityRaster

__all__ = ["ContaminationTracker"]


class ContaminationTracker:
    """Tracks which free-space cells are contaminated as pursuers move.

    Parameters
    ----------
    world_map : WorldMap
        The environment.
    resolution : float
        Cell side in metres (default 0.05).
    r : float
        Pursuer sensor radius in metres (default 1, §6.4.1).
    """

    def __init__(self, world_map: WorldMap, resolution: float = 0.05, r: float = 1.0) -> None:
        self.raster = VisibilityRaster(world_map, resolution)
        self.r = float(r)
        n = self.raster.n_cells
        self.contaminated = np.ones(n, dtype=bool)
        self.visible = np.zeros(n, dtype=bool)
        self.updates = 0
        # 4-neighbour edges between free cells that no wall separates
        pos = np.full(self.raster.nx * self.raster.ny, -1, dtype=np.int64)
        pos[self.raster.flat_index] = np.arange(n)
        grid = pos.reshape(self.raster.ny, self.raster.nx)
        u = np.concatenate([grid[:, :-1].ravel(), grid[:-1, :].ravel()])
        v = np.concatenate([grid[:, 1:].ravel(), grid[1:, :].ravel()])
        ok = (u >= 0) & (v >= 0)
        u, v = u[ok], v[ok]
        cells = self.raster.cells
        sep = self.raster.walls.blocked(cells[u], cells[v])
        self._u, self._v = u[~sep], v[~sep]

    @property
    def fraction(self) -> float:
        """Current contaminated fraction of the free space, in [0, 1]."""
        return float(self.contaminated.mean()) if len(self.contaminated) else 0.0

    def update(self, pursuer_xy: ArrayLike) -> float:
        """Clear what the pursuers at ``pursuer_xy`` (P, 2) see, spread contamination, return the
        contaminated fraction."""
        seen = self.raster.seen(np.asarray(pursuer_xy, dtype=float).reshape(-1, 2), self.r)
        self.visible = seen
        self.contaminated[seen] = False
        unseen = ~seen
        keep = unseen[self._u] & unseen[self._v]
        n = len(seen)
        graph = coo_matrix((np.ones(int(keep.sum()), dtype=np.int8), (self._u[keep], self._v[keep])), shape=(n, n))
        _, label = connected_components(graph, directed=False)
        dirty = np.zeros(label.max() + 1 if n else 0, dtype=bool)
        dirty[label[unseen & self.contaminated]] = True
        self.contaminated = unseen & dirty[label]
        self.updates += 1
        return self.fraction

    def contaminated_grid(self) -> NDArray[np.bool_]:
        """The contaminated cells as a (ny, nx) raster (row 0 at the map's ymin)."""
        return self.raster.to_grid(self.contaminated)
