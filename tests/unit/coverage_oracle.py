"""Test oracle shared by the coverage tests: true bearings and visibility from positions."""

from __future__ import annotations

import math
from itertools import combinations


def sense(pos: dict[int, tuple[float, float]], r_v: float = 1.0, headings: dict[int, float] | None = None,
          blocked: set[frozenset[int]] = frozenset()):
    """Bearings in each robot's own frame + mutual adjacency, from true positions (test oracle)."""
    headings = headings or {}
    bear: dict[int, dict[int, float]] = {i: {} for i in pos}
    adj: dict[int, set[int]] = {i: set() for i in pos}
    for i, j in combinations(pos, 2):
        (xi, yi), (xj, yj) = pos[i], pos[j]
        if math.hypot(xj - xi, yj - yi) > r_v or frozenset((i, j)) in blocked:
            continue
        a = math.atan2(yj - yi, xj - xi)
        bear[i][j] = math.remainder(a - headings.get(i, 0.0), 2 * math.pi)
        bear[j][i] = math.remainder(a + math.pi - headings.get(j, 0.0), 2 * math.pi)
        adj[i].add(j)
        adj[j].add(i)
    return bear, adj
