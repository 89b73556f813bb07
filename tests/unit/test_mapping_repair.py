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


def test_a_link_lost_by_a_hair_gets_a_nudge_that_brings_it_back() -> None:
    from coordinator.mapping.repair import pick_nudges

    # the link 2-5 recorded at 0.998 m; 5 then 4 mm further out (the filter's noise, a
    # graze): the link is gone, and neither robot has moved enough for homing to mend it
    at = dict(LATTICE)
    u = np.subtract(LATTICE[5], LATTICE[2]) / math.dist(LATTICE[5], LATTICE[2])
    at[5] = tuple(np.asarray(LATTICE[2]) + 0.998 * u)
    homes = bearings_of(at)
    assert 5 in homes[2]
    now_xy = dict(at)
    now_xy[5] = tuple(np.asarray(LATTICE[2]) + 1.002 * u)
    now = bearings_of(now_xy)
    assert 5 not in now[2] and pick_repairs(homes, now, set(LATTICE)) == {}
    picks = pick_nudges(homes, now, set(LATTICE))
    assert len(picks) == 1
    (x, (way, other)), = picks.items()
    assert {x, other} == {2, 5} and way == homes[x][other]
    # drive the nudge on true positions: along the recorded bearing until the other is in
    # sight, 3 cm further; every recorded link is back and none is lost
    p = np.asarray(now_xy[x], float)
    step = 0.001 * np.array([math.cos(way), math.sin(way)])
    moved = 0.0
    while math.dist(p, now_xy[other]) >= R_V and moved < 0.08:
        p, moved = p + step, moved + 0.001
    p = p + 30 * step
    after = bearings_of({**now_xy, x: tuple(p)})
    assert all(set(homes[r]) <= set(after[r]) for r in homes)
    # nothing to nudge when the link stands, when a robot of it is busy or off the map
    assert pick_nudges(homes, bearings_of(at), set(LATTICE)) == {}
    assert pick_nudges(homes, now, set(LATTICE), busy={2}) == {}
    assert pick_nudges(homes, now, set(LATTICE) - {5}) == {}


def test_the_nudge_goes_to_the_end_whose_other_links_it_stretches_least() -> None:
    from coordinator.mapping.repair import pick_nudges

    # 1 and 2 lost their link (1 -> 2 along +x). 1's other neighbour is behind it
    # (-x), 2's is beside 1 (toward it): moving 2 toward 1 stretches nothing
    homes = {1: {2: 0.0, 3: math.pi}, 2: {1: math.pi, 4: math.pi - 0.3}}
    now = {1: {3: math.pi}, 2: {4: math.pi - 0.3}, 3: {1: 0.0}, 4: {2: -0.3}}
    assert pick_nudges(homes, now, {1, 2, 3, 4}) == {2: (math.pi, 1)}
    homes = {1: {2: 0.0, 3: 0.3}, 2: {1: math.pi, 4: 0.0}}
    now = {1: {3: 0.3}, 2: {4: 0.0}, 3: {}, 4: {}}
    assert pick_nudges(homes, now, {1, 2, 3, 4}) == {1: (0.0, 2)}


def test_only_the_links_given_are_mended() -> None:
    from coordinator.mapping.repair import pick_nudges

    homes = bearings_of(LATTICE)
    moved = dict(LATTICE)
    moved[1] = (LATTICE[1][0] + 0.08, LATTICE[1][1] - 0.03)  # 1 pushed off its link to 0
    now = bearings_of(moved)
    assert 0 not in now[1]
    assert set(pick_repairs(homes, now, set(LATTICE))) == {1}
    # a link lost before the map's last good state is not one of those given: left alone
    others = {frozenset((a, b)) for a in LATTICE for b in homes[a] if {a, b} != {0, 1}}
    assert pick_repairs(homes, now, set(LATTICE), links=others) == {}
    assert set(pick_repairs(homes, now, set(LATTICE), links=others | {frozenset((0, 1))})) == {1}
    assert pick_nudges(homes, now, set(LATTICE), links=others) == {}
