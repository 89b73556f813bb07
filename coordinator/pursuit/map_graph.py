"""Graph representation of a known map from the pursuers' sensor model (dissertation §6.1.1).

Sensor model O(p): the points of free space within radius r of p *with line of sight* (a
disc footprint clipped by walls), built by casting ``rays`` rays from p.

1. **Representative points.** A triangular lattice of side r√3 (its discs of radius r cover
   the plane) is laid over the bounding box; lattice points in free space are kept, the others
   set aside. While some free test point (a grid of spacing ``resolution``) is seen by no
   sample, the uncovered point u takes a new sample: the point of free space closest to the
   set-aside lattice point nearest u, if it sees u, else u itself (§6.1.1: "choose the point
   in W closest to the nearest samples from the discarded points"). Redundant samples are
   then dropped and the best of several lattice placements kept (fewest points: the text
   asks for a small representative set).
2. **Čech-complex graph.** Candidate edges are the 1-simplices of the Čech complex of the
   discs (``coordinator.topology.cech``); an edge is kept when the footprints O(u) ∩ O(v)
   share area (walls can separate overlapping discs).
3. **Paths τ_uv.** The straight segment u → v, or u → m → v through a point m of
   O(u) ∩ O(v), is accepted when every point of a grid over O(u) ∩ O(v) is seen from every
   point along the path (the property ⋂_t O(τ(t)) ⊇ O(u) ∩ O(v)). Edges for which no
   candidate passes keep the best one and are counted in ``MapGraphInfo.unverified_paths``.
4. **Additional edge removals (§6.2.1).** Edge (u, v) gets blocker {w} when O(u) ∩ O(v) lies
   inside O(w) (Fig 6.6a), and blocker {w1, w2} when it lies inside O(w1) ∪ O(w2) but in
   neither alone (Fig 6.6b, a 4-way intersection; ``crossing_blockers`` counts those where
   the edges (u, v) and (w1, w2) cross). Containment is tested on polygons with a tolerance
   of ``2e-3 r`` (the ray polygons are inscribed).

This module is pure: it takes a :class:`swarm_maps.model.WorldMap` (or a shapely Polygon)
and returns data.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import nearest_points

from .errors import PursuitInputError
from .graph import PursuitGraph

__all__ = ["MapGraph", "MapGraphInfo", "footprint", "graph_from_map"]

logger = logging.getLogger(__name__)

CONTAIN_TOL = 2e-3  # × r, buffer of a footprint when testing containment
AREA_TOL = 1e-4  # × r², smallest footprint intersection that makes an edge


@dataclass(frozen=True)
class MapGraphInfo:
    """Figures of the construction."""

    lattice_kept: int
    added: int
    test_points: int
    edges: int
    unverified_paths: int
    single_blockers: int
    pair_blockers: int
    crossing_blockers: int
    bent_paths: int


@dataclass(frozen=True)
class MapGraph:
    """The PE graph of a map: ``graph`` (positions [m], τ paths, blockers), footprints, figures."""

    graph: PursuitGraph
    footprints: tuple[Polygon, ...] = field(repr=False)
    info: MapGraphInfo
    polygon: Polygon = field(repr=False)

    def nearest_vertex(self, xy: tuple[float, float]) -> int:
        """Vertex whose footprint contains ``xy`` and is nearest (else the nearest vertex)."""
        pos = np.asarray(self.graph.positions)
        d = np.hypot(pos[:, 0] - xy[0], pos[:, 1] - xy[1])
        for v in np.argsort(d):
            if self.footprints[int(v)].buffer(1e-9).contains(Point(xy)):
                return int(v)
        return int(np.argmin(d))


def _free_polygon(world: Any) -> Polygon:
    poly = world.polygon if hasattr(world, "polygon") else world
    if not isinstance(poly, Polygon) or poly.is_empty or not poly.is_valid:
        raise PursuitInputError("map: free space must be one valid polygon (outer wall with obstacle holes)")
    return poly


def _walls(poly: Polygon) -> np.ndarray:
    rows = []
    for ring in (poly.exterior, *poly.interiors):
        a = np.asarray(ring.coords, dtype=float)[:-1]
        rows.append(np.hstack([a, np.roll(a, -1, axis=0)]))
    return np.vstack(rows)


def footprint(p: tuple[float, float], radius: float, walls: np.ndarray, rays: int = 128) -> Polygon:
    """O(p): disc of ``radius`` around p clipped by line of sight, as a ray-cast polygon.

    Parameters
    ----------
    p : (x, y)
        Position [m] in free space.
    radius : float
        Sensing radius r [m].
    walls : ndarray (M, 4)
        Wall segments x1, y1, x2, y2 [m].
    rays : int
        Number of rays (angular resolution 2π / rays).
    """
    ang = np.linspace(0.0, 2 * np.pi, rays, endpoint=False)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)  # (K, 2)
    a = walls[:, :2]
    e = walls[:, 2:] - a  # (M, 2)
    ap = a - np.asarray(p)  # (M, 2)
    den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # (K, M)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ap[None, :, 0] * e[None, :, 1] - ap[None, :, 1] * e[None, :, 0]) / den
        s = (ap[None, :, 0] * d[:, None, 1] - ap[None, :, 1] * d[:, None, 0]) / den
    ok = (np.abs(den) > 1e-12) & (t > 1e-9) & (s >= -1e-9) & (s <= 1 + 1e-9)
    t = np.where(ok, t, np.inf).min(axis=1)
    t = np.minimum(t, radius)
    pts = np.asarray(p) + d * t[:, None]
    poly = Polygon(pts)
    if not poly.is_valid:
        poly = poly.buffer(0)
    if not isinstance(poly, Polygon):
        poly = max(poly.geoms, key=lambda q: q.area)
    return poly


def _lattice(bounds: tuple[float, float, float, float], side: float, offset: tuple[float, float], turn: bool) -> np.ndarray:
    if turn:  # rows along y instead of x
        b = (bounds[1], bounds[0], bounds[3], bounds[2])
        return _lattice(b, side, offset, False)[:, ::-1].copy()
    dy = side * math.sqrt(3) / 2
    xmin, ymin, xmax, ymax = bounds
    xmin, ymin = xmin - side + offset[0] * side, ymin - dy + offset[1] * dy
    rows = int(math.ceil((ymax - ymin) / dy)) + 2
    cols = int(math.ceil((xmax - xmin) / side)) + 2
    out = []
    for i in range(rows):
        y = ymin + i * dy
        off = (side / 2) if i % 2 else 0.0
        for j in range(cols):
            out.append((xmin + off + j * side, y))
    return np.asarray(out)


def _grid(poly: Polygon, step: float) -> np.ndarray:
    xmin, ymin, xmax, ymax = poly.bounds
    xs = np.arange(xmin + step / 2, xmax, step)
    ys = np.arange(ymin + step / 2, ymax, step)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    return pts[shapely.contains_xy(poly, pts[:, 0], pts[:, 1])] if len(pts) else pts


def _sample(
    poly: Polygon, radius: float, walls: np.ndarray, rays: int, res: float, offset: tuple[float, float], turn: bool
) -> tuple[list[tuple[float, float]], int, int]:
    lat = _lattice(poly.bounds, radius * math.sqrt(3) * 0.999, offset, turn)
    inside = shapely.contains_xy(poly, lat[:, 0], lat[:, 1])
    kept = [tuple(map(float, q)) for q in lat[inside]]
    discarded = lat[~inside]
    tests = _grid(poly, res)
    if len(tests) == 0:
        tests = np.asarray([poly.representative_point().coords[0]])
    covered = np.zeros(len(tests), dtype=bool)
    cols = []
    for q in kept:
        fp = footprint(q, radius, walls, rays).buffer(1e-9)
        cols.append(shapely.contains_xy(fp, tests[:, 0], tests[:, 1]))
        covered |= cols[-1]
    inner = poly.buffer(-0.05 * radius)
    shapely.prepare(poly)
    added = 0
    while not covered.all():
        u = tests[int(np.flatnonzero(~covered)[0])]
        cand = tuple(map(float, u))
        if len(discarded) and not inner.is_empty:
            d = discarded[int(np.argmin(np.hypot(discarded[:, 0] - u[0], discarded[:, 1] - u[1])))]
            near = nearest_points(inner, Point(d))[0]
            c = (float(near.x), float(near.y))
            if footprint(c, radius, walls, rays).buffer(1e-9).contains(Point(u)):
                cand = c
        fp = footprint(cand, radius, walls, rays).buffer(1e-9)
        hit = shapely.contains_xy(fp, tests[:, 0], tests[:, 1])
        hit[int(np.flatnonzero(~covered)[0])] = True  # u sees itself
        covered |= hit
        cols.append(hit)
        kept.append(cand)
        added += 1
    # drop samples whose every test point another sample also sees, least useful first
    cov = np.stack(cols, axis=1)
    count = cov.sum(axis=1)
    keep = np.ones(len(kept), dtype=bool)
    for s in np.argsort(cov.sum(axis=0), kind="stable"):
        if np.all(count[cov[:, s]] >= 2):
            keep[s] = False
            count -= cov[:, s]
    n_lat = int(inside.sum())
    pts = [q for q, k in zip(kept, keep) if k]
    return pts, int(keep[:n_lat].sum()), int(keep[n_lat:].sum())


def _sees(poly_cov: Polygon, a: np.ndarray, b: np.ndarray) -> bool:
    """Every segment a[i]–b[j] lies in free space (within tolerance)."""
    if len(a) == 0 or len(b) == 0:
        return True
    aa = np.repeat(a, len(b), axis=0)
    bb = np.tile(b, (len(a), 1))
    lines = shapely.linestrings(np.stack([aa, bb], axis=1))
    return bool(np.all(shapely.covers(poly_cov, lines)))


def _path_ok(path: list[tuple[float, float]], inter: Polygon, radius: float, poly_cov: Polygon) -> bool:
    zs = _grid(inter, radius / 8)
    ring = np.asarray(inter.exterior.coords)[:-1]
    zs = np.vstack([zs, ring]) if len(zs) else ring
    pts = []
    for a, b in zip(path, path[1:]):
        n = max(2, int(math.ceil(math.dist(a, b) / (radius / 10))) + 1)
        for t in np.linspace(0.0, 1.0, n):
            pts.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
    w = np.asarray(pts)
    dist = np.hypot(w[:, None, 0] - zs[None, :, 0], w[:, None, 1] - zs[None, :, 1])
    if np.any(dist > radius * (1 + CONTAIN_TOL)):
        return False
    return _sees(poly_cov, w, zs)


def _tau(u: tuple[float, float], v: tuple[float, float], inter: Polygon, radius: float, poly_cov: Polygon) -> tuple[list[tuple[float, float]], bool]:
    cands: list[list[tuple[float, float]]] = []
    if poly_cov.covers(LineString([u, v])):
        cands.append([u, v])
    mid = ((u[0] + v[0]) / 2, (u[1] + v[1]) / 2)
    vias = [inter.representative_point(), inter.centroid]
    vias += [Point(q) for q in sorted(_grid(inter, radius / 6), key=lambda q: math.dist(q, mid))[:12]]
    for m in vias:
        m2 = (float(m.x), float(m.y))
        if inter.buffer(1e-9).contains(m) and poly_cov.covers(LineString([u, m2, v])):
            cands.append([u, m2, v])
    for c in cands:
        if _path_ok(c, inter, radius, poly_cov):
            return c, True
    return (cands[0] if cands else [u, v]), False


OFFSETS = tuple((i / 3, j / 3) for j in range(3) for i in range(3))


def graph_from_map(
    world: Any,
    radius: float = 1.0,
    *,
    resolution: float | None = None,
    rays: int = 128,
    offsets: tuple[tuple[float, float], ...] = OFFSETS,
) -> MapGraph:
    """Build the PE graph of §6.1.1 for a map and a disc footprint with line of sight.

    Parameters
    ----------
    world : swarm_maps.model.WorldMap or shapely Polygon
        Free space W [m].
    radius : float
        Footprint radius r [m] (1 m in §6.4.1).
    resolution : float, optional
        Spacing [m] of the coverage test points (default r / 4).
    rays : int
        Rays per footprint polygon.
    offsets : tuple of (fx, fy)
        Lattice shifts to try (each with rows along x and along y), as fractions of the
        lattice spacing; the one giving the fewest representative points is kept, after
        dropping samples that see nothing no other sample sees (a cheap stand-in for the
        set-cover minimum of §6.1.1).

    Returns
    -------
    MapGraph

    Raises
    ------
    PursuitInputError
        If the free space is not one valid polygon, r ≤ 0, or the graph is disconnected.
    """
    if not (radius > 0 and math.isfinite(radius)):
        raise PursuitInputError(f"radius: must be a positive number of metres, got {radius}")
    poly = _free_polygon(world)
    walls = _walls(poly)
    res = resolution or radius / 4
    best: tuple[list[tuple[float, float]], int, int] | None = None
    for turn in (False, True):
        for off in offsets or ((0.0, 0.0),):
            got = _sample(poly, radius, walls, rays, res, off, turn)
            if best is None or len(got[0]) < len(best[0]):
                best = got
    assert best is not None
    pts, kept, added = best
    fps = [footprint(q, radius, walls, rays) for q in pts]
    arr = np.asarray(pts)
    try:
        from coordinator.topology.cech import cech_complex

        cand = sorted(tuple(sorted(e)) for e in cech_complex(arr, radius, max_dim=1).edges())
    except ImportError:  # pragma: no cover - topology package absent
        cand = [(i, j) for i in range(len(pts)) for j in range(i + 1, len(pts)) if math.dist(pts[i], pts[j]) <= 2 * radius]
    poly_cov = poly.buffer(1e-7)
    shapely.prepare(poly_cov)
    edges, inters = [], {}
    for i, j in cand:
        inter = fps[i].intersection(fps[j])
        if inter.area > AREA_TOL * radius * radius:
            if not isinstance(inter, Polygon):
                inter = max(getattr(inter, "geoms", [inter]), key=lambda g: g.area)
            edges.append((i, j))
            inters[(i, j)] = inter
    paths: dict[tuple[int, int], tuple[tuple[float, float], ...]] = {}
    unverified = bent = 0
    for i, j in edges:
        path, ok = _tau(pts[i], pts[j], inters[(i, j)], radius, poly_cov)
        paths[(i, j)] = tuple(path)
        unverified += not ok
        bent += len(path) > 2
    nbr: dict[int, set[int]] = {i: set() for i in range(len(pts))}
    for i, j in edges:
        nbr[i].add(j)
        nbr[j].add(i)
    blockers: list[tuple[int, int, list[int]]] = []
    singles = pairs = crossing = 0
    tol = CONTAIN_TOL * radius
    grown = [f.buffer(tol) for f in fps]
    for i, j in edges:
        inter = inters[(i, j)]
        eps = AREA_TOL * inter.area
        common = sorted(w for w in nbr[i] & nbr[j] if grown[w].intersects(inter))
        single = [w for w in common if inter.difference(grown[w]).area <= eps]
        for w in single:
            blockers.append((i, j, [w]))
        singles += len(single)
        rest = [w for w in common if w not in single]
        for a in range(len(rest)):
            left = inter.difference(grown[rest[a]])
            for b in range(a + 1, len(rest)):
                if left.difference(grown[rest[b]]).area <= eps:
                    w1, w2 = rest[a], rest[b]
                    blockers.append((i, j, [w1, w2]))
                    pairs += 1
                    if LineString([pts[i], pts[j]]).crosses(LineString([pts[w1], pts[w2]])):
                        crossing += 1
    graph = PursuitGraph.from_edges(
        len(pts), edges, blockers, labels=tuple(range(len(pts))), positions=tuple(pts), paths=paths, radius=radius
    )
    if not graph.is_connected():
        raise PursuitInputError("map: the sampled graph is disconnected; is the free space one connected region?")
    info = MapGraphInfo(kept, added, 0, len(edges), unverified, singles, pairs, crossing, bent)
    logger.info("map graph: %d vertices, %d edges, %d blockers", graph.n, len(edges), singles + pairs)
    return MapGraph(graph, tuple(fps), info, poly)
