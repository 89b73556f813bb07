"""Occupancy grids to free-space polygons (used by the ROS map_server loader).

A grid of free cells is traced exactly (every free cell is a square of side ``resolution``):
free cells of each image row are merged into horizontal strips, the strips are unioned with
shapely, and the result is simplified with a Douglas–Peucker tolerance (default: one cell) so
that staircase walls become straight. One connected component is kept (see
:func:`free_polygon`); its interior rings are the obstacles.

>>> import numpy as np
>>> free = np.ones((4, 6), bool); free[1:3, 2:4] = False   # a 6 x 4 cell room, 2 x 2 pillar
>>> poly = free_polygon(free, resolution=0.5, origin=(0.0, 0.0), simplify=0.0)
>>> poly.area, len(poly.interiors)
(5.0, 1)
"""

from __future__ import annotations

import logging
from typing import Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.affinity import rotate
from shapely.geometry import MultiPolygon, Polygon

from swarm_maps.errors import MapError

__all__ = ["free_polygon", "max_clearance_point"]

logger = logging.getLogger(__name__)


def _strips(free: NDArray[np.bool_], resolution: float, origin: Sequence[float]) -> NDArray[np.object_]:
    h, w = free.shape
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = free
    d = np.diff(padded, axis=1)
    rs, cs = np.nonzero(d == 1)
    re, ce = np.nonzero(d == -1)
    # nonzero returns row-major order, so starts and ends pair up run by run
    if not np.array_equal(rs, re):  # pragma: no cover - guaranteed by the padding
        raise RuntimeError("run-length encoding of the occupancy grid went out of step")
    ox, oy = float(origin[0]), float(origin[1])
    x0 = ox + cs * resolution
    x1 = ox + ce * resolution
    # image row 0 is the top of the map; edges as origin + k·resolution so strips share them exactly
    y0 = oy + (h - 1 - rs) * resolution
    y1 = oy + (h - rs) * resolution
    return np.asarray(shapely.box(x0, y0, x1, y1))


def free_polygon(
    free: NDArray[np.bool_],
    resolution: float,
    origin: Sequence[float],
    *,
    simplify: float | None = None,
    keep: tuple[float, float] | None = None,
    min_hole_area: float = 0.0,
    name: str = "map",
) -> Polygon:
    """Trace the free cells of an occupancy grid into one polygon with holes.

    Parameters
    ----------
    free : (H, W) bool array
        True where a cell is free; row 0 is the top of the image (ROS map_server convention).
    resolution : float
        Cell size in metres.
    origin : (x, y) or (x, y, yaw)
        World pose of the lower-left corner of the grid (metres, radians CCW).
    simplify : float, optional
        Douglas–Peucker tolerance in metres (default: ``resolution``; 0 keeps the staircase).
    keep : (x, y), optional
        Keep the component containing this point; if None, the one containing the world
        origin (0, 0), else the largest.
    min_hole_area : float
        Holes smaller than this (m²) are dropped (sensor noise); 0 keeps every hole.
    name : str
        For error messages.

    Raises
    ------
    MapError
        When no cell is free, or ``keep`` lies outside every free component.
    """
    free = np.asarray(free, dtype=bool)
    if free.ndim != 2 or not free.any():
        raise MapError(f"map {name!r} has no free cells; check negate/free_thresh or the image")
    union = shapely.union_all(_strips(free, resolution, origin))
    yaw = float(origin[2]) if len(origin) > 2 else 0.0
    if yaw:
        union = rotate(union, yaw, origin=(float(origin[0]), float(origin[1])), use_radians=True)
    parts = list(union.geoms) if isinstance(union, MultiPolygon) else [union]
    if keep is not None:
        chosen = [p for p in parts if p.covers(shapely.Point(keep))]
        if not chosen:
            raise MapError(
                f"map {name!r}: spot 'source' at ({keep[0]:g}, {keep[1]:g}) is not in free space; "
                "move it onto a free (white) cell"
            )
        poly = chosen[0]
    else:
        at_origin = [p for p in parts if p.contains(shapely.Point(0.0, 0.0))]
        poly = at_origin[0] if at_origin else max(parts, key=lambda p: p.area)
    tol = resolution if simplify is None else float(simplify)
    if tol > 0:
        simple = poly.simplify(tol, preserve_topology=True)
        if isinstance(simple, Polygon) and simple.is_valid and not simple.is_empty:
            poly = simple
        else:  # pragma: no cover - preserve_topology keeps validity in practice
            logger.warning("map %r: simplification broke the polygon; keeping the staircase", name)
    holes = [r for r in poly.interiors if Polygon(r).area >= min_hole_area]
    return Polygon(poly.exterior, holes)


def max_clearance_point(poly: Polygon, n: int = 80) -> tuple[float, float]:
    """Point of a grid over ``poly`` (about n × n) farthest from its boundary."""
    xmin, ymin, xmax, ymax = poly.bounds
    step = max(xmax - xmin, ymax - ymin) / n
    xs = np.arange(xmin + step / 2, xmax, step)
    ys = np.arange(ymin + step / 2, ymax, step)
    gx, gy = np.meshgrid(xs, ys)
    gx, gy = gx.ravel(), gy.ravel()
    inside = shapely.contains_xy(poly, gx, gy)
    if not inside.any():
        c = poly.representative_point()
        return (float(c.x), float(c.y))
    gx, gy = gx[inside], gy[inside]
    dist = shapely.distance(poly.boundary, shapely.points(gx, gy))
    k = int(np.argmax(dist))
    return (float(gx[k]), float(gy[k]))
