"""Concave-corner detection and segmentation of 𝒪 on hand-built chains (dissertation §4.2.1,
Fig 4.3 a–c, Fig 4.5)."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coordinator.mapping.corners import GAMMA, concave_corners, obstacle_gap
from coordinator.mapping.segmentation import segment_obstacles


def bearings_from(positions: dict[str, tuple[float, float]], r: float, seed: int = 0) -> dict:
    """Local-frame bearings for every pair closer than ``r``, each robot with a random heading."""
    rng = np.random.default_rng(seed)
    heading = {k: float(rng.uniform(-math.pi, math.pi)) for k in positions}
    out: dict[str, dict[str, float]] = {k: {} for k in positions}
    for a, pa in positions.items():
        for b, pb in positions.items():
            if a != b and math.dist(pa, pb) < r:
                world = math.atan2(pb[1] - pa[1], pb[0] - pa[0])
                out[a][b] = (world - heading[a] + math.pi) % (2 * math.pi) - math.pi
    return out


def chain(*names: str) -> list[tuple[str, str]]:
    return list(zip(names, names[1:]))


# Fig 4.3a: a straight wall is not a corner.
STRAIGHT = {
    "a": (0.0, 0.1), "b": (0.9, 0.1), "c": (1.8, 0.1), "d": (2.7, 0.1),
    "p": (0.45, 0.9), "q": (1.35, 0.9), "s": (2.25, 0.9),
}
# Fig 4.3b: a right-angle corner at "c" (walls along y = 0 and x = 0).
RIGHT = {
    "a2": (1.9, 0.1), "a1": (1.0, 0.1), "c": (0.1, 0.1), "b1": (0.1, 1.0), "b2": (0.1, 1.9),
    "m": (0.8, 0.8), "m2": (1.7, 0.9), "m3": (0.9, 1.7),
}
# Convex obstacle corner: the obstacle is the quadrant x < 0, y < 0; "t" sits at its tip.
CONVEX = {
    "a2": (-1.9, 0.1), "a1": (-1.0, 0.1), "t": (0.1, 0.1), "b1": (0.1, -1.0), "b2": (0.1, -1.9),
    "m": (-1.4, 0.9), "n": (0.8, 0.8), "o": (0.9, -1.4),
}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_straight_wall_has_no_corner(seed: int) -> None:
    b = bearings_from(STRAIGHT, 1.3, seed)
    assert concave_corners(b, chain("a", "b", "c", "d")) == set()
    gap = obstacle_gap(b["b"], {"a", "c"})
    assert gap is not None and gap.free_angle == pytest.approx(math.pi, abs=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_right_angle_corner_is_found_in_any_frame(seed: int) -> None:
    b = bearings_from(RIGHT, 1.3, seed)
    assert concave_corners(b, chain("a2", "a1", "c", "b1", "b2")) == {"c"}
    gap = obstacle_gap(b["c"], {"a1", "b1"})
    assert gap is not None and gap.free_angle == pytest.approx(math.pi / 2, abs=1e-9)


def test_convex_obstacle_corner_is_not_concave() -> None:
    b = bearings_from(CONVEX, 1.3)
    gap = obstacle_gap(b["t"], {"a1", "b1"})
    assert gap is not None and gap.free_angle == pytest.approx(1.5 * math.pi, abs=1e-9)
    assert concave_corners(b, chain("a2", "a1", "t", "b1", "b2")) == set()


def test_threshold_gamma_is_three_quarters_pi() -> None:
    assert GAMMA == pytest.approx(3 * math.pi / 4)
    # a 120° bend is a corner, a 150° bend is not
    for angle, expected in ((math.radians(120), {"i"}), (math.radians(150), set())):
        pos = {
            "j1": (-1.0, 0.0),
            "i": (0.0, 0.0),
            "j2": (-math.cos(angle), math.sin(angle)),  # ∠ j1 i j2 = angle, above the x axis
            "k": (-0.6 * math.cos(angle / 2), 0.6 * math.sin(angle / 2)),  # on the free side
        }
        b = bearings_from(pos, 1.5)
        assert concave_corners(b, chain("j1", "i", "j2")) == expected


def fig_4_3c() -> dict[str, dict[str, float]]:
    """Fig 4.3c: {i, j2} and {j2, j3} are in 𝒪 by Algorithm 3's convex-corner rule; the
    obstacle wedge at j2 is thin, so the chain turns back at j2."""
    pos = {
        "j1": (-1.0, 0.0), "i": (0.0, 0.0), "j2": (0.35, 0.95), "j3": (0.45, 0.05),
        "k": (-0.5, 0.8),
    }
    b = bearings_from(pos, 1.2)
    b["j3"] = {"j2": b["j3"]["j2"]}  # j3's far side does not matter here
    b["k"] = {}
    b["i"].pop("j3", None)
    b["j3"].pop("i", None)
    return b


def test_normality_condition_rejects_fig_4_3c() -> None:
    b = fig_4_3c()
    edges = chain("j1", "i", "j2", "j3")
    gap_i = obstacle_gap(b["i"], {"j1", "j2"})
    assert gap_i is not None and gap_i.free_angle < GAMMA  # the angle alone says "corner"
    gap_j2 = obstacle_gap(b["j2"], {"i", "j3"})
    assert gap_j2 is not None and gap_j2.free_angle > 2 * math.pi - GAMMA
    assert concave_corners(b, edges, normality=False) == {"i"}
    assert concave_corners(b, edges) == set()


def test_two_neighbours_only_needs_touch_to_decide() -> None:
    b = bearings_from({"i": (0.0, 0.0), "j1": (0.9, 0.0), "j2": (0.0, 0.9)}, 1.0, seed=3)
    edges = chain("j1", "i", "j2")
    assert obstacle_gap(b["i"], {"j1", "j2"}) is None
    assert concave_corners(b, edges) == set()
    # the bisector of the 90° free wedge, in i's frame, and its opposite (into the obstacle)
    free_dir = math.atan2(math.sin(b["i"]["j1"]) + math.sin(b["i"]["j2"]), math.cos(b["i"]["j1"]) + math.cos(b["i"]["j2"]))
    n_t = 8

    def sector(direction: float) -> tuple[bool, ...]:
        k = int(((direction + math.pi) % (2 * math.pi)) / (2 * math.pi / n_t))
        return tuple(s == k for s in range(n_t))

    assert concave_corners(b, edges, touch={"i": sector(free_dir + math.pi)}) == {"i"}
    assert concave_corners(b, edges, touch={"i": sector(free_dir)}) == set()


def test_segmentation_of_a_room_by_its_four_corners() -> None:
    ring = nx.cycle_graph(16)  # 4 walls of 4 robots; corners at 0, 4, 8, 12
    segments = segment_obstacles(ring, {0, 4, 8, 12})
    assert len(segments) == 4
    assert sorted(v for s in segments for v in s) == list(range(16))
    for s in segments:
        assert nx.is_connected(ring.subgraph(s))
        assert len(s - {0, 4, 8, 12}) == 3  # one wall each; corners join either side


def test_segmentation_keeps_a_corner_free_obstacle_whole() -> None:
    room = nx.cycle_graph(12)
    hole = nx.relabel_nodes(nx.cycle_graph(8), lambda v: 100 + v)
    obstacle = nx.union(room, hole)
    segments = segment_obstacles(obstacle, {0, 3, 6, 9})
    assert {frozenset(range(100, 108))} <= {frozenset(s) for s in segments}
    assert len(segments) == 5


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(2, 25),
    p=st.floats(0.05, 0.5),
    seed=st.integers(0, 10_000),
    corner_frac=st.floats(0.0, 0.6),
)
def test_segments_partition_o_into_connected_pieces(n: int, p: float, seed: int, corner_frac: float) -> None:
    graph = nx.gnp_random_graph(n, p, seed=seed)
    rng = np.random.default_rng(seed)
    corners = {v for v in graph if rng.random() < corner_frac}
    segments = segment_obstacles(graph, corners)
    flat = [v for s in segments for v in s]
    assert sorted(flat) == sorted(graph)  # disjoint and covering
    for s in segments:
        assert nx.is_connected(graph.subgraph(s))
    # two non-corner robots adjacent in O - corners share a label
    label = {v: k for k, s in enumerate(segments) for v in s}
    for a, b in graph.edges():
        if a not in corners and b not in corners:
            assert label[a] == label[b]


def test_zig_zag_along_an_oblique_lattice_wall_is_not_a_corner() -> None:
    # a wall along x = 0 cutting a triangular lattice: the chain alternates 120° / 240°
    pos = {}
    for row in range(6):
        for col in range(3):
            pos[f"{row},{col}"] = (0.1 + 0.4 * (row % 2) + 0.8 * col, 0.69 * row)
    b = bearings_from(pos, 0.85, seed=5)
    wall = chain(*(f"{row},0" for row in range(6)))
    gap = obstacle_gap(b["2,0"], {"1,0", "3,0"})
    assert gap is not None and gap.free_angle == pytest.approx(math.radians(120), abs=0.02)
    assert concave_corners(b, wall, normality=False) >= {"2,0"}  # the angle alone is fooled
    assert concave_corners(b, wall) == set()
