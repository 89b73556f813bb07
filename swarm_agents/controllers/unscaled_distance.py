"""Unscaled-distance controller of the revised exploration strategy (dissertation §5.4.1).

* Unscaled distance (law of sines, Fig 5.19): moving straight by an unknown ``|v|``, a
  landmark whose bearing turns by ``θ̇`` and that made the angle α with the motion at the
  first position is at ``d̃ = d / |v| = sin α / sin θ̇`` from the second position.
* With unscaled vectors ``a, b`` to two reference landmarks (the same unknown scale C):
  ``u0 = (a‖a‖ + b‖b‖) / (‖a‖² + ‖b‖²)`` drives to their midpoint (Fig 5.21a), and with
  ``ĉ = (b − a)/‖b − a‖`` and ``ĉ⊥ = R(π/2) ĉ``,
  ``u = k (u0·ĉ) ĉ + |u0·ĉ⊥| ĉ⊥`` drives to the equidistant line and along it in the ĉ⊥
  direction (Fig 5.21b); ``u = ĉ⊥`` when ``u0 = 0``. ``u`` is returned as a unit vector, as
  the robot has no odometry.
* Isosceles test ``φ(a, b) = exp(|A − B|) + (‖a‖ + ‖b‖)/(2δ) − 2`` with A, B the angles of
  triangle O-A-B opposite ``a`` and ``b`` and δ the (unscaled) distance to the nearest landmark
  of the observation; φ = 0 exactly on the bounded Voronoi graph of the two nearest landmarks.

Frames: any frame, used consistently (the robot's own frame suffices — no compass needed).

>>> u = equidistant_control(np.array([-1.0, 1.0]), np.array([1.0, 1.0]))
>>> u.round(3).tolist()          # on the bisector: move along it, towards +ĉ⊥ = +y
[0.0, 1.0]
>>> round(isosceles_score(np.array([-1.0, 1.0]), np.array([1.0, 1.0]), math.sqrt(2)), 6)
0.0
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["unscaled_distance", "unscaled_vector", "midpoint_control", "equidistant_control", "isosceles_score"]

Vec = NDArray[np.float64]


def unscaled_distance(alpha: float, dtheta: float) -> float:
    """Unscaled distance ``d̃ = sin α / sin θ̇`` (law of sines, Fig 5.19).

    Parameters
    ----------
    alpha : float
        Angle at the first position between the motion and the landmark (radians).
    dtheta : float
        Change of bearing to the landmark between the two positions (radians, ≠ 0).

    Returns
    -------
    float
        Distance from the second position divided by the (unknown) travelled distance.

    >>> round(unscaled_distance(math.pi / 2, math.pi / 4), 6)    # 1-1-√2 right triangle
    1.414214
    """
    s = math.sin(dtheta)
    if abs(s) < 1e-12:
        raise ValueError("unscaled_distance: bearing did not change (dtheta = 0); distance unobservable")
    return abs(math.sin(alpha) / s)


def unscaled_vector(theta_prev: float, theta_now: float, motion_heading: float) -> Vec:
    """Unscaled vector to a landmark from two bearings and the straight-motion heading.

    All angles in the same frame (radians). Returns ``d̃ (cos θ_now, sin θ_now)``.
    """
    alpha = theta_prev - motion_heading
    dtheta = theta_now - theta_prev
    d = unscaled_distance(alpha, dtheta)
    return d * np.array([math.cos(theta_now), math.sin(theta_now)])


def midpoint_control(a: Vec, b: Vec) -> Vec:
    """``u0 = (a‖a‖ + b‖b‖) / (‖a‖² + ‖b‖²)`` (Fig 5.21a); zero at the midpoint."""
    na, nb = float(np.hypot(*a)), float(np.hypot(*b))
    den = na * na + nb * nb
    if den == 0.0:
        return np.zeros(2)
    return (a * na + b * nb) / den


def equidistant_control(a: Vec, b: Vec, k: float = 1.0) -> Vec:
    """Unit ``u = k(u0·ĉ)ĉ + |u0·ĉ⊥| ĉ⊥`` (§5.4.1), or ``ĉ⊥`` when it vanishes.

    Parameters
    ----------
    a, b : numpy.ndarray, shape (2,)
        Unscaled vectors from the robot to landmarks L_a and L_b.
    k : float
        Convergence gain towards the equidistant line (default 1).
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    cb = b - a
    nc = float(np.hypot(*cb))
    if nc == 0.0:
        raise ValueError("equidistant_control: the two landmarks coincide")
    c = cb / nc
    cp = np.array([-c[1], c[0]])
    u0 = midpoint_control(a, b)
    u = k * float(u0 @ c) * c + abs(float(u0 @ cp)) * cp
    n = float(np.hypot(*u))
    return cp if n < 1e-12 else u / n


def isosceles_score(a: Vec, b: Vec, delta: float) -> float:
    """φ(a, b) = exp(|A − B|) + (‖a‖ + ‖b‖)/(2δ) − 2 (§5.4.1).

    ``A`` is the angle of triangle O-A-B opposite side ``a`` (at vertex B), ``B`` the one
    opposite ``b`` (at vertex A); δ > 0 is the unscaled distance to the nearest landmark.
    """
    if delta <= 0:
        raise ValueError(f"isosceles_score: delta must be > 0, got {delta}")
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    o = b - a
    ang_at_a = _angle(-a, o)  # at vertex A between A->O and A->B; opposite to b
    ang_at_b = _angle(-b, -o)  # at vertex B between B->O and B->A; opposite to a
    big_a, big_b = ang_at_b, ang_at_a
    return math.exp(abs(big_a - big_b)) + (float(np.hypot(*a)) + float(np.hypot(*b))) / (2.0 * delta) - 2.0


def _angle(u: Vec, v: Vec) -> float:
    nu, nv = float(np.hypot(*u)), float(np.hypot(*v))
    if nu == 0.0 or nv == 0.0:
        return 0.0
    return math.acos(max(-1.0, min(1.0, float(u @ v) / (nu * nv))))
