"""Frontier identification over ordered landmark pairs (dissertation §5.2.1, Fig 5.3–5.4).

A frontier is an ordered pair ``(a, b)`` of landmarks; the order names a side of the segment
from landmark a to landmark b. Convention used throughout this package (chapter-5 wrap of the
relative bearing, reading note 1): seen from an observer, ``θ_ab = (θ_b − θ_a) mod 2π`` in
[0, 2π). ``θ_ab < π`` iff the observer is on the **left** of the directed line a → b, so the
frontier ``(a, b)`` is the region on the left of a → b.

Clearing rules (§5.2.1):

* every ordered pair of an observation becomes a potential frontier (``UNEXPLORED``) unless it
  already has a final status;
* if the observation lies inside its explored polygon — the largest gap between its sorted
  bearings is below π (Fig 5.3) — the half of the pairs whose region holds the observer
  (``θ_ab < π``) is ``CLEARED``; outside, nothing is cleared;
* a robot that meets an obstacle right after crossing a → b into the frontier marks it
  ``OBSTACLE`` (an obstacle boundary, Fig 5.4a);
* a frontier still undetermined when its exploration time limit runs out becomes
  ``POTENTIAL`` (a potential obstacle boundary).

``CLEARED`` and ``OBSTACLE`` are final; ``POTENTIAL`` can still be cleared by a later
observation. Exploration is over when no ``UNEXPLORED`` frontier is left.

>>> t = FrontierTable()
>>> t.observe({1: 0.0, 2: 2.1, 3: -2.1})   # observer inside the triangle 1-2-3
(3, 3)
>>> sorted(t.unexplored())
[(1, 3), (2, 1), (3, 2)]
"""

from __future__ import annotations

import enum
import logging
import math
from typing import Iterable, Iterator, Mapping

__all__ = [
    "FrontierStatus",
    "relative_bearing",
    "largest_gap",
    "inside_explored_polygon",
    "split_frontiers",
    "FrontierTable",
]

logger = logging.getLogger(__name__)

TWO_PI = 2.0 * math.pi
Pair = tuple[int, int]


class FrontierStatus(enum.Enum):
    """Status of an ordered landmark pair (a frontier), §5.2.1."""

    UNEXPLORED = "unexplored"
    CLEARED = "cleared"
    OBSTACLE = "obstacle"
    POTENTIAL = "potential"


_FINAL = (FrontierStatus.CLEARED, FrontierStatus.OBSTACLE)


def relative_bearing(theta_j: float, theta_k: float) -> float:
    """Relative bearing ``θ_jk = (θ_k − θ_j) mod 2π`` in [0, 2π) (chapter-5 convention, §5.1.1).

    >>> round(relative_bearing(3.0, -3.0), 4)
    0.2832
    """
    return (theta_k - theta_j) % TWO_PI


def largest_gap(bearings: Iterable[float]) -> float:
    """Largest angle between cyclically adjacent bearings (radians, in (0, 2π]).

    The bearings are sorted on the circle and the gaps between neighbours (including the
    wrap-around gap) are compared; one bearing gives 2π.

    >>> round(largest_gap([0.0, 2.0, 4.0]), 4)
    2.2832
    """
    th = sorted(b % TWO_PI for b in bearings)
    if not th:
        raise ValueError("largest_gap: no bearings")
    gaps = [th[i + 1] - th[i] for i in range(len(th) - 1)]
    gaps.append(th[0] + TWO_PI - th[-1])
    return max(gaps)


def inside_explored_polygon(bearings: Iterable[float]) -> bool:
    """Inside/outside test of Fig 5.3: inside the convex hull of the seen landmarks.

    The observer is strictly inside iff the largest gap between cyclically adjacent bearings
    is smaller than π (§5.2.1). Fewer than three bearings are never inside.

    >>> inside_explored_polygon([0.0, 2.1, -2.1]), inside_explored_polygon([0.0, 1.0, 2.0])
    (True, False)
    """
    th = list(bearings)
    return len(th) >= 3 and largest_gap(th) < math.pi


def split_frontiers(bearings: Mapping[int, float]) -> tuple[set[Pair], set[Pair]]:
    """Potential frontiers of one observation, split into (cleared, undetermined).

    Parameters
    ----------
    bearings : Mapping[int, float]
        Landmark ID -> bearing (radians, any common frame; only differences matter).

    Returns
    -------
    cleared, undetermined : set of (a, b)
        Inside the explored polygon, ``cleared`` holds every ordered pair with
        ``θ_ab < π`` (half of the k(k−1) pairs) and ``undetermined`` the reversed pairs;
        outside, ``cleared`` is empty and all pairs are undetermined (§5.2.1).

    >>> split_frontiers({1: 0.0, 2: 0.5})
    (set(), {(1, 2), (2, 1)})
    """
    ids = sorted(bearings)
    inside = inside_explored_polygon(bearings.values())
    cleared: set[Pair] = set()
    undetermined: set[Pair] = set()
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            if inside:
                if relative_bearing(bearings[a], bearings[b]) < math.pi:
                    cleared.add((a, b))
                    undetermined.add((b, a))
                else:
                    cleared.add((b, a))
                    undetermined.add((a, b))
            else:
                undetermined.update(((a, b), (b, a)))
    return cleared, undetermined


class FrontierTable:
    """Status of every frontier seen so far (the set 𝓕 of Algorithm 7, §5.2.1).

    Keeps a landmark -> unexplored-frontiers index so that the numerator of the utility
    (eq. 5.2) is cheap.
    """

    def __init__(self) -> None:
        self.status: dict[Pair, FrontierStatus] = {}
        self._open: set[Pair] = set()
        self._by_landmark: dict[int, set[Pair]] = {}

    # ------------------------------------------------------------------ bookkeeping
    def _set(self, pair: Pair, st: FrontierStatus) -> None:
        self.status[pair] = st
        if st is FrontierStatus.UNEXPLORED:
            if pair not in self._open:
                self._open.add(pair)
                for lid in pair:
                    self._by_landmark.setdefault(lid, set()).add(pair)
        elif pair in self._open:
            self._open.discard(pair)
            for lid in pair:
                self._by_landmark[lid].discard(pair)

    def observe(self, bearings: Mapping[int, float]) -> tuple[int, int]:
        """Apply one observation; return (frontiers newly cleared, newly unexplored)."""
        cleared, undetermined = split_frontiers(bearings)
        n_clear = n_new = 0
        for p in cleared:
            if self.status.get(p) not in _FINAL:
                self._set(p, FrontierStatus.CLEARED)
                n_clear += 1
        for p in undetermined:
            if p not in self.status:
                self._set(p, FrontierStatus.UNEXPLORED)
                n_new += 1
        return n_clear, n_new

    def clear(self, pair: Pair) -> None:
        """Mark a frontier cleared (e.g. the robot exploring it identified it)."""
        self._set(pair, FrontierStatus.CLEARED)

    def mark_obstacle(self, pair: Pair) -> None:
        """The robot met an obstacle right after crossing the frontier (Fig 5.4a)."""
        if self.status.get(pair) is not FrontierStatus.CLEARED:
            self._set(pair, FrontierStatus.OBSTACLE)

    def mark_potential(self, pair: Pair) -> None:
        """The time limit ran out with the frontier undetermined: potential obstacle boundary."""
        if self.status.get(pair) not in _FINAL:
            self._set(pair, FrontierStatus.POTENTIAL)

    def reopen(self, pair: Pair) -> None:
        """Make a potential obstacle boundary unexplored again (to re-explore it)."""
        if self.status.get(pair) is FrontierStatus.POTENTIAL:
            self._set(pair, FrontierStatus.UNEXPLORED)

    # ------------------------------------------------------------------ queries
    def is_open(self, pair: Pair) -> bool:
        """True while ``pair`` is unexplored."""
        return pair in self._open

    def unexplored(self) -> list[Pair]:
        """Unexplored frontiers, in a deterministic (sorted) order."""
        return sorted(self._open)

    def __len__(self) -> int:
        return len(self._open)

    def __iter__(self) -> Iterator[Pair]:
        return iter(self.unexplored())

    def sharing(self, pair: Pair) -> int:
        """``|{⟨c,d⟩ ∈ 𝓕 : {a,b} ∩ {c,d} ≠ ∅}|`` — the numerator of eq. 5.2."""
        a, b = pair
        sa = self._by_landmark.get(a, set())
        sb = self._by_landmark.get(b, set())
        return len(sa | sb)

    def counts(self) -> dict[str, int]:
        """Number of frontiers per status (for summaries and progress)."""
        out = {s.value: 0 for s in FrontierStatus}
        for st in self.status.values():
            out[st.value] += 1
        return out
