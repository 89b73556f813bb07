"""One APGVG computation from one stage's complex (dissertation §4.2.1, Algorithm 6 line 4).

APGVG^i = ComputeGVG(𝒢^i_rv, {𝒪^i_α}): find the concave corners of 𝒪^i from the robots'
bearings, segment 𝒪^i between them, run the labelled wavefront (Algorithm 5) and thin the
result with the redundant-vertex post-check (Fig 4.6). This module only chains the four
algorithms of :mod:`~coordinator.mapping.corners`, :mod:`~coordinator.mapping.segmentation`,
:mod:`~coordinator.mapping.wavefront` and :mod:`~coordinator.mapping.redundant`.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import networkx as nx

from coordinator.mapping.corners import GAMMA, concave_corners
from coordinator.mapping.redundant import remove_redundant_vertices
from coordinator.mapping.segmentation import obstacle_graph, segment_obstacles
from coordinator.mapping.wavefront import Wavefront, compute_gvg

__all__ = ["StageGVG", "carry_labels", "compute_apgvg"]


@dataclass(frozen=True)
class StageGVG:
    """Everything computed for one stage.

    Attributes
    ----------
    vertices : frozenset
        APGVG^i after the post-check.
    raw : frozenset
        𝒱 straight from Algorithm 5.
    corners : frozenset
        Concave-corner robots of 𝒪^i.
    segments : tuple[frozenset, ...]
        V(𝒪^i_1), …, V(𝒪^i_σ).
    wavefront : Wavefront
        Distances and labels.
    """

    vertices: frozenset[Hashable]
    raw: frozenset[Hashable]
    corners: frozenset[Hashable]
    segments: tuple[frozenset[Hashable], ...]
    wavefront: Wavefront


def carry_labels(seeds: Mapping[Hashable, tuple[float, int]],
                 segments: Sequence[Collection[Hashable]]) -> dict[Hashable, tuple[float, int]]:
    """The earlier stage's ``(g, label)`` of robots of 𝒦^i in this stage's labels.

    A wall that runs on past 𝒦^i is one segment in each stage, under two numbers. An old
    label takes the number of the new segment that holds one of its wall robots (g = 0 in
    both stages; the first such robot by ``repr`` decides); an old label none of whose wall robots is
    on this stage's 𝒪 is a wall the stage does not see, and gets a number past the stage's
    own (``len(segments) + label``). Unreached robots (g = ∞) carry nothing.

    >>> carry_labels({"a": (0.0, 0), "b": (1.0, 0), "c": (2.0, 1)}, [{"x"}, {"a", "y"}])
    {'a': (0.0, 1), 'b': (1.0, 1), 'c': (2.0, 3)}
    """
    where = {v: k for k, segment in enumerate(segments) for v in segment}  # the later label wins, as in Algorithm 5
    same: dict[int, int] = {}
    for v, (g0, k) in sorted(seeds.items(), key=lambda item: repr(item[0])):
        if g0 == 0.0 and v in where:
            same.setdefault(k, where[v])
    sigma = len(segments)
    return {v: (float(g0), same.get(k, sigma + k)) for v, (g0, k) in seeds.items() if math.isfinite(g0) and k >= 0}


def compute_apgvg(
    graph: nx.Graph,
    obstacle_edges: Iterable[Collection[Hashable]],
    bearings: Mapping[Hashable, Mapping[Hashable, float]],
    *,
    obstacle_vertices: Iterable[Hashable] = (),
    triangles: Iterable[Collection[Hashable]] | None = None,
    touch: Mapping[Hashable, Sequence[bool]] | None = None,
    gamma: float = GAMMA,
    frontier: Collection[Hashable] = (),
    protected: Collection[Hashable] = (),
    seeds: Mapping[Hashable, tuple[float, int]] | None = None,
) -> StageGVG:
    """APGVG of one stage.

    Parameters
    ----------
    graph : networkx.Graph
        𝒢^i_rv, the stage's 1-skeleton.
    obstacle_edges : Iterable[Collection[Hashable]]
        1-simplices of 𝒪^i.
    bearings : Mapping[Hashable, Mapping[Hashable, float]]
        ``bearings[i][j]``, rad in ``i``'s own frame.
    obstacle_vertices : Iterable[Hashable]
        0-simplices of 𝒪^i without an obstacle edge (one-robot obstacle contacts).
    triangles : Iterable[Collection[Hashable]], optional
        2-simplices of the stage complex (default: 3-cliques of ``graph``).
    touch : Mapping[Hashable, Sequence[bool]], optional
        Touch sectors per robot.
    gamma : float
        Corner threshold γ (rad).
    frontier : Collection[Hashable]
        Robots of 𝒦^i (and of the old frontier the stage grew from). GVG robots on or next
        to them, and GVG robots of 𝒪 (branch tips at corners), are the ends of branches:
        the post-check keeps them, so a band two robots wide is thinned, not eaten from
        its end.
    protected : Collection[Hashable]
        Further robots the post-check must not drop.
    seeds : Mapping[Hashable, tuple[float, int]], optional
        ``(g, label)`` of 𝒦^i's robots from the stage before (labels in that stage's
        numbering, :func:`carry_labels`): the wavefront starts from them too, so the walls
        behind 𝒦^i count. Default: none, the dissertation's stage.

    Returns
    -------
    StageGVG

    Examples
    --------
    A 4-grid strip 5 robots wide between two straight walls: the GVG is the middle row.

    >>> G = nx.grid_2d_graph(6, 5)
    >>> walls = [((x, 0), (x + 1, 0)) for x in range(5)] + [((x, 4), (x + 1, 4)) for x in range(5)]
    >>> sorted(compute_apgvg(G, walls, {}).vertices) == [(x, 2) for x in range(6)]
    True
    """
    obstacle_edges = [tuple(e) for e in obstacle_edges]
    obstacle = obstacle_graph(obstacle_edges, obstacle_vertices)
    obstacle = obstacle.subgraph(v for v in obstacle if v in graph).copy()
    corners = concave_corners(bearings, list(obstacle.edges()), touch=touch, gamma=gamma) if bearings else set()
    segments = segment_obstacles(obstacle, corners)
    wave = compute_gvg(graph, segments, carry_labels(seeds, segments) if seeds else None)
    tri = None if triangles is None else [tuple(t) for t in triangles]
    anchors = set(frontier)
    ends = {
        v
        for v in wave.vertices
        if wave.g[v] == 0 or v in anchors or any(u in anchors for u in graph.neighbors(v))
    }
    kept = remove_redundant_vertices(wave.vertices, graph, tri, wave.g, ends | set(protected))
    return StageGVG(
        frozenset(kept),
        wave.vertices,
        frozenset(corners),
        tuple(frozenset(s) for s in segments),
        wave,
    )
