"""Rigid-body physics of a swarm of holonomic disc robots (pymunk 7).

Each robot is a disc of radius ``robot_radius`` driven to the commanded velocity every
substep (kinematic-ish control of a holonomic robot, dissertation §5.1.1: "the robots are
holonomic"). The velocity is not written directly: Chipmunk integrates positions *before* it
solves contacts, so a written velocity would carry a robot into a wall. Instead each substep
applies the force f = m v_cmd / h in a space with damping 0 (Chipmunk scales the previous
velocity by damping^h = 0), so the velocity integration sets v = v_cmd *before* the contact
solver corrects it. Commands are in the robot's own frame (x forward)
and rotated by its hidden heading; their norm is clipped to ``max_speed``. A new command
takes effect one substep (dt / substeps) after it is given.

- **Fixed step.** :meth:`Physics.step` advances ``dt`` in ``substeps`` equal pymunk steps
  (default: enough that a robot moves at most half its radius per substep, so a robot at
  full speed cannot tunnel through a wall). Contacts are found after the substep that makes
  them, so a robot hitting a wall overlaps it by at most one substep of motion before it is
  pushed back. As a last guard, a robot whose motion in a tick crosses a wall is put back
  where it was.
- **Brakes.** A robot with no motion command (exactly zero) weighs ``rest_mass`` times a
  driving one: a real robot at rest holds its wheels, so one driving past slides round it
  instead of shoving it along (mapping-quick seed 4: a resting map robot was carried 0.26 m
  by one passing robot and the map split). ``rest_mass = 1`` (the default) is no brake.
- **Depot.** :meth:`park` removes the body from the space (not sensed, not colliding);
  :meth:`place` puts it back at a position (DESIGN §6).
- **Failure.** :meth:`fail` turns the body kinematic with zero velocity: it stays an obstacle
  that others feel by touch, but it no longer moves (and the sensor ignores it, §3.4.1).
- **Contacts** are geometric: a robot touches a wall or another live body when the gap is at
  most ``touch_tolerance`` (default 10 % of the radius); angles are world-frame.

Bodies are read and written with ``pymunk.batch`` (one C call for all bodies), which keeps a
tick for 1000 robots near a millisecond. Same inputs give the same trajectory.

>>> from swarm_maps.catalogue import CATALOGUE
>>> ph = Physics(CATALOGUE["quick-room"][0](), dt=0.1)
>>> ph.add_robot(0, (1.0, 1.0), heading=np.pi / 2)
>>> ph.set_velocity_local(0, 0.2, 0.0)        # forward = world +y for this heading
>>> for _ in range(10):
...     ph.step()
>>> ids, xy, heading, deployed, failed = ph.state()
>>> xy.round(2).tolist()        # 1 s at 0.2 m/s, less one substep of actuation lag
[[1.0, 1.19]]
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch as pb
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from swarm_maps.model import WorldMap
from world_server.geometry import WallIndex

__all__ = ["Physics"]

logger = logging.getLogger(__name__)

_FIELDS_GET = pb.BodyFields.BODY_ID | pb.BodyFields.POSITION
_FIELDS_SET = pb.BodyFields.FORCE


@dataclass
class _Robot:
    rid: int
    body: pymunk.Body
    heading: float
    in_space: bool = False
    failed: bool = False


class Physics:
    """pymunk world of disc robots inside a :class:`~swarm_maps.model.WorldMap`.

    Parameters
    ----------
    world_map : WorldMap
        Walls (outer wall and obstacle edges become static segments).
    robot_radius : float
        Disc radius in metres (default 0.05).
    max_speed : float
        Speed limit in m/s (default 0.3); commands are clipped to it.
    dt : float
        Tick length in seconds (default 0.1).
    substeps : int, optional
        pymunk steps per tick (default: so that one substep moves at most r/2 at max speed).
    touch_tolerance : float, optional
        Gap in metres at which a contact is felt (default 0.1 · robot_radius).
    rest_mass : float
        Mass of a robot at rest over that of a driving one (1 or more; default 1, no brakes).
    """

    def __init__(
        self,
        world_map: WorldMap,
        robot_radius: float = 0.05,
        max_speed: float = 0.3,
        dt: float = 0.1,
        substeps: int | None = None,
        touch_tolerance: float | None = None,
        rest_mass: float = 1.0,
    ) -> None:
        if not (robot_radius > 0 and max_speed >= 0 and dt > 0):
            raise ValueError(
                f"physics: need robot_radius > 0, max_speed >= 0, dt > 0 (got {robot_radius}, {max_speed}, {dt})"
            )
        self.world_map = world_map
        if not (math.isfinite(rest_mass) and rest_mass >= 1.0):
            raise ValueError(f"physics: need rest_mass >= 1 (got {rest_mass})")
        self.rest_mass = float(rest_mass)
        self.radius = float(robot_radius)
        self.max_speed = float(max_speed)
        self.dt = float(dt)
        self.substeps = substeps or max(1, math.ceil(self.max_speed * self.dt / (0.5 * self.radius)))
        self.touch_tolerance = 0.1 * self.radius if touch_tolerance is None else float(touch_tolerance)
        self.walls = WallIndex(world_map.segments(), cell=max(0.25, 10 * self.radius))
        space = pymunk.Space()
        space.iterations = 10
        space.collision_slop = 0.02 * self.radius  # allowed overlap; the default 0.1 m is huge
        space.damping = 0.0  # v = v_cmd after each velocity integration (see _write_forces)
        # a spatial hash of cells ~ 10 radii: about half the cost of the default bounding-box
        # tree, whose leaves are re-inserted whenever a velocity changes (every tick here)
        space.use_spatial_hash(10 * self.radius, 10_000)
        for x1, y1, x2, y2 in world_map.segments():
            seg = pymunk.Segment(space.static_body, (float(x1), float(y1)), (float(x2), float(y2)), 0.0)
            seg.friction = 0.0
            seg.elasticity = 0.0
            space.add(seg)
        self.space = space
        self._robots: list[_Robot] = []
        self._index: dict[int, int] = {}
        self._cmd = np.zeros((0, 2))
        self._xy = np.zeros((0, 2))
        self._in_space = np.zeros(0, dtype=bool)
        self._failed = np.zeros(0, dtype=bool)
        self._heading = np.zeros(0)
        self._mass = np.zeros(0)
        self._cos = self._sin = np.zeros(0)
        self._ids = np.zeros(0, dtype=np.int64)
        self._buf = pb.Buffer()
        self._vbuf = pb.Buffer()
        self._order_ids: NDArray[np.uint64] | None = None
        self._order_rows: NDArray[np.int64] = np.zeros(0, dtype=np.int64)
        self._order_ok = self._order_dst = np.zeros(0, dtype=np.int64)
        self._stale = True  # bodies changed since the last read (placed, parked, failed, added)
        self._lb_xy: NDArray[np.float64] | None = None  # walls.clearance_lb(self._xy) while valid

    def __getstate__(self) -> dict[str, object]:
        """Picklable state (a checkpoint of a run for diagnostics): the batch buffers are C
        memory and are made anew; the body order is read again after loading."""
        state = dict(self.__dict__)
        del state["_buf"], state["_vbuf"]
        state["_order_ids"], state["_stale"] = None, True
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._buf, self._vbuf = pb.Buffer(), pb.Buffer()

    # ------------------------------------------------------------------ robots
    def add_robot(self, rid: int, xy: tuple[float, float], heading: float, deployed: bool = True) -> None:
        """Add robot ``rid`` at ``xy`` (metres) with hidden ``heading`` (radians, world frame)."""
        rid = int(rid)
        if rid in self._index:
            raise ValueError(f"physics: robot {rid} already added")
        body = pymunk.Body(1.0, float("inf"))
        body.position = (float(xy[0]), float(xy[1]))
        shape = pymunk.Circle(body, self.radius)
        shape.friction = 0.0
        shape.elasticity = 0.0
        self._index[rid] = len(self._robots)
        self._robots.append(_Robot(rid, body, float(heading)))
        self._cmd = np.vstack([self._cmd, np.zeros((1, 2))])
        self._xy = np.vstack([self._xy, np.asarray(xy, dtype=float).reshape(1, 2)])
        self._lb_xy = None
        self._in_space = np.append(self._in_space, False)
        self._failed = np.append(self._failed, False)
        self._heading = np.append(self._heading, float(heading))
        self._mass = np.append(self._mass, 1.0)
        if deployed:
            self._enter(self._robots[-1])

    def _robot(self, rid: int) -> _Robot:
        try:
            return self._robots[self._index[int(rid)]]
        except KeyError:
            raise KeyError(f"physics: unknown robot {rid}") from None

    def _enter(self, r: _Robot) -> None:
        if not r.in_space:
            self.space.add(r.body, *r.body.shapes)
            r.in_space = True
            self._in_space[self._index[r.rid]] = True
            self._order_ids = None
            self._stale = True

    def park(self, rid: int) -> None:
        """Take robot ``rid`` out of the space (depot): no collisions, not sensed."""
        r = self._robot(rid)
        if r.in_space:
            self.space.remove(r.body, *r.body.shapes)
            r.in_space = False
            self._in_space[self._index[r.rid]] = False
            self._order_ids = None
            self._stale = True
        self._cmd[self._index[r.rid]] = 0.0

    def place(self, rid: int, xy: tuple[float, float]) -> None:
        """Put robot ``rid`` at ``xy`` in the space (leaving the depot, or teleporting)."""
        r = self._robot(rid)
        r.body.position = (float(xy[0]), float(xy[1]))
        r.body.velocity = (0.0, 0.0)
        self._xy[self._index[r.rid]] = xy
        self._stale = True
        self._lb_xy = None
        if r.in_space:
            self.space.reindex_shapes_for_body(r.body)
        else:
            self._enter(r)

    def fail(self, rid: int) -> None:
        """Make robot ``rid`` inert: it stops for good and stays an obstacle."""
        r = self._robot(rid)
        r.failed = True
        self._failed[self._index[r.rid]] = True
        r.body.velocity = (0.0, 0.0)
        r.body.body_type = pymunk.Body.KINEMATIC
        self._cmd[self._index[r.rid]] = 0.0
        self._order_ids = None
        self._stale = True

    def set_velocity_local(self, rid: int, vx: float, vy: float) -> None:
        """Command robot ``rid`` with velocity (vx, vy) m/s in its own frame (x forward).

        The command holds until changed; its norm is clipped to ``max_speed``, a non-finite
        command counts as zero, and failed robots ignore commands.
        """
        i = self._index[int(rid)]
        if self._failed[i]:
            return
        vx, vy = float(vx), float(vy)
        if not (math.isfinite(vx) and math.isfinite(vy)):
            vx = vy = 0.0
        speed = math.hypot(vx, vy)
        if speed > self.max_speed:
            k = self.max_speed / speed
            vx, vy = vx * k, vy * k
        h = self._robots[i].heading
        c, s = math.cos(h), math.sin(h)
        self._cmd[i, 0] = c * vx - s * vy
        self._cmd[i, 1] = s * vx + c * vy

    def set_velocities_local(self, rids: NDArray[np.int64] | list[int] | None, vel: NDArray[np.float64]) -> None:
        """Vectorised :meth:`set_velocity_local` for robots ``rids`` and (N, 2) local velocities.

        ``rids=None`` means every robot, in the order they were added.
        """
        v = np.array(vel, dtype=float).reshape(-1, 2)
        # a superset of the commands over the limit (and of the non-finite ones), then exact tests
        with np.errstate(over="ignore", invalid="ignore"):  # huge or non-finite commands: handled below
            near = np.flatnonzero(~(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] <= (self.max_speed * (1 - 1e-9)) ** 2))
        if len(near):
            bad = ~np.isfinite(v[near]).all(axis=1)
            v[near[bad]] = 0.0
            near = near[~bad]
            speed = np.hypot(v[near, 0], v[near, 1])
            fast = speed > self.max_speed
            v[near[fast]] *= (self.max_speed / speed[fast])[:, None]
        if len(self._cos) != len(self._heading):  # headings are fixed once a robot is added
            self._cos, self._sin = np.cos(self._heading), np.sin(self._heading)
        if rids is None:
            c, s, failed, cmd = self._cos, self._sin, self._failed, self._cmd
            world = np.empty_like(v)
            np.subtract(c * v[:, 0], s * v[:, 1], out=world[:, 0])
            np.add(s * v[:, 0], c * v[:, 1], out=world[:, 1])
            if failed.any():
                cmd[~failed] = world[~failed]
            else:
                cmd[:] = world
            return
        rows = np.array([self._index[int(r)] for r in rids], dtype=np.int64)
        c, s = self._cos[rows], self._sin[rows]
        world = np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], axis=1)
        ok = ~self._failed[rows]
        self._cmd[rows[ok]] = world[ok]

    # ------------------------------------------------------------------ stepping
    def _read(self) -> None:
        """Positions of every body in the space into ``self._xy`` (one batch call)."""
        self._buf.clear()
        pb.get_space_bodies(self.space, _FIELDS_GET, self._buf)
        ids = np.frombuffer(self._buf.int_buf(), dtype=np.uintp)
        pos = np.frombuffer(self._buf.float_buf(), dtype=np.float64).reshape(-1, 2)
        if self._order_ids is None or not np.array_equal(ids, self._order_ids):
            lookup = {r.body.id: k for k, r in enumerate(self._robots) if r.in_space}
            self._order_rows = np.array([lookup.get(int(b), -1) for b in ids.tolist()], dtype=np.int64)
            self._order_ids = ids.copy()
            self._order_ok = np.flatnonzero(self._order_rows >= 0)
            self._order_dst = self._order_rows[self._order_ok]
        self._xy[self._order_dst] = pos[self._order_ok]
        self._stale = False

    def _brake(self) -> None:
        """Masses for this tick: ``rest_mass`` for robots with a zero command, 1 for the rest
        (forces are m v_cmd / h, zero for a robot at rest whatever its mass)."""
        want = np.where((self._cmd == 0.0).all(axis=1), self.rest_mass, 1.0)
        for k in np.flatnonzero(want != self._mass):
            body = self._robots[k].body
            if body.body_type == pymunk.Body.DYNAMIC:
                body.mass = float(want[k])
            self._mass[k] = want[k]

    def _write_forces(self, h: float) -> None:
        """Forces m v_cmd / h in native body order (mass 1; ignored by kinematic bodies).

        With ``space.damping = 0`` the velocity integration of every substep sets v = v_cmd
        before the contact solver runs (Chipmunk clears forces after each step, so the same
        buffer is written again each substep).
        """
        force = np.zeros((len(self._order_rows), 2))
        force[self._order_ok] = self._cmd[self._order_dst] / h
        self._force_arr = force.ravel()
        self._vbuf.set_float_buf(self._force_arr)

    def step(self) -> None:
        """Advance one tick of ``dt`` seconds with the current commands."""
        if self._stale:
            self._read()
            self._lb_xy = None
        before = self._xy.copy()
        lb_before = self.walls.clearance_lb(before) if self._lb_xy is None else self._lb_xy
        h = self.dt / self.substeps
        if self.rest_mass != 1.0:
            self._brake()
        self._write_forces(h)
        for _ in range(self.substeps):
            pb.set_space_bodies(self.space, _FIELDS_SET, self._vbuf)
            self.space.step(h)
        self._read()
        lb_after = self._lb_xy = self.walls.clearance_lb(self._xy)  # also for the contacts and the next tick
        # only a robot that moved farther than its clearance can have crossed a wall, and only
        # if the wall-free discs around both ends (radius: the clearance bounds) miss part of
        # its path (the filter WallIndex.blocked applies anyway; here it spares the call)
        dx, dy = self._xy[:, 0] - before[:, 0], self._xy[:, 1] - before[:, 1]
        step_len = np.sqrt(dx * dx + dy * dy)
        risky = np.flatnonzero(self._in_space & (step_len > lb_before) & (lb_before + lb_after <= step_len))
        if len(risky):
            crossed = self.walls.blocked(before[risky], self._xy[risky], lb_before[risky], lb_after[risky])
            for k in risky[crossed]:
                r = self._robots[k]
                logger.warning("physics: robot %d crossed a wall; put back at (%.3f, %.3f)", r.rid, *before[k])
                self.place(r.rid, (float(before[k, 0]), float(before[k, 1])))

    # ------------------------------------------------------------------ queries
    def state(
        self,
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]:
        """Ground truth: ``ids (N,), xy (N, 2), heading (N,), deployed (N,), failed (N,)``.

        Robots are in the order they were added; a parked robot's ``xy`` is where it was last.
        """
        if len(self._ids) != len(self._robots):
            self._ids = np.array([r.rid for r in self._robots], dtype=np.int64)
        return self._ids.copy(), self._xy.copy(), self._heading.copy(), self._in_space.copy(), self._failed.copy()

    def clearance(self) -> NDArray[np.float64]:
        """Lower bounds (m) of each robot's distance to the walls (add order; cached per tick)."""
        if self._lb_xy is None:
            self._lb_xy = self.walls.clearance_lb(self._xy)
        return self._lb_xy

    def contact_arrays(
        self, pairs: tuple[NDArray[np.int64], ...] | None = None
    ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Contacts as arrays ``(row, angle)``: robot row (add order) and world-frame angle.

        One entry per touched wall piece or body, for live (deployed, not failed) robots only;
        failed and live bodies both count as things to touch. ``pairs`` = ``(i, j)`` or
        ``(i, j, xy[j] − xy[i])`` (rows, i < j) may give candidate body pairs that include every
        pair of bodies within 2·radius + tolerance (the sensing k-d tree finds them); it is used
        only while no failed body is in the space.
        """
        bodies = np.flatnonzero(self._in_space)
        if len(bodies) == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        xy = self._xy[bodies]
        qi, _, wall_ang = self.walls.near(xy, self.radius + self.touch_tolerance, self.clearance()[bodies])
        rows = [bodies[qi]]
        angles = [wall_ang]
        reach = 2 * self.radius + self.touch_tolerance
        if pairs is not None and not self._failed[bodies].any():
            i, j = pairs[0], pairs[1]
            d = pairs[2] if len(pairs) > 2 else self._xy[j] - self._xy[i]
            near = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] <= reach * reach
            i, j, d = i[near], j[near], d[near]
        else:
            found = cKDTree(xy).query_pairs(reach, output_type="ndarray")
            i, j = bodies[found[:, 0]], bodies[found[:, 1]]
            d = self._xy[j] - self._xy[i]
        if len(i):
            a = np.arctan2(d[:, 1], d[:, 0])
            rows += [i, j]
            angles += [a, np.where(a <= 0, a + math.pi, a - math.pi)]
        row = np.concatenate(rows)
        ang = np.concatenate(angles)
        keep = ~self._failed[row]
        return row[keep], ang[keep]

    def contacts(self) -> dict[int, list[float]]:
        """World-frame angles (radians) of every wall or body each live deployed robot touches."""
        live = np.flatnonzero(self._in_space & ~self._failed)
        out: dict[int, list[float]] = {self._robots[k].rid: [] for k in live.tolist()}
        row, ang = self.contact_arrays()
        for k, a in zip(row.tolist(), ang.tolist()):
            out[self._robots[k].rid].append(a)
        return out
