"""A cycle's wavefront carried on from the cycle before (``seed_wave``: ``carry_labels`` and
the ``seeds`` of ComputeGVG, an addition to Algorithm 5 of dissertation §4.2.1).

A corridor seven robots wide (walls on rows 0 and 6) mapped in two stages: stage 1 is
columns 0-5, its frontier 𝒦^1 column 5; stage 2 is columns 5-11. The oracle is the
wavefront of the whole corridor in one piece, whose GVG is the middle row.
"""

from __future__ import annotations

import networkx as nx

from coordinator.mapping.apgvg import carry_labels, compute_apgvg
from coordinator.mapping.wavefront import compute_gvg

LENGTH, WIDTH = 12, 7


def corridor(columns: range) -> nx.Graph:
    return nx.relabel_nodes(nx.grid_2d_graph(len(columns), WIDTH), lambda v: (columns[v[0]], v[1]))


def wall_edges(columns: range, row: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    return [((x, row), (x + 1, row)) for x in columns[:-1]]


def stage_one_seeds() -> dict[tuple[int, int], tuple[float, int]]:
    """𝒦^1's (g, label) at the close of stage 1 (bottom wall first: label 0)."""
    one = range(0, 6)
    res = compute_apgvg(corridor(one), wall_edges(one, 0) + wall_edges(one, WIDTH - 1), {})
    wave = res.wavefront
    return {(5, y): (wave.g[(5, y)], wave.label[(5, y)]) for y in range(WIDTH)}


def test_carried_labels_match_the_whole_corridor():
    whole = compute_gvg(nx.grid_2d_graph(LENGTH, WIDTH), [{(x, 0) for x in range(LENGTH)}, {(x, 6) for x in range(LENGTH)}])
    two = range(5, LENGTH)
    seeds = stage_one_seeds()
    # stage 2 lists its walls the other way round: top first, so its numbers differ from stage 1's
    segments = [{(x, 6) for x in two}, {(x, 0) for x in two}]
    carried = carry_labels(seeds, segments)
    assert carried[(5, 0)][1] == 1 and carried[(5, 6)][1] == 0
    wave = compute_gvg(corridor(two), segments, carried)
    assert set(wave.vertices) == {v for v in whole.vertices if v[0] >= 5} == {(x, 3) for x in two}
    assert all(wave.g[v] == whole.g[v] for v in corridor(two))
    # the same seeds in stage 1's numbers would make the bottom wall two walls: spurious GVG robots
    raw = compute_gvg(corridor(two), segments, seeds)
    assert set(raw.vertices) - {(x, 3) for x in two}


def test_a_wall_the_stage_never_touched_still_counts():
    two = range(5, LENGTH)
    graph = corridor(two)
    bottom_only = wall_edges(two, 0)  # no robot of stage 2 touched the top wall
    alone = compute_apgvg(graph, bottom_only, {})
    assert not alone.vertices  # one wall: no two wavefronts meet
    seeded = compute_apgvg(graph, bottom_only, {}, seeds=stage_one_seeds())
    near = {y for x, y in seeded.vertices if x <= 6}
    assert near and near <= {2, 3, 4}  # next to 𝒦^1 the GVG stays near the middle row
    segments = [{(x, 0) for x in two}]
    top_label = stage_one_seeds()[(5, 6)][1]
    assert carry_labels(stage_one_seeds(), segments)[(5, 6)][1] == len(segments) + top_label  # unseen: past σ
