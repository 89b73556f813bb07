"""Fence, frontier and obstacle subcomplexes: dissertation §3.3.1, Algorithm 3.

For each 1-simplex {i, j} of the Rips complex R (not in the exception set E), the UnCov
test looks at the signs of θ^i_{j,k_u} over the 2-simplices {i, j, k_u}: a side without
any 2-simplex is uncovered and {i, j} is a fence 1-simplex (Fig 3.6). Each uncovered side
gets a deployment location (Algorithm 4, :mod:`.deployment_angle`) and is classified:

i.   obstacle when both i and j touch an obstacle on that side (a touch sector is active and
     no robot is visible in its direction; Fig 3.5b);
ii.  obstacle at a convex corner when the closest neighbour on the open side is less than
     π/3 − 2β away from j (Fig 3.5c; both {i, j} and {i, k} go to O);
iii. frontier otherwise (Fig 3.6 left);
iv.  sides found blocked by a test drive (Fig 3.5d) are passed in as ``marked`` and go to O.

The exception case (§3.3.1, Fig 3.5a): from a common neighbour k of i and j, the bearings
θ^k_{i,j} = θ^k_{i,k_1} + θ^k_{k_1,k_2} + … + θ^k_{k_r,j}, all summands of the same sign,
through a chain of 2-simplices {k, i, k_1}, {k, k_1, k_2}, …, {k, k_r, j}; then {i, j}
lies inside 2-simplices it does not bound and is not a fence simplex. We also ask that
k_1 (seen from i) and k_r (seen from j) lie on the other side of ij than k, so the chain
actually passes beyond the segment.

One addition to the dissertation's test: a side closed by a small convex cycle of robots
(4 or 5 of them, :func:`closed_by_small_hole`) is covered although no 2-simplex fills it —
a hole of the Rips complex that is not a hole of the coverage. Without it every slightly
long lattice diagonal (a missing edge) turns two triangles into a frontier and costs a
robot; ``max_hole=0`` restores the plain test.

Bearings: ``bearings[a][b]`` = θ^a_b, rad, a's own frame; relative bearings use the
chapter-3 wrap to [-π, π) (:func:`~swarm_agents.controllers.angles.relative_bearing_pi`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Set

from swarm_agents.controllers.angles import relative_bearing_pi

from .deployment_angle import Deployment, deployment_angle

__all__ = [
    "HalfEdge",
    "Fence",
    "side_key",
    "covered_sides",
    "compute_exceptions",
    "touches_side",
    "closed_by_small_hole",
    "fence_subcomplex",
]

Bearings = Mapping[int, Mapping[int, float]]
Adjacency = Mapping[int, Set[int]]


def side_key(i: int, j: int, sigma: int) -> tuple[int, int, int]:
    """Canonical key of the side σ (seen from i) of {i, j}: (min, max, side seen from min)."""
    return (i, j, sigma) if i < j else (j, i, -sigma)


@dataclass(frozen=True)
class HalfEdge:
    """One uncovered side of a fence 1-simplex, seen from ``i`` (``sigma`` = ±1)."""

    i: int
    j: int
    sigma: int
    deployment: Deployment
    kind: str  # "frontier" or "obstacle"
    reason: str  # "frontier", "touch", "corner", "marked"

    @property
    def key(self) -> tuple[int, int, int]:
        return side_key(self.i, self.j, self.sigma)

    @property
    def edge(self) -> frozenset[int]:
        return frozenset((self.i, self.j))


@dataclass
class Fence:
    """Output of :func:`fence_subcomplex`: F = K ∪ O as 1-simplices, with their sides."""

    half_edges: list[HalfEdge] = field(default_factory=list)
    exceptions: set[frozenset[int]] = field(default_factory=set)
    closed: dict[tuple[int, int, int], tuple[int, ...]] = field(default_factory=dict)
    frontier_edges: set[frozenset[int]] = field(default_factory=set)
    obstacle_edges: set[frozenset[int]] = field(default_factory=set)

    @property
    def fence_edges(self) -> set[frozenset[int]]:
        return self.frontier_edges | self.obstacle_edges

    @property
    def frontier_vertices(self) -> set[int]:
        return {v for e in self.frontier_edges for v in e}

    @property
    def obstacle_vertices(self) -> set[int]:
        return {v for e in self.obstacle_edges for v in e}

    def frontier_sides(self) -> list[HalfEdge]:
        return [h for h in self.half_edges if h.kind == "frontier"]


def _side_of(i: int, j: int, k: int, bearings: Bearings) -> int:
    """Side of k relative to the directed segment i→j (+1 left/CCW, −1 right), 0 if unknown."""
    bi, bj = bearings.get(i, {}), bearings.get(j, {})
    r = 0.0
    if j in bi and k in bi:
        r += relative_bearing_pi(bi[j], bi[k])
    if i in bj and k in bj:
        r -= relative_bearing_pi(bj[i], bj[k])
    return 0 if r == 0.0 else (1 if r > 0 else -1)


def covered_sides(i: int, j: int, adj: Adjacency, bearings: Bearings) -> set[int]:
    """Signs {sign θ^i_{j,k_u}} over the 2-simplices {i, j, k_u} (line 5 of Algorithm 3).

    Both ends' bearings are used when available (θ^i_{j,k} and −θ^j_{i,k} have the same
    sign), which halves the effect of noise on nearly collinear triples.
    """
    out: set[int] = set()
    for k in adj.get(i, set()) & adj.get(j, set()):
        s = _side_of(i, j, k, bearings)
        if s:
            out.add(s)
    return out


def compute_exceptions(adj: Adjacency, bearings: Bearings, centres: Iterable[int] | None = None) -> set[frozenset[int]]:
    """ComputeException of Algorithm 3 (§3.3.1, Fig 3.5a): 1-simplices covered from a neighbour k.

    ``centres`` restricts the common neighbours k that are tried (default: every vertex).

    >>> compute_exceptions({}, {})
    set()
    """
    out: set[frozenset[int]] = set()
    for k in (adj if centres is None else centres):
        nk = adj.get(k, set())
        bk = bearings.get(k, {})
        nbrs = [n for n in nk if n in bk]
        for a in nbrs:
            for b in nbrs:
                if a >= b or b not in adj.get(a, set()):
                    continue
                e = frozenset((a, b))
                if e in out:
                    continue
                total = relative_bearing_pi(bk[a], bk[b])
                if total == 0.0:
                    continue
                if _fan_chain(k, a, b, total, nbrs, adj, bearings):
                    out.add(e)
    return out


def _fan_chain(k: int, i: int, j: int, total: float, nbrs: list[int], adj: Adjacency, bearings: Bearings) -> bool:
    """Is there a chain i, k_1, …, k_r, j (r ≥ 1) of 2-simplices around k inside the angle?

    The chain visits k's neighbours in angular order from i to j (all summands of the
    same sign); consecutive members must be 1-simplices, so {k, u, v} are 2-simplices. The
    first and last intermediates must lie beyond ij, on the side away from k.
    """
    bk = bearings[k]
    sgn = 1.0 if total > 0 else -1.0
    inside = []
    for n in nbrs:
        if n in (i, j):
            continue
        r = relative_bearing_pi(bk[i], bk[n])
        if r * sgn > 0 and abs(r) < abs(total):
            inside.append((abs(r), n))
    if not inside:
        return False
    inside.sort()
    side_k = _side_of(i, j, k, bearings)

    def beyond(x: int) -> bool:
        s = _side_of(i, j, x, bearings)
        return side_k == 0 or s != side_k

    reach: list[int] = [i]
    for _, v in inside:
        ok = any(v in adj.get(u, set()) and (u != i or beyond(v)) for u in reach)
        if ok:
            reach.append(v)
    return any(u != i and j in adj.get(u, set()) and beyond(u) for u in reach)


def closed_by_small_hole(
    i: int,
    j: int,
    sigma: int,
    adj: Adjacency,
    bearings: Bearings,
    max_len: int = 5,
    exclude: Set[int] = frozenset(),
) -> tuple[int, ...] | None:
    """A convex cycle of at most ``max_len`` robots through the side σ of {i, j}, or None.

    The cycle i → j → … → i runs on side σ, and at every vertex v the turn from the next
    vertex to the previous one has the sign σ (all interior angles < π, read from v's own
    bearings). Every side is a 1-simplex, so shorter than r_v, and a convex polygon of k ≤ 6
    such sides lies within r_v of its vertices: a point p inside at more than r_v from two
    consecutive vertices sees the side between them (< r_v) under less than π/3 (law of
    cosines), and the k ≤ 6 sides seen from p add up to 2π, so no such p exists (the regular
    hexagon is the limit; r_v / (2 sin(π/k)) ≤ 0.85 r_v for k ≤ 5 leaves a margin for
    noise). The hole is covered although no 2-simplex fills it. Robots in
    ``exclude`` (touching obstacles) may not be on the cycle, since an obstacle corner could
    poke into it.
    """
    if i in exclude or j in exclude:
        return None

    def turn_ok(v: int, nxt: int, prev: int) -> bool:
        bv = bearings.get(v, {})
        if nxt not in bv or prev not in bv:
            return False
        r = relative_bearing_pi(bv[nxt], bv[prev])
        return r != 0.0 and (r > 0) == (sigma > 0)

    def extend(path: list[int]) -> tuple[int, ...] | None:
        last = path[-1]
        for nxt in sorted(adj.get(last, set())):
            if nxt in path[1:] or nxt in exclude:
                continue
            if nxt == i:
                if len(path) >= 4 and turn_ok(last, i, path[-2]) and turn_ok(i, path[1], last):
                    return tuple(path)
                continue
            if len(path) >= max_len or not turn_ok(last, nxt, path[-2]):
                continue
            found = extend(path + [nxt])
            if found is not None:
                return found
        return None

    return extend([i, j])


def touches_side(i: int, j: int, sigma: int, bearings: Bearings, touch_dirs: Mapping[int, Iterable[float]]) -> bool:
    """Does robot i feel an obstacle on side σ of the segment i→j (§3.3.1 case i)?"""
    bi = bearings.get(i, {})
    if j not in bi:
        return False
    for d in touch_dirs.get(i, ()):
        r = relative_bearing_pi(bi[j], d)
        if r * sigma > 0 and math.pi / 12 < abs(r) < math.pi - math.pi / 12:
            return True
    return False


def fence_subcomplex(
    adj: Adjacency,
    bearings: Bearings,
    touch_dirs: Mapping[int, Iterable[float]] | None = None,
    beta: float = 0.0,
    marked: Set[tuple[int, int, int]] = frozenset(),
    touch_rule: str = "both",
    corner_rule: str = "text",
    max_hole: int = 5,
    no_hole: Set[int] = frozenset(),
) -> Fence:
    """FenceSubcomplex of Algorithm 3: the frontier K and obstacle O 1-simplices.

    Parameters
    ----------
    adj : Mapping[int, set[int]]
        1-skeleton of the Rips complex R (Algorithm 2), mutual neighbours.
    bearings : Mapping[int, Mapping[int, float]]
        θ^a_b (rad, a's own frame) for every robot a and each robot b it sees.
    touch_dirs : Mapping[int, Iterable[float]], optional
        Obstacle contact directions (rad, own frame) per robot (touch sectors with no robot
        visible in them, see :func:`swarm_agents.controllers.obstacle_slide.obstacle_directions`).
    beta : float
        Bearing error β (rad) of the convex-corner rule.
    marked : set[tuple[int, int, int]]
        Sides (``side_key``) a test drive found blocked (case iv).
    touch_rule : {"both", "either"}
        Case i needs both ends touching on that side ("both", as in the text) or one.
    corner_rule : {"text", "algorithm"}
        Threshold of case ii, see :func:`~.deployment_angle.deployment_angle`.
    max_hole : int
        Sides closed by a convex cycle of at most this many robots are covered
        (:func:`closed_by_small_hole`); below 4 switches this off (the dissertation's test).
    no_hole : set[int]
        Robots that may not be on such a cycle (besides the ones touching an obstacle).

    Returns
    -------
    Fence

    References
    ----------
    Dissertation §3.3.1, Algorithm 3, cases i–iv, Figs 3.5–3.6.
    """
    touch_dirs = touch_dirs or {}
    touching = {v for v, d in touch_dirs.items() if list(d)} | set(no_hole)
    fence = Fence(exceptions=compute_exceptions(adj, bearings))
    corners: set[frozenset[int]] = set()
    for i in sorted(adj):
        for j in sorted(adj[i]):
            if j <= i or frozenset((i, j)) in fence.exceptions:
                continue
            uncov = {1, -1} - covered_sides(i, j, adj, bearings)
            for sigma in sorted(uncov, reverse=True):
                if max_hole >= 4:
                    hole = closed_by_small_hole(i, j, sigma, adj, bearings, max_hole, touching)
                    if hole is not None:
                        fence.closed[side_key(i, j, sigma)] = hole
                        continue
                dep = deployment_angle(i, j, sigma, adj, bearings, beta=beta, corner_rule=corner_rule)
                ti = touches_side(i, j, sigma, bearings, touch_dirs)
                tj = touches_side(j, i, -sigma, bearings, touch_dirs)
                touched = (ti and tj) if touch_rule == "both" else (ti or tj)
                if side_key(i, j, sigma) in marked:
                    kind, reason = "obstacle", "marked"
                elif touched:
                    kind, reason = "obstacle", "touch"
                elif dep.corner is not None:
                    kind, reason = "obstacle", "corner"
                    corners.add(dep.corner)
                else:
                    kind, reason = "frontier", "frontier"
                h = HalfEdge(i, j, sigma, dep, kind, reason)
                fence.half_edges.append(h)
                (fence.frontier_edges if kind == "frontier" else fence.obstacle_edges).add(h.edge)
    fence.obstacle_edges |= {c for c in corners if all(v in adj for v in c)}
    return fence
