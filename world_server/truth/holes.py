"""Topology of the free space from a raster: connected components and holes.

The number of holes of W (its first Betti number β1) is what the APGVG of chapter 4 and the
landmark complex of chapter 5 must reproduce ("the number of holes is equal to the number of
obstacles", Fig 5.10; κ of §5.3.2). It is computed here independently of the polygon's ring
list: the map is rasterised, the blocked cells are labelled with 8-connectivity (the dual of the
4-connectivity used for free cells) and every blocked component that does not touch the raster
border is one hole.

>>> from swarm_maps.catalogue import CATALOGUE
>>> hole_count(CATALOGUE["structured"][0]()), free_components(CATALOGUE["structured"][0]())
(4, 1)
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from swarm_maps.model import WorldMap

__all__ = ["hole_count", "free_components", "betti_numbers"]

_CROSS = ndimage.generate_binary_structure(2, 1)
_SQUARE = ndimage.generate_binary_structure(2, 2)


def _free_grid(world_map: WorldMap, resolution: float) -> np.ndarray:
    xmin, ymin, xmax, ymax = world_map.bounds
    pad = 2 * resolution
    xs = np.arange(xmin - pad, xmax + pad, resolution) + resolution / 2
    ys = np.arange(ymin - pad, ymax + pad, resolution) + resolution / 2
    gx, gy = np.meshgrid(xs, ys)
    return world_map.contains(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape)


def _resolution(world_map: WorldMap, resolution: float | None) -> float:
    if resolution is not None:
        return float(resolution)
    xmin, ymin, xmax, ymax = world_map.bounds
    return max(0.02, min(0.05, max(xmax - xmin, ymax - ymin) / 1000))


def hole_count(world_map: WorldMap, resolution: float | None = None) -> int:
    """Number of holes (β1) of the free space, from a raster of cell ``resolution`` (m).

    Obstacles closer together than about one cell may merge; the default resolution is
    0.05 m (finer for small maps).
    """
    free = _free_grid(world_map, _resolution(world_map, resolution))
    labels, n = ndimage.label(~free, structure=_SQUARE)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    return int(n - np.count_nonzero(border))


def free_components(world_map: WorldMap, resolution: float | None = None) -> int:
    """Number of connected components (β0) of the free space (4-connected cells)."""
    free = _free_grid(world_map, _resolution(world_map, resolution))
    return int(ndimage.label(free, structure=_CROSS)[1])


def betti_numbers(world_map: WorldMap, resolution: float | None = None) -> tuple[int, int]:
    """(β0, β1) of the free space."""
    return free_components(world_map, resolution), hole_count(world_map, resolution)
