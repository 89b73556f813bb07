"""Algorithm 9's partition computed group by group (dissertation §6.2.2, Algorithm 9).

Same result as :mod:`.partition` (the partition of P by Definition 10 and the moves that
cross it), organised for speed. Every one-pursuer move p → q has a unique *rest*
R = p ∩ q (the N − 1 pursuers that stay). For each rest R (a multiset of N − 1 vertices) the
engine computes the evader components of R once; a configuration R + x then differs only in
the component C of R that contains x, which splits into the *pieces* of C − x. Which moves of
the pursuer x inside C are bijective, and how the pieces correspond, depends on C alone, so it
is computed once per distinct component (memoised) as a small local partition of C's
vertices (:class:`~.local_moves.LocalMoves`). Per rest, each configuration R + x is reported joined to its local class
representative (one move per configuration instead of one per edge), non-bijective moves and
local loops with non-trivial transport are reported as they are, and the moves onto or off
the vertices of R, or across blocked edges, are evaluated directly. Dropping the other
bijective moves loses nothing: each is parallel to a path of local moves with the same
transport, so components, frames and monodromy are unchanged.

§6.2.1 blockers: edges that can never matter are dropped from the evader graph once
(``PursuitGraph.evader_adjacency``); the rest of R's blocked edges are removed from the
flood; a pursuer x whose own blocked edges lie in its component is handled inside
``LocalMoves`` (its pieces are re-cut), and a component holding an x whose blocked edges
reach another component is evaluated directly for that rest.

Cost: one pass over the C(|V|+N−2, N−1) rests, O(|V| + |E|) Python work each (a Tarjan
search of the new components, a bitmask flood for the one-piece classes), instead of
O(dN) bijection tests per configuration; the merging of classes into abstract states and
the frames run in scipy/numpy (:mod:`.abstraction`).

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> partition_grouped(PursuitGraph.from_networkx(nx.cycle_graph(6)), 2).n_states
2
"""

from __future__ import annotations

import logging
from bisect import bisect_left
from itertools import combinations_with_replacement

from .abstraction import Abstraction, MoveSink, build_abstraction
from .configuration import ConfigurationSpace
from .errors import PursuitInputError
from .graph import PursuitGraph, bits
from .local_moves import ID2, ONE, LocalMoves
from .transition import evader_adjacency, evader_components, match_components, transition_relation

__all__ = ["partition_grouped"]

logger = logging.getLogger(__name__)

Perm = tuple[int, ...]

MEMO_LIMIT = 50_000  # memoised components kept at once (small ones recur across rests)


class _Grouped:
    def __init__(self, graph: PursuitGraph, n: int, space: ConfigurationSpace, sink: MoveSink) -> None:
        self.g = graph
        self.n = n
        self.space = space
        self.sink = sink
        self.memo: dict[object, LocalMoves] = {}
        self.sig_cache: dict[tuple[object, ...], int] = {}
        self.rel_cache: dict[tuple[object, ...], int] = {}
        self.ident: dict[int, int] = {}
        self.ident_ids = self.ident
        self.single = [(i,) for i in range(graph.n + 1)]  # interned one-piece positions
        self.edges = graph.edges()
        self.by_vertex: list[list[tuple[int, int, int]]] = [[] for _ in range(graph.n)]
        for u, v, m in graph.live_blockers:
            for w in bits(m):
                self.by_vertex[w].append((u, v, m))

    # ----- helpers ------------------------------------------------------------------------
    def ranks(self, rest: tuple[int, ...]) -> list[int]:
        binom = self.space.binom
        m = len(rest)
        a = [0] * (m + 1)
        for j in range(1, m + 1):
            a[j] = a[j - 1] + binom[j - 1][rest[j - 1] + j - 1]
        b = [0] * (m + 1)
        for j in range(m - 1, -1, -1):
            b[j] = b[j + 1] + binom[j + 1][rest[j] + j + 1]
        out = []
        j = 0
        for x in range(self.g.n):
            while j < m and rest[j] <= x:
                j += 1
            out.append(a[j] + b[j] + binom[j][x + j])
        return out

    def identity(self, k: int) -> int:
        i = self.ident.get(k)
        if i is None:
            i = self.ident[k] = self.sink.pid(tuple(range(k)))
        return i

    def sigma(self, k: int, px: tuple[int, ...], py: tuple[int, ...], local: Perm) -> int:
        """Frame permutation for a move whose changed pieces sit at px (in p) and py (in q)."""
        key = (k, px, py, local)
        got = self.sig_cache.get(key)
        if got is None:
            sig = [-1] * k
            for i, pos in enumerate(px):
                sig[pos] = py[local[i]]
            free_y = [j for j in range(k) if j not in py]
            t = 0
            for i in range(k):
                if sig[i] < 0:
                    sig[i] = free_y[t]
                    t += 1
            got = self.sig_cache[key] = self.sink.pid(tuple(sig))
        return got

    def relation(
        self, kx: int, ky: int, px: tuple[int, ...], py: tuple[int, ...], local: tuple[tuple[int, int], ...]
    ) -> int:
        key = (kx, ky, px, py, local)
        got = self.rel_cache.get(key)
        if got is None:
            pairs = [(px[i], py[j]) for i, j in local]
            ox = [i for i in range(kx) if i not in px]
            oy = [j for j in range(ky) if j not in py]
            pairs.extend(zip(ox, oy))
            got = self.rel_cache[key] = self.sink.rid(tuple(sorted(pairs)))
        return got

    def emit(self, rp: int, rq: int, sigma_id: int) -> None:
        s = self.sink
        s.bp.append(rp)
        s.bq.append(rq)
        s.bs.append(sigma_id)

    def emit_nb(self, rp: int, rq: int, rel_id: int) -> None:
        s = self.sink
        s.np_.append(rp)
        s.nq.append(rq)
        s.nr.append(rel_id)

    # ----- one rest R -----------------------------------------------------------------------
    def group(self, rest: tuple[int, ...]) -> None:
        g, sink = self.g, self.sink
        n_v = g.n
        occ = 0
        for v in rest:
            occ |= 1 << v
        ranks = self.ranks(rest)
        over = evader_adjacency(g, occ) if g.live_blockers else {}
        flood_adj: dict[int, int] | tuple[int, ...] = g.evader_adjacency
        if over:
            fa = list(g.evader_adjacency)
            for v, a in over.items():
                fa[v] = a
            flood_adj = tuple(fa)
        base = evader_components(g, occ)
        k0 = len(base)
        lows = [m & -m for m in base]
        ci_of = [-1] * n_v
        for ci, m in enumerate(base):
            while m:
                lw = m & -m
                ci_of[lw.bit_length() - 1] = ci
                m ^= lw
        # blocked edges a pursuer on x removes besides its own (§6.2.1); "foreign" when such
        # an edge leaves x's component, which is then evaluated directly
        trig: dict[int, list[tuple[int, int]]] = {}
        special = 0
        if g.live_blockers:
            for x in range(n_v):
                if (occ >> x) & 1 or not self.by_vertex[x]:
                    continue
                ox = occ | (1 << x)
                for u, v, m in self.by_vertex[x]:
                    if m & ~ox == 0 and not (ox >> u) & 1 and not (ox >> v) & 1 and (flood_adj[u] >> v) & 1:
                        trig.setdefault(x, []).append((u, v))
                        if ci_of[u] != ci_of[x] or ci_of[v] != ci_of[x]:
                            special |= 1 << x
        info: list[LocalMoves | None] = [None] * k0
        kx = [k0] * n_v  # number of components of R + x
        px: list[tuple[int, ...]] = [()] * n_v  # positions of the pieces of C_x - x in its frame
        frames: dict[int, tuple[int, ...]] = {}
        single = self.single
        for ci, comp in enumerate(base):
            if comp & special:
                for x in bits(comp):
                    f = evader_components(g, occ | (1 << x))
                    frames[x] = f
                    kx[x] = len(f)
                continue
            local = {x: tuple(e) for x, e in trig.items() if (comp >> x) & 1} if trig else None
            if over or local:
                key: object = (
                    comp,
                    tuple(sorted((v, a & comp) for v, a in over.items() if (comp >> v) & 1)),
                    tuple(sorted(local.items())) if local else (),
                )
            else:
                key = comp
            c = self.memo.get(key)
            if c is None:
                if len(self.memo) >= MEMO_LIMIT:
                    self.memo.clear()
                c = self.memo[key] = LocalMoves(comp, g.adjacency, flood_adj, local)
            info[ci] = c
            others = lows[:ci] + lows[ci + 1 :]
            km = k0 - 1
            where: dict[int, int] = {}
            for x, pl in c.pieces.items():
                if len(pl) == 1:
                    m = pl[0] & -pl[0]
                    p = where.get(m)
                    if p is None:
                        p = where[m] = bisect_left(others, m)
                    px[x] = single[p]
                    kx[x] = k0
                else:
                    px[x] = tuple(bisect_left(others, m & -m) + i for i, m in enumerate(pl))
                    kx[x] = km + len(pl)
        nc = sink.ncomp
        for x in range(n_v):
            nc[ranks[x]] = kx[x]
        bp, bq, bs = sink.bp.append, sink.bq.append, sink.bs.append
        ident = self.ident_ids
        # moves inside memoised components
        for ci, c in enumerate(info):
            if c is None:
                continue
            frame = c.frame
            for x, r in c.rep.items():
                if r != x:
                    p1, p2, fr = px[x], px[r], frame[x]
                    if p1 is p2 and (fr is ONE or fr == ID2):
                        k = kx[x]
                        sid = ident.get(k)
                        if sid is None:
                            sid = ident[k] = self.sink.pid(tuple(range(k)))
                    else:
                        sid = self.sigma(kx[x], p1, p2, fr)
                    bp(ranks[x])
                    bq(ranks[r])
                    bs(sid)
            for x, y, rel in c.nonbij:
                self.emit_nb(ranks[x], ranks[y], self.relation(kx[x], kx[y], px[x], px[y], rel))
            for x, y, sg in c.holo:
                self.emit(ranks[x], ranks[y], self.sigma(kx[x], px[x], px[y], sg))
        # every other move
        for x, y in self.edges:
            fx, fy = (occ >> x) & 1, (occ >> y) & 1
            if fx and fy:
                self.emit(ranks[x], ranks[y], self.identity(k0))
                continue
            if not fx and not fy and ci_of[x] == ci_of[y] and info[ci_of[x]] is not None:
                continue  # handled by the component
            if fx and info[ci_of[y]] is not None:
                self.stack_move(ranks[x], ranks[y], k0, ci_of[y], kx[y], px[y])
                continue
            if fy and info[ci_of[x]] is not None:
                self.stack_move(ranks[y], ranks[x], k0, ci_of[x], kx[x], px[x])
                continue
            a = frames.get(x) or self.frame_of(x, occ, base, info, ci_of)
            b = frames.get(y) or self.frame_of(y, occ, base, info, ci_of)
            sig = match_components(a, b)
            if sig is not None:
                self.emit(ranks[x], ranks[y], sink.pid(sig))
            else:
                self.emit_nb(ranks[x], ranks[y], sink.rid(transition_relation(a, b)))

    def stack_move(self, r_stack: int, r_free: int, k0: int, ci: int, k1: int, pos: tuple[int, ...]) -> None:
        """Move between R + x with x ∈ R (frame = base) and R + y, y in component ci."""
        if len(pos) == 1:
            self.emit(r_stack, r_free, self.sigma(k0, (ci,), pos, (0,)))
        else:
            local = tuple((0, j) for j in range(len(pos)))
            self.emit_nb(r_stack, r_free, self.relation(k0, k1, (ci,), pos, local))

    def frame_of(
        self, x: int, occ: int, base: tuple[int, ...], info: list[LocalMoves | None], ci_of: list[int]
    ) -> tuple[int, ...]:
        if (occ >> x) & 1:
            return base
        ci = ci_of[x]
        c = info[ci]
        if c is None:
            return evader_components(self.g, occ | (1 << x))
        return tuple(sorted(base[:ci] + base[ci + 1 :] + c.pieces[x], key=lambda m: m & -m))


def partition_grouped(graph: PursuitGraph, n: int) -> Abstraction:
    """Partition G^N into abstract states (Algorithm 9's result), grouped by rest.

    Parameters
    ----------
    graph : PursuitGraph
        Connected graph G (with optional §6.2.1 blockers).
    n : int
        Number of pursuers N ≥ 1.

    Returns
    -------
    Abstraction

    Notes
    -----
    One pass over the C(|V|+N−2, N−1) rests, O(|V| + |E|) work each after memoisation,
    instead of O(d N) bijection tests for each of the C(|V|+N−1, N) configurations.
    """
    if n < 1:
        raise PursuitInputError(f"pursuers: need N >= 1, got {n}")
    if not graph.is_connected():
        raise PursuitInputError("graph: must be connected for pursuit-evasion")
    space = ConfigurationSpace(graph.n, n)
    sink = MoveSink(space.size)
    eng = _Grouped(graph, n, space, sink)
    for rest in combinations_with_replacement(range(graph.n), n - 1):
        eng.group(rest)
    ab = build_abstraction(graph, n, space, sink)
    ab.stats["memo_components"] = float(len(eng.memo))
    return ab
