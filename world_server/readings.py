"""Sensor readings of one tick: flat detection arrays and the per-robot :class:`Reading`.

:class:`~world_server.sensing.Sensor` produces :class:`Detections` (numpy arrays, cheap to
build for a whole swarm); :meth:`Detections.readings` packages them into one
:class:`Reading` per robot (Python lists of ``(id, bearing)``, what a sensor frame carries).
Bearings are in the robot's local frame, radians in [-π, π) (dissertation §3.1).

Packaging a tick of a large swarm allocates thousands of small containers at once; it runs
under :func:`bulk_allocation` (cyclic GC paused, then one young-generation collection), which
spares about ten young and one middle collection per tick and keeps short-lived readings out of
the old generation (whose full collections would otherwise run every few ticks).

>>> import numpy as np
>>> d = Detections(np.array([4, 9]), np.array([True, True]), np.array([1, 0]), np.array([4, 9]),
...                np.array([0.5, -2.0]), np.zeros(0, int), np.zeros(0, int), np.zeros(0), {0: (True, False)}, None)
>>> r = d.readings(2)
>>> r[4].neighbours, r[4].touch, r[9].neighbours, r[9].touch
([(9, -2.0)], (True, False), [(4, 0.5)], (False, False))
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from itertools import repeat
from typing import Iterator, NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["Reading", "Detections", "group_tuples", "bulk_allocation"]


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
        with bulk_allocation():
            return self._readings(n_touch)

    def _readings(self, n_touch: int) -> dict[int, Reading]:
        n = len(self.ids)
        obs = np.flatnonzero(self.observers)
        obs_l = obs.tolist()
        neigh = _group(self.neighbour_rows, self.neighbour_ids, self.neighbour_bearings, n, obs)
        if len(self.landmark_rows):
            lms = _group(self.landmark_rows, self.landmark_ids, self.landmark_bearings, n, obs)
        else:
            lms = [[] for _ in obs_l]
        touch = map(self.touch.get, obs_l, repeat((False,) * n_touch))
        comp = self.heading[obs].tolist() if self.heading is not None else repeat(None)
        # tuple.__new__(Reading, fields) is what Reading(*fields) does, without a Python frame
        return dict(zip(_py_ints(self.ids[obs]), map(tuple.__new__, repeat(Reading), zip(neigh, touch, lms, comp))))


@contextmanager
def bulk_allocation() -> Iterator[None]:
    """Pause the cyclic garbage collector for a burst of allocations, then collect the young
    generation once (if the collector was on): the same objects are traversed, but the burst
    counts as one young collection instead of one per 700 allocations."""
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
        gc.collect(0)


_INTS: NDArray[np.object_] = np.array(range(8192), dtype=object)


def _py_ints(a: NDArray[np.int64]) -> list[int]:
    """``a.tolist()``, but with one shared int object per value (IDs repeat across a tick's
    detections; looking them up in an object array allocates nothing)."""
    global _INTS
    if len(a) == 0 or a.min() < 0 or a.max() >= 1 << 20:
        return a.tolist()
    hi = int(a.max())
    if hi >= len(_INTS):
        _INTS = np.array(range(max(hi + 1, 2 * len(_INTS))), dtype=object)
    return _INTS[a].tolist()


def _stable_order(rows: NDArray[np.int64], n: int) -> NDArray[np.intp]:
    """``argsort(rows, kind="stable")``; as 16-bit keys when rows < 2**16 (numpy's radix sort)."""
    if n <= 1 << 16:
        return np.argsort(rows.astype(np.uint16), kind="stable")
    return np.argsort(rows, kind="stable")


def _bounds(rows: NDArray[np.int64], n: int, sel: NDArray[np.int64] | None) -> tuple[list[int], list[int]]:
    """Start and end of each row's run in ``rows`` sorted stably (rows ``sel`` only, if given)."""
    counts = np.bincount(rows.astype(np.intp, copy=False), minlength=n)
    ends = np.cumsum(counts)
    starts = ends - counts
    if sel is not None:
        starts, ends = starts[sel], ends[sel]
    return starts.tolist(), ends.tolist()


def _group(
    rows: NDArray[np.int64], ids: NDArray[np.int64], bearings: NDArray[np.float64], n: int,
    sel: NDArray[np.int64] | None = None,
) -> list[list[tuple[int, float]]]:
    """Split directed detections into one list per observer row (in detection order).

    With ``sel``, only the lists of rows ``sel`` (in that order).
    """
    order = _stable_order(rows, n)
    pairs = list(zip(_py_ints(ids[order]), bearings[order].tolist()))
    return list(map(pairs.__getitem__, map(slice, *_bounds(rows, n, sel))))


def group_tuples(
    rows: NDArray[np.int64], ids: NDArray[np.int64], bearings: NDArray[np.float64], n: int
) -> list[tuple[tuple[int, float], ...]]:
    """Like the per-robot lists of :meth:`Detections.readings`, as tuples (for messages)."""
    if len(rows) == 0:
        return [()] * n
    order = _stable_order(rows, n)
    pairs = tuple(zip(_py_ints(ids[order]), bearings[order].tolist()))
    return list(map(pairs.__getitem__, map(slice, *_bounds(rows, n, None))))
