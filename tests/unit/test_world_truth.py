"""world_server.truth: coverage, hexagonal count, holes, medial axis, contamination."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.model import WorldMap
from world_server.truth import (
    ContaminationTracker,
    VisibilityRaster,
    betti_numbers,
    coverage_fraction,
    distance_to_medial_axis,
    hex_lattice,
    hex_packing_count,
    hole_count,
    medial_axis,
)
from world_server.truth.holes import hole_loops, hole_points

SQUARE = WorldMap("sq", ((0, 0), (4, 0), (4, 4), (0, 4)), (), {"source": (2, 2)})
# the table of test_maps.EXPECTED_OBSTACLES, by construction of each map
EXPECTED_OBSTACLES = {
    "open-rect": 0, "structured": 4, "simple-entrance": 3, "office": 3, "pe-tree": 0, "pe-ladder": 2,
    "pe-grid": 12, "pe-hallway": 3, "quick-room": 0, "quick-loop": 1,
}


def test_one_robot_in_an_open_square_covers_pi_r2_over_area() -> None:
    for r in (0.5, 1.0, 1.5):
        f = coverage_fraction(SQUARE, [[2.0, 2.0]], r_v=r, resolution=0.02)
        assert f == pytest.approx(math.pi * r * r / 16.0, rel=0.01)


def test_walls_block_coverage() -> None:
    m = CATALOGUE["quick-loop"][0]()  # obstacle x 1.9..3.1, y 1.65..2.85
    vr = VisibilityRaster(m, 0.05)
    seen = vr.seen(np.array([[1.5, 2.25]]), 3.0)
    cells = vr.cells[seen]
    assert not np.any((cells[:, 0] > 3.2) & (np.abs(cells[:, 1] - 2.25) < 0.3))  # shadow behind it
    # exact oracle: cells whose segment to the robot crosses no wall (shapely)
    lines = shapely.linestrings(np.stack([np.broadcast_to([1.5, 2.25], vr.cells.shape), vr.cells], axis=1))
    near = np.hypot(*(vr.cells - [1.5, 2.25]).T) <= 3.0
    truth = near & ~shapely.intersects(lines, m.polygon.boundary)
    assert np.array_equal(seen, truth)


def test_full_coverage_and_empty_swarm() -> None:
    pts = hex_lattice(SQUARE, 1.0)
    assert coverage_fraction(SQUARE, pts, r_v=1.0, resolution=0.05) == 1.0
    assert coverage_fraction(SQUARE, np.zeros((0, 2)), r_v=1.0) == 0.0


def test_hex_packing_count() -> None:
    assert hex_packing_count(67.45, 1.0) == 78  # Fig 3.10
    assert hex_packing_count(4 * math.sqrt(3) / 2, 2.0) == 1
    # an overlaid lattice loses part of a row/column at the walls: within 10 % of the area count
    assert 70 <= len(hex_lattice(CATALOGUE["open-rect"][0](), 1.0)) <= 78
    with pytest.raises(ValueError):
        hex_packing_count(1.0, 0.0)


@pytest.mark.parametrize("name", sorted(EXPECTED_OBSTACLES))
def test_hole_count_of_built_in_maps_equals_obstacles(name: str) -> None:
    m = CATALOGUE[name][0]()
    assert hole_count(m) == EXPECTED_OBSTACLES[name] == m.n_holes
    assert betti_numbers(m)[0] == 1


def test_hole_count_of_random_maps() -> None:
    for seed in range(3):
        m = CATALOGUE["random-rect"][0](d=1.0, o=0.3, seed=seed)
        assert hole_count(m) == m.n_holes > 3


def test_medial_axis_of_a_corridor_is_its_centre_line() -> None:
    m = WorldMap("c", ((0, 0), (6, 0), (6, 1), (0, 1)), (), {})
    ax = medial_axis(m, spacing=0.02)
    mid = ax.points[(ax.points[:, 0] > 0.6) & (ax.points[:, 0] < 5.4)]
    assert len(mid) > 100
    assert np.all(np.abs(mid[:, 1] - 0.5) < 0.02)
    assert np.allclose(ax.radius[(ax.points[:, 0] > 0.6) & (ax.points[:, 0] < 5.4)], 0.5, atol=0.02)
    d = distance_to_medial_axis(m, [[3.0, 0.5], [3.0, 0.9]], spacing=0.02)
    assert d[0] < 0.02 and d[1] == pytest.approx(0.4, abs=0.02)


def test_medial_axis_goes_around_an_obstacle() -> None:
    m = CATALOGUE["quick-loop"][0]()
    ax = medial_axis(m)
    # between the obstacle (x 1.9..3.1) and the south wall (y 0) the axis runs at y = 1.65/2
    south = ax.points[(ax.points[:, 0] > 2.2) & (ax.points[:, 0] < 2.8) & (ax.points[:, 1] < 1.65)]
    assert len(south) and np.all(np.abs(south[:, 1] - 0.825) < 0.05)
    # every axis point is (nearly) equidistant from two walls: its clearance equals the disc radius
    assert np.all(ax.radius > 0)


def test_medial_axis_runs_through_a_door() -> None:
    # A room under a corridor, parted by a 0.2 m wall with a 1 m door (x 2.5..3.5, y
    # 4.4..4.6). Every point of the door's centre line below the door has the two jamb
    # corners as its nearest boundary points: one long Voronoi ridge with no vertex
    # inside, so the axis must be sampled along ridges, not only at vertices (it was not
    # before Round 13: the truth's axis did not go through any door of mapping-office).
    from shapely.geometry import box

    free = box(0, 0, 6, 6.5).difference(box(0, 4.4, 2.5, 4.6)).difference(box(3.5, 4.4, 6, 4.6))
    m = WorldMap.from_polygon("room-corridor", free, {})
    ax = medial_axis(m)
    # in the passage, and up to half the door's width beyond each face (object angle
    # ≥ π/2 from the jamb corners) ...
    d = ax.distance([[3.0, 4.5], [3.0, 4.0], [3.0, 5.0], [3.0, 3.95]])
    assert np.all(d < 0.05), d
    # ... but not further on the centre line, where the corners subtend less than π/2:
    # there the nearest axis point is the stub's end or the room's own axis
    far = ax.distance([[3.0, 3.4]])[0]
    assert far > 0.3, far
    # and the ridges between neighbouring samples of one wall add nothing along the walls
    wall = (ax.points[:, 1] > 1.0) & (ax.points[:, 1] < 4.0) & (ax.points[:, 0] < 0.3)
    assert not wall.any(), ax.points[wall]


def corridor() -> WorldMap:
    return WorldMap("c", ((0, 0), (8, 0), (8, 1), (0, 1)), (), {"source": (0.5, 0.5)})


def test_corridor_swept_by_one_observer_ends_clear() -> None:
    tr = ContaminationTracker(corridor(), resolution=0.05, r=1.0)
    first = tr.update([[0.5, 0.5]])
    assert 0.7 < first < 0.9
    for x in np.arange(0.5, 7.55, 0.1):
        f = tr.update([[x, 0.5]])
    assert f == 0.0
    assert tr.contaminated_grid().sum() == 0


def test_stationary_observer_leaves_corridor_contaminated() -> None:
    tr = ContaminationTracker(corridor(), resolution=0.05, r=1.0)
    for _ in range(50):
        f = tr.update([[0.5, 0.5]])
    assert f == pytest.approx(first_fraction := tr.fraction) and 0.7 < first_fraction < 0.9


def test_walking_back_lets_contamination_return() -> None:
    tr = ContaminationTracker(corridor(), resolution=0.05, r=1.0)
    for x in np.arange(0.5, 4.0, 0.1):
        tr.update([[x, 0.5]])
    cleared = tr.fraction
    assert cleared < 0.6
    # jump back to the start: the cleared middle is exposed to the contaminated far end
    f = tr.update([[0.5, 0.5]])
    assert f > cleared


def test_loop_needs_two_pursuers() -> None:
    """A 1 m wide ring corridor: one pursuer walking round never clears it, two meeting do."""
    m = WorldMap("ring", ((0, 0), (4, 0), (4, 4), (0, 4)), (((1, 1), (3, 1), (3, 3), (1, 3)),), {})

    def along(points: list[tuple[float, float]], step: float = 0.1) -> list[np.ndarray]:
        out = []
        for a, b in zip(points[:-1], points[1:]):
            n = max(1, int(np.ceil(np.hypot(b[0] - a[0], b[1] - a[1]) / step)))
            out += [np.array(a) + (np.array(b) - np.array(a)) * t for t in np.arange(n) / n]
        return out + [np.array(points[-1])]

    loop = along([(0.5, 2.0), (0.5, 3.5), (3.5, 3.5), (3.5, 0.5), (0.5, 0.5), (0.5, 2.0), (0.5, 3.5)])
    one = ContaminationTracker(m, resolution=0.05, r=1.0)
    f1 = [one.update([p]) for p in loop]
    assert min(f1) > 0.2
    north = along([(0.5, 2.0), (0.5, 3.5), (3.5, 3.5), (3.5, 2.0)])
    south = along([(0.5, 2.0), (0.5, 0.5), (3.5, 0.5), (3.5, 2.0)])
    two = ContaminationTracker(m, resolution=0.05, r=1.0)
    f2 = [two.update([a, b]) for a, b in zip(north, south)]
    assert f2[-1] == 0.0
    assert all(x >= y - 1e-12 for x, y in zip(f2, f2[1:]))  # never recontaminates on the way


def test_thin_wall_does_not_leak_contamination() -> None:
    """A 1 cm wall (thinner than a cell) splits two rooms joined by a door at the top.

    Sweeping the narrow left room bottom-up and stopping in front of the door leaves it clear:
    its unseen part touches the contaminated right room only across the thin wall."""
    m = WorldMap(
        "two", ((0, 0), (1.2, 0), (1.2, 2.4), (1.21, 2.4), (1.21, 0), (3, 0), (3, 3), (0, 3)), (),
        {"source": (0.6, 0.3)},
    )
    tr = ContaminationTracker(m, resolution=0.05, r=1.0)
    for y in np.arange(0.3, 2.61, 0.05):
        f = tr.update([[0.6, y]])
    left = tr.raster.cells[:, 0] < 1.2
    unseen_left = left & ~tr.visible
    assert unseen_left.sum() > 100  # most of the left room is out of view now ...
    assert not tr.contaminated[left].any()  # ... and still clear
    right_low = (tr.raster.cells[:, 0] > 1.21) & (tr.raster.cells[:, 1] < 2.0)
    assert tr.contaminated[right_low].all() and f > 0.4


def _ring(bounds: tuple[float, float, float, float], offset: float, step: float = 0.4) -> list[tuple[float, float]]:
    """Points every ``step`` m on the rectangle ``bounds`` grown by ``offset``, in order."""
    x0, y0, x1, y1 = bounds[0] - offset, bounds[1] - offset, bounds[2] + offset, bounds[3] + offset
    ring = shapely.LinearRing([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    return [ring.interpolate(d).coords[0] for d in np.arange(0.0, ring.length, step)]


def _ring_graph(rings: list[list[tuple[float, float]]]) -> tuple[dict[int, tuple[float, float]], list[tuple[int, int]]]:
    pos: dict[int, tuple[float, float]] = {}
    edges: list[tuple[int, int]] = []
    for ring in rings:
        ids = list(range(len(pos), len(pos) + len(ring)))
        pos.update(zip(ids, ring))
        edges += list(zip(ids, ids[1:] + ids[:1]))
    return pos, edges


def test_hole_points_lie_inside_the_holes() -> None:
    for name in sorted(EXPECTED_OBSTACLES):
        m = CATALOGUE[name][0]()
        pts = hole_points(m)
        assert len(pts) == hole_count(m)
        assert not m.contains(pts).any() if len(pts) else True
        holes = [shapely.Polygon(r) for r in m.polygon.interiors]
        assert sorted(next(k for k, h in enumerate(holes) if h.contains(shapely.Point(p))) for p in pts) == list(range(len(holes)))


def test_hole_loops_count_loops_round_holes_not_round_floor() -> None:
    m = CATALOGUE["simple-entrance"][0]()
    holes = [shapely.Polygon(r).bounds for r in m.polygon.interiors]
    pts = hole_points(m)
    one = _ring(holes[0], 0.4)
    floor = [(x, y) for x, y in _ring((1.0, 0.5, 2.0, 1.5), 0.3)]  # round free floor in a corner
    pos, edges = _ring_graph([one])
    assert hole_loops(pts, pos, edges) == 1
    pos, edges = _ring_graph([floor])
    assert hole_loops(pts, pos, edges) == 0  # a loop (β1 = 1) that goes round no hole
    pos, edges = _ring_graph([one, _ring(holes[1], 0.4), floor])
    assert hole_loops(pts, pos, edges) == 2
    # one loop round all three obstacles: β1 = 1 and one hole loop, not three
    x0 = min(b[0] for b in holes); y0 = min(b[1] for b in holes)
    x1 = max(b[2] for b in holes); y1 = max(b[3] for b in holes)
    pos, edges = _ring_graph([_ring((x0, y0, x1, y1), 0.4)])
    assert hole_loops(pts, pos, edges) == 1
    pos, edges = _ring_graph([_ring(h, 0.4) for h in holes])
    assert hole_loops(pts, pos, edges) == 3 == hole_count(m)
