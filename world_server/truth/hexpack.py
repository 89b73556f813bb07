"""Robots needed by a hexagonal (triangular-lattice) packing, the yardstick of dissertation §3.4.2.

A triangular lattice of spacing s has one point per rhombus of area (√3/2)·s², so an area A
needs about A / ((√3/2) s²) robots: Fig 3.10's obstacle-free rectangle "requires
approximately 78 robots", Fig 3.11's structured environment 82.

>>> hex_packing_count(67.45, 1.0)
78
>>> from swarm_maps.catalogue import CATALOGUE
>>> len(hex_lattice(CATALOGUE["quick-room"][0](), 1.0))   # 7.5 m² / 0.866 = 8.7
8
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from swarm_maps.model import WorldMap

__all__ = ["hex_packing_count", "hex_lattice"]


def hex_packing_count(area: float, spacing: float) -> int:
    """Robots of a hexagonal packing with ``spacing`` (m) over ``area`` (m²), rounded.

    Raises
    ------
    ValueError
        When area < 0 or spacing <= 0.
    """
    if area < 0 or not spacing > 0:
        raise ValueError(f"hex_packing_count: need area >= 0 and spacing > 0 (got {area}, {spacing})")
    return int(round(area / (math.sqrt(3.0) / 2.0 * spacing * spacing)))


def hex_lattice(world_map: WorldMap, spacing: float, offset: tuple[float, float] = (0.5, 0.5)) -> NDArray[np.float64]:
    """Points of a triangular lattice of ``spacing`` (m) that lie in free space (Fig 3.11d).

    ``offset`` places the lattice origin at ``offset · spacing`` from the lower-left corner.
    """
    xmin, ymin, xmax, ymax = world_map.bounds
    dy = spacing * math.sqrt(3.0) / 2.0
    ys = np.arange(ymin + offset[1] * spacing, ymax, dy)
    xs = np.arange(xmin + offset[0] * spacing, xmax + spacing, spacing)
    gx, gy = np.meshgrid(xs, ys)
    gx = gx + (np.arange(len(ys)) % 2)[:, None] * (spacing / 2)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    return pts[world_map.contains(pts)]
