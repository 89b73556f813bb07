"""Frame alignment without a compass from reciprocal bearings (DESIGN §6).

Two robots i and j that see each other measure θ^i_j (bearing to j in i's frame) and θ^j_i.
In the world frame these two rays are opposite, so the headings satisfy
φ_j − φ_i = θ^i_j − θ^j_i + π. A bearing β measured in j's frame is therefore
β + (φ_j − φ_i) in i's frame. This is how a robot taking another's place in a push
(dissertation §3.3.2) receives the other robot's bearings as its own desired bearings.

>>> import math
>>> off = heading_offset(theta_i_j=0.0, theta_j_i=math.pi / 2)   # j is rotated by +π/2
>>> round(off, 6)
1.570796
>>> round(rotate_bearing(0.0, off), 6)
1.570796
"""

from __future__ import annotations

import math
from typing import Mapping

from .angles import wrap_pi

__all__ = ["heading_offset", "rotate_bearing", "rotate_bearings"]


def heading_offset(theta_i_j: float, theta_j_i: float) -> float:
    """φ_j − φ_i (rad, wrapped to [-π, π)) from reciprocal bearings θ^i_j and θ^j_i."""
    return wrap_pi(theta_i_j - theta_j_i + math.pi)


def rotate_bearing(beta_in_j: float, offset_j_minus_i: float) -> float:
    """A bearing measured in j's frame, expressed in i's frame (rad, [-π, π))."""
    return wrap_pi(beta_in_j + offset_j_minus_i)


def rotate_bearings(bearings_in_j: Mapping[int, float], offset_j_minus_i: float) -> dict[int, float]:
    """:func:`rotate_bearing` applied to a whole bearing set."""
    return {k: rotate_bearing(b, offset_j_minus_i) for k, b in bearings_in_j.items()}
