"""Mending broken map links (coordinator.mapping.repair): which robot goes home, on a small
kinematic case with true positions and bearings computed from them."""

from __future__ import annotations

import math

import numpy as np

from coordinator.mapping.repair import bearing_drift, pick_repairs

R_V = 1.0


def bearings_of(xy: dict[int, tuple[float, float]]) -> dict[int, dict[int, float]]:
    """Bearings (world frame, robots do not turn) of every pair closer than r_v."""
    out: dict[int, dict[int, float]] = {r: {} for r in xy}
    for a, pa in xy.items():
        for b, pb in xy.items():
            if a != b and math.dist(pa, pb) < R_V:
                out[a][b] = math.atan2(pb[1] - pa[1], pb[0] - pa[0])
    return out


# a strip of triangles: 0-1-2-3 along the bottom, 4-5-6 along the top, links 0.95 m
LATTICE = {0: (0.0, 0.0), 1: (0.95, 0.0), 2: (1.9, 0.0), 3: (2.85, 0.0),
           4: (0.475, 0.8), 5: (1.425, 0.8), 6: (2.375, 0.8)}


def test_the_robot_that_was_pushed_goes_home_not_its_neighbour() -> None:
    homes = bearings_of(LATTICE)
    rng = np.random.default_rng(3)
    for pushed in (1, 2, 5):
        moved = dict(LATTICE)
        # pushed 8 cm away from a neighbour along their link: that link (0.95 m) breaks
        nb = min((n for n in homes[pushed]), key=lambda n: (-math.dist(LATTICE[pushed], LATTICE[n]), n))
        ux, uy = np.subtract(LATTICE[pushed], LATTICE[nb]) / math.dist(LATTICE[pushed], LATTICE[nb])
        moved[pushed] = (LATTICE[pushed][0] + 0.08 * ux + rng.normal(0, 0.003), LATTICE[pushed][1] + 0.08 * uy)
        now = bearings_of(moved)
        assert nb not in now[pushed]  # the link broke
        picks = pick_repairs(homes, now, set(LATTICE))
        assert set(picks) == {pushed}, (pushed, picks)
        # it homes on the recorded bearings of the neighbours it still sees
        assert picks[pushed] == {k: homes[pushed][k] for k in now[pushed] if k in homes[pushed]}
        assert len(picks[pushed]) >= 2


def test_nothing_to_mend_when_links_hold_or_flicker_or_robots_are_busy() -> None:
    homes = bearings_of(LATTICE)
    assert pick_repairs(homes, bearings_of(LATTICE), set(LATTICE)) == {}
    now = bearings_of(LATTICE)
    del now[1][2]  # seen from one end only: a flicker of the filter, the link stands
    assert pick_repairs(homes, now, set(LATTICE)) == {}
    del now[2][1]
    assert set(pick_repairs(homes, now, set(LATTICE))) <= {1, 2}
    assert pick_repairs(homes, now, set(LATTICE), busy={1, 2}) == {}
    # a robot that is no longer on the map is not mended, nor is its link
    assert pick_repairs(homes, now, set(LATTICE) - {2}) == {}


def test_bearing_drift_wraps_round() -> None:
    d, n = bearing_drift({1: math.pi - 0.01}, {1: -math.pi + 0.01})
    assert n == 1 and math.isclose(d, 0.02, abs_tol=1e-9)
    assert bearing_drift({}, {1: 0.0}) == (math.inf, 0)


def test_a_neighbour_that_did_not_move_is_not_sent_home() -> None:
    homes = bearings_of(LATTICE)
    moved = dict(LATTICE)
    moved[5] = (1.425, 1.6)  # pushed far off: it sees none of its references any more
    now = bearings_of(moved)
    assert not set(now[5]) & set(homes[5])
    assert pick_repairs(homes, now, set(LATTICE)) == {}
