"""Bearing, touch and landmark sensing of the whole swarm in one vectorised pass.

Sensing model (dissertation §3.1, §3.2, §5.1.1, §5.4.2):

- **Bearings to robots.** Robot i measures θ^i_j ∈ [-π, π) to every robot j with
  ‖x_i − x_j‖ ≤ r_v whose line of sight is not blocked by a wall (robots do not block), in its
  own frame (world angle − hidden heading), with Gaussian noise N(0, σ), σ = π/72 by default
  (§5.3.1). The base beacons passed in ``beacons`` are seen like robots (§3.3).
- **Touch.** N_T binary sectors; sector k covers local angles [-π + 2πk/N_T, -π + 2π(k+1)/N_T)
  and is set when the robot touches a wall or another body in that direction (§3.1, τ = π/N_T).
- **Landmarks.** Point landmarks within ``landmark_range`` with a free line of sight
  (the set S_i of §5.1.1); an edge landmark when both its corners are in range and visible,
  the robot is on its free side and no wall vertex lies inside the triangle robot–corner–
  corner (the whole edge is visible, §5.4.2). Bearings are local like the robot bearings;
  with ``compass=True`` the reading also carries the robot's heading so an agent can rotate
  them into the world frame (chapter 5 assumes a compass).
- **Faults** (off by default): each detection is missed with probability ``p_miss``, and its
  ID replaced by a random other ID with probability ``p_confuse``.

Candidate pairs come from k-d trees (scipy ``cKDTree``; robot pairs through a Verlet list
with a skin of r_v / 4, rebuilt once a robot has moved r_v / 8, and taken in row order);
lines of sight are tested in one batch against the wall grid of
:class:`~world_server.geometry.WallIndex`. A sight line to a point on a wall (a corner) is
shortened by 1 µm so that the wall it sits on does not block it.

>>> from swarm_maps.catalogue import CATALOGUE
>>> m = CATALOGUE["quick-room"][0]()
>>> s = Sensor(m, SensingParams(sigma=0.0))
>>> xy = np.array([[1.0, 1.0], [1.5, 1.0]])
>>> r = s.sense(np.array([0, 1]), xy, np.array([0.0, np.pi / 2]), np.array([True, True]), {},
...             np.random.default_rng(0))
>>> r[0].neighbours, [(j, round(b, 4)) for j, b in r[1].neighbours]
([(1, 0.0)], [(0, 1.5708)])
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from swarm_maps.model import WorldMap
from world_server.geometry import WallIndex, wrap_angle
from world_server.landmarks import Landmarks
from world_server.readings import Detections, Reading

__all__ = ["SensingParams", "Reading", "Detections", "Sensor"]  # Reading, Detections: world_server.readings

logger = logging.getLogger(__name__)

_SHORTEN = 1e-6

I64 = NDArray[np.int64]
F64 = NDArray[np.float64]
ContactFn = Callable[[tuple[NDArray[Any], ...]], tuple[NDArray[np.int64], NDArray[np.float64]]]


@dataclass(frozen=True)
class SensingParams:
    """Sensor settings (SI units, radians).

    Attributes
    ----------
    r_v : float
        Visibility radius for robots and beacons (m), default 1.
    sigma : float
        Standard deviation of bearing noise (rad), default π/72 (§5.3.1).
    n_touch : int
        Number of touch sectors N_T, default 8.
    landmark_range : float
        Landmark sensing radius r (m), default 1.
    compass : bool
        Whether readings carry the world heading (default False).
    p_miss, p_confuse : float
        Probability that a detection is missed / reported under a wrong ID.
    """

    r_v: float = 1.0
    sigma: float = math.pi / 72
    n_touch: int = 8
    landmark_range: float = 1.0
    compass: bool = False
    p_miss: float = 0.0
    p_confuse: float = 0.0

    def __post_init__(self) -> None:
        if not (self.r_v > 0 and self.landmark_range > 0 and self.sigma >= 0 and self.n_touch >= 1):
            raise ValueError(
                f"sensing: need r_v > 0, landmark_range > 0, sigma >= 0, n_touch >= 1 (got {self})"
            )
        if not (0.0 <= self.p_miss <= 1.0 and 0.0 <= self.p_confuse <= 1.0):
            raise ValueError(f"sensing: p_miss={self.p_miss}, p_confuse={self.p_confuse} must be in [0, 1]")


class Sensor:
    """Sensing of a swarm in one map.

    Parameters
    ----------
    world_map : WorldMap
        Walls that block sight.
    params : SensingParams
        Ranges, noise and faults.
    landmarks : Landmarks, optional
        Landmarks to detect.
    walls : WallIndex, optional
        A prebuilt wall index (e.g. the physics one) to share.
    """

    def __init__(
        self,
        world_map: WorldMap,
        params: SensingParams | None = None,
        landmarks: Landmarks | None = None,
        walls: WallIndex | None = None,
    ) -> None:
        self.world_map = world_map
        self.params = params or SensingParams()
        reach = max(self.params.r_v, self.params.landmark_range)
        self.walls = walls or WallIndex(world_map.segments(), cell=max(0.25, reach))
        self.landmarks = landmarks
        self._lm_tree: cKDTree | None = None
        self._skin = 0.25 * self.params.r_v
        self._verlet: tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]] | None = None
        self._vert_tree = cKDTree(world_map.vertices())
        self._verts = world_map.vertices()
        if landmarks is not None and len(landmarks):
            self._lm_tree = cKDTree(landmarks.xy)
            self._lm_pool = np.sort(landmarks.ids)
            self._lm_lb = np.maximum(world_map.clearance(landmarks.xy) - 2 * _SHORTEN, 0.0)
            self._is_edge = landmarks.kind == "edge"  # an edge in range has its midpoint in range

    # ------------------------------------------------------------------ pieces
    def _near_pairs(self, xy: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        """Every (i, j), i < j, of points within r_v, in lexicographic order, and xy[j] − xy[i].

        A Verlet list: the k-d tree lists the pairs within r_v + skin, which stay a superset of
        the pairs within r_v until some point has moved more than skin / 2; until then a tick
        only filters them by distance. The result depends on the positions alone (not on when
        the list was rebuilt).
        """
        r = self.params.r_v
        c = self._verlet
        if c is not None and c[0].shape == xy.shape:
            moved = xy - c[0]
            if not np.max(moved[:, 0] * moved[:, 0] + moved[:, 1] * moved[:, 1]) <= (self._skin / 2) ** 2:
                c = None  # (NaN positions rebuild too)
        else:
            c = None
        if c is None:
            pairs = cKDTree(xy).query_pairs(r + self._skin, output_type="ndarray").astype(np.int64)
            pairs = pairs[np.argsort(pairs[:, 0] * len(xy) + pairs[:, 1])]
            c = self._verlet = (xy.copy(), np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1]))
        d = xy[c[2]] - xy[c[1]]
        ok = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] <= r * r
        return c[1][ok], c[2][ok], d[ok]

    def _robot_pairs(
        self, xy: NDArray[np.float64], n_robots: int, lb: NDArray[np.float64] | None = None
    ) -> tuple[I64, I64, F64, I64, I64, F64]:
        """Mutually visible (i, j), i < j, among robots and beacons (beacons at rows ≥ n_robots)
        with xy[j] − xy[i], then every robot–robot (i, j), i < j, within r_v whatever the walls
        (with its offset too).

        ``lb``: lower bounds of the points' distances to the walls, if known."""
        e = np.zeros(0, dtype=np.int64)
        if len(xy) < 2:
            return e, e, np.zeros((0, 2)), e, e, np.zeros((0, 2))
        i, j, d = self._near_pairs(xy)
        if len(xy) - n_robots > 1:
            keep = i < n_robots  # i < j, so a pair with a robot has it at i; beacon–beacon dropped
            i, j, d = i[keep], j[keep], d[keep]
        if lb is None:
            lb = self.walls.clearance_lb(xy)
        clear = ~self.walls.blocked(xy[i], xy[j], lb[i], lb[j])
        both = j < n_robots
        return i[clear], j[clear], d[clear], i[both], j[both], d[both]

    def _landmark_hits(
        self, xy: NDArray[np.float64], lb: NDArray[np.float64] | None = None
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """(observer row, landmark index) of every detected landmark (``lb`` as for pairs)."""
        if self._lm_tree is None or self.landmarks is None:
            e = np.zeros(0, dtype=np.int64)
            return e, e
        R = self.params.landmark_range
        sdm = cKDTree(xy).sparse_distance_matrix(self._lm_tree, R, output_type="ndarray")
        if len(sdm) == 0:
            e = np.zeros(0, dtype=np.int64)
            return e, e
        obs, lm = sdm["i"].astype(np.int64), sdm["j"].astype(np.int64)
        edge = self._is_edge[lm]
        # point landmarks: one shortened sight line each
        p, q = xy[obs], self.landmarks.xy[lm]
        ok = ~edge
        if ok.any():
            lb = (self.walls.clearance_lb(xy) if lb is None else lb)[obs[ok]]
            ok[ok] = ~self._blocked_to(p[ok], q[ok], lb, self._lm_lb[lm[ok]])
        if edge.any():
            ok[edge] = self._edge_visible(p[edge], self.landmarks.ends[lm[edge]], R)
        return obs[ok], lm[ok]

    def _blocked_to(
        self,
        p: NDArray[np.float64],
        q: NDArray[np.float64],
        lb_p: NDArray[np.float64] | None = None,
        lb_q: NDArray[np.float64] | None = None,
    ) -> NDArray[np.bool_]:
        """Sight lines p→q shortened by 1 µm at q (q may sit on a wall: a corner)."""
        d = q - p
        n = np.hypot(d[:, 0], d[:, 1])
        q2 = q - d * (_SHORTEN / np.where(n > 0, n, 1.0))[:, None]
        return self.walls.blocked(p, q2, lb_p, lb_q)

    def _edge_visible(self, p: NDArray[np.float64], ends: NDArray[np.float64], R: float) -> NDArray[np.bool_]:
        a, b = ends[:, :2], ends[:, 2:]
        e = b - a
        front = e[:, 0] * (p[:, 1] - a[:, 1]) - e[:, 1] * (p[:, 0] - a[:, 0]) > 0
        in_range = (np.hypot(*(a - p).T) <= R) & (np.hypot(*(b - p).T) <= R)
        ok = front & in_range
        if ok.any():
            idx = np.flatnonzero(ok)
            clear = ~self._blocked_to(p[idx], a[idx]) & ~self._blocked_to(p[idx], b[idx])
            idx2 = idx[clear]
            ok[:] = False
            ok[idx2] = True
            if len(idx2):
                ok[idx2] = ~self._vertex_inside(p[idx2], a[idx2], b[idx2], R)
        return ok

    def _vertex_inside(self, p: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64], R: float) -> NDArray[np.bool_]:
        """Whether some wall vertex lies strictly inside triangle (p, a, b), per row."""
        near = self._vert_tree.query_ball_point(p, R)
        counts = np.array([len(v) for v in near], dtype=np.int64)
        if counts.sum() == 0:
            return np.zeros(len(p), dtype=bool)
        row = np.repeat(np.arange(len(p)), counts)
        v = self._verts[np.concatenate([np.asarray(x, dtype=np.int64) for x in near])]
        P, A, B = p[row], a[row], b[row]

        def cross(o: NDArray[np.float64], u: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
            return (u[:, 0] - o[:, 0]) * (w[:, 1] - o[:, 1]) - (u[:, 1] - o[:, 1]) * (w[:, 0] - o[:, 0])

        c1, c2, c3 = cross(P, A, v), cross(A, B, v), cross(B, P, v)
        tol = 1e-12
        inside = ((c1 > tol) & (c2 > tol) & (c3 > tol)) | ((c1 < -tol) & (c2 < -tol) & (c3 < -tol))
        out = np.zeros(len(p), dtype=bool)
        out[row[inside]] = True
        return out

    def _faults(
        self, rows: NDArray[np.int64], ids: NDArray[np.int64], pool: NDArray[np.int64], rng: np.random.Generator
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
        """Apply missed detections and ID confusion; ``pool`` is the sorted set of true IDs."""
        keep = np.ones(len(rows), dtype=bool)
        if self.params.p_miss > 0:
            keep = rng.random(len(rows)) >= self.params.p_miss
        if self.params.p_confuse > 0 and len(pool) > 1:
            wrong = np.flatnonzero(rng.random(len(rows)) < self.params.p_confuse)
            if len(wrong):
                ids = ids.copy()
                true_at = np.searchsorted(pool, ids[wrong])
                u = rng.integers(0, len(pool) - 1, size=len(wrong))
                ids[wrong] = pool[u + (u >= true_at)]  # uniform over the other IDs
        return rows, ids, keep

    # ------------------------------------------------------------------ main
    def detect(
        self,
        ids: NDArray[np.int64],
        xy: NDArray[np.float64],
        heading: NDArray[np.float64],
        visible: NDArray[np.bool_],
        contacts: Mapping[int, Sequence[float]] | tuple[NDArray[np.int64], NDArray[np.float64]] | ContactFn,
        rng: np.random.Generator,
        beacons: Mapping[int, tuple[float, float]] | None = None,
        observers: NDArray[np.bool_] | None = None,
        clearance: NDArray[np.float64] | None = None,
    ) -> Detections:
        """All detections of the tick as flat arrays (see :meth:`sense` for the parameters).

        ``clearance`` may give lower bounds (m) of each robot's distance to the walls, e.g.
        :meth:`Physics.clearance <world_server.physics.Physics.clearance>`, so the sight-line
        filter need not look them up again.

        ``contacts`` may also be a function that gets the pairs ``(rows_i, rows_j, offsets)`` of
        visible robots within r_v of each other (walls or not; found for the bearings anyway;
        offsets xy[j] − xy[i]) and returns ``(row, angle)`` contact arrays, e.g. :meth:`Physics.contact_arrays
        <world_server.physics.Physics.contact_arrays>` when r_v covers the touch reach.
        """
        p = self.params
        ids = np.asarray(ids, dtype=np.int64)
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        heading = np.asarray(heading, dtype=float)
        visible = np.asarray(visible, dtype=bool)
        observers = visible if observers is None else np.asarray(observers, dtype=bool)
        vis_rows = np.flatnonzero(visible)
        beacon_ids = np.array(list((beacons or {}).keys()), dtype=np.int64)
        beacon_xy = np.array(list((beacons or {}).values()), dtype=float).reshape(-1, 2)
        pts = np.vstack([xy[vis_rows], beacon_xy])
        nv = len(vis_rows)
        all_ids = np.concatenate([ids[vis_rows], beacon_ids])
        if clearance is None:
            pts_lb = None
        else:
            clearance = np.asarray(clearance, dtype=float)
            pts_lb = np.concatenate([clearance[vis_rows], self.walls.clearance_lb(beacon_xy)])
        i, j, d, ri, rj, rd = self._robot_pairs(pts, nv, pts_lb)
        if callable(contacts):  # the caller derives body contacts from the pairs within r_v
            contacts = contacts((vis_rows[ri], vis_rows[rj], rd))
        # directed detections: i sees j always; j sees i only when j is a robot
        jr = j < nv
        obs_pt = np.concatenate([i, j[jr]])
        tgt_pt = np.concatenate([j, i[jr]])
        obs_row = vis_rows[obs_pt]
        # d = pts[j] − pts[i]; the reverse offset is its exact negation
        world = np.concatenate([np.arctan2(d[:, 1], d[:, 0]), np.arctan2(-d[jr, 1], -d[jr, 0])])
        noise = rng.normal(0.0, p.sigma, len(world)) if p.sigma > 0 else 0.0
        bearing = wrap_angle(world - heading[obs_row] + noise)
        tgt_id = all_ids[tgt_pt]
        if observers is not visible:  # (every visible robot observes by default)
            sel = observers[obs_row]
            obs_row, tgt_id, bearing = obs_row[sel], tgt_id[sel], bearing[sel]
        if p.p_miss > 0 or p.p_confuse > 0:
            obs_row, tgt_id, keep = self._faults(obs_row, tgt_id, np.sort(all_ids), rng)
            obs_row, tgt_id, bearing = obs_row[keep], tgt_id[keep], bearing[keep]
        n_rows, n_ids, n_b = obs_row, tgt_id, bearing

        l_rows = l_ids = np.zeros(0, dtype=np.int64)
        l_b = np.zeros(0)
        obs_idx = np.flatnonzero(observers)
        if self._lm_tree is not None and self.landmarks is not None and len(obs_idx):
            o, lm = self._landmark_hits(xy[obs_idx], None if clearance is None else clearance[obs_idx])
            o = obs_idx[o]
            d = self.landmarks.xy[lm] - xy[o]
            noise = rng.normal(0.0, p.sigma, len(lm)) if p.sigma > 0 else 0.0
            lb = wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - heading[o] + noise)
            lid = self.landmarks.ids[lm]
            if p.p_miss > 0 or p.p_confuse > 0:
                o, lid, keep = self._faults(o, lid, self._lm_pool, rng)
                o, lid, lb = o[keep], lid[keep], lb[keep]
            l_rows, l_ids, l_b = o, lid, lb
        return Detections(ids, observers, n_rows, n_ids, n_b, l_rows, l_ids, l_b, self._touch(ids, heading, contacts),
                          heading if p.compass else None)

    def sense(
        self,
        ids: NDArray[np.int64],
        xy: NDArray[np.float64],
        heading: NDArray[np.float64],
        visible: NDArray[np.bool_],
        contacts: Mapping[int, Sequence[float]] | tuple[NDArray[np.int64], NDArray[np.float64]],
        rng: np.random.Generator,
        beacons: Mapping[int, tuple[float, float]] | None = None,
        observers: NDArray[np.bool_] | None = None,
    ) -> dict[int, Reading]:
        """Readings of every observing robot.

        Parameters
        ----------
        ids, xy, heading : arrays (N,), (N, 2), (N,)
            Robot IDs, true positions (m) and hidden headings (rad, world frame).
        visible : (N,) bool
            Which robots can be seen (deployed and not failed).
        contacts : mapping ID -> world-frame contact angles, or ``(row, angle)`` arrays
            Touches of each robot (rows index ``ids``), e.g. from :class:`Physics`.
        rng : numpy.random.Generator
            Noise and fault source.
        beacons : mapping ID -> (x, y), optional
            Fixed beacons seen like robots (the base, §3.3).
        observers : (N,) bool, optional
            Which robots sense (default: ``visible``).

        Returns
        -------
        dict
            Robot ID -> :class:`Reading`, for observers only; neighbour and landmark lists in
            detection order.
        """
        return self.detect(ids, xy, heading, visible, contacts, rng, beacons, observers).readings(self.params.n_touch)

    def _touch(
        self,
        ids: NDArray[np.int64],
        heading: NDArray[np.float64],
        contacts: Mapping[int, Sequence[float]] | tuple[NDArray[np.int64], NDArray[np.float64]],
    ) -> dict[int, tuple[bool, ...]]:
        """Touch sectors per robot row from world-frame contact angles."""
        if isinstance(contacts, tuple):
            rows, ang = (np.asarray(contacts[0], dtype=np.int64), np.asarray(contacts[1], dtype=float))
        else:
            row_of = {int(r): k for k, r in enumerate(ids.tolist())}
            rr, aa = [], []
            for rid, angles in contacts.items():
                k = row_of.get(int(rid))
                if k is not None:
                    rr += [k] * len(angles)
                    aa += list(angles)
            rows, ang = np.asarray(rr, dtype=np.int64), np.asarray(aa, dtype=float)
        if len(rows) == 0:
            return {}
        n = self.params.n_touch
        local = wrap_angle(ang - heading[rows])
        sector = np.clip(np.floor((local + math.pi) / (2 * math.pi / n)).astype(np.int64), 0, n - 1)
        flags = np.zeros((len(ids), n), dtype=bool)
        flags[rows, sector] = True
        touched = np.unique(rows)
        return dict(zip(touched.tolist(), map(tuple, flags[touched].tolist())))
