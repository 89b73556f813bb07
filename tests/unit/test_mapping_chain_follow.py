"""The chain-following controller of §4.2.2 (swarm_agents.controllers.chain_follow) on a small
kinematic simulation: a point robot of radius 5 cm with line-of-sight bearings and touch
sectors travels along a single-robot chain round a corridor corner."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon, box
from shapely.ops import nearest_points

from swarm_agents.controllers.chain_follow import chain_follow, touched_directions

R_V, RADIUS, DT, N_T = 1.0, 0.05, 0.1, 8
# an L-shaped corridor 0.8 m wide: east along y in [0, 0.8], then north along x in [4.2, 5]
CORRIDOR = Polygon([(0, 0), (5, 0), (5, 5), (4.2, 5), (4.2, 0.8), (0, 0.8)])
CHAIN = [(0.9, 0.4), (1.8, 0.4), (2.7, 0.4), (3.6, 0.4), (4.6, 0.4), (4.6, 1.3), (4.6, 2.2), (4.6, 3.1), (4.6, 4.0)]


def sense(xy: np.ndarray, heading: float, others: dict[int, tuple[float, float]], free: Polygon = CORRIDOR):
    bearings, touch = {}, [False] * N_T
    for rid, p in others.items():
        if math.dist(xy, p) < R_V and free.covers(LineString([tuple(xy), p])):
            bearings[rid] = math.remainder(math.atan2(p[1] - xy[1], p[0] - xy[0]) - heading, 2 * math.pi)
            if math.dist(xy, p) < 2 * RADIUS + 0.035:  # a tick moves 3 cm
                touch[int((bearings[rid] + math.pi) / (2 * math.pi / N_T)) % N_T] = True
    boundary = free.boundary
    if boundary.distance(Point(xy)) < RADIUS + 0.035:
        q = nearest_points(boundary, Point(xy))[0].coords[0]
        b = math.remainder(math.atan2(q[1] - xy[1], q[0] - xy[0]) - heading, 2 * math.pi)
        touch[int((b + math.pi) / (2 * math.pi / N_T)) % N_T] = True
    return bearings, tuple(touch)


def simulate(start: tuple[float, float], heading: float, chain_xy: list[tuple[float, float]], ticks: int = 1200,
             free: Polygon = CORRIDOR, parked: tuple[tuple[float, float], ...] = (), detour_ticks: int = 15):
    others = dict(enumerate(chain_xy))
    chain = list(others)
    others.update({100 + k: p for k, p in enumerate(parked)})
    bodies = list(chain_xy) + list(parked)
    xy = np.array(start, dtype=float)
    index, trace = 0, [xy.copy()]
    detour, left = None, 0
    for _ in range(ticks):
        bearings, touch = sense(xy, heading, others, free)
        step = chain_follow(bearings, chain, index, touch, speed=0.3, detour=detour if left > 0 else None)
        if step.detour is not None and step.detour != detour:
            detour, left = step.detour, detour_ticks  # the behaviour keeps a detour 1.5 s
        left -= 1
        index = step.index
        if step.at_end or step.lost:
            return step, xy, trace
        c, s = math.cos(heading), math.sin(heading)
        world = np.array([c * step.vx - s * step.vy, s * step.vx + c * step.vy])
        new = xy + DT * world
        # bodies do not overlap: stop at contact with the walls or a chain robot
        if free.buffer(-RADIUS * 0.5).covers(Point(new)) and all(math.dist(new, p) >= 2 * RADIUS - 1e-3 for p in bodies):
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


def test_skips_ahead_and_goes_back_only_when_nothing_ahead_is_in_sight() -> None:
    bearings = {0: math.pi, 1: 0.2, 2: 0.1}
    step = chain_follow(bearings, [0, 1, 2, 3], 1)
    assert step.index == 2
    # robot 0 behind is ignored while 2 is in sight ...
    assert chain_follow({0: math.pi, 2: 0.1}, [0, 1, 2, 3], 2).index == 2
    # ... and becomes the target once nothing at or beyond the target is in sight
    back = chain_follow({0: math.pi, 1: math.pi / 2}, [0, 1, 2, 3], 2)
    assert not back.lost and back.index == 1
    assert back.vx == pytest.approx(0.0, abs=1e-9) and back.vy == pytest.approx(0.3)
    lost = chain_follow({9: 0.0}, [0, 1, 2, 3], 2)
    assert lost.lost and lost.index == 2 and (lost.vx, lost.vy) == (0.0, 0.0)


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


# mapping-quick seed 1 (tree of 12 Dec): robot 4 parked at the obstacle's top-right corner, a free
# robot coming up the obstacle's right face towards chain robot 15 is wedged between robot 4 and
# the corner (sliding on both leaves no velocity) and timed out after 240 s.
ROOM = box(0, 0, 3.6, 3.0).difference(box(1.4, 1.2, 2.2, 1.8))


def test_a_robot_wedged_against_a_parked_robot_detours_round_it() -> None:
    chain = [(2.25, 1.86), (1.97, 2.31), (1.07, 1.96)]  # robots 4, 15, 14 of that run
    step, xy, trace = simulate((2.255, 1.5), 0.7, chain, ticks=600, free=ROOM)
    assert step.at_end and step.index == 2
    assert math.dist(xy, chain[-1]) < 2 * RADIUS + 0.05
    assert all(ROOM.buffer(1e-6).covers(Point(p)) for p in trace)
    # (the controller without rules 2's shared-sector case and 5 stays wedged at (2.24, 1.75))


def test_detour_orbits_the_blocker_on_the_free_side() -> None:
    # target up-left (117°), a robot touched straight above (sector 6), the obstacle corner
    # up-left (sector 7, no robot in it): heading on is blocked, the detour goes right
    touch = tuple(k in (6, 7) for k in range(8))
    step = chain_follow({4: math.pi / 2, 15: math.radians(117)}, [4, 15, 14], 0, touch, speed=0.3)
    assert step.detour == (4, -1)
    assert step.vx > 0.25 and abs(step.vy) < 0.05
    kept = chain_follow({4: math.pi / 2 + 0.5, 15: math.radians(117)}, [4, 15, 14], 1, (False,) * 8, detour=(4, -1))
    assert kept.detour == (4, -1) and kept.vx * math.cos(0.5) + kept.vy * math.sin(0.5) == pytest.approx(0.3)
