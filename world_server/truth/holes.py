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

from collections.abc import Iterable, Mapping, Sequence

import networkx as nx
import numpy as np
from scipy import ndimage

from swarm_maps.model import WorldMap

__all__ = ["hole_count", "free_components", "betti_numbers", "hole_points", "hole_loops"]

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


def hole_points(world_map: WorldMap, resolution: float | None = None) -> np.ndarray:
    """One point inside each hole counted by :func:`hole_count` (m, shape (holes, 2)): the
    centre of the blocked cell of each hole's component farthest from free cells."""
    res = _resolution(world_map, resolution)
    free = _free_grid(world_map, res)
    labels, n = ndimage.label(~free, structure=_SQUARE)
    border = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])).tolist())
    depth = ndimage.distance_transform_edt(~free)
    xmin, ymin, _, _ = world_map.bounds
    pad = 2 * res
    out = []
    for k in range(1, n + 1):
        if k in border:
            continue
        cells = np.argwhere(labels == k)
        i, j = cells[int(np.argmax(depth[cells[:, 0], cells[:, 1]]))]
        out.append((xmin - pad + res * (j + 0.5), ymin - pad + res * (i + 0.5)))
    return np.array(out, dtype=float).reshape(-1, 2)


def hole_loops(points: np.ndarray, positions: Mapping[int, Sequence[float]],
               edges: Iterable[tuple[int, int]]) -> int:
    """How many independent loops of the graph (``edges`` between robots at ``positions``)
    go round different sets of holes (one point inside each hole, :func:`hole_points`).

    Each edge gets the parity of its crossings with a ray from each hole point in +x; a
    loop's parities XOR to the holes it winds round an odd number of times. The answer is
    the rank over Z2 of those vectors over a cycle basis. A map whose β1 equals the holes
    but that has a loop round free floor instead of one round a hole has fewer hole loops
    than holes. Edges must not cross holes (they are lines of sight).

    >>> ring = [(0, 1), (1, 2), (2, 3), (3, 0)]
    >>> square = {0: (0, 0), 1: (2, 0), 2: (2, 2), 3: (0, 2)}
    >>> hole_loops(np.array([[1.0, 1.0]]), square, ring), hole_loops(np.array([[5.0, 1.0]]), square, ring)
    (1, 0)
    """
    graph = nx.Graph()
    graph.add_edges_from(edges)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not len(pts) or graph.number_of_edges() == 0:
        return 0

    def parity(a: int, b: int) -> int:
        (xa, ya), (xb, yb) = positions[a], positions[b]
        bits = 0
        for k, (px, py) in enumerate(pts):
            if (ya > py) != (yb > py) and xa + (py - ya) * (xb - xa) / (yb - ya) > px:
                bits |= 1 << k
        return bits

    # Z2 rank by pivot insertion, written out here rather than taken from the coordinator's
    # homology or free-loop code: this is the judge of that code and must not share it
    pivots: dict[int, int] = {}
    for cycle in nx.cycle_basis(graph):
        v = 0
        for a, b in zip(cycle, cycle[1:] + cycle[:1]):
            v ^= parity(a, b)
        while v:
            top = v.bit_length() - 1
            if top not in pivots:
                pivots[top] = v
                break
            v ^= pivots[top]
    return len(pivots)
