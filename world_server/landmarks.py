"""Unique landmarks of an environment: free-space points, obstacle corners, obstacle edges.

Dissertation §5.1.1: a robot measures the bearing to every landmark within radius r whose
line of sight is free (the set S_i). §5.3.1 scatters landmarks over free space with a target
dispersion δ (§5.1.2: δ = sup over W of the distance to the nearest landmark; e.g.
δ = r/√3); §5.3.2 uses the corners of the obstacles; §5.4.2 uses the obstacle edges, an edge
being seen when both its corners and the whole segment between them are visible.

:func:`generate_landmarks` builds them:

- ``"free"``: a triangular lattice of spacing 0.8·√3·δ with a random offset and a random
  jitter of at most 0.2·δ per point (a perfect lattice of spacing √3·δ has dispersion δ),
  kept where it falls in free space, then topped up farthest-point-first until the measured
  dispersion over a raster of free space (cell δ/10) is at most δ;
- ``"corner"``: every vertex of the obstacles (and of the outer wall if ``include_outer``);
- ``"edge"``: every edge of the obstacles (and of the outer wall if ``include_outer``); its
  ``xy`` is the midpoint and ``ends`` holds both corners (bearings point at the midpoint).

IDs are 0..M−1, free points first, then corners, then edges.

>>> from swarm_maps.catalogue import CATALOGUE
>>> lm = generate_landmarks(CATALOGUE["quick-loop"][0](), None, np.random.default_rng(0),
...                         kinds=("corner", "edge"), include_outer=False)
>>> lm.kind.tolist().count("corner"), lm.kind.tolist().count("edge")
(4, 4)
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from swarm_maps.model import WorldMap

__all__ = ["Landmarks", "generate_landmarks", "measure_dispersion", "free_raster"]

logger = logging.getLogger(__name__)

KINDS = ("free", "corner", "edge")


@dataclass(frozen=True)
class Landmarks:
    """A set of landmarks.

    Attributes
    ----------
    ids : (M,) int array
        Unique landmark IDs.
    xy : (M, 2) float array
        Position in metres (the midpoint for edges).
    kind : (M,) str array
        ``"free"``, ``"corner"`` or ``"edge"``.
    ends : (M, 4) float array
        ``x1, y1, x2, y2`` of an edge landmark's corners (free space on the left of
        1 → 2); NaN for point landmarks.
    dispersion : float or None
        Measured L2 dispersion over free space (m), when computed.
    """

    ids: NDArray[np.int64]
    xy: NDArray[np.float64]
    kind: NDArray[np.str_]
    ends: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4)))
    dispersion: float | None = None

    def __post_init__(self) -> None:
        m = len(self.ids)
        if self.xy.shape != (m, 2) or self.kind.shape != (m,):
            raise ValueError(f"landmarks: ids, xy, kind disagree in length ({m}, {self.xy.shape}, {self.kind.shape})")
        if len(np.unique(self.ids)) != m:
            raise ValueError("landmarks: ids must be unique")
        if self.ends.shape != (m, 4):
            object.__setattr__(self, "ends", np.full((m, 4), np.nan))

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def points(cls, xy: NDArray[np.float64], kind: str = "free", start_id: int = 0) -> "Landmarks":
        """Point landmarks at ``xy`` (N, 2) with IDs ``start_id`` … and one kind."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        n = len(xy)
        return cls(np.arange(start_id, start_id + n), xy, np.array([kind] * n, dtype="<U6"))


def free_raster(world_map: WorldMap, step: float) -> NDArray[np.float64]:
    """Centres of a square grid of cell ``step`` (m) that lie in free space, (K, 2)."""
    xmin, ymin, xmax, ymax = world_map.bounds
    xs = np.arange(xmin + step / 2, xmax, step)
    ys = np.arange(ymin + step / 2, ymax, step)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    return pts[world_map.contains(pts)]


def measure_dispersion(world_map: WorldMap, xy: NDArray[np.float64], step: float = 0.05) -> float:
    """L2 dispersion (§5.1.2) of the points ``xy`` over free space, on a raster of cell ``step``."""
    grid = free_raster(world_map, step)
    if len(xy) == 0 or len(grid) == 0:
        return math.inf
    d, _ = cKDTree(np.asarray(xy, dtype=float)).query(grid)
    return float(d.max())


def _lattice(world_map: WorldMap, delta: float, rng: np.random.Generator) -> NDArray[np.float64]:
    s = 0.8 * math.sqrt(3.0) * delta
    xmin, ymin, xmax, ymax = world_map.bounds
    off = rng.uniform(0.0, s, size=2)
    rows = np.arange(ymin - s + off[1], ymax + s, s * math.sqrt(3.0) / 2)
    cols = np.arange(xmin - s + off[0], xmax + s, s)
    gx, gy = np.meshgrid(cols, rows)
    gx = gx + (np.arange(len(rows)) % 2)[:, None] * (s / 2)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    r = 0.2 * delta * np.sqrt(rng.uniform(0, 1, len(pts)))
    a = rng.uniform(-np.pi, np.pi, len(pts))
    pts = pts + np.column_stack([r * np.cos(a), r * np.sin(a)])
    keep = world_map.contains(pts)
    pts = pts[keep]
    return pts[world_map.clearance(pts) > 1e-3]


def _top_up(world_map: WorldMap, xy: NDArray[np.float64], delta: float) -> tuple[NDArray[np.float64], float]:
    """Add raster points farthest-first until every free cell is within δ of a landmark."""
    grid = free_raster(world_map, delta / 10)
    if len(grid) == 0:
        return xy, math.inf
    if len(xy):
        dist, _ = cKDTree(xy).query(grid)
    else:
        dist = np.full(len(grid), np.inf)
    added = []
    while dist.max() > delta and len(added) < len(grid):
        k = int(np.argmax(dist))
        p = grid[k]
        added.append(p)
        dist = np.minimum(dist, np.hypot(grid[:, 0] - p[0], grid[:, 1] - p[1]))
    if added:
        xy = np.vstack([xy, np.asarray(added)]) if len(xy) else np.asarray(added)
    return xy, float(dist.max())


def generate_landmarks(
    world_map: WorldMap,
    delta: float | None,
    rng: np.random.Generator,
    *,
    kinds: tuple[str, ...] = ("free", "corner"),
    include_outer: bool = True,
) -> Landmarks:
    """Landmarks of ``world_map`` with target dispersion ``delta`` (dissertation §5.1.2, §5.3).

    Parameters
    ----------
    world_map : WorldMap
        The environment.
    delta : float or None
        Target dispersion in metres for the ``"free"`` points (None: no free points).
    rng : numpy.random.Generator
        Source of the lattice offset and jitter.
    kinds : tuple of str
        Which of ``"free"``, ``"corner"``, ``"edge"`` to make.
    include_outer : bool
        Whether corners and edges of the outer wall count too (default True).

    Returns
    -------
    Landmarks
        With ``dispersion`` measured over free space (all point landmarks count).
    """
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        raise ValueError(f"landmarks: unknown kind {bad[0]!r}; use free, corner or edge")
    rings = ([world_map.outer] if include_outer else []) + list(world_map.holes)
    corners = np.vstack([np.asarray(r, dtype=float) for r in rings]) if rings else np.zeros((0, 2))
    corner_xy = corners if "corner" in kinds else np.zeros((0, 2))
    free_xy = np.zeros((0, 2))
    dispersion: float | None = None
    if "free" in kinds and delta is not None:
        if not delta > 0:
            raise ValueError(f"landmarks: delta={delta} must be positive (metres)")
        free_xy = _lattice(world_map, float(delta), rng)
        both, dispersion = _top_up(world_map, np.vstack([free_xy, corner_xy]), float(delta))
        free_xy = np.vstack([free_xy, both[len(free_xy) + len(corner_xy):]])
    edges = np.zeros((0, 4))
    if "edge" in kinds:
        edges = np.vstack([np.hstack([np.asarray(r, float), np.roll(np.asarray(r, float), -1, axis=0)]) for r in rings])
    n_f, n_c, n_e = len(free_xy), len(corner_xy), len(edges)
    xy = np.vstack([free_xy, corner_xy, (edges[:, :2] + edges[:, 2:]) / 2]) if n_f + n_c + n_e else np.zeros((0, 2))
    kind = np.array(["free"] * n_f + ["corner"] * n_c + ["edge"] * n_e, dtype="<U6")
    ends = np.full((len(xy), 4), np.nan)
    ends[n_f + n_c:] = edges
    if dispersion is None and n_f + n_c:
        dispersion = measure_dispersion(world_map, xy[: n_f + n_c], step=max(0.02, (delta or 0.5) / 10))
    logger.debug("landmarks: %d free, %d corners, %d edges, dispersion %s", n_f, n_c, n_e, dispersion)
    return Landmarks(np.arange(len(xy), dtype=np.int64), xy, kind, ends, dispersion)
