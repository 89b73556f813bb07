"""Push path, ID re-mapping and the movers' desired bearings (dissertation §3.3.2, Fig 3.8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordinator.coverage.fence import fence_subcomplex
from coordinator.coverage.planner import oriented, plan_push
from coordinator.coverage.push import (
    mover_desired_bearings,
    push_path,
    remap_edges,
    remap_sides,
    rename_map,
)
from tests.unit.coverage_oracle import sense





def _fig38():
    # A strip: source robot 12 next to the base, frontier at 2. Path 12 -> 10 -> 6 -> 2.
    edges = [(12, 10), (12, 11), (10, 11), (10, 6), (11, 7), (6, 7), (10, 7), (6, 2), (7, 3), (2, 3), (6, 3)]
    adj: dict[int, set[int]] = {}
    for a, b in edges:
        adj.setdefault(a, set()).add(b)
        adj.setdefault(b, set()).add(a)
    return adj


def test_fig38_shortest_path_and_obstacle_weight():
    adj = _fig38()
    assert push_path(adj, [12], {2}) == [12, 10, 6, 2]
    # With {6, 2} in O and w_O = 3, going round through 3 (12-10-6-3-2 costs 4 < 5) is chosen.
    assert push_path(adj, [12], {2}, obstacle_edges={frozenset((6, 2))}, w_o=3.0) == [12, 10, 6, 3, 2]
    # Several sources (redundant robots): the closest one wins.
    assert push_path(adj, [12, 7], {2, 3}) == [7, 3]
    assert push_path(adj, [12], set()) is None
    with pytest.raises(ValueError):
        push_path(adj, [12], {2}, w_o=0.5)


def test_fig38_id_remapping_in_K_and_O():
    path = [12, 10, 6, 2]
    ren = rename_map(path, new_robot=13)
    assert ren == {12: 13, 10: 12, 6: 10, 2: 6}
    K = {frozenset((2, 3))}
    O = {frozenset((6, 7)), frozenset((3, 7))}
    assert remap_edges(K, ren) == {frozenset((6, 3))}
    assert remap_edges(O, ren) == {frozenset((10, 7)), frozenset((3, 7))}
    # From a redundant robot (no new robot): its place vanishes with its edges.
    ren2 = rename_map([7, 3], new_robot=None)
    assert remap_edges({frozenset((7, 11)), frozenset((3, 2))}, ren2) == {frozenset((7, 2))}
    # Side keys keep their orientation through re-labelling.
    assert remap_sides({(2, 3, 1)}, ren) == {(3, 6, -1)}


@pytest.mark.parametrize("seed", range(4))
def test_mover_bearings_equal_truth_after_an_ideal_push(seed):
    """Oracle: push with true positions; the mover's desired bearings must be the true
    bearings, in its own frame, from the place it takes to the robots then holding each place."""
    rng = np.random.default_rng(seed)
    s = 0.9
    pos = {}
    n = 0
    for r in range(3):
        for c in range(4):
            pos[n] = (c * s + (s / 2 if r % 2 else 0.0), r * s * math.sqrt(3) / 2)
            n += 1
    hd = {k: float(rng.uniform(-math.pi, math.pi)) for k in pos}
    b, adj = sense(pos, headings=hd)
    path = push_path(adj, [0], {11})
    ren = rename_map(path, new_robot=99)
    after = {ren.get(k, k): p for k, p in pos.items() if ren.get(k, k) is not None}
    for a, q in zip(path[:-1], path[1:]):
        d = mover_desired_bearings(a, q, b, ren)
        assert d, "a mover needs references"
        assert a not in d
        for ref, th in d.items():
            true = math.atan2(after[ref][1] - pos[q][1], after[ref][0] - pos[q][0]) - hd[a]
            assert math.remainder(th - true, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
        assert path[-1] not in d  # nobody references the frontier robot's new place


def test_plan_push_on_a_strip_gives_every_robot_references():
    s = 0.9
    pos = {k: (k * s / 2, (k % 2) * s * math.sqrt(3) / 2) for k in range(6)}
    b, adj = sense(pos, headings={k: 0.4 * k for k in pos})
    fence = fence_subcomplex(adj, b)
    plan = plan_push(adj, b, fence, sources=[0], new_robot=50)
    assert plan is not None
    assert plan.path[0] == 0 and plan.mover == plan.path[-1]
    assert set(plan.goto) == set(plan.path)
    assert all(len(plan.goto[r]) >= 2 for r in plan.path[:-1])
    # The frontier robot: its partner, plus its start point tracked by odometry.
    assert plan.partner in plan.goto[plan.mover]
    assert plan.scale_refs[0] == plan.partner
    # Seen from the apex, the start point and the partner subtend the triangle's apex angle.
    _, tv, tw = oriented(plan.side, plan.mover)
    gap = abs(math.remainder(plan.goto[plan.mover][plan.partner] - plan.odo_bearing, 2 * math.pi))
    assert gap == pytest.approx(math.pi - abs(tv) - abs(tw), abs=1e-9)
    assert plan.rename[plan.path[0]] == 50
    assert plan.test_dir is None
    # Touch memory next to the frontier robot asks for a test drive first (case iv).
    plan2 = plan_push(adj, b, fence, sources=[0], new_robot=50, touch_dirs={plan.mover: [0.0]})
    assert plan2 is not None and plan2.test_dir is not None
