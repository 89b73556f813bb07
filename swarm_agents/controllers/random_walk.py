"""Biased random walk for local search at a frontier (dissertation §5.2.4, phase 2).

The walker keeps a heading that diffuses (Gaussian turn of standard deviation
``turn_sigma · √dt`` per step) and is bent towards an optional bias direction: the step
direction is the unit vector of ``(cos h, sin h) + w · bias``. With ``w = 0`` this is a
plain correlated random walk (the baseline of Fig 5.13). On contact, the heading is
reflected away from the touched side so the walker does not keep pushing into a wall.

All angles in radians CCW, in whatever frame the caller uses consistently (world frame with
a compass, §5.2).

>>> rng = np.random.default_rng(0)
>>> h, d = random_walk_step(0.0, rng, dt=0.1, turn_sigma=0.0)
>>> h, d.round(3).tolist()
(0.0, [1.0, 0.0])
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["random_walk_step", "reflect_heading"]


def random_walk_step(
    heading: float,
    rng: np.random.Generator,
    dt: float,
    turn_sigma: float = 1.0,
    bias: NDArray[np.float64] | None = None,
    bias_weight: float = 0.0,
) -> tuple[float, NDArray[np.float64]]:
    """One step of the (biased) random walk.

    Parameters
    ----------
    heading : float
        Current walk heading (radians).
    rng : numpy.random.Generator
        The robot's generator.
    dt : float
        Time step (s).
    turn_sigma : float
        Heading diffusion (rad / √s), default 1.
    bias : numpy.ndarray, shape (2,), optional
        Preferred direction (any length; its length scales the pull).
    bias_weight : float
        Weight w of the bias (0 = unbiased).

    Returns
    -------
    heading : float
        New walk heading (radians, wrapped to [-π, π)).
    direction : numpy.ndarray, shape (2,)
        Unit step direction (zero only if heading and bias cancel exactly).
    """
    h = heading + float(rng.normal(0.0, turn_sigma * math.sqrt(dt))) if turn_sigma > 0 else heading
    h = (h + math.pi) % (2 * math.pi) - math.pi
    d = np.array([math.cos(h), math.sin(h)])
    if bias is not None and bias_weight != 0.0:
        d = d + bias_weight * np.asarray(bias, dtype=float)
    n = float(np.hypot(d[0], d[1]))
    return h, (d / n if n > 1e-12 else np.zeros(2))


def reflect_heading(heading: float, contact_angle: float) -> float:
    """Reflect a heading off a contact seen at ``contact_angle`` (same frame, radians).

    The component of the heading towards the contact is flipped (mirror reflection); a
    heading already pointing away is returned unchanged.

    >>> round(reflect_heading(0.0, 0.0), 6), round(reflect_heading(0.5, math.pi), 6)
    (3.141593, 0.5)
    """
    n = np.array([math.cos(contact_angle), math.sin(contact_angle)])
    d = np.array([math.cos(heading), math.sin(heading)])
    into = float(d @ n)
    if into <= 0.0:
        return heading
    r = d - 2.0 * into * n
    return math.atan2(r[1], r[0])
