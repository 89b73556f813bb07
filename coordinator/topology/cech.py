"""Čech complex of equal discs in the plane (Definition 2).

Dissertation §2.1.1, Definition 2 (R. Ramaithitima): an n-simplex for every (n+1)-tuple of
discs with a common point. Equal discs of radius r centred at c_1..c_k share a point exactly
when the smallest circle enclosing the centres has radius <= r (its centre is then such a
point; conversely a common point p is within r of every centre, so the r-circle at p
encloses them). The smallest enclosing circle is computed exactly (up to float round-off)
with Welzl's incremental algorithm.

>>> discs_have_common_point([[0, 0], [1, 0], [0.5, 0.9]], 0.55)
False
>>> discs_have_common_point([[0, 0], [1, 0], [0.5, 0.9]], 0.6)
True
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from .complex import SimplicialComplex
from .errors import InvalidInput

__all__ = ["cech_complex", "discs_have_common_point", "smallest_enclosing_circle"]

logger = logging.getLogger(__name__)

REL_TOL = 1e-9  # relative tolerance on radius comparisons (float round-off only)


def _circle2(a: NDArray[np.float64], b: NDArray[np.float64]) -> tuple[float, float, float]:
    cx, cy = (a + b) / 2.0
    return float(cx), float(cy), float(math.dist(a, b) / 2.0)


def _circle3(a: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]) -> tuple[float, float, float]:
    """Circumcircle of three points (the widest diametral circle if they are collinear)."""
    bx, by = b - a
    cx, cy = c - a
    d = 2.0 * (bx * cy - by * cx)
    if abs(d) < 1e-300:
        pairs = [_circle2(a, b), _circle2(a, c), _circle2(b, c)]
        return max(pairs, key=lambda t: t[2])
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    ux = (cy * b2 - by * c2) / d
    uy = (bx * c2 - cx * b2) / d
    return float(a[0] + ux), float(a[1] + uy), float(math.hypot(ux, uy))


def _inside(circ: tuple[float, float, float], p: NDArray[np.float64]) -> bool:
    return math.hypot(p[0] - circ[0], p[1] - circ[1]) <= circ[2] * (1.0 + REL_TOL) + 1e-15


def smallest_enclosing_circle(points: ArrayLike) -> tuple[float, float, float]:
    """Smallest circle enclosing planar points (Welzl's algorithm, iterative form).

    Parameters
    ----------
    points : array_like, shape (k, 2)
        Points [m]; k >= 1.

    Returns
    -------
    (x, y, radius) : tuple of float
        Centre [m] and radius [m].

    Notes
    -----
    Deterministic move-to-front order: O(k) expected for points in general order, O(k^3)
    worst case; k is a simplex size here (<= 4 in practice).

    Examples
    --------
    >>> smallest_enclosing_circle([[0, 0], [2, 0], [1, 0.2]])
    (1.0, 0.0, 1.0)
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0 or not np.all(np.isfinite(pts)):
        raise InvalidInput(f"points must be a finite (k, 2) array with k >= 1, got shape {pts.shape}")
    circ = (float(pts[0, 0]), float(pts[0, 1]), 0.0)
    for i in range(1, len(pts)):
        if _inside(circ, pts[i]):
            continue
        circ = (float(pts[i, 0]), float(pts[i, 1]), 0.0)
        for j in range(i):
            if _inside(circ, pts[j]):
                continue
            circ = _circle2(pts[i], pts[j])
            for m in range(j):
                if not _inside(circ, pts[m]):
                    circ = _circle3(pts[i], pts[j], pts[m])
    return circ


def discs_have_common_point(centers: ArrayLike, radius: float) -> bool:
    """Whether equal discs of ``radius`` around ``centers`` have a common point.

    Parameters
    ----------
    centers : array_like, shape (k, 2)
        Disc centres [m].
    radius : float
        Disc radius r [m] (closed discs).

    Returns
    -------
    bool
        True iff the smallest enclosing circle of the centres has radius <= r (relative
        tolerance 1e-9 for round-off).

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.1, Definition 2 (Čech complex).

    Examples
    --------
    >>> discs_have_common_point([[0, 0], [2, 0]], 1.0)
    True
    >>> discs_have_common_point([[0, 0], [2.01, 0]], 1.0)
    False
    """
    if not (radius >= 0 and math.isfinite(radius)):
        raise InvalidInput(f"radius={radius!r}: use a finite radius >= 0 [m]")
    return smallest_enclosing_circle(centers)[2] <= radius * (1.0 + REL_TOL)


def cech_complex(points: ArrayLike, radius: float, max_dim: int | None = 2) -> SimplicialComplex:
    """Čech complex (nerve) of closed discs of equal ``radius`` centred at ``points``.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Disc centres [m]; vertex ``i`` is ``points[i]``.
    radius : float
        Disc radius r [m] (Definition 2's eps/2).
    max_dim : int or None, optional
        Highest simplex dimension (default 2).

    Returns
    -------
    SimplicialComplex
        Vertices ``0..n-1``; an edge for centres within 2r; a k-simplex (k >= 2) when its
        k+1 discs share a point.

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.1, Definition 2 and Figure 2.3.

    Examples
    --------
    Three unit discs on an equilateral triangle of side 1.9 pairwise overlap (Rips has
    the triangle) but share no point (circumradius 1.097 > 1):

    >>> h = 1.9 * 3 ** 0.5 / 2
    >>> cech_complex([[0, 0], [1.9, 0], [0.95, h]], 1.0).f_vector()
    [3, 3]
    >>> cech_complex([[0, 0], [1.9, 0], [0.95, h]], 1.1).f_vector()
    [3, 3, 1]
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or (len(pts) and pts.shape[1] != 2) or not np.all(np.isfinite(pts)):
        raise InvalidInput(f"points must be a finite (n, 2) array, got shape {pts.shape}")
    if not (radius > 0 and math.isfinite(radius)):
        raise InvalidInput(f"radius={radius!r}: use a finite radius > 0 [m]")
    n = len(pts)
    higher: list[set[int]] = [set() for _ in range(n)]
    if n:
        pairs = cKDTree(pts).query_pairs(2.0 * radius * (1.0 + REL_TOL), output_type="ndarray")
        for a, b in pairs.tolist():
            higher[min(a, b)].add(max(a, b))

    def accept(s: tuple[int, ...]) -> bool:
        return discs_have_common_point(pts[list(s)], radius)

    return SimplicialComplex._from_cliques(list(range(n)), higher, max_dim, accept)
