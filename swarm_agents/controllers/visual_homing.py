"""Bearing-only visual homing: the gradient controller of dissertation §2.2.1, eq. 2.6.

With f(c) = 1 − c the cost φ = Σ_i (1 − β*_iᵀ β_i) has the gradient
grad φ = −Σ β_i + Σ β*_i (eq. 2.6, the Average Landmark Vector method), and the control
input is u = −grad φ = Σ β_i − Σ β*_i (eq. 2.3): the robot moves so that the sum of the unit
bearing vectors to its reference robots matches the sum of the desired ones.

Everything here is in the robot's own frame (x forward, radians CCW): the current bearings
θ_i are what its camera measures, the desired bearings θ*_i were rotated into its frame by
whoever computed them (DESIGN §6). No range and no position is used.

>>> vx, vy = homing_velocity({1: math.pi / 2, 2: -math.pi / 2}, {1: 3 * math.pi / 4, 2: -3 * math.pi / 4})
>>> vx > 0 and abs(vy) < 1e-12  # references end up behind: the goal is ahead
True
"""

from __future__ import annotations

import math
from typing import Mapping

__all__ = ["homing_velocity", "bearing_error", "rms_bearing_error"]


def homing_velocity(
    current: Mapping[int, float],
    desired: Mapping[int, float],
    gain: float = 1.0,
    max_speed: float | None = None,
) -> tuple[float, float]:
    """Velocity command u = k (Σ β_i − Σ β*_i) over the references seen now (eq. 2.6).

    Parameters
    ----------
    current : Mapping[int, float]
        Measured bearings θ_i (rad, own frame) by reference ID; references missing here
        are not used (they are out of sight this tick).
    desired : Mapping[int, float]
        Desired bearings θ*_i (rad, own frame) by reference ID.
    gain : float
        k in 1/s (the output is m/s for unit bearing vectors).
    max_speed : float, optional
        Saturation of the output norm, m/s.

    Returns
    -------
    tuple[float, float]
        (vx, vy) in m/s, own frame; (0, 0) when no reference is visible.

    References
    ----------
    Dissertation §2.2.1, eq. 2.3–2.6; §3.3.2 (Fig 3.9a) for its use in coverage.
    """
    ux = uy = 0.0
    for rid, th_star in desired.items():
        th = current.get(rid)
        if th is None:
            continue
        ux += math.cos(th) - math.cos(th_star)
        uy += math.sin(th) - math.sin(th_star)
    ux *= gain
    uy *= gain
    if max_speed is not None:
        n = math.hypot(ux, uy)
        if n > max_speed > 0.0:
            ux, uy = ux * max_speed / n, uy * max_speed / n
    return ux, uy


def bearing_error(current: Mapping[int, float], desired: Mapping[int, float]) -> float:
    """Largest absolute bearing error |θ_i − θ*_i| (rad) over references seen now; inf if none."""
    worst = -1.0
    for rid, th_star in desired.items():
        th = current.get(rid)
        if th is None:
            continue
        d = abs(math.remainder(th - th_star, 2.0 * math.pi))
        worst = max(worst, d)
    return math.inf if worst < 0.0 else worst


def rms_bearing_error(current: Mapping[int, float], desired: Mapping[int, float]) -> float:
    """Root-mean-square bearing error (rad) over references seen now; inf if none."""
    acc, n = 0.0, 0
    for rid, th_star in desired.items():
        th = current.get(rid)
        if th is None:
            continue
        acc += math.remainder(th - th_star, 2.0 * math.pi) ** 2
        n += 1
    return math.sqrt(acc / n) if n else math.inf
