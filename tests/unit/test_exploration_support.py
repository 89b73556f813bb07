"""Stand-ins for the exploration tests: an Algorithm-8 landmark complex and a kinematic world.

``StandInLandmarkComplex`` follows the API of ``coordinator.topology.landmark_complex``
(add_observation, blt, free_simplices, navigation_graph) in the most direct way, so the
exploration code can be tested without it. ``KinematicWorld`` is a point-robot world in a
rectangle with optional rectangular obstacles: bearings to landmarks within range and line
of sight (local frame, Gaussian noise), a compass, touch sectors near walls. It hands out
``SensorFrame``s exactly as the real world does.
"""

from __future__ import annotations

import itertools
import math
from typing import Mapping

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, Point, box

from swarm_msgs import SensorFrame


class StandInLandmarkComplex:
    """Algorithm 8 done naively: every observation set is kept, BLT overwritten."""

    def __init__(self) -> None:
        self.blt: dict[frozenset, dict[int, float]] = {}

    def add_observation(self, bearings: Mapping[int, float], robot: int | None = None) -> None:
        s = frozenset(bearings)
        if s:
            self.blt[s] = dict(bearings)

    def free_simplices(self) -> list[frozenset]:
        sets = list(self.blt)
        return [s for s in sets if not any(s < t for t in sets)]

    def navigation_graph(self, n_l: int = 2) -> nx.Graph:
        g = nx.Graph()
        free = self.free_simplices()
        g.add_nodes_from(free)
        for a, b in itertools.combinations(free, 2):
            k = len(a & b)
            if k >= n_l:
                g.add_edge(a, b, weight=1.0 / (k - 1), shared=k)
        return g


class KinematicWorld:
    """Point robots, landmarks, walls; local-frame sensing as in the sensing contract."""

    def __init__(self, width: float, height: float, landmarks: np.ndarray, robots: np.ndarray,
                 obstacles: list[tuple[float, float, float, float]] = (), r: float = 1.0,
                 sigma: float = 0.0, n_touch: int = 8, dt: float = 0.1, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)
        self.lm = np.asarray(landmarks, float)
        self.xy = np.asarray(robots, float).copy()
        self.heading = self.rng.uniform(-math.pi, math.pi, len(self.xy))
        self.free = box(0, 0, width, height)
        for o in obstacles:
            self.free = self.free.difference(box(*o))
        self.boundary = self.free.boundary
        self.r, self.sigma, self.n_touch, self.dt = r, sigma, n_touch, dt
        self.tick = 0
        self.radius = 0.05

    def visible(self, p: np.ndarray) -> list[int]:
        d = np.hypot(*(self.lm - p).T)
        out = []
        for j in np.flatnonzero(d <= self.r):
            seg = LineString([tuple(p), tuple(self.lm[j])])
            if self.free.buffer(1e-9).contains(seg):
                out.append(int(j))
        return out

    def frames(self) -> dict[int, SensorFrame]:
        out = {}
        for i, p in enumerate(self.xy):
            lms = []
            for j in self.visible(p):
                v = self.lm[j] - p
                b = math.atan2(v[1], v[0]) - self.heading[i] + float(self.rng.normal(0, self.sigma))
                lms.append((j, (b + math.pi) % (2 * math.pi) - math.pi))
            touch = [False] * self.n_touch
            pt = Point(p)
            if self.boundary.distance(pt) < self.radius + 0.02:
                q = self.boundary.interpolate(self.boundary.project(pt))
                ang = math.atan2(q.y - p[1], q.x - p[0]) - self.heading[i]
                k = int(((ang + math.pi) % (2 * math.pi)) / (2 * math.pi / self.n_touch)) % self.n_touch
                touch[k] = True
            out[i] = SensorFrame(robot_id=i, tick=self.tick, time=self.tick * self.dt, landmarks=tuple(lms),
                                 touch=tuple(touch), compass=(self.heading[i] + math.pi) % (2 * math.pi) - math.pi)
        return out

    def step(self, cmds: Mapping[int, tuple[float, float]]) -> None:
        for i, (vx, vy) in cmds.items():
            c, s = math.cos(self.heading[i]), math.sin(self.heading[i])
            d = np.array([c * vx - s * vy, s * vx + c * vy]) * self.dt
            new = self.xy[i] + d
            if self.free.buffer(-self.radius).contains(Point(new)):
                self.xy[i] = new
            else:  # slide: keep the tangential part if it stays free
                for cand in (self.xy[i] + [d[0], 0.0], self.xy[i] + [0.0, d[1]]):
                    if self.free.buffer(-self.radius).contains(Point(cand)):
                        self.xy[i] = cand
                        break
        self.tick += 1


def jittered_grid(width: float, height: float, spacing: float, rng: np.random.Generator, jitter: float = 0.15) -> np.ndarray:
    """Landmarks on a triangular lattice with random jitter (dispersion ≈ spacing/√3)."""
    pts = []
    for row, y in enumerate(np.arange(spacing / 2, height, spacing * math.sqrt(3) / 2)):
        off = spacing / 2 if row % 2 else 0.0
        for x in np.arange(spacing / 4 + off, width, spacing):
            pts.append((x, y))
    p = np.array(pts) + rng.uniform(-jitter, jitter, (len(pts), 2))
    return np.clip(p, 0.05, [width - 0.05, height - 0.05])


def test_stand_in_complex_is_algorithm_8() -> None:
    lc = StandInLandmarkComplex()
    lc.add_observation({1: 0.0, 2: 1.0})
    lc.add_observation({1: 0.0, 2: 1.0, 3: 2.0})
    lc.add_observation({2: 0.0, 3: 1.0, 4: 2.0})
    assert sorted(map(sorted, lc.free_simplices())) == [[1, 2, 3], [2, 3, 4]]
    g = lc.navigation_graph()
    assert g.number_of_edges() == 1
    assert g.edges[frozenset({1, 2, 3}), frozenset({2, 3, 4})]["weight"] == 1.0


def test_kinematic_world_sensing_is_local_frame() -> None:
    w = KinematicWorld(4, 4, np.array([[2.0, 3.0]]), np.array([[2.0, 2.5]]))
    f = w.frames()[0]
    (lid, b), = f.landmarks
    assert lid == 0
    assert math.isclose((b + f.compass + math.pi) % (2 * math.pi) - math.pi, math.pi / 2, abs_tol=1e-9)
    assert shapely.Point(2, 2).within(w.free)
