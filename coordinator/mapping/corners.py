"""Concave corners of the obstacle subcomplex from bearings (dissertation §4.2.1, Fig 4.3).

A robot ``i`` of the obstacle subcomplex 𝒪 with two obstacle 1-simplices ``{i, j1}`` and
``{i, j2}`` sees the angle ∠j1 i j2 *on the side opposite to the obstacle* as the relative
bearing between ``j1`` and ``j2`` in its own frame. It is a concave corner when that angle
is below γ = π/2 + ε (ε = π/4 in all the dissertation's simulations, Fig 4.3b), and when
the chain is "normal" at ``j1`` and ``j2`` (Fig 4.3c).

Which side is the obstacle side is decided from what the robot itself senses:

* every neighbour of ``i`` lies on the free side (line of sight through an obstacle is
  blocked), so the obstacle side is an *empty* angular gap between two consecutive
  neighbour bearings, bounded on both sides by obstacle neighbours;
* a gap narrower than π whose two bounding neighbours see each other is covered by the
  2-simplex {i, j1, j2} and is free;
* if several gaps remain, a gap that contains an activated touch sector is the obstacle
  side; otherwise the widest gap is, provided ``i`` has at least one other neighbour to
  witness the free side. A robot with only its two chain neighbours and no touch is
  ambiguous and is not reported as a corner (a missed corner only removes a GVG branch,
  not a loop: the text notes corners affect the "branchiness" only).

Normality condition (Fig 4.3c). The text does not give a formula. Fig 4.3c shows the
spurious case: Algorithm 3's convex-corner rule puts ``{i, j2}`` and ``{j2, j3}`` into 𝒪,
so at ``j2`` the chain turns *back* sharply (its free-side angle is reflex, the obstacle
wedge at ``j2`` is thin) and the small angle at ``i`` is an artefact of the zig-zag. The same
happens all along a wall that cuts a triangular lattice of robots obliquely: the chain
alternates 120° and 240°. We therefore ask that the neighbours do not undo the turn: with
the turn of the chain at a robot defined as π − (free-side angle), the net turn over
``j1, i, j2`` must still exceed π − γ, the least turn the threshold admits at ``i`` alone.
A neighbour whose own obstacle gap is not bounded by ``i`` (a chain end, no information)
counts as straight. A right-angle corner (turns 0, 90°, 0) and a corner cut by two robots
(0, 55°, 35°) pass; a zig-zag (−60°, +60°, −60°) and Fig 4.3c do not.

Bearings are in each robot's own frame (radians CCW); only differences of bearings seen by
the same robot are used, so no common frame is needed.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Collection, Hashable, Mapping, Sequence
from dataclasses import dataclass

__all__ = ["GAMMA", "EPSILON", "ObstacleGap", "obstacle_gap", "concave_corners"]

logger = logging.getLogger(__name__)

EPSILON: float = math.pi / 4
"""ε of §4.2.1: slack for the mismatch between robot placement and the corner (rad)."""
GAMMA: float = math.pi / 2 + EPSILON
"""γ of §4.2.1: corner threshold for environments with right-angle corners (rad)."""

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ObstacleGap:
    """The obstacle side seen by one robot of 𝒪.

    Attributes
    ----------
    first, second : Hashable
        The obstacle neighbours bounding the gap; the gap runs counter-clockwise from
        ``first`` to ``second``.
    gap : float
        Angular size of the obstacle side (rad, in (0, 2π)).
    free_angle : float
        ∠ first–i–second on the free side, ``2π − gap`` (rad).
    """

    first: Hashable
    second: Hashable
    gap: float
    free_angle: float


def _ccw(a: float, b: float) -> float:
    """Counter-clockwise angle from bearing ``a`` to bearing ``b``, in [0, 2π)."""
    return (b - a) % _TWO_PI


def _touch_directions(touch: Sequence[bool]) -> list[float]:
    """Centre bearings (local frame) of the activated touch sectors.

    Sector k covers [-π + 2πk/N_T, -π + 2π(k+1)/N_T) (sensing contract).
    """
    n = len(touch)
    return [-math.pi + _TWO_PI * (k + 0.5) / n for k, hit in enumerate(touch) if hit]


def obstacle_gap(
    bearings: Mapping[Hashable, float],
    obstacle_neighbours: Collection[Hashable],
    touch: Sequence[bool] | None = None,
    linked: Callable[[Hashable, Hashable], bool] | None = None,
) -> ObstacleGap | None:
    """Find the obstacle side of a robot of 𝒪 from its own bearings (§4.2.1).

    Parameters
    ----------
    bearings : Mapping[Hashable, float]
        Bearing (rad, the robot's own frame) of every neighbour of the robot in the
        complex.
    obstacle_neighbours : Collection[Hashable]
        The neighbours ``j`` with ``{i, j}`` in 𝒪.
    touch : Sequence[bool], optional
        The robot's touch sectors (sector k spans [-π + 2πk/N_T, -π + 2π(k+1)/N_T)).
    linked : Callable[[Hashable, Hashable], bool], optional
        Whether two neighbours see each other (then {i, j1, j2} is a 2-simplex).

    Returns
    -------
    ObstacleGap or None
        None when no empty gap is bounded by two obstacle neighbours, or when the choice
        between several is ambiguous (no touch, no other neighbour).

    Examples
    --------
    A robot in a right-angle corner, walls along bearings 0 and π/2, an interior
    neighbour at π/4:

    >>> g = obstacle_gap({1: 0.0, 2: math.pi / 2, 3: math.pi / 4}, {1, 2})
    >>> (g.first, g.second, round(math.degrees(g.free_angle)))
    (2, 1, 90)
    """
    items = sorted(((b % _TWO_PI, repr(k), k) for k, b in bearings.items()))
    if len(items) < 2:
        return None
    obstacle = set(obstacle_neighbours)
    gaps: list[ObstacleGap] = []
    for idx, (b0, _, k0) in enumerate(items):
        b1, _, k1 = items[(idx + 1) % len(items)]
        if k0 in obstacle and k1 in obstacle and k0 != k1:
            gap = _ccw(b0, b1)
            if gap > 0.0:
                gaps.append(ObstacleGap(k0, k1, gap, _TWO_PI - gap))
    if linked is not None and len(gaps) > 1:
        open_gaps = [g for g in gaps if not (g.gap < math.pi and linked(g.first, g.second))]
        gaps = open_gaps or gaps
    if not gaps:
        return None
    if len(gaps) == 1:
        return gaps[0]
    if touch:
        directions = _touch_directions(touch)
        touched = [
            g for g in gaps if any(_ccw(bearings[g.first], d) < g.gap for d in directions)
        ]
        if len(touched) == 1:
            return touched[0]
    if len(bearings) <= 2:
        return None  # two chain neighbours only: either side may be the obstacle
    return max(gaps, key=lambda g: g.gap)


def concave_corners(
    bearings: Mapping[Hashable, Mapping[Hashable, float]],
    obstacle_edges: Collection[Collection[Hashable]],
    touch: Mapping[Hashable, Sequence[bool]] | None = None,
    gamma: float = GAMMA,
    normality: bool = True,
) -> set[Hashable]:
    """Robots of 𝒪 that sit at a concave corner (§4.2.1, Fig 4.3 b–c).

    Parameters
    ----------
    bearings : Mapping[Hashable, Mapping[Hashable, float]]
        ``bearings[i][j]``: bearing (rad, ``i``'s own frame) of neighbour ``j`` as seen by
        ``i``, for the neighbours of ``i`` in the complex.
    obstacle_edges : Collection[Collection[Hashable]]
        The 1-simplices ``{i, j}`` of the obstacle subcomplex 𝒪.
    touch : Mapping[Hashable, Sequence[bool]], optional
        Touch sectors per robot (used to resolve which gap is the obstacle side).
    gamma : float
        Corner threshold γ (rad); default π/2 + π/4.
    normality : bool
        Apply the normality condition of Fig 4.3c (see the module docstring).

    Returns
    -------
    set
        The corner robots.

    Examples
    --------
    An L-shaped wall chain 1–2–3 turning by 90° at robot 2, robot 4 inside:

    >>> b = {2: {1: math.pi, 3: math.pi / 2, 4: 3 * math.pi / 4},
    ...      1: {2: 0.0, 4: math.pi / 4}, 3: {2: -math.pi / 2, 4: -3 * math.pi / 4}}
    >>> sorted(concave_corners(b, [(1, 2), (2, 3)]))
    [2]
    """
    o_nbrs: dict[Hashable, set[Hashable]] = {}
    for edge in obstacle_edges:
        a, b = tuple(edge)
        o_nbrs.setdefault(a, set()).add(b)
        o_nbrs.setdefault(b, set()).add(a)
    touch = touch or {}

    def linked(a: Hashable, b: Hashable) -> bool:
        return b in bearings.get(a, {}) and a in bearings.get(b, {})

    gaps: dict[Hashable, ObstacleGap | None] = {}
    for i, nbrs in o_nbrs.items():
        seen = {j: bearings[i][j] for j in bearings.get(i, {})}
        gaps[i] = obstacle_gap(seen, [j for j in nbrs if j in seen], touch.get(i), linked)
    corners: set[Hashable] = set()
    for i, gap in gaps.items():
        if gap is None or gap.free_angle >= gamma:
            continue
        if normality:
            net = sum(_turn(gaps.get(j), i) for j in (gap.first, gap.second)) + math.pi - gap.free_angle
            if net <= math.pi - gamma:
                logger.debug("corner candidate %r rejected by the normality condition", i)
                continue
        corners.add(i)
    return corners


def _turn(gap: ObstacleGap | None, towards: Hashable) -> float:
    """Turn of the chain (π − free-side angle, rad) at a neighbour of ``towards`` (Fig 4.3c)."""
    if gap is None or towards not in (gap.first, gap.second):
        return 0.0  # chain end, or no information at the neighbour: straight
    return math.pi - gap.free_angle
