"""Redundant robots (dissertation §3.3.3): relative H2 plus a fence-preserving greedy pass.

§3.3.3 keeps the vertices of a relative 2-cycle of (R, F) through every fence vertex
(:func:`coordinator.topology.relative.sufficient_set`); all other robots are redundant. The
greedy search over Z2 combinations of generators can miss removals, so a second pass here
tries to drop the remaining non-fence robots one at a time, densest first, and accepts a
removal when the fence test of Algorithm 3 on the complex without that robot finds no side
uncovered that was covered before. By the completeness argument of §3.4.1 (when K is empty,
every 2-simplex's convex hull is covered and the fence encloses the rest), a removal that
opens no side keeps the coverage the complex certifies.

>>> import math
>>> pos = {0: (0, 0), 1: (0.9, 0), 2: (0.45, 0.78), 3: (0.45, 0.3)}
>>> adj = {i: {j for j in pos if j != i} for i in pos}
>>> b = {i: {j: math.atan2(pos[j][1] - pos[i][1], pos[j][0] - pos[i][0]) for j in adj[i]} for i in pos}
>>> sorted(greedy_redundant(adj, b, fence_vertices={0, 1, 2}))
[3]
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping, Set

from .fence import Fence, closed_by_small_hole, compute_exceptions, covered_sides

__all__ = ["greedy_redundant", "uncovered_sides", "filled_complex"]

Bearings = Mapping[int, Mapping[int, float]]
Adjacency = Mapping[int, Set[int]]


def uncovered_sides(
    adj: Adjacency,
    bearings: Bearings,
    edges: Iterable[frozenset[int]],
    max_hole: int = 5,
    no_hole: Set[int] = frozenset(),
) -> set[tuple[int, int, int]]:
    """Side keys (i < j, σ seen from i) of ``edges`` that are open: no 2-simplex on them
    (UnCov ≠ ∅) and no small convex hole closing them (see :func:`.fence.closed_by_small_hole`)."""
    edges = list(edges)
    ends = {v for e in edges for v in e}
    centres = {k for v in ends if v in adj for k in adj[v]} | (ends & set(adj))
    exc = compute_exceptions(adj, bearings, centres)
    out: set[tuple[int, int, int]] = set()
    for e in edges:
        if e in exc:
            continue
        i, j = sorted(e)
        if j not in adj.get(i, set()):
            continue
        for s in {1, -1} - covered_sides(i, j, adj, bearings):
            if max_hole >= 4 and closed_by_small_hole(i, j, s, adj, bearings, max_hole, no_hole) is not None:
                continue
            out.add((i, j, s))
    return out


def filled_complex(R: Any, fence: Fence) -> Any:
    """The Rips complex with every small convex hole of ``fence.closed`` filled by a fan.

    The fence test counts a side closed by a convex cycle of 4–5 robots as covered
    (:func:`.fence.closed_by_small_hole`), so that side is not in F; the hole is then a
    1-cycle of R that bounds nothing and is not in F, and H2(R, F) has no class running
    along the whole fence (§3.3.3 would keep every robot). Filling each such hole with the
    triangles {c_0, c_k, c_(k+1)} of a fan (virtual 2-simplices, the hole being covered)
    restores the fundamental class. R itself is not changed.

    Parameters
    ----------
    R : SimplicialComplex
        Rips complex (Algorithm 2).
    fence : Fence
        Output of :func:`.fence.fence_subcomplex`; ``fence.closed`` maps side keys to hole
        cycles.

    Returns
    -------
    SimplicialComplex
        R itself when there is no hole, else a filled copy.
    """
    holes = {frozenset(c): tuple(c) for c in fence.closed.values()}
    if not holes:
        return R
    K = R.copy()
    verts = set(K.vertices())
    for cyc in holes.values():
        if not set(cyc) <= verts:
            continue
        for k in range(1, len(cyc) - 1):
            K.add((cyc[0], cyc[k], cyc[k + 1]))
    return K


def greedy_redundant(
    adj: Adjacency,
    bearings: Bearings,
    fence_vertices: Set[int],
    protected: Set[int] = frozenset(),
    candidates: Iterable[int] | None = None,
    max_hole: int = 5,
    no_hole: Set[int] = frozenset(),
) -> set[int]:
    """Robots whose removal (one after the other) leaves no new uncovered side.

    Parameters
    ----------
    adj : Mapping[int, set[int]]
        1-skeleton of the Rips complex.
    bearings : Mapping[int, Mapping[int, float]]
        θ^a_b (rad, a's frame).
    fence_vertices : set[int]
        Vertices of F = K ∪ O, never removed.
    protected : set[int]
        Other robots not to remove (the source robot, robots on the move).
    candidates : Iterable[int], optional
        Robots to try (default: every other vertex), tried densest first.
    max_hole, no_hole
        Small-hole closure of the fence test, as in :func:`.fence.fence_subcomplex`.

    Returns
    -------
    set[int]
        The redundant robots. The 1-skeleton without them stays connected.
    """
    cur: dict[int, set[int]] = {v: set(n) for v, n in adj.items()}
    cand = [v for v in (candidates if candidates is not None else cur) if v in cur]
    cand = [v for v in cand if v not in fence_vertices and v not in protected]
    cand.sort(key=lambda v: (-len(cur[v]), v))
    removed: set[int] = set()
    for v in cand:
        nb = cur[v]
        if len(nb) < 3:
            continue
        local = {frozenset((a, b)) for a in nb for b in cur[a] if b != v}
        before = uncovered_sides(cur, bearings, local, max_hole, no_hole)
        trial = {u: (n - {v}) for u, n in cur.items() if u != v}
        after = uncovered_sides(trial, bearings, local, max_hole, no_hole)
        if not after <= before or not _connected(trial, nb):
            continue
        cur = trial
        removed.add(v)
    return removed


def _connected(adj: Mapping[int, Set[int]], seeds: Set[int]) -> bool:
    """Are the ``seeds`` still in one connected component of ``adj``?"""
    seeds = set(seeds)
    if not seeds:
        return True
    start = next(iter(seeds))
    seen = {start}
    stack = [start]
    while stack:
        u = stack.pop()
        for w in adj.get(u, ()):
            if w not in seen:
                seen.add(w)
                stack.append(w)
    return seeds <= seen
