"""The geometry of a robot environment: the free space W ⊂ R² (dissertation §3.1, §5.1.1).

A :class:`WorldMap` is a polygon with holes: ``outer`` is the boundary wall (counter-clockwise),
``holes`` are the obstacles inside it (clockwise), ``spots`` are named points of free space
(``"source"`` where robots are released, §3.3; ``"base"`` where the base beacon stands;
``"pursuer_start"`` for pursuit–evasion, §6.1.1). Coordinates are metres in the world frame.

Every map is validated when it is built: rings must have at least three distinct vertices and
non-zero area, may not cross themselves or each other, obstacles must lie inside the outer
wall, and every spot must be in free space. A bad map raises :class:`~swarm_maps.errors.MapError`.

>>> m = WorldMap("box", outer=((0, 0), (2, 0), (2, 1), (0, 1)), holes=(), spots={"source": (1, 0.5)})
>>> m.area, m.n_holes, m.bounds
(2.0, 0, (0.0, 0.0, 2.0, 1.0))
>>> m.segments().shape
(4, 4)
>>> m.contains([[1.0, 0.5], [3.0, 0.5]]).tolist()
[True, False]
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Mapping, Sequence

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from swarm_maps.errors import MapError

__all__ = ["WorldMap", "Point", "Ring", "ring_of", "base_spot"]

logger = logging.getLogger(__name__)

Point = tuple[float, float]
Ring = tuple[Point, ...]


def ring_of(points: Iterable[Sequence[float]], what: str) -> Ring:
    """Return ``points`` as a ring of float pairs without the repeated closing vertex.

    Raises
    ------
    MapError
        When a vertex is not a finite (x, y) pair or the ring has fewer than 3 distinct
        vertices or all its vertices are collinear ("open" polygon).
    """
    out: list[Point] = []
    for k, p in enumerate(points):
        try:
            x, y = (float(p[0]), float(p[1]))
            if len(p) != 2:
                raise ValueError
        except (TypeError, ValueError, IndexError):
            raise MapError(f"{what}: vertex {k} is {p!r}, expected a pair [x, y] of numbers") from None
        if not (np.isfinite(x) and np.isfinite(y)):
            raise MapError(f"{what}: vertex {k} is not finite ({x}, {y}); use finite coordinates in metres")
        if out and out[-1] == (x, y):
            continue
        out.append((x, y))
    if len(out) > 1 and out[0] == out[-1]:
        out.pop()
    arr = np.asarray(out, dtype=float).reshape(-1, 2)
    if len(set(out)) < 3 or np.linalg.matrix_rank(arr - arr[0], tol=1e-12) < 2:
        raise MapError(
            f"{what} is open or degenerate ({len(set(out))} distinct vertices, no area); "
            "give at least 3 non-collinear vertices [x, y]"
        )
    return tuple(out)


def _signed_area(ring: Sequence[Point]) -> float:
    a = np.asarray(ring, dtype=float)
    x, y = a[:, 0], a[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _oriented(ring: Ring, ccw: bool) -> Ring:
    return ring if (_signed_area(ring) > 0) == ccw else tuple(reversed(ring))


@dataclass(frozen=True)
class WorldMap:
    """Free space of an environment: an outer wall with obstacle holes and named spots.

    Parameters
    ----------
    name : str
        Identifier (catalogue spec or file name).
    outer : sequence of (x, y)
        Outer wall in metres; stored counter-clockwise, closing vertex not repeated.
    holes : sequence of sequences of (x, y)
        Obstacles strictly inside ``outer``; stored clockwise.
    spots : mapping str -> (x, y)
        Named points of free space (``"source"`` is required by the world).

    Raises
    ------
    MapError
        When a ring is open or self-intersecting, an obstacle leaves the outer wall or
        overlaps another one, or a spot is not in free space.
    """

    name: str
    outer: Ring
    holes: tuple[Ring, ...] = ()
    spots: dict[str, Point] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        outer = _oriented(ring_of(self.outer, f"map {self.name!r}: outer wall"), ccw=True)
        holes = tuple(
            _oriented(ring_of(h, f"map {self.name!r}: obstacle {k}"), ccw=False)
            for k, h in enumerate(self.holes)
        )
        spots: dict[str, Point] = {}
        for key, p in dict(self.spots).items():
            try:
                spots[str(key)] = (float(p[0]), float(p[1]))
            except (TypeError, ValueError, IndexError):
                raise MapError(f"map {self.name!r}: spot {key!r} is {p!r}, expected [x, y]") from None
        object.__setattr__(self, "outer", outer)
        object.__setattr__(self, "holes", holes)
        object.__setattr__(self, "spots", spots)
        self._validate()

    def _validate(self) -> None:
        shell = Polygon(self.outer)
        if not shell.is_valid:
            raise MapError(
                f"map {self.name!r}: outer wall intersects itself ({explain_validity(shell)}); "
                "list its vertices in order around the boundary"
            )
        for k, h in enumerate(self.holes):
            hp = Polygon(h)
            if not hp.is_valid:
                raise MapError(
                    f"map {self.name!r}: obstacle {k} intersects itself ({explain_validity(hp)}); "
                    "list its vertices in order around it"
                )
            if not shell.contains(hp):
                raise MapError(
                    f"map {self.name!r}: obstacle {k} is not strictly inside the outer wall; "
                    "move it inside or make it part of the outer wall"
                )
        poly = self.polygon
        if not poly.is_valid:
            raise MapError(
                f"map {self.name!r}: obstacles overlap or touch ({explain_validity(poly)}); "
                "merge touching obstacles into one polygon"
            )
        if poly.area <= 0.0:
            raise MapError(f"map {self.name!r} has no free space; make the outer wall larger than the obstacles")
        for key, (x, y) in self.spots.items():
            if not bool(shapely.contains_xy(poly, x, y)):
                where = "inside an obstacle" if shell.contains(shapely.Point(x, y)) else "outside the outer wall"
                raise MapError(
                    f"map {self.name!r}: spot {key!r} at ({x:g}, {y:g}) is {where}; move it into free space"
                )

    # ------------------------------------------------------------------ geometry
    @cached_property
    def polygon(self) -> Polygon:
        """Free space as a shapely Polygon (outer shell, obstacle holes)."""
        poly = Polygon(self.outer, list(self.holes))
        shapely.prepare(poly)
        return poly

    @property
    def area(self) -> float:
        """Free area in m²."""
        return float(self.polygon.area)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the outer wall in metres."""
        xmin, ymin, xmax, ymax = self.polygon.bounds
        return (float(xmin), float(ymin), float(xmax), float(ymax))

    @property
    def n_holes(self) -> int:
        """Number of obstacles (holes of the free space)."""
        return len(self.holes)

    @cached_property
    def _segments(self) -> NDArray[np.float64]:
        rows = []
        for ring in (self.outer, *self.holes):
            a = np.asarray(ring, dtype=float)
            rows.append(np.hstack([a, np.roll(a, -1, axis=0)]))
        seg = np.vstack(rows)
        seg.setflags(write=False)
        return seg

    def segments(self) -> NDArray[np.float64]:
        """Wall segments as an (M, 4) array of ``x1, y1, x2, y2`` (outer wall first)."""
        return self._segments

    def vertices(self) -> NDArray[np.float64]:
        """All wall vertices as a (V, 2) array (outer wall first, then each obstacle)."""
        return np.vstack([np.asarray(r, dtype=float) for r in (self.outer, *self.holes)])

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Boolean array: which of the (N, 2) ``points`` lie in free space (boundary excluded)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.asarray(shapely.contains_xy(self.polygon, p[:, 0], p[:, 1]), dtype=bool)

    def clearance(self, points: ArrayLike) -> NDArray[np.float64]:
        """Distance in metres from each of the (N, 2) ``points`` to the nearest wall."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.asarray(shapely.distance(self.polygon.boundary, shapely.points(p)), dtype=float)

    def with_spots(self, spots: Mapping[str, Sequence[float]], name: str | None = None) -> "WorldMap":
        """A copy with ``spots`` added or replaced (validated)."""
        merged: dict[str, Point] = dict(self.spots)
        merged.update({k: (float(v[0]), float(v[1])) for k, v in spots.items()})
        return WorldMap(name or self.name, self.outer, self.holes, merged)

    @classmethod
    def from_polygon(cls, name: str, polygon: Polygon, spots: Mapping[str, Sequence[float]]) -> "WorldMap":
        """Build from a shapely Polygon (interior rings become obstacles)."""
        if polygon.is_empty or not isinstance(polygon, Polygon):
            raise MapError(f"map {name!r} has no free space (got {polygon.geom_type}); check the geometry")
        return cls(
            name,
            tuple(polygon.exterior.coords),
            tuple(tuple(r.coords) for r in polygon.interiors),
            {k: (float(v[0]), float(v[1])) for k, v in spots.items()},
        )


def base_spot(world_map: WorldMap, source: str = "source") -> Point:
    """Where the base beacon stands (dissertation §3.3): the ``"base"`` spot if the map has one.

    Otherwise just behind the source towards the nearest wall: 0.1 m off the wall when the wall
    is within 0.6 m of the source, else 0.3 m from the source towards it. The result is always
    in free space.
    """
    if "base" in world_map.spots:
        return world_map.spots["base"]
    s = np.asarray(world_map.spots[source], dtype=float)
    q = shapely.ops.nearest_points(world_map.polygon.boundary, shapely.Point(s))[0]
    qv = np.array([q.x, q.y])
    d = float(np.linalg.norm(s - qv))
    if d <= 1e-9:
        return (float(s[0]), float(s[1]))
    u = (qv - s) / d
    b = qv - 0.1 * u if d <= 0.6 else s + 0.3 * u
    if not world_map.contains(b[None, :])[0]:
        b = s
    return (float(b[0]), float(b[1]))
