"""Moving a robot along a single-robot chain of the GVG (dissertation §4.2.2).

Between APGVG cycles the redeployable robots travel to the new frontier through the
1-skeleton. Where the path runs along a part of the approximate GVG that is only one robot
wide, the visual-homing controller (§2.2.1) lacks references: every place on the chain
sees just its two chain neighbours. The dissertation calls for "a separate controller ...
that physically navigates the re-deployable robot along the single-robot chain
constituting the GVG" and leaves it unimplemented (§4.2.2); this is one.

The chain is a list of robot IDs ``c_0, c_1, …, c_m`` (consecutive ones see each other).
Bearing-only rules, per tick:

1. **Skip ahead.** The target is the *furthest* chain robot in sight, never one behind the
   current target while one at or beyond it is in sight. A robot is in sight only along an unobstructed line, so driving straight
   at it never drives into a wall (the touch slide of §3.3.2 handles grazing contacts).
2. **Pass beside.** Touching the target robot (its bearing lies in an active touch
   sector) means the next chain robot is still out of sight, typically because the chain
   bends round an obstacle corner at the target: orbit the target (move tangentially,
   counter-clockwise by default) until the next one comes into view. When another robot
   lies in the same touch sector, either may be the one touched (a sector has no range):
   the robot then heads on and rule 5 handles a contact with the other one.
3. **End.** Touching the last chain robot ends the follow (``at_end``). Callers usually
   stop earlier, when enough references of the destination are in sight for homing.
4. **Fall back, or lost.** No chain robot at or beyond the current target in sight: the
   target becomes the furthest chain robot *behind* it that is in sight (a robot sliding
   along a wall round an obstacle corner loses the robot it skipped ahead to; mapping-simple
   seed 1 lost 6 of its 58 free robots in cycle 2 this way, each given up after three
   trips that ended within centimetres of where the next robot went out of sight). With no
   chain robot in sight at all ``lost`` is set and the velocity is zero; the behaviour
   drives back along its odometry (as §3.3.2 prescribes for a lost single visual link)
   until a chain robot is in sight again.
5. **Detour.** Wedged (the slid velocity is below a third of the speed) against a robot that
   is not the target, e.g. one parked in the gap between an obstacle corner and the chain:
   orbit that robot on the side that leaves the most speed after sliding (``detour`` =
   (robot, ±1) in the result). The caller keeps the detour for a moment (passes it back
   in), since on leaving the contact the direct heading would lead back into the wedge.

Other touched robots and obstacles are slid along (velocity projection, Fig 3.9b).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from swarm_agents.controllers.obstacle_slide import slide_velocity

__all__ = ["ChainStep", "chain_follow", "touched_directions"]


@dataclass(frozen=True)
class ChainStep:
    """One tick of :func:`chain_follow`.

    Attributes
    ----------
    vx, vy : float
        Velocity (m/s, own frame).
    index : int
        Index in the chain of the current target.
    lost : bool
        No chain robot at or beyond ``index`` in sight.
    at_end : bool
        Touching the last robot of the chain.
    """

    vx: float
    vy: float
    index: int
    lost: bool = False
    at_end: bool = False
    detour: tuple[int, int] | None = None


def _sector(bearing: float, n: int) -> int:
    width = 2.0 * math.pi / n
    return int(math.floor((math.remainder(bearing, 2.0 * math.pi) + math.pi) / width)) % n


def touched_directions(
    touch: Sequence[bool], bearings: Mapping[int, float]
) -> tuple[dict[int, float], list[float]]:
    """Split active touch sectors into robot contacts and obstacle contacts.

    Returns ``(robots, obstacles)``: the touched robots with their bearings (a robot whose
    bearing lies in an active sector), and the centre bearings (rad, own frame) of the
    active sectors with no robot in them.

    >>> robots, walls = touched_directions((True, False, False, True), {5: -2.9})
    >>> sorted(robots), [round(w, 4) for w in walls]
    ([5], [2.3562])
    """
    n = len(touch)
    if n == 0:
        return {}, []
    robots = {rid: b for rid, b in bearings.items() if touch[_sector(b, n)]}
    occupied = {_sector(b, n) for b in bearings.values()}
    width = 2.0 * math.pi / n
    walls = [-math.pi + width * (k + 0.5) for k in range(n) if touch[k] and k not in occupied]
    return robots, walls


def chain_follow(
    bearings: Mapping[int, float],
    chain: Sequence[int],
    index: int,
    touch: Sequence[bool] = (),
    speed: float = 0.3,
    orbit: int = 1,
    detour: tuple[int, int] | None = None,
    ghost: tuple[int, float] | None = None,
) -> ChainStep:
    """Velocity that moves the robot along ``chain`` (see the module docstring).

    Parameters
    ----------
    bearings : Mapping[int, float]
        Bearings (rad, own frame) of the robots in sight.
    chain : Sequence[int]
        Robot IDs of the chain, in travel order.
    index : int
        Current target index (start with 0).
    touch : Sequence[bool]
        Touch sectors (sector k spans [-π + 2πk/N_T, -π + 2π(k+1)/N_T)).
    speed : float
        Travel speed (m/s).
    orbit : int
        +1 to pass a touched target counter-clockwise, −1 clockwise.
    detour : tuple[int, int], optional
        (robot, sign) of a detour started earlier (rule 5): orbit that robot in that sense
        while it is in sight.
    ghost : tuple[int, float], optional
        (index, bearing) of a chain robot ahead that was in sight a moment ago: with no
        chain robot at or beyond ``index`` in sight, head along that bearing instead of
        falling back (rule 4), with rules 5 and the slide as for a robot in sight
        (``follow_recall`` of :class:`~swarm_agents.behaviours.mapping.MappingBehaviour`).

    Returns
    -------
    ChainStep

    Examples
    --------
    Robots 1, 2, 3 of the chain in sight; the robot heads for 3, the furthest:

    >>> s = chain_follow({1: 0.0, 2: 0.1, 3: math.pi / 2}, [1, 2, 3, 4], 0)
    >>> s.index, round(s.vx, 6), round(s.vy, 6)
    (2, 0.0, 0.3)
    """
    ahead = [k for k in range(max(index, 0), len(chain)) if chain[k] in bearings]
    target: int | None
    if not ahead and ghost is not None and ghost[0] >= index:
        index, target, beta = ghost[0], None, ghost[1]
    else:
        if not ahead:
            ahead = [k for k in range(0, min(max(index, 0), len(chain))) if chain[k] in bearings]
        if not ahead:
            return ChainStep(0.0, 0.0, index, lost=True)
        index = ahead[-1]
        target = chain[index]
        beta = bearings[target]
    robots, walls = touched_directions(touch, bearings)
    if target is not None and target in robots:
        if index == len(chain) - 1:
            return ChainStep(0.0, 0.0, index, at_end=True)
        n = len(touch)
        if not any(_sector(b, n) == _sector(beta, n) for r, b in robots.items() if r != target):
            beta = beta + orbit * math.pi / 2.0  # pass beside the target
        # else another robot shares the target's touched sector: it may be the one touched
    if detour is not None and detour[0] in bearings and detour[0] != target:
        beta = bearings[detour[0]] + detour[1] * math.pi / 2.0
        v = slide_velocity((speed * math.cos(beta), speed * math.sin(beta)),
                           walls + [b for rid, b in robots.items() if rid not in (target, detour[0])])
        return ChainStep(v[0], v[1], index, detour=detour)
    blockers = {rid: b for rid, b in robots.items() if rid != target}
    v = slide_velocity((speed * math.cos(beta), speed * math.sin(beta)), walls + list(blockers.values()))
    if math.hypot(*v) < speed / 3.0 and blockers:
        rid = min(blockers, key=lambda r: (abs(math.remainder(blockers[r] - beta, 2.0 * math.pi)), r))
        others = walls + [b for r, b in blockers.items() if r != rid]
        best: tuple[float, float, int, tuple[float, float]] | None = None
        for sign in (1, -1):
            d = blockers[rid] + sign * math.pi / 2.0
            u = slide_velocity((speed * math.cos(d), speed * math.sin(d)), others)
            score = (math.hypot(*u), -abs(math.remainder(d - beta, 2.0 * math.pi)), sign, u)
            if best is None or score[:2] > best[:2]:
                best = score
        assert best is not None
        if best[0] > math.hypot(*v):
            return ChainStep(best[3][0], best[3][1], index, detour=(rid, best[2]))
    return ChainStep(v[0], v[1], index)
