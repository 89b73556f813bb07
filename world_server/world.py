"""The pure per-tick world: physics, sensing and landmarks glued together (no I/O).

Used by the zenoh world node and by the in-process runner alike. One tick (DESIGN §5):
:meth:`World.frames` gives every robot its :class:`~swarm_msgs.SensorFrame` for the current
tick; the caller collects commands; :meth:`World.step` applies them (local-frame velocities)
and advances the physics by ``dt``.

- Robots start in the depot (``initial="depot"``, §3.3) or already deployed around the
  source (``initial="cluster"``: random free positions within about 1 m of the source, in
  line of sight of it, not overlapping — for the trivial "disperse" mission).
- :meth:`World.release` takes a robot out of the depot and puts it at the source spot (or
  the nearest free place next to it when a body is already there).
- :meth:`World.fail` makes a robot inert: it stays an obstacle others can touch, no longer
  appears in bearing lists, and gets no more frames.
- The base beacon stands at ``base_xy`` (the map's ``"base"`` spot, else just behind the
  source) and is reported in bearing lists under :data:`swarm_msgs.BASE_ID`.

Random streams derive from ``seed`` with ``numpy.random.SeedSequence``: headings and
placement at construction, landmark generation, and one noise stream per tick (so frames of
a tick do not depend on how often they are asked for). Same seed and commands, same run.

>>> from swarm_maps.catalogue import CATALOGUE
>>> w = World(CATALOGUE["quick-room"][0](), robot_ids=[0, 1], seed=1)
>>> w.release(0)
>>> f = w.frames()
>>> f[0].deployed, f[1].deployed, [n for n, _ in f[0].neighbours]
(True, False, [4096])
>>> w.step({0: (0.1, 0.0)}); w.tick
1
"""

from __future__ import annotations

import logging
import math
from itertools import chain
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from swarm_maps.model import WorldMap, base_spot
from swarm_msgs import BASE_ID, MAX_ROBOTS, SensorFrame
from world_server.landmarks import Landmarks, generate_landmarks
from world_server.physics import Physics
from world_server.readings import bulk_allocation, group_tuples
from world_server.sensing import Detections, Reading, SensingParams, Sensor

__all__ = ["World"]

logger = logging.getLogger(__name__)

_STREAM_HEADING, _STREAM_PLACE, _STREAM_NOISE, _STREAM_LANDMARKS = 0, 1, 2, 3


class World:
    """Ground-truth world of one run.

    Parameters
    ----------
    world_map : WorldMap
        The environment; must have the ``source`` spot.
    robot_ids : list of int
        IDs of all robots, each in [0, MAX_ROBOTS).
    robot_radius, max_speed, dt : float
        Disc radius (m), speed limit (m/s) and tick length (s).
    sensing : SensingParams, optional
        Sensor settings (default :class:`SensingParams()`).
    seed : int
        Root of every random stream.
    source : str
        Name of the spot where robots are released.
    initial : {"depot", "cluster"}
        Where robots start.
    landmark_delta : float, optional
        Generate landmarks with this target dispersion (m) when ``landmarks`` is None.
    landmarks : Landmarks, optional
        Landmarks to use as given.
    landmark_kinds : tuple of str
        Kinds generated with ``landmark_delta`` (default free points and corners).
    rest_mass : float
        Brakes: a robot at rest weighs this many driving ones (1: none; see
        :mod:`world_server.physics`).
    """

    def __init__(
        self,
        world_map: WorldMap,
        *,
        robot_ids: Sequence[int],
        robot_radius: float = 0.05,
        max_speed: float = 0.3,
        dt: float = 0.1,
        sensing: SensingParams | None = None,
        seed: int = 0,
        source: str = "source",
        initial: str = "depot",
        landmark_delta: float | None = None,
        landmarks: Landmarks | None = None,
        landmark_kinds: tuple[str, ...] = ("free", "corner"),
        rest_mass: float = 1.0,
    ) -> None:
        ids = [int(r) for r in robot_ids]
        if len(set(ids)) != len(ids) or any(not 0 <= r < MAX_ROBOTS for r in ids):
            raise ValueError(f"world: robot IDs must be unique and in [0, {MAX_ROBOTS}) (base beacon is {BASE_ID})")
        if source not in world_map.spots:
            raise ValueError(f"world: map {world_map.name!r} has no spot {source!r}; add it to the map's spots")
        if initial not in ("depot", "cluster", "scatter"):
            raise ValueError(f"world: initial={initial!r} must be 'depot', 'cluster' or 'scatter'")
        self.world_map = world_map
        self.robot_ids = ids
        self._row = {r: k for k, r in enumerate(ids)}
        self.dt = float(dt)
        self.params = sensing or SensingParams()
        self.seed = int(seed)
        self.tick = 0
        self.source_xy = np.asarray(world_map.spots[source], dtype=float)
        self.base_xy = tuple(map(float, base_spot(world_map, source)))
        self.physics = Physics(world_map, robot_radius, max_speed, dt, rest_mass=rest_mass)
        if landmarks is None and landmark_delta is not None:
            landmarks = generate_landmarks(world_map, landmark_delta, self._rng(_STREAM_LANDMARKS), kinds=landmark_kinds)
        self.landmarks = landmarks
        self.sensor = Sensor(world_map, self.params, landmarks)
        heading = self._rng(_STREAM_HEADING).uniform(-math.pi, math.pi, len(ids))
        if initial in ("cluster", "scatter"):
            place = self._cluster if initial == "cluster" else self._scatter
            starts = place(len(ids), self._rng(_STREAM_PLACE))
            for rid, h, p in zip(ids, heading, starts):
                self.physics.add_robot(rid, (float(p[0]), float(p[1])), float(h))
        else:
            for rid, h in zip(ids, heading):
                self.physics.add_robot(rid, self.base_xy, float(h), deployed=False)
        self._frames: dict[int, SensorFrame] | None = None
        self._detections: Detections | None = None

    # ------------------------------------------------------------------ helpers
    def _rng(self, stream: int, *key: int) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(stream, *key)))

    @property
    def time(self) -> float:
        """Simulated time in seconds (tick · dt)."""
        return self.tick * self.dt

    def _free_spot(self, p: NDArray[np.float64], xy: NDArray[np.float64], reach: float) -> bool:
        r = self.physics.radius
        if not self.world_map.contains(p[None, :])[0] or self.world_map.clearance(p[None, :])[0] < 1.2 * r:
            return False
        if len(xy) and np.min(np.hypot(*(xy - p).T)) < reach:
            return False
        return not self.physics.walls.blocked(self.source_xy[None, :], p[None, :])[0]

    def _cluster(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """n non-overlapping free positions within ~1 m of the source, in its line of sight."""
        r = self.physics.radius
        placed: list[NDArray[np.float64]] = []
        radius, misses = 1.0, 0
        while len(placed) < n:
            rho = radius * math.sqrt(rng.uniform())
            a = rng.uniform(-math.pi, math.pi)
            p = self.source_xy + rho * np.array([math.cos(a), math.sin(a)])
            if self._free_spot(p, np.asarray(placed).reshape(-1, 2), 2.4 * r):
                placed.append(p)
                misses = 0
            else:
                misses += 1
                if misses > 2000:
                    radius, misses = radius + 0.5, 0
                    logger.info("world: cluster of %d robots does not fit; radius now %.1f m", n, radius)
        return np.asarray(placed).reshape(-1, 2)

    def _scatter(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """n non-overlapping free positions uniform over the whole map (benchmarks)."""
        r = self.physics.radius
        x0, y0, x1, y1 = self.world_map.bounds
        placed: list[NDArray[np.float64]] = []
        tries = 0
        while len(placed) < n:
            tries += 1
            if tries > 1000 * n:
                raise ValueError(f"world: cannot scatter {n} robots of radius {r} m over map {self.world_map.name!r}")
            p = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            if not self.world_map.contains(p[None, :])[0] or self.world_map.clearance(p[None, :])[0] < 1.2 * r:
                continue
            if placed and np.min(np.hypot(*(np.asarray(placed) - p).T)) < 2.4 * r:
                continue
            placed.append(p)
        return np.asarray(placed).reshape(-1, 2)

    # ------------------------------------------------------------------ actions
    def release(self, rid: int) -> None:
        """Take robot ``rid`` out of the depot and place it at the source (§3.3)."""
        ids, xy, _, deployed, failed = self.physics.state()
        k = self._row[int(rid)]
        if deployed[k] or failed[k]:
            logger.debug("world: release of robot %d ignored (deployed=%s failed=%s)", rid, deployed[k], failed[k])
            return
        others = xy[deployed]
        r = self.physics.radius
        spot = self.source_xy
        if not self._free_spot(spot, others, 2.1 * r):
            for ring in range(1, 12):
                rho = ring * 2.2 * r
                m = 6 * ring
                cands = [self.source_xy + rho * np.array([math.cos(2 * math.pi * t / m), math.sin(2 * math.pi * t / m)]) for t in range(m)]
                ok = [c for c in cands if self._free_spot(c, others, 2.1 * r)]
                if ok:
                    spot = ok[0]
                    break
        self.physics.place(int(rid), (float(spot[0]), float(spot[1])))
        self._frames = None
        self._detections = None

    def fail(self, rid: int) -> None:
        """Make robot ``rid`` inert (§3.4.1): an obstacle, invisible to bearings, no frames."""
        self.physics.fail(int(rid))
        self._frames = None
        self._detections = None

    def step(self, commands: Mapping[int, Any]) -> None:
        """Apply local-frame velocity commands ``{rid: (vx, vy)}`` (or objects with ``vx``, ``vy``)
        and advance one tick; robots without a command get zero velocity."""
        vel = np.zeros((len(self.robot_ids), 2))
        values = list(commands.values())
        try:  # fast path: known IDs with (vx, vy) pairs
            if set(map(len, values)) - {2}:
                raise TypeError("not pairs")
            flat = np.fromiter(chain.from_iterable(values), float, 2 * len(values)).reshape(-1, 2)
            if len(values) == len(vel) and list(commands) == self.robot_ids:
                vel = flat  # every robot, in order (the usual case)
            else:
                vel[np.fromiter(map(self._row.__getitem__, commands), np.int64, len(values))] = flat
        except (KeyError, TypeError, IndexError, ValueError):
            vel[:] = 0.0
            rows_l, vals_l = [], []
            for rid, c in commands.items():
                k = self._row.get(rid)
                if k is None:
                    logger.debug("world: command for unknown robot %s dropped", rid)
                    continue
                rows_l.append(k)
                vals_l.append((c[0], c[1]) if isinstance(c, (tuple, list)) else (c.vx, c.vy))
            if rows_l:
                vel[rows_l] = np.asarray(vals_l, dtype=float).reshape(-1, 2)
        self.physics.set_velocities_local(None, vel)
        self.physics.step()
        self.tick += 1
        self._frames = None
        self._detections = None

    # ------------------------------------------------------------------ outputs
    def detections(self) -> Detections:
        """Every detection of the current tick as flat arrays (:meth:`Sensor.detect`)."""
        if self._detections is None:
            ids, xy, heading, deployed, failed = self.physics.state()
            ph = self.physics
            # robot contacts from the sensing pairs (r_v covers the touch reach), else a tree of their own
            reuse = self.params.r_v >= 2 * ph.radius + ph.touch_tolerance
            self._detections = self.sensor.detect(
                ids, xy, heading, deployed & ~failed, ph.contact_arrays if reuse else ph.contact_arrays(),
                self._rng(_STREAM_NOISE, self.tick), beacons={BASE_ID: self.base_xy}, clearance=ph.clearance(),
            )
        return self._detections

    def readings(self) -> dict[int, Reading]:
        """Raw :class:`Reading` of every deployed live robot for the current tick."""
        return self.detections().readings(self.params.n_touch)

    def frames(self) -> dict[int, SensorFrame]:
        """One :class:`SensorFrame` per robot that is not failed (depot robots: deployed=False)."""
        if self._frames is not None:
            return self._frames
        d = self.detections()
        with bulk_allocation():
            self._frames = self._build_frames(d)
        return self._frames

    def _build_frames(self, d: Detections) -> dict[int, SensorFrame]:
        """The frames of :meth:`frames` from the tick's detections."""
        _, _, heading, deployed, failed = self.physics.state()
        n = len(self.robot_ids)
        neigh = group_tuples(d.neighbour_rows, d.neighbour_ids, d.neighbour_bearings, n)
        lms = group_tuples(d.landmark_rows, d.landmark_ids, d.landmark_bearings, n)
        tick, t = self.tick, self.time
        empty = (False,) * self.params.n_touch
        compass = heading.tolist() if self.params.compass else [None] * n
        live = (deployed & ~failed).tolist()
        gone = failed.tolist()
        touch = d.touch
        out: dict[int, SensorFrame] = {}
        for k, rid in enumerate(self.robot_ids):
            if gone[k]:
                continue
            if live[k]:
                out[rid] = SensorFrame(rid, tick, t, neigh[k], touch.get(k, empty), lms[k], compass[k], True)
            else:
                out[rid] = SensorFrame(rid, tick, t, (), empty, (), compass[k], deployed=False)
        return out

    def state(self) -> dict[str, NDArray[Any]]:
        """Ground truth: ``ids``, ``xy``, ``heading``, ``deployed``, ``failed`` arrays."""
        ids, xy, heading, deployed, failed = self.physics.state()
        return {"ids": ids, "xy": xy, "heading": heading, "deployed": deployed, "failed": failed}
