"""Bio-inspired bearing-only homing controller (dissertation §2.2.2, eq. 2.7–2.8).

With β_i the unit bearing vector to landmark i seen now, β*_i the one recorded at the home
position and β_i⊥ = R(π/2) β_i (eq. 2.7), the control law

    u = − Σ_i (β*_iᵀ β_i⊥) β_i⊥                                    (eq. 2.8)

is globally asymptotically stable at the home position (the dissertation cites [64]).
Both bearing sets must be in the same frame: exploration grants a compass (§5.2), so the
agent rotates its local bearings into the world frame first and rotates ``u`` back.

Units: bearings in radians CCW, ``u`` dimensionless (|u| ≤ number of landmarks); scale it
to a speed with :func:`saturate`.

>>> u = bio_inspired_control({1: 0.0, 2: 1.5708}, {1: 0.1, 2: 1.5708})
>>> bool(u[1] < 0)   # landmark 1 must turn CCW: move away from its left side
True
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np
from numpy.typing import NDArray

__all__ = ["bio_inspired_control", "bearing_error", "saturate"]


def bio_inspired_control(
    current: Mapping[int, float],
    desired: Mapping[int, float],
    gain: float = 1.0,
) -> NDArray[np.float64]:
    """Eq. 2.8 over the landmarks present in both ``current`` and ``desired``.

    Parameters
    ----------
    current : Mapping[int, float]
        Landmark ID -> bearing now (radians, frame F).
    desired : Mapping[int, float]
        Landmark ID -> bearing at the home position (radians, frame F).
    gain : float
        Scalar gain (default 1).

    Returns
    -------
    numpy.ndarray, shape (2,)
        Velocity direction ``u`` in frame F; zero when no landmark is shared.
    """
    u = np.zeros(2)
    for lid, th in current.items():
        ths = desired.get(lid)
        if ths is None:
            continue
        # β*ᵀ β⊥ = sin(θ* − θ); β⊥ = (−sin θ, cos θ)
        s = math.sin(ths - th)
        u[0] -= s * -math.sin(th)
        u[1] -= s * math.cos(th)
    return gain * u


def bearing_error(current: Mapping[int, float], desired: Mapping[int, float]) -> float:
    """Largest absolute bearing difference over shared landmarks (radians, in [0, π]).

    ``math.inf`` when no landmark is shared.

    >>> round(bearing_error({1: 0.1, 2: 3.1}, {1: 0.0, 2: -3.1}), 4)
    0.1
    """
    errs = [
        abs((desired[k] - v + math.pi) % (2 * math.pi) - math.pi) for k, v in current.items() if k in desired
    ]
    return max(errs) if errs else math.inf


def saturate(u: NDArray[np.float64], max_speed: float, knee: float = 0.2) -> NDArray[np.float64]:
    """Scale a direction field to a speed: ``max_speed`` above ``|u| = knee``, linear below.

    >>> saturate(np.array([3.0, 4.0]), 0.3).round(3).tolist(), saturate(np.array([0.1, 0.0]), 0.3).round(3).tolist()
    ([0.18, 0.24], [0.15, 0.0])
    """
    n = float(np.hypot(u[0], u[1]))
    if n == 0.0:
        return np.zeros(2)
    return u * (max_speed / max(n, knee))
