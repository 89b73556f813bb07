"""Sensor readings of one tick: flat detection arrays and the per-robot :class:`Reading`.

:class:`~world_server.sensing.Sensor` produces :class:`Detections` (numpy arrays, cheap to
build for a whole swarm); :meth:`Detections.readings` packages them into one
:class:`Reading` per robot (Python lists of ``(id, bearing)``, what a sensor frame carries).
Bearings are in the robot's local frame, radians in [-π, π) (dissertation §3.1).

>>> import numpy as np
>>> d = Detections(np.array([4, 9]), np.array([True, True]), np.array([1, 0]), np.array([4, 9]),
...                np.array([0.5, -2.0]), np.zeros(0, int), np.zeros(0, int), np.zeros(0), {0: (True, False)}, None)
>>> r = d.readings(2)
>>> r[4].neighbours, r[4].touch, r[9].neighbours, r[9].touch
([(9, -2.0)], (True, False), [(4, 0.5)], (False, False))
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["Reading", "Detections", "group_tuples"]


class Reading(NamedTuple):
    """What one robot senses in one tick (local frame, radians in [-π, π))."""

    neighbours: list[tuple[int, float]]
    touch: tuple[bool, ...]
    landmarks: list[tuple[int, float]]
    compass: float | None


class Detections(NamedTuple):
    """One tick of sensing as flat arrays (rows index the ``ids`` passed to :meth:`Sensor.detect`).

    ``touch`` maps a row to its sector flags (rows without contact are absent); ``heading``
    is set only when the compass is granted.
    """

    ids: NDArray[np.int64]
    observers: NDArray[np.bool_]
    neighbour_rows: NDArray[np.int64]
    neighbour_ids: NDArray[np.int64]
    neighbour_bearings: NDArray[np.float64]
    landmark_rows: NDArray[np.int64]
    landmark_ids: NDArray[np.int64]
    landmark_bearings: NDArray[np.float64]
    touch: dict[int, tuple[bool, ...]]
    heading: NDArray[np.float64] | None

    def readings(self, n_touch: int) -> dict[int, Reading]:
        """Package into one :class:`Reading` per observer (Python lists of (id, bearing))."""
        n = len(self.ids)
        neigh = _group(self.neighbour_rows, self.neighbour_ids, self.neighbour_bearings, n)
        if len(self.landmark_rows):
            lms = _group(self.landmark_rows, self.landmark_ids, self.landmark_bearings, n)
        else:
            lms = [[] for _ in range(n)]
        no_touch = (False,) * n_touch
        ids_l = self.ids.tolist()
        comp = self.heading.tolist() if self.heading is not None else [None] * n
        touch = self.touch
        return {
            ids_l[k]: Reading(neigh[k], touch.get(k, no_touch), lms[k], comp[k])
            for k in np.flatnonzero(self.observers).tolist()
        }


def _group(rows: NDArray[np.int64], ids: NDArray[np.int64], bearings: NDArray[np.float64], n: int) -> list[list[tuple[int, float]]]:
    """Split directed detections into one list per observer row (in detection order)."""
    order = np.argsort(rows, kind="stable")
    pairs = list(zip(ids[order].tolist(), bearings[order].tolist()))
    bounds = np.searchsorted(rows[order], np.arange(n + 1)).tolist()
    return [pairs[a:b] for a, b in zip(bounds[:-1], bounds[1:])]


def group_tuples(
    rows: NDArray[np.int64], ids: NDArray[np.int64], bearings: NDArray[np.float64], n: int
) -> list[tuple[tuple[int, float], ...]]:
    """Like the per-robot lists of :meth:`Detections.readings`, as tuples (for messages)."""
    if len(rows) == 0:
        return [()] * n
    order = np.argsort(rows, kind="stable")
    pairs = tuple(zip(ids[order].tolist(), bearings[order].tolist()))
    bounds = np.searchsorted(rows[order], np.arange(n + 1)).tolist()
    return [pairs[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
