"""The swarm's shape up to scale from bearings alone, and the redundancy test built on it.

Dissertation §3.3.3 finds redundant robots from H2(R, F) and this package adds a greedy pass
that accepts a removal when the hole it opens is a convex ring of at most six robots
(:func:`.fence.closed_by_small_hole`, sound with links ≤ r_v only). Measured on the final
``coverage-open`` lattice, most interior robots fail that test because a neighbouring face
is already a 4- or 5-hole, so the merged hole has 7+ robots, although the world's truth shows
40 % of them could go. This module is a departure that decides such cases with more of
what the robots measure:

1. **Frames** (:func:`frame_offsets`): robot a's bearing θ^a_b and b's reciprocal θ^b_a give
   the rotation between their frames, φ_b − φ_a = θ^a_b − θ^b_a + π (DESIGN §6); the
   rotations of all robots follow from the leading eigenvector of the Hermitian matrix of
   these unit phases (angular synchronisation), a least-squares fit over every link.
2. **Shape** (:func:`bearing_shape`): with every bearing in one frame, positions satisfy
   ``(p_b − p_a) × u_ab = 0`` on every link; the least-squares solution orthogonal to the
   translations is the bottom eigenvector of the bearing Laplacian. A triangulated swarm is
   bearing-rigid, so it is unique up to scale; when it is not (a second near-zero eigenvalue)
   the function says so and the caller falls back to the ring test.
3. **Scale**: links exist only up to r_v, so the largest reconstructed link is at most r_v.
   Scaling it to exactly r_v is the worst case for coverage (discs of radius r_v round a
   shape that can only be smaller cover at least as much), so a region covered at that scale
   is covered in the world.

:func:`geometric_redundant` removes interior robots one at a time while every sample point of
the region the interior robots enclose stays within ``(1 − margin) r_v`` of a remaining robot
at the worst-case scale, and the 1-skeleton stays connected. Walls are not known to the
coordinator; fence robots (K ∪ O) are never removed, and only points inside the stars of
interior robots are required, so the strip between the fence and the walls keeps the fence
robots' coverage. Line of sight is not modelled: the mission uses the test only on maps
whose interior robots see no obstacle (``final_shape = true``), and the benchmark checks the
result against the world's truth (``coverage_by_necessary``).

>>> import math
>>> pos = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.5, 0.8)}
>>> adj = {0: {1, 2}, 1: {0, 2}, 2: {0, 1}}
>>> rot = {0: 0.3, 1: -1.0, 2: 2.0}   # unknown frame rotations of the robots
>>> b = {a: {c: math.atan2(pos[c][1] - pos[a][1], pos[c][0] - pos[a][0]) - rot[a] for c in adj[a]} for a in adj}
>>> sh = bearing_shape(adj, b)
>>> d = lambda i, j: math.dist(sh.xy[i], sh.xy[j])
>>> round(d(0, 1) / d(0, 2), 6) == round(1.0 / math.dist(pos[0], pos[2]), 6), sh.rigid
(True, True)
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import Mapping, Set

import numpy as np

from .redundancy import _connected

__all__ = ["Shape", "frame_offsets", "bearing_shape", "geometric_redundant"]

Bearings = Mapping[int, Mapping[int, float]]
Adjacency = Mapping[int, Set[int]]


@dataclass(frozen=True)
class Shape:
    """Positions up to similarity (``xy``; the largest link has length 1) and rigidity.

    ``rigid`` is False when the bearing Laplacian has more than one near-zero eigenvalue
    beyond the translations (the shape is not determined); ``gap`` is the ratio of the second
    to the first of those eigenvalues (large for a rigid, well-measured swarm).
    """

    xy: dict[int, tuple[float, float]]
    rigid: bool
    gap: float


def _links(adj: Adjacency, bearings: Bearings) -> list[tuple[int, int]]:
    return sorted({(a, b) if a < b else (b, a) for a in adj for b in adj[a]
                   if b in adj and a in adj[b] and b in bearings.get(a, {}) and a in bearings.get(b, {})})


def frame_offsets(adj: Adjacency, bearings: Bearings) -> dict[int, float]:
    """Rotation φ of every robot's frame relative to a common one, by angular synchronisation.

    Parameters
    ----------
    adj : Mapping[int, set[int]]
        Links (both bearings must be known for a link to count). Must be connected.
    bearings : Mapping[int, Mapping[int, float]]
        θ^a_b (rad, CCW, a's frame).

    Returns
    -------
    dict[int, float]
        φ_a (rad) with φ of the smallest ID equal to 0.

    >>> import math
    >>> b = {1: {2: 0.0}, 2: {1: math.pi - 0.5}}   # robot 2's frame is turned by +0.5 rad
    >>> round(frame_offsets({1: {2}, 2: {1}}, b)[2], 6)
    0.5
    """
    ids = sorted(adj)
    k = {v: i for i, v in enumerate(ids)}
    h = np.zeros((len(ids), len(ids)), complex)
    for a, b in _links(adj, bearings):
        z = cmath.exp(1j * (bearings[a][b] - bearings[b][a] + math.pi))  # z_b / z_a
        h[k[b], k[a]] += z
        h[k[a], k[b]] += z.conjugate()
    _, vec = np.linalg.eigh(h)
    z = vec[:, -1]
    z = z / np.where(np.abs(z) > 1e-12, np.abs(z), 1.0)
    z = z * z[0].conjugate()
    return {v: float(cmath.phase(z[k[v]])) for v in ids}


def bearing_shape(adj: Adjacency, bearings: Bearings, rigid_gap: float = 50.0) -> Shape:
    """Positions up to scale from bearings (see the module docstring, steps 1–2).

    Parameters
    ----------
    adj, bearings
        As in :func:`frame_offsets`.
    rigid_gap : float
        ``rigid`` needs the second-smallest non-translation eigenvalue to be at least this many
        times the smallest.

    Returns
    -------
    Shape
        Largest link scaled to 1.
    """
    ids = sorted(adj)
    n = len(ids)
    k = {v: i for i, v in enumerate(ids)}
    phi = frame_offsets(adj, bearings)
    lap = np.zeros((2 * n, 2 * n))
    links = _links(adj, bearings)
    for a, b in links:
        # the direction a -> b in the common frame, from both ends
        u = cmath.exp(1j * (phi[a] + bearings[a][b])) - cmath.exp(1j * (phi[b] + bearings[b][a]))
        t = cmath.phase(u)
        nrm = np.array([-math.sin(t), math.cos(t)])
        m = np.outer(nrm, nrm)
        ia, ib = 2 * k[a], 2 * k[b]
        for i, j, s in ((ia, ia, 1), (ib, ib, 1), (ia, ib, -1), (ib, ia, -1)):
            lap[i:i + 2, j:j + 2] += s * m
    # an orthonormal basis of the centred subspace (no translation)
    basis = np.linalg.qr(np.column_stack([np.tile([1.0, 0.0], n), np.tile([0.0, 1.0], n), np.eye(2 * n)]))[0][:, 2:]
    w, vec = np.linalg.eigh(basis.T @ lap @ basis)
    p = (basis @ vec[:, 0]).reshape(n, 2)
    # rigid: one eigenvalue near zero (the shape itself) and the next one well above it, on
    # the scale of the whole spectrum (a dangling robot or a flexible cycle adds a second,
    # exactly-zero mode, which would otherwise come out as "the shape")
    typical = float(np.median(w)) if len(w) else 0.0
    gap = float(w[1] / max(w[0], 1e-12 * max(typical, 1e-12))) if len(w) > 1 else math.inf
    rigid = len(w) > 1 and w[1] >= 1e-3 * typical and gap >= rigid_gap
    sign = sum(float(np.dot(p[k[b]] - p[k[a]], [math.cos(phi[a] + bearings[a][b]), math.sin(phi[a] + bearings[a][b])]))
               for a, b in links)
    p = p if sign >= 0 else -p
    longest = max((float(np.hypot(*(p[k[b]] - p[k[a]]))) for a, b in links), default=1.0)
    p = p / (longest if longest > 0 else 1.0)
    return Shape({v: (float(p[k[v], 0]), float(p[k[v], 1])) for v in ids}, bool(rigid), gap)


def _star_polygon(v: int, adj: Adjacency, xy: Mapping[int, tuple[float, float]]) -> list[tuple[float, float]] | None:
    """v's neighbours in angular order round v, or None when an angular gap is ≥ π (v is on the rim)."""
    if len(adj[v]) < 3:
        return None
    c = xy[v]
    ring = sorted((math.atan2(xy[u][1] - c[1], xy[u][0] - c[0]), u) for u in adj[v])
    gaps = [(ring[(i + 1) % len(ring)][0] - ring[i][0]) % (2 * math.pi) for i in range(len(ring))]
    if max(gaps) >= math.pi:
        return None
    return [xy[u] for _, u in ring]


def geometric_redundant(
    adj: Adjacency,
    bearings: Bearings,
    fence_vertices: Set[int],
    protected: Set[int] = frozenset(),
    margin: float = 0.08,
    step: float = 0.05,
) -> set[int] | None:
    """Interior robots whose removal keeps the enclosed region covered (module docstring).

    Parameters
    ----------
    adj, bearings
        Rips 1-skeleton and bearings θ^a_b.
    fence_vertices, protected
        Never removed.
    margin : float
        A point counts as covered within ``(1 − margin)`` r_v (bearing noise in the shape).
    step : float
        Sample spacing in units of r_v.

    Returns
    -------
    set[int] or None
        The removed robots, densest first; None when the shape is not rigid (no decision).
    """
    import shapely
    from shapely.ops import unary_union

    if len(adj) < 4:
        return set()
    shape = bearing_shape(adj, bearings)
    if not shape.rigid:
        return None
    xy = shape.xy
    interior = [v for v in sorted(adj) if v not in fence_vertices]
    stars = [_star_polygon(v, adj, xy) for v in interior]
    polys = [shapely.Polygon(s).buffer(0) for s in stars if s is not None]
    if not polys:
        return set()
    region = unary_union(polys)
    x0, y0, x1, y1 = region.bounds
    gx, gy = np.meshgrid(np.arange(x0, x1 + step, step), np.arange(y0, y1 + step, step))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]
    ids = sorted(adj)
    pos = np.array([xy[v] for v in ids])
    reach = 1.0 - margin
    within = np.hypot(pts[:, None, 0] - pos[None, :, 0], pts[:, None, 1] - pos[None, :, 1]) <= reach
    count = within.sum(axis=1)
    if (count == 0).any():
        return set()  # the region is not covered even now (a gap in the shape): decide nothing
    col = {v: i for i, v in enumerate(ids)}
    cur = {v: set(n) for v, n in adj.items()}
    removed: set[int] = set()
    for v in sorted((u for u in interior if u not in protected), key=lambda u: (-len(cur[u]), u)):
        mine = within[:, col[v]]
        if (count[mine] <= 1).any():
            continue
        trial = {u: (n - {v}) for u, n in cur.items() if u != v}
        if not _connected(trial, cur[v]):
            continue
        cur = trial
        count = count - mine
        removed.add(v)
    return removed

