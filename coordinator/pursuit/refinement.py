"""Refinement of an abstract plan into a pursuer strategy (dissertation §6.3.2).

For each abstract transition (s, L) →ρ (s′, L′) of the plan, a breadth-first search inside s
("forward search inside each abstraction state", the first method of §6.3.2) goes from the
current configuration to a boundary configuration b that has a stored move b → b′ with
γ(b′) = s′ and exactly this ρ; then the move is taken. Inside s only bijective moves are
used (the stored non-bijective moves of s with itself are excluded), so the contamination is
carried along unchanged in labels. Where s has non-trivial monodromy the labels on arrival
depend on the path: the nearest boundary is tried first, then detours through moves known to
permute the labels (``Abstraction.witnesses``), and as a last resort an exact search over
(configuration, label set) pairs; either way b is reached with the label set ``pre`` the
plan applies ρ to.

The result is a sequence of multisets in which consecutive entries differ by one pursuer
moving along one edge.
"""

from __future__ import annotations

import logging
from array import array
from bisect import bisect_right
from collections import deque
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from .abstraction import Abstraction
from .configuration import Config, adjacent, support
from .graph import bits
from .planning import AbstractPlan
from .transition import evader_components, match_components

__all__ = ["RefinementError", "refine"]

logger = logging.getLogger(__name__)


class RefinementError(RuntimeError):
    """The abstraction is inconsistent with the graph (a bug, never bad input)."""


class _Refiner:
    def __init__(self, ab: Abstraction) -> None:
        self.ab = ab
        self.size = ab.space.size
        self.self_moves: dict[int, set[int]] = {}
        self.binom = ab.space.binom
        self.nbrs = [bits(a) for a in ab.graph.adjacency]
        self.gamma = array("i")
        self.gamma.frombytes(ab.gamma.astype(np.int32).tobytes())
        graph = ab.graph

        @lru_cache(maxsize=1 << 16)
        def cc(occupied: int) -> tuple[int, ...]:
            return evader_components(graph, occupied)

        self.cc = cc

    def blocked(self, s: int) -> set[int]:
        """Keys p*P+q of the non-bijective moves of s with itself (both orientations)."""
        got = self.self_moves.get(s)
        if got is None:
            mv = self.ab.moves
            sel = np.flatnonzero((mv["gp"] == s) & (mv["gq"] == s))
            p, q = mv["p"][sel], mv["q"][sel]
            got = set((p * self.size + q).tolist()) | set((q * self.size + p).tolist())
            self.self_moves[s] = got
        return got

    def targets(self, s: int, s2: int, rho: int) -> dict[int, int]:
        """Boundary configurations b of s (ranks) → b′ with γ(b′) = s2 through ``rho``."""
        mv = self.ab.moves
        out: dict[int, int] = {}
        f = np.flatnonzero((mv["gp"] == s) & (mv["gq"] == s2) & (mv["fwd"] == rho))
        for b, b2 in zip(mv["p"][f].tolist(), mv["q"][f].tolist()):
            out.setdefault(b, b2)
        r = np.flatnonzero((mv["gq"] == s) & (mv["gp"] == s2) & (mv["rev"] == rho))
        for b, b2 in zip(mv["q"][r].tolist(), mv["p"][r].tolist()):
            out.setdefault(b, b2)
        return out

    def transport(self, p: Config, q: Config, labels: int) -> int:
        """Labels of the contamination after the bijective move p → q (frames of γ)."""
        ab = self.ab
        sigma = match_components(self.cc(support(p)), self.cc(support(q)))
        if sigma is None:
            raise RefinementError(f"move {p} -> {q} is not bijective")
        fp = ab.perms[int(ab.phi[ab.space.rank(p)])]
        fq = ab.perms[int(ab.phi[ab.space.rank(q)])]
        back = [0] * len(fp)
        for i, lab in enumerate(fp):
            back[lab] = i
        out = 0
        for lab in range(len(fp)):
            if (labels >> lab) & 1:
                out |= 1 << fq[sigma[back[lab]]]
        return out

    def along(self, path: Sequence[Config], labels: int) -> int | None:
        """Labels after following ``path`` (None if a step is not a bijective move)."""
        try:
            for a, b in zip(path, path[1:]):
                labels = self.transport(a, b, labels)
        except RefinementError:
            return None
        return labels

    def witness_path(self, s: int, pa: int, pb: int) -> list[Config] | None:
        """Moves realising a reported bijective move pa → pb (one pursuer, the others fixed)."""
        a, b = self.ab.space.unrank(pa), self.ab.space.unrank(pb)
        rest = list(a)
        for v in b:
            if v in rest:
                rest.remove(v)
        if len(rest) != 1:
            return None
        keep = list(a)
        keep.remove(rest[0])
        return self.bfs(a, s, {pb}, keep=tuple(keep))

    def bfs(
        self, start: Config, s: int, goal: dict[int, int] | set[int], keep: tuple[int, ...] | None = None
    ) -> list[Config] | None:
        """Shortest path of bijective moves inside s from ``start`` to a rank in ``goal``.

        With ``keep`` only the pursuer not in the multiset ``keep`` moves.
        """
        ab = self.ab
        gamma, size = self.gamma, self.size
        blocked = self.blocked(s)
        r0 = ab.space.rank(start)
        if r0 in goal:
            return [start]
        parent: dict[Config, Config | None] = {start: None}
        queue = deque([(start, r0)])
        while queue:
            cfg, rk = queue.popleft()
            base = rk * size
            for nxt, rn in self.moves(cfg):
                if nxt in parent:
                    continue
                if keep is not None and not _contains(nxt, keep):
                    continue
                if gamma[rn] != s or base + rn in blocked:
                    continue
                parent[nxt] = cfg
                if rn in goal:
                    path = [nxt]
                    k = cfg
                    while k is not None:
                        path.append(k)
                        k = parent[k]
                    path.reverse()
                    return path
                queue.append((nxt, rn))
        return None

    def moves(self, cfg: Config) -> list[tuple[Config, int]]:
        """Adjacent(cfg) with the rank of each neighbour (prefix/suffix sums of the ranks)."""
        binom, nbrs = self.binom, self.nbrs
        n = len(cfg)
        out = []
        prev = -1
        for i in range(n):
            u = cfg[i]
            if u == prev:
                continue
            prev = u
            rest = cfg[:i] + cfg[i + 1 :]
            pre = [0] * n
            for j in range(1, n):
                pre[j] = pre[j - 1] + binom[j - 1][rest[j - 1] + j - 1]
            suf = [0] * n
            for j in range(n - 2, -1, -1):
                suf[j] = suf[j + 1] + binom[j + 1][rest[j] + j + 1]
            for w in nbrs[u]:
                j = bisect_right(rest, w)
                out.append((rest[:j] + (w,) + rest[j:], pre[j] + suf[j] + binom[j][w + j]))
        return out

    def search_labels(self, start: Config, labels: int, s: int, pre: int, goal: dict[int, int]) -> list[Config]:
        """Exact search over (configuration, label set) pairs inside a state with monodromy."""
        ab = self.ab
        space, gamma, size = ab.space, self.gamma, self.size
        blocked = self.blocked(s)
        key0 = (start, labels)
        parent: dict[tuple[Config, int], tuple[Config, int] | None] = {key0: None}
        queue = deque([key0])
        while queue:
            key = queue.popleft()
            cfg, lab = key
            rk = space.rank(cfg)
            if rk in goal and lab == pre:
                path = []
                k: tuple[Config, int] | None = key
                while k is not None:
                    path.append(k[0])
                    k = parent[k]
                path.reverse()
                return path
            for nxt in adjacent(ab.graph, cfg):
                rn = space.rank(nxt)
                if gamma[rn] != s or rk * size + rn in blocked:
                    continue
                k2 = (nxt, self.transport(cfg, nxt, lab))
                if k2 not in parent:
                    parent[k2] = key
                    queue.append(k2)
        raise RefinementError(f"no boundary configuration with labels {pre} inside state {s}")

    def search(self, start: Config, labels: int, s: int, pre: int, goal: dict[int, int]) -> tuple[list[Config], int]:
        """Path inside s from ``start`` to a boundary configuration reached with label set ``pre``."""
        ab = self.ab
        mono = bool(ab.generators.get(s))
        if not mono:
            if labels != pre:
                raise RefinementError(f"state {s} has trivial monodromy but labels {labels} != {pre}")
            path = self.bfs(start, s, goal)
            if path is None:
                raise RefinementError(f"no boundary configuration reachable inside state {s}")
            return path, goal[ab.space.rank(path[-1])]
        path = self.bfs(start, s, goal)
        if path is not None and self.along(path, labels) == pre:
            return path, goal[ab.space.rank(path[-1])]
        # go round a loop through a move known to permute the labels, then to the boundary
        for a, a2 in ab.witnesses.get(s, []):
            for u, w in ((a, a2), (a2, a)):
                p1 = self.bfs(start, s, {u})
                mid = self.witness_path(s, u, w)
                if p1 is None or mid is None:
                    continue
                p2 = self.bfs(mid[-1], s, goal)
                if p2 is None:
                    continue
                cand = p1 + mid[1:] + p2[1:]
                if self.along(cand, labels) == pre:
                    return cand, goal[ab.space.rank(cand[-1])]
        path = self.search_labels(start, labels, s, pre, goal)
        return path, goal[ab.space.rank(path[-1])]


def _contains(cfg: Config, sub: tuple[int, ...]) -> bool:
    """Whether the sorted multiset ``sub`` is contained in the sorted multiset ``cfg``."""
    i = 0
    for v in cfg:
        if i < len(sub) and v == sub[i]:
            i += 1
    return i == len(sub)


def refine(ab: Abstraction, plan: AbstractPlan, start: Sequence[int]) -> list[Config]:
    """Concrete configurations p_0 = p_I … p_T realising ``plan`` (§6.3.2).

    Parameters
    ----------
    ab : Abstraction
    plan : AbstractPlan
        From :func:`~.planning.plan_abstract` with the same ``start``.
    start : sequence of int
        p_I.

    Returns
    -------
    list of Config
        Sorted tuples; consecutive ones differ by one pursuer moving along one edge.
    """
    rf = _Refiner(ab)
    cur: Config = tuple(sorted(start))
    labels = plan.start_labels
    out: list[Config] = [cur]
    for step in plan.steps:
        goal = rf.targets(step.state, step.target, step.rho)
        path, b2 = rf.search(cur, labels, step.state, step.pre, goal)
        out.extend(path[1:])
        cur = ab.space.unrank(b2)
        out.append(cur)
        labels = step.post
    return out
