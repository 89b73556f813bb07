"""Shape from bearings and the shape-based redundancy test (coordinator.coverage.shape).

Independent checks: the true positions the bearings were made from (Procrustes fit), the
flexible 4-cycle (a rectangle has the same edge directions as a square), and a brute-force
coverage check on the true positions at the true scale.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordinator.coverage.shape import bearing_shape, frame_offsets, geometric_redundant


def rips(pos: dict[int, tuple[float, float]], r: float = 1.0) -> dict[int, set[int]]:
    return {a: {b for b in pos if b != a and math.dist(pos[a], pos[b]) <= r} for a in pos}


def measured(pos, adj, rot, rng=None, sigma=0.0):
    out = {}
    for a in adj:
        out[a] = {}
        for b in adj[a]:
            th = math.atan2(pos[b][1] - pos[a][1], pos[b][0] - pos[a][0]) - rot[a]
            if rng is not None:
                th += rng.normal(0.0, sigma)
            out[a][b] = (th + math.pi) % (2 * math.pi) - math.pi
    return out


def lattice(nx_: int, ny: int, spacing: float, rng: np.random.Generator, jitter: float = 0.0):
    pos = {}
    for j in range(ny):
        for i in range(nx_):
            x = spacing * (i + 0.5 * (j % 2)) + rng.normal(0, jitter)
            y = spacing * j * math.sqrt(3) / 2 + rng.normal(0, jitter)
            pos[j * nx_ + i] = (x, y)
    return pos


def procrustes_error(shape_xy, pos) -> float:
    ids = sorted(pos)
    p = np.array([shape_xy[i] for i in ids])
    t = np.array([pos[i] for i in ids])
    p, t = p - p.mean(0), t - t.mean(0)
    u, s, vt = np.linalg.svd(p.T @ t)
    d = np.sign(np.linalg.det(u @ vt))
    r = u @ np.diag([1, d]) @ vt
    scale = (s * [1, d]).sum() / (p**2).sum()
    return float(np.abs(p @ r * scale - t).max())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_frames_and_shape_recovered_from_noise_free_bearings(seed: int) -> None:
    rng = np.random.default_rng(seed)
    pos = lattice(6, 5, 0.8, rng, jitter=0.05)
    adj = rips(pos)
    rot = {v: float(rng.uniform(-math.pi, math.pi)) for v in pos}
    b = measured(pos, adj, rot)
    phi = frame_offsets(adj, b)
    for v in pos:  # relative to robot 0, up to 2π
        want = rot[v] - rot[0]
        assert math.isclose(math.remainder(phi[v] - want, 2 * math.pi), 0.0, abs_tol=1e-9)
    sh = bearing_shape(adj, b)
    assert sh.rigid
    assert procrustes_error(sh.xy, pos) < 1e-9
    longest = max(math.dist(sh.xy[a], sh.xy[c]) for a in adj for c in adj[a])
    assert longest == pytest.approx(1.0)


@pytest.mark.parametrize("sigma, max_err, max_rel", [(math.pi / 72, 0.25, 0.3), (math.pi / 720, 0.03, 0.03)])
def test_shape_with_bearing_noise_is_close(sigma: float, max_err: float, max_rel: float) -> None:
    # σ = π/72 is one raw reading of the study's noise; the coordinator works on the agents'
    # filtered bearings (the final coverage-open lattice came out within 31 mm over 9.5 m)
    rng = np.random.default_rng(5)
    pos = lattice(7, 6, 0.85, rng, jitter=0.04)
    adj = rips(pos)
    rot = {v: float(rng.uniform(-math.pi, math.pi)) for v in pos}
    sh = bearing_shape(adj, measured(pos, adj, rot, rng, sigma))
    assert sh.rigid
    assert procrustes_error(sh.xy, pos) < max_err
    scale = np.mean([math.dist(pos[a], pos[c]) / math.dist(sh.xy[a], sh.xy[c]) for a in adj for c in adj[a]])
    rel = [abs(math.dist(sh.xy[a], sh.xy[c]) * scale / math.dist(pos[a], pos[c]) - 1) for a in adj for c in adj[a]]
    assert max(rel) < max_rel


def test_dangling_robot_is_not_rigid() -> None:
    rng = np.random.default_rng(0)
    pos = lattice(4, 4, 0.8, rng, jitter=0.03)
    pos[-1] = (pos[0][0] - 0.9, pos[0][1])  # one link only: it may slide along its bearing
    adj = rips(pos)
    assert adj[-1] == {0}
    assert not bearing_shape(adj, measured(pos, adj, {v: 0.0 for v in pos})).rigid


def test_four_cycle_is_not_rigid() -> None:
    # a square and a rectangle have the same edge directions: bearings do not fix the shape
    pos = {0: (0.0, 0.0), 1: (0.9, 0.0), 2: (0.9, 0.9), 3: (0.0, 0.9)}
    adj = {0: {1, 3}, 1: {0, 2}, 2: {1, 3}, 3: {2, 0}}
    sh = bearing_shape(adj, measured(pos, adj, {v: 0.0 for v in pos}))
    assert not sh.rigid
    assert geometric_redundant(adj, measured(pos, adj, {v: 0.0 for v in pos}), fence_vertices=set()) is None


def _rim(pos, adj) -> set[int]:
    """Robots with an angular gap ≥ π between neighbours (the lattice's outer ring)."""
    out = set()
    for v in pos:
        ang = sorted(math.atan2(pos[u][1] - pos[v][1], pos[u][0] - pos[v][0]) for u in adj[v])
        gaps = [b - a for a, b in zip(ang, ang[1:])] + [ang[0] + 2 * math.pi - ang[-1]]
        if len(ang) < 3 or max(gaps) >= math.pi - 1e-9:
            out.add(v)
    return out


def _brute_force_uncovered(pos, adj, removed, fence, r: float, step: float = 0.02) -> int:
    """Points of the interior robots' star polygons farther than r from every kept robot."""
    import shapely
    from shapely.ops import unary_union

    stars = []
    for v in pos:
        if v in fence:
            continue
        nb = sorted(adj[v], key=lambda u: math.atan2(pos[u][1] - pos[v][1], pos[u][0] - pos[v][0]))
        stars.append(shapely.Polygon([pos[u] for u in nb]).buffer(0))
    region = unary_union(stars)
    x0, y0, x1, y1 = region.bounds
    gx, gy = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]
    kept = np.array([pos[v] for v in pos if v not in removed])
    d = np.hypot(pts[:, None, 0] - kept[None, :, 0], pts[:, None, 1] - kept[None, :, 1]).min(axis=1)
    return int((d > r).sum())


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_geometric_redundant_keeps_the_region_covered_in_truth(seed: int) -> None:
    rng = np.random.default_rng(seed)
    pos = lattice(8, 7, 0.7, rng, jitter=0.03)
    # one robot below the rim, 0.98 from robots 0 and 1, fixes the scale: links ≤ r_v = 1
    (ax, ay), (bx, by) = pos[0], pos[1]
    half = math.dist(pos[0], pos[1]) / 2
    depth = math.sqrt(0.98**2 - half**2)
    nx_, ny_ = (by - ay) / (2 * half), -(bx - ax) / (2 * half)  # unit normal, pointing down
    pos[-1] = ((ax + bx) / 2 + depth * nx_, (ay + by) / 2 + depth * ny_)
    adj = rips(pos)
    assert adj[-1] == {0, 1}
    fence = _rim(pos, adj)
    rot = {v: float(rng.uniform(-math.pi, math.pi)) for v in pos}
    red = geometric_redundant(adj, measured(pos, adj, rot, rng, math.pi / 72), fence, margin=0.08)
    assert red is not None and len(red) >= 8  # a lattice at 0.7 r_v has room to thin
    assert not red & fence
    assert _brute_force_uncovered(pos, adj, red, fence, r=1.0) == 0
    kept = {v: adj[v] - red for v in adj if v not in red}
    seen, stack = {min(kept)}, [min(kept)]
    while stack:
        for w in kept[stack.pop()]:
            if w not in seen:
                seen.add(w)
                stack.append(w)
    assert seen == set(kept)


def test_nothing_goes_from_a_lattice_at_full_spacing() -> None:
    # spacing r_v: removing any robot leaves a hexagon whose centre is r_v from its ring
    rng = np.random.default_rng(0)
    pos = lattice(7, 6, 1.0, rng)
    adj = rips(pos, r=1.0 + 1e-9)
    fence = _rim(pos, adj)
    red = geometric_redundant(adj, measured(pos, adj, {v: 0.3 for v in pos}), fence, margin=0.08)
    assert red == set()
