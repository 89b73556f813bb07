"""The chain-following controller of §4.2.2 (swarm_agents.controllers.chain_follow) on a small
kinematic simulation: a point robot of radius 5 cm with line-of-sight bearings and touch
sectors travels along a single-robot chain round a corridor corner."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from swarm_agents.controllers.chain_follow import chain_follow, touched_directions

R_V, RADIUS, DT, N_T = 1.0, 0.05, 0.1, 8
# an L-shaped corridor 0.8 m wide: east along y in [0, 0.8], then north along x in [4.2, 5]
CORRIDOR = Polygon([(0, 0), (5, 0), (5, 5), (4.2, 5), (4.2, 0.8), (0, 0.8)])
CHAIN = [(0.9, 0.4), (1.8, 0.4), (2.7, 0.4), (3.6, 0.4), (4.6, 0.4), (4.6, 1.3), (4.6, 2.2), (4.6, 3.1), (4.6, 4.0)]


def sense(xy: np.ndarray, heading: float, others: dict[int, tuple[float, float]]):
    bearings, touch = {}, [False] * N_T
    for rid, p in others.items():
        if math.dist(xy, p) < R_V and CORRIDOR.covers(LineString([tuple(xy), p])):
            bearings[rid] = math.remainder(math.atan2(p[1] - xy[1], p[0] - xy[0]) - heading, 2 * math.pi)
            if math.dist(xy, p) < 2 * RADIUS + 0.035:  # a tick moves 3 cm
                touch[int((bearings[rid] + math.pi) / (2 * math.pi / N_T)) % N_T] = True
    boundary = CORRIDOR.exterior
    if boundary.distance(Point(xy)) < RADIUS + 0.035:
        q = boundary.interpolate(boundary.project(Point(xy))).coords[0]
        b = math.remainder(math.atan2(q[1] - xy[1], q[0] - xy[0]) - heading, 2 * math.pi)
        touch[int((b + math.pi) / (2 * math.pi / N_T)) % N_T] = True
    return bearings, tuple(touch)


def simulate(start: tuple[float, float], heading: float, chain_xy: list[tuple[float, float]], ticks: int = 1200):
    others = dict(enumerate(chain_xy))
    chain = list(others)
    xy = np.array(start, dtype=float)
    index, trace = 0, [xy.copy()]
    for _ in range(ticks):
        bearings, touch = sense(xy, heading, others)
        step = chain_follow(bearings, chain, index, touch, speed=0.3)
        index = step.index
        if step.at_end or step.lost:
            return step, xy, trace
        c, s = math.cos(heading), math.sin(heading)
        world = np.array([c * step.vx - s * step.vy, s * step.vx + c * step.vy])
        new = xy + DT * world
        # bodies do not overlap: stop at contact with the walls or a chain robot
        if CORRIDOR.buffer(-RADIUS * 0.5).covers(Point(new)) and all(math.dist(new, p) >= 2 * RADIUS - 1e-3 for p in chain_xy):
            xy = new
        trace.append(xy.copy())
    return step, xy, trace


@pytest.mark.parametrize("heading", [0.0, 1.3, -2.4])
def test_follows_the_chain_round_the_corner_to_its_end(heading: float) -> None:
    step, xy, trace = simulate((0.3, 0.4), heading, CHAIN)
    assert step.at_end and step.index == len(CHAIN) - 1
    assert math.dist(xy, CHAIN[-1]) < 2 * RADIUS + 0.05
    assert all(CORRIDOR.buffer(1e-6).covers(Point(p)) for p in trace)
    # it went round the corner, not through the wall
    assert max(p[1] for p in trace) > 3.5


def test_skips_ahead_and_never_goes_back() -> None:
    bearings = {0: math.pi, 1: 0.2, 2: 0.1}
    step = chain_follow(bearings, [0, 1, 2, 3], 1)
    assert step.index == 2
    later = chain_follow({0: math.pi}, [0, 1, 2, 3], 2)
    assert later.lost and later.index == 2 and (later.vx, later.vy) == (0.0, 0.0)


def test_touching_the_target_orbits_it_until_the_next_is_seen() -> None:
    touch = tuple(k == 4 for k in range(8))  # sector 4 spans [0, π/4): the target at 0.3 rad
    step = chain_follow({7: 0.3}, [7, 8], 0, touch, speed=0.2)
    assert not step.at_end and step.index == 0
    v = np.array([step.vx, step.vy])
    assert abs(v @ np.array([math.cos(0.3), math.sin(0.3)])) < 1e-9  # tangential
    assert np.hypot(*v) == pytest.approx(0.2)
    end = chain_follow({8: 0.3}, [7, 8], 1, touch)
    assert end.at_end


def test_walls_are_slid_along_not_entered() -> None:
    touch = tuple(k == 4 for k in range(8))  # a wall ahead, sector [0, π/4), no robot there
    robots, walls = touched_directions(touch, {3: math.pi / 2})
    assert robots == {} and walls == [pytest.approx(math.pi / 8)]
    step = chain_follow({3: math.pi / 8 + 0.0}, [3, 4], 0, touch=(False,) * 8)
    assert step.vx > 0
    blocked = chain_follow({3: 2.0}, [3, 4], 0, touch)
    n = (math.cos(math.pi / 8), math.sin(math.pi / 8))
    assert blocked.vx * n[0] + blocked.vy * n[1] <= 1e-9
