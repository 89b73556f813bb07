"""Rips complex of the visibility disks, built from neighbour lists (Algorithm 2).

Dissertation §3.2 and Algorithm 2 (R. Ramaithitima, dissertation §3.2, Algorithm 2): robots
know that their disks of visibility overlap only when *both* see each other, so an edge
{i, j} needs i ∈ N_j and j ∈ N_i, and a triangle {i, j, k} needs all three pairs. The complex
is the clique (flag) complex of that mutual-visibility graph, truncated at dimension 2 by
default ("we do not construct any 3 or higher dimensional simplices", §3.2).

>>> K = rips_from_neighbours({1: [2, 3], 2: [1, 3], 3: [1, 2, 4], 4: []})
>>> K.f_vector()
[4, 3, 1]
"""

from __future__ import annotations

import logging
from collections.abc import Hashable, Iterable, Mapping

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from .complex import SimplicialComplex
from .errors import InvalidInput

__all__ = ["rips_from_neighbours", "rips_from_points", "neighbours_within"]

logger = logging.getLogger(__name__)


def rips_from_neighbours(
    neighbours: Mapping[Hashable, Iterable[Hashable]],
    max_dim: int | None = 2,
    mutual: bool = True,
) -> SimplicialComplex:
    """Rips complex R_rv from each robot's list of visible neighbours (Algorithm 2).

    Parameters
    ----------
    neighbours : Mapping[H, Iterable[H]]
        ``neighbours[i]`` is N_i, the IDs robot ``i`` sees (bearing-sensor detections; no
        ranges needed). Every key becomes a vertex; self-references are ignored.
    max_dim : int or None, optional
        Highest simplex dimension (default 2, dissertation §3.2). ``None`` builds the full
        clique complex.
    mutual : bool, optional
        True (default): an edge needs both robots to see each other (§3.2 mutual
        visibility). False: one sighting suffices (IDs not among the keys then also become
        vertices).

    Returns
    -------
    SimplicialComplex
        Vertices are the robot IDs; a k-simplex for every (k+1)-clique of the visibility
        graph up to ``max_dim``.

    Raises
    ------
    InvalidInput
        If a neighbour list is not an iterable of hashable IDs.

    Notes
    -----
    O(E·d) for E edges and mean degree d at ``max_dim=2``. With ``mutual=True`` this is
    Algorithm 2 with its test "j ∈ N_k" applied to every pair of the triangle.

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §3.2, Algorithm 2 (ComputeRipsComplex).

    Examples
    --------
    Robot 3 sees 4 but 4 does not see 3, so there is no edge {3, 4}:

    >>> K = rips_from_neighbours({1: [2, 3], 2: [1, 3], 3: [1, 2, 4], 4: [5], 5: [4]})
    >>> sorted(sorted(e) for e in K.edges())
    [[1, 2], [1, 3], [2, 3], [4, 5]]
    >>> rips_from_neighbours({3: [4], 4: []}, mutual=False).f_vector()
    [2, 1]
    """
    if not isinstance(neighbours, Mapping):
        raise InvalidInput(f"neighbours must be a mapping robot -> iterable of IDs, got {type(neighbours).__name__}")
    sees: dict[Hashable, set[Hashable]] = {}
    for i, lst in neighbours.items():
        try:
            sees[i] = set(lst) - {i}
        except TypeError as exc:
            raise InvalidInput(f"neighbours[{i!r}] = {lst!r} is not an iterable of hashable robot IDs") from exc
    labels: list[Hashable] = list(sees)
    if not mutual:
        extra = dict.fromkeys(j for s in sees.values() for j in s if j not in sees)
        labels.extend(extra)
    pos = {v: n for n, v in enumerate(labels)}
    higher: list[set[int]] = [set() for _ in labels]
    for i, s in sees.items():
        a = pos[i]
        for j in s:
            if mutual and (j not in sees or i not in sees[j]):
                continue
            b = pos[j]
            higher[min(a, b)].add(max(a, b))
    return SimplicialComplex._from_cliques(labels, higher, max_dim)


def neighbours_within(points: ArrayLike, radius: float) -> dict[int, list[int]]:
    """Neighbour lists of points within ``radius`` of each other (a geometric stand-in for sensing).

    Parameters
    ----------
    points : array_like, shape (n, d)
        Positions [m].
    radius : float
        Visibility radius r_v [m]; pairs at distance <= radius are neighbours.

    Returns
    -------
    dict[int, list[int]]
        ``{i: sorted neighbours of i}`` for point indices ``0..n-1``.

    Examples
    --------
    >>> neighbours_within([[0, 0], [1, 0], [3, 0]], 1.5)
    {0: [1], 1: [0], 2: []}
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or not np.all(np.isfinite(pts)):
        raise InvalidInput(f"points must be a finite (n, d) array, got shape {pts.shape}")
    if not (radius > 0 and np.isfinite(radius)):
        raise InvalidInput(f"radius={radius!r}: use a finite radius > 0 [m]")
    nb: dict[int, list[int]] = {i: [] for i in range(len(pts))}
    if len(pts):
        for a, b in cKDTree(pts).query_pairs(radius, output_type="ndarray").tolist():
            nb[a].append(b)
            nb[b].append(a)
    for lst in nb.values():
        lst.sort()
    return nb


def rips_from_points(points: ArrayLike, radius: float, max_dim: int | None = 2) -> SimplicialComplex:
    """Vietoris–Rips complex R_eps of points: simplices are sets pairwise within ``radius``.

    Dissertation §2.1.1, Definition 3 (with eps = ``radius``); vertices are point indices.

    Parameters
    ----------
    points : array_like, shape (n, d)
        Positions [m].
    radius : float
        eps [m].
    max_dim : int or None, optional
        Highest dimension (default 2).

    Returns
    -------
    SimplicialComplex

    Examples
    --------
    >>> rips_from_points([[0, 0], [1, 0], [0.5, 0.8]], 1.1).f_vector()
    [3, 3, 1]
    """
    return rips_from_neighbours(neighbours_within(points, radius), max_dim=max_dim)
