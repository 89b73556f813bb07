"""Ground-truth sensor coverage of the free space (dissertation §3.4, DESIGN §9).

The coverage fraction is the share of free-space cells that some live robot sees: within its
visibility radius r_v and with a free line of sight (§3.2). It is the metric behind "the
swarm covers W with no hole" of chapter 3 and the completion rate ρ of §5.3.

>>> from swarm_maps.catalogue import CATALOGUE
>>> m = CATALOGUE["quick-room"][0]()
>>> round(coverage_fraction(m, [[1.5, 1.25]], r_v=1.0, resolution=0.05), 3)   # π/7.5 = 0.419
0.421
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from swarm_maps.model import WorldMap
from world_server.truth.raster import VisibilityRaster

__all__ = ["coverage_fraction", "covered_mask", "VisibilityRaster"]


@lru_cache(maxsize=4)
def _cached_raster(world_map: WorldMap, resolution: float) -> VisibilityRaster:
    return VisibilityRaster(world_map, resolution)


def _raster(world_map: WorldMap | VisibilityRaster, resolution: float) -> VisibilityRaster:
    """The prepared raster of a map (built once per map and resolution, then reused)."""
    if isinstance(world_map, VisibilityRaster):
        return world_map
    return _cached_raster(world_map, float(resolution))


def covered_mask(
    world_map: WorldMap | VisibilityRaster, observers_xy: ArrayLike, r_v: float, resolution: float = 0.05
) -> np.ndarray:
    """Per-cell mask of covered free space (see :func:`coverage_fraction`)."""
    return _raster(world_map, resolution).seen(np.asarray(observers_xy, dtype=float).reshape(-1, 2), r_v)


def coverage_fraction(
    world_map: WorldMap | VisibilityRaster, observers_xy: ArrayLike, r_v: float, resolution: float = 0.05
) -> float:
    """Fraction of free space seen by at least one observer (dissertation §3.2, §3.4.1).

    Parameters
    ----------
    world_map : WorldMap or VisibilityRaster
        The environment, or a prepared raster. Rasters of the last few maps are cached, so
        calling this every few ticks with the same map does not rebuild it.
    observers_xy : (N, 2) array
        Positions in metres of the live, deployed robots.
    r_v : float
        Visibility radius in metres.
    resolution : float
        Cell side in metres when ``world_map`` is a map (default 0.05).

    Returns
    -------
    float
        Covered cells / free cells, in [0, 1].

    Notes
    -----
    Cost: one k-d-tree range query and one batched line-of-sight test per (robot, cell) pair
    within r_v, i.e. O(N · π r_v² / resolution²).
    """
    vr = _raster(world_map, resolution)
    if vr.n_cells == 0:
        return 0.0
    return float(vr.seen(np.asarray(observers_xy, dtype=float).reshape(-1, 2), r_v).mean())
