"""Angle wrapping, one helper per convention of the dissertation.

The dissertation uses two conventions for relative bearings (reading note 1 of the
reference index):

* chapter 3 (coverage, dissertation §3.1): θ^i_jk is the bearing to k relative to the
  bearing to j, *wrapped to* [-π, π). The printed formula ``((θ^i_k − θ^i_j) mod 2π) − π``
  sends "same direction" to −π; the intended wrap is ``((θ^i_k − θ^i_j + π) mod 2π) − π``,
  which is what :func:`relative_bearing_pi` computes.
* chapter 5 (exploration, dissertation §5.1): θ^i_jk = (θ^i_k − θ^i_j) mod 2π ∈ [0, 2π),
  computed by :func:`relative_bearing_2pi`.

All angles are radians, counter-clockwise.

>>> round(wrap_pi(3 * math.pi / 2), 6)
-1.570796
>>> relative_bearing_pi(0.1, 0.1)
0.0
>>> round(relative_bearing_2pi(0.5, 0.0), 6)
5.783185
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["wrap_pi", "wrap_2pi", "relative_bearing_pi", "relative_bearing_2pi", "wrap_pi_array", "circular_mean"]

_TWO_PI = 2.0 * math.pi


def wrap_pi(a: float) -> float:
    """Wrap an angle to [-π, π) (chapter 3 convention), radians."""
    w = math.fmod(a + math.pi, _TWO_PI)
    if w < 0.0:
        w += _TWO_PI
    w -= math.pi
    return -math.pi if w >= math.pi else w


def wrap_2pi(a: float) -> float:
    """Wrap an angle to [0, 2π) (chapter 5 convention), radians."""
    w = math.fmod(a, _TWO_PI)
    if w < 0.0:
        w += _TWO_PI
    return 0.0 if w >= _TWO_PI else w


def wrap_pi_array(a: ArrayLike) -> NDArray[np.float64]:
    """Vectorised :func:`wrap_pi` for an array of angles (radians)."""
    x = np.asarray(a, dtype=float)
    return np.mod(x + math.pi, _TWO_PI) - math.pi


def relative_bearing_pi(theta_j: float, theta_k: float) -> float:
    """θ^i_jk of dissertation §3.1: bearing to k relative to the bearing to j, in [-π, π).

    Positive when k lies counter-clockwise of j as seen from i.
    """
    return wrap_pi(theta_k - theta_j)


def relative_bearing_2pi(theta_j: float, theta_k: float) -> float:
    """θ^i_jk of dissertation §5.1: counter-clockwise angle from j to k, in [0, 2π)."""
    return wrap_2pi(theta_k - theta_j)


def circular_mean(angles: ArrayLike) -> float:
    """Mean direction of a set of angles (radians), in [-π, π); 0 for an empty set."""
    a = np.asarray(angles, dtype=float)
    if a.size == 0:
        return 0.0
    return wrap_pi(math.atan2(float(np.sin(a).sum()), float(np.cos(a).sum())))
