"""Mending the map's broken links between trips (a departure from the dissertation, §4.2.2).

Every link of the map is a line of sight no longer than r_v, and the placement's scale
correction (§3.3.2) leaves the link of a new robot to its reference just inside r_v on
purpose. A free robot brushing past on its way to the frontier can push a map robot a few
millimetres, and such a link breaks (mapping-simple seed 1: a 0.996 r_v link went when
its robot moved 8 mm). Nothing in Algorithm 6 brings it back, and a loop of the map round
an obstacle that ran over it is lost.

The coordinator sees a break without positions: robot ``r`` of the map no longer reports
map robot ``n`` that it once did. Which of the two moved is read from their other
bearings: each map robot's bearings to its map neighbours are recorded the first time they
are seen, and the robot whose current bearings to the neighbours it still sees are further
(RMS) from the recorded ones is sent back onto them by visual homing (the ``goto`` task of
§2.2.1, desired bearings in its own frame, which does not turn). Each broken link is tried
``repair_tries`` times; after that it is forgotten.

A link can also go with neither robot pushed: a placement's scale correction leaves a link
at r_v minus a few millimetres, and a later robot at the same spacing sees it from 1.002
r_v (open-rect seed 2, axis phase: the map split in two, β0 = 2). Homing cannot mend that
(both stand where they were recorded, to within the homing's tolerance), so in the axis
phase (:mod:`coordinator.mapping.tighten`) one of the two drives toward its recorded
bearing of the other until it is in sight again, ``scale_eps`` further, at most
``nudge_max`` metres (:func:`pick_nudges`; the ``openloop`` task with ``until``).

:func:`pick_repairs` and :func:`pick_nudges` are the pure part; :class:`LinkRepairMixin` is its glue in the mission.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Collection, Mapping
from typing import Any

__all__ = ["bearing_drift", "pick_repairs", "pick_nudges", "LinkRepairMixin"]

logger = logging.getLogger(__name__)


def bearing_drift(now: Mapping[int, float], home: Mapping[int, float]) -> tuple[float, int]:
    """RMS difference (rad) between ``now`` and ``home`` over the robots in both, and how many.

    >>> d, n = bearing_drift({1: 0.1, 2: 1.0}, {1: 0.0, 2: 1.0, 3: 2.0})
    >>> round(d, 4), n
    (0.0707, 2)
    """
    common = [k for k in home if k in now]
    if not common:
        return math.inf, 0
    err = [math.remainder(now[k] - home[k], 2.0 * math.pi) ** 2 for k in common]
    return math.sqrt(sum(err) / len(err)), len(common)


def pick_repairs(
    homes: Mapping[int, Mapping[int, float]],
    bearings: Mapping[int, Mapping[int, float]],
    members: Collection[int],
    busy: Collection[int] = (),
    min_refs: int = 2,
    min_drift: float = 0.01,
    links: Collection[frozenset[int]] | None = None,
) -> dict[int, dict[int, float]]:
    """Map robots to send home, each with the desired bearings (rad, own frame) to use.

    Parameters
    ----------
    homes : Mapping[int, Mapping[int, float]]
        Per map robot, its recorded bearings to its map neighbours.
    bearings : Mapping[int, Mapping[int, float]]
        Current bearings of every deployed robot.
    members : Collection[int]
        The map's robots now.
    busy : Collection[int]
        Robots with a task running (left alone).
    min_refs : int
        Recorded neighbours a robot must still see to home on them.
    min_drift : float
        RMS bearing drift (rad) below which a robot has not moved and is not sent: when
        the robot that moved sees too few of its references, homing its neighbour, which
        stands where it stood, would not mend the link (mapping-quick seed 4).
    links : Collection[frozenset[int]], optional
        Only these links are mended (the axis phase: the links of the map's last state
        with the right β; a link lost long before, with nothing changed by it, stays lost).

    Returns
    -------
    dict[int, dict[int, float]]
        robot -> desired bearings to the recorded neighbours it still sees.

    Examples
    --------
    Robot 1 lost sight of 2 and its bearings to 3 and 4 are off; 2's are not: 1 goes home.

    >>> homes = {1: {2: 0.0, 3: 1.0, 4: 2.0}, 2: {1: math.pi, 3: 1.5, 4: 2.5}}
    >>> now = {1: {3: 1.2, 4: 2.2}, 2: {3: 1.5, 4: 2.5}, 3: {}, 4: {}}
    >>> pick_repairs(homes, now, {1, 2, 3, 4})
    {1: {3: 1.0, 4: 2.0}}
    """
    members = set(members)
    out: dict[int, dict[int, float]] = {}
    for r in sorted(homes):
        if r not in members or r not in bearings:
            continue
        for n in sorted(homes[r]):
            if n not in members or n not in bearings or n in bearings[r] or r in bearings[n]:
                continue  # not a map link, or still seen from one end (a flicker)
            if links is not None and frozenset((r, n)) not in links:
                continue
            if r in out or n in out:
                continue  # one of the two is already going home
            best: tuple[float, int] | None = None
            for x in (r, n):
                if x in busy:
                    continue
                drift, refs = bearing_drift(bearings[x], homes.get(x, {}))
                if refs >= min_refs and drift >= min_drift and (best is None or drift > best[0]):
                    best = (drift, x)
            if best is not None:
                x = best[1]
                out[x] = {k: b for k, b in homes[x].items() if k in bearings[x]}
    return out


def pick_nudges(
    homes: Mapping[int, Mapping[int, float]],
    bearings: Mapping[int, Mapping[int, float]],
    members: Collection[int],
    busy: Collection[int] = (),
    links: Collection[frozenset[int]] | None = None,
) -> dict[int, tuple[float, int]]:
    """Map robots to nudge toward a map neighbour they lost: robot -> (direction, neighbour).

    For each map link recorded in ``homes`` that neither end sees now and that no robot of
    ``busy`` is on, the end to move is the one whose other recorded neighbours, still in
    sight, lie most nearly in the direction of the lost one (moving toward it stretches
    its other links least: the largest ``-cos`` of the angle between a neighbour's
    recorded bearing and the move is smallest); ties go to the lower ID. The direction is
    the recorded bearing (rad, the robot's own frame, which does not turn).

    Examples
    --------
    Robots 1 and 2 lost their link. Robot 1's other neighbour 3 lies behind it, robot 2's
    neighbour 4 lies ahead of it (toward 1): 2 goes, along its recorded bearing to 1.

    >>> homes = {1: {2: 0.0, 3: math.pi}, 2: {1: math.pi, 4: 3.0}}
    >>> now = {1: {3: math.pi}, 2: {4: 3.0}, 3: {}, 4: {}}
    >>> d, n = pick_nudges(homes, now, {1, 2, 3, 4})[2]
    >>> round(d, 4), n
    (3.1416, 1)
    """
    members = set(members)
    busy = set(busy)
    out: dict[int, tuple[float, int]] = {}
    for r in sorted(homes):
        for n in sorted(homes[r]):
            if r not in members or n not in members or r not in bearings or n not in bearings:
                continue
            if n in bearings[r] or r in bearings[n] or {r, n} & (busy | set(out)):
                continue
            if links is not None and frozenset((r, n)) not in links:
                continue
            if any(v[1] in (r, n) for v in out.values()):
                continue
            best: tuple[float, int] | None = None
            for x, y in ((r, n), (n, r)):
                if y not in homes.get(x, {}):
                    continue
                way = homes[x][y]
                stretch = max((-math.cos(b - way) for k, b in homes[x].items() if k != y and k in bearings[x]),
                              default=-1.0)
                if best is None or stretch < best[0] - 1e-9:
                    best = (stretch, x)
            if best is not None:
                x = best[1]
                y = n if x == r else r
                out[x] = (float(homes[x][y]), y)
    return out


class LinkRepairMixin:
    """Glue of :func:`pick_repairs` in the mapping mission (option ``repair_links``).

    Expects the mission's ``deployed``, ``waiting``, ``_map_robots()``, ``_bearings()``,
    ``_task()`` and ``_goto_phase()``; keeps ``link_homes`` and ``repair_count``.
    """

    def _record_homes(self, bearings: Mapping[int, Mapping[int, float]]) -> None:
        """Record every map robot's bearings to map neighbours it sees for the first time."""
        members = self._map_robots()
        for r in members:
            home = self.link_homes.setdefault(r, {})
            for n, b in bearings.get(r, {}).items():
                if n in members:
                    home.setdefault(n, b)
        # a robot that left the map: a new place, a new record
        self._forget_homes([r for r in self.link_homes if r not in members])

    def _forget_homes(self, robots: Any) -> None:
        """Drop the recorded links of ``robots``, theirs and their neighbours' to them."""
        robots = set(robots)
        if not robots:
            return
        for r in robots:
            self.link_homes.pop(r, None)
        for home in self.link_homes.values():
            for r in robots:
                home.pop(r, None)

    def _repair_links(self, out: Any, nudge: bool = False, links: Any = None) -> bool:
        """Send map robots whose links broke home; True when any went. With ``nudge``, the
        links that homing cannot mend get a nudge (:func:`pick_nudges`); with ``links``,
        only those links are mended."""
        bearings = self._bearings()
        self._record_homes(bearings)
        members = self._map_robots() & set(self.deployed)
        picks = pick_repairs(self.link_homes, bearings, members, busy=set(self.waiting), links=links)
        sent = False
        if nudge:
            busy = set(self.waiting) | set(picks)
            for r, (way, n) in sorted(pick_nudges(self.link_homes, bearings, members, busy, links).items()):
                key = (self.stage, r, n)
                self.repair_count[key] = self.repair_count.get(key, 0) + 1
                if self.repair_count[key] > self.repair_tries:
                    continue
                logger.info("cycle %d: map robot %d lost map robot %d by a hair: nudged toward it", self.stage, r, n)
                out.tasks.append(self._task(r, "openloop", dir=way, until=float(n), dist=self.nudge_max))
                self.repairs += 1
                sent = True
        for r, desired in sorted(picks.items()):
            key = (self.stage, r)
            self.repair_count[key] = self.repair_count.get(key, 0) + 1
            if self.repair_count[key] > self.repair_tries:
                # give up on the links it cannot get back: forget them
                for n in [n for n in self.link_homes.get(r, {}) if n not in bearings.get(r, {})]:
                    self.link_homes[r].pop(n, None)
                    self.link_homes.get(n, {}).pop(r, None)
                continue
            logger.info("cycle %d: map robot %d lost a map link: homing back", self.stage, r)
            out.tasks.append(self._task(r, "goto", waypoints=(tuple(sorted(desired.items())),)))
            self.repairs += 1
            sent = True
        return sent

    def _phase_repairing(self, tick: int, out: Any) -> None:
        if not self._busy():
            self._goto_phase("settle")
