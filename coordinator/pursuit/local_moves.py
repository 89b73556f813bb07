"""Moves of one pursuer inside one evader component (part of dissertation §6.2.2, Algorithm 9).

With the other N − 1 pursuers fixed (the *rest* R), a configuration R + x differs from R only
in the component C of G_R that holds x, which splits into the *pieces* of C − x (its local
frame: pieces sorted by lowest vertex). This module computes, for one component C and every
position x ∈ C, the pieces, which one-pursuer moves x → y inside C are bijective
(Definition 9) and with which piece correspondence, the local classes of positions joined
by bijective moves with each position's frame map to its class representative, and the
non-bijective moves with their relations. :mod:`.partition_grouped` reuses the result for
every rest in which C occurs.

A move x → y along an evader edge of C is bijective exactly when (a) the edge is a bridge
and x and y each lie in two blocks (a corridor: one piece behind, one ahead), or (b) the
edge lies in a block of ≥ 3 vertices and neither x nor y is a cut vertex. Moves along edges
the evader graph lacks (§6.2.1 removals) and positions whose own blocked edges split a piece
are tested on the pieces directly.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> g = PursuitGraph.from_networkx(nx.path_graph(4))
>>> c = LocalMoves(0b1111, g.adjacency, g.adjacency)
>>> c.pieces[1], sorted(set(c.rep.values())), [(x, y) for x, y, _ in c.nonbij]
((1, 12), [0, 1, 3], [(0, 1), (2, 3)])
"""

from __future__ import annotations

from .abstraction import compose, invert
from .graph import bits
from .transition import match_components, transition_relation

__all__ = ["ID2", "ONE", "SWAP", "LocalMoves", "blocks"]

Perm = tuple[int, ...]


def blocks(comp: int, adj: dict[int, int] | tuple[int, ...]) -> tuple[dict[int, tuple[int, ...]], set[int]]:
    """Pieces of C − x for every x ∈ C and the bridges of C, from one DFS (Tarjan).

    A DFS child c of x with low(c) ≥ disc(x) hangs off x alone, so its subtree is a piece of
    C − x; what remains of C − x (if anything) is the piece holding x's DFS parent. The
    number of pieces of C − x is the number of blocks (biconnected components) holding x; a
    tree edge (x, c) with low(c) > disc(x) is a bridge. O(|C| + |E(C)|).

    Returns
    -------
    pieces : dict
        x → pieces of C − x (bitmasks sorted by lowest vertex).
    bridges : set of int
        Bridges (u, v) of C encoded as ``(1 << u) | (1 << v)``.
    """
    size = comp.bit_length()
    root = (comp & -comp).bit_length() - 1
    disc = [-1] * size
    low = [0] * size
    sub = [0] * size
    sep: list[list[int] | None] = [None] * size
    disc[root] = 0
    sub[root] = 1 << root
    bridges: set[int] = set()
    stack_v = [root]
    stack_t = [adj[root] & comp]
    order = [root]
    t = 1
    while stack_v:
        todo = stack_t[-1]
        v = stack_v[-1]
        if todo:
            lw = todo & -todo
            stack_t[-1] = todo ^ lw
            w = lw.bit_length() - 1
            d = disc[w]
            if d >= 0:
                if d < low[v]:
                    low[v] = d
            else:
                disc[w] = low[w] = t
                t += 1
                sub[w] = lw
                stack_v.append(w)
                stack_t.append(adj[w] & comp & ~(1 << v))
                order.append(w)
        else:
            stack_v.pop()
            stack_t.pop()
            if stack_v:
                u = stack_v[-1]
                sub[u] |= sub[v]
                lv = low[v]
                if lv < low[u]:
                    low[u] = lv
                du = disc[u]
                if lv >= du:
                    kids = sep[u]
                    if kids is None:
                        sep[u] = [v]
                    else:
                        kids.append(v)
                    if lv > du:
                        bridges.add((1 << u) | (1 << v))
    pieces: dict[int, tuple[int, ...]] = {}
    for x in order:
        rest = comp & ~(1 << x)
        kids = sep[x]
        if kids is None:
            pieces[x] = (rest,) if rest else ()
            continue
        if len(kids) == 1:
            m = sub[kids[0]]
            rest &= ~m
            if not rest:
                pieces[x] = (m,)
            elif (m & -m) < (rest & -rest):
                pieces[x] = (m, rest)
            else:
                pieces[x] = (rest, m)
            continue
        ps = [sub[c] for c in kids]
        for m in ps:
            rest &= ~m
        if rest:
            ps.append(rest)
        ps.sort(key=lambda m: m & -m)
        pieces[x] = tuple(ps)
    return pieces, bridges


def _cut_edges(
    pieces: tuple[int, ...], removed: tuple[tuple[int, int], ...], adj: dict[int, int] | tuple[int, ...]
) -> tuple[int, ...] | None:
    """Pieces after also deleting ``removed`` edges, or None if none of them splits a piece."""
    gone: dict[int, int] = {}
    for u, v in removed:
        gone[u] = gone.get(u, 0) | (1 << v)
        gone[v] = gone.get(v, 0) | (1 << u)
    dirty = 0
    for u, v in removed:
        piece = next((m for m in pieces if (m >> u) & 1), 0)
        if not (piece >> v) & 1 or piece & dirty:
            continue
        # grow u's side inside the piece until v is reached (usually at once)
        side, frontier, target = 1 << u, 1 << u, 1 << v
        while frontier and not side & target:
            nb = 0
            while frontier:
                low = frontier & -frontier
                w = low.bit_length() - 1
                nb |= adj[w] & ~gone.get(w, 0)
                frontier ^= low
            frontier = nb & piece & ~side
            side |= frontier
        if not side & target:
            dirty |= piece
    if not dirty:
        return None
    cut = {w: adj[w] & ~gone.get(w, 0) for w in bits(dirty)}
    out = [m for m in pieces if not m & dirty] + list(_flood_pieces(dirty, cut))
    out.sort(key=lambda m: m & -m)
    return tuple(out)


def _flood_pieces(rest: int, adj: dict[int, int]) -> tuple[int, ...]:
    """Components of the vertex set ``rest`` under ``adj`` (sorted by lowest vertex)."""
    out = []
    while rest:
        c = rest & -rest
        frontier = c
        while frontier:
            nb = 0
            while frontier:
                low = frontier & -frontier
                nb |= adj[low.bit_length() - 1]
                frontier ^= low
            frontier = nb & rest & ~c
            c |= frontier
        out.append(c)
        rest &= ~c
    return tuple(out)


SWAP: Perm = (1, 0)
ID2: Perm = (0, 1)
ONE: Perm = (0,)


class LocalMoves:
    """Local partition of the positions x of one moving pursuer inside a component C.

    Parameters
    ----------
    comp : int
        Bitmask of C (a component of the evader graph of the rest R).
    move_adj : tuple of int
        Adjacency the pursuer moves along (G).
    flood_adj : tuple or dict of int
        Evader adjacency with R's blocked edges removed.
    trig : dict, optional
        x → blocked edges inside C that a pursuer on x removes as well (§6.2.1).

    Attributes
    ----------
    pieces : dict
        x → pieces of C − x, sorted by lowest vertex.
    rep, frame : dict
        Class representative of x and the map pieces of x → pieces of the representative.
    nonbij : list of (x, y, relation)
        Non-bijective moves with ρ on piece indices.
    holo : list of (x, y, sigma)
        Bijective moves closing a local loop whose transport permutes pieces (only possible
        with blocked edges; then :meth:`_general` checks every loop).

    Notes
    -----
    One-piece positions of a component with ≥ 3 vertices always move bijectively to each
    other and bridges form a forest, so without blocked edges local loops transport
    trivially.
    """

    __slots__ = ("pieces", "rep", "frame", "nonbij", "holo")

    def __init__(
        self,
        comp: int,
        move_adj: tuple[int, ...],
        flood_adj: dict[int, int] | tuple[int, ...],
        trig: dict[int, tuple[tuple[int, int], ...]] | None = None,
    ) -> None:
        pieces, bridges = blocks(comp, flood_adj)
        self.pieces = pieces
        self.nonbij: list[tuple[int, int, tuple[tuple[int, int], ...]]] = []
        self.holo: list[tuple[int, int, Perm]] = []
        odd: set[int] = set()
        if trig:
            # a pursuer on x also removes the blocked edges trig[x] (§6.2.1), all inside C;
            # usually u and v stay connected round another common neighbour
            for x, removed in trig.items():
                new = _cut_edges(pieces[x], removed, flood_adj)
                if new is not None:
                    pieces[x] = new
                    odd.add(x)
        if not self._fast(comp, move_adj, flood_adj, bridges, odd):
            self.nonbij.clear()
            self._general(comp, move_adj, flood_adj, bridges, odd)

    def _kind(self, x: int, y: int, bridges: set[int], big: bool) -> int:
        """0: not bijective, 1: bijective keeping one piece, 2: corridor, pieces kept, 3: swapped."""
        px, py = self.pieces[x], self.pieces[y]
        if len(px) == 1 and len(py) == 1:
            return 1 if big else 0
        if len(px) == 2 and len(py) == 2 and ((1 << x) | (1 << y)) in bridges:
            # the piece of C−x holding y ↔ the piece of C−y away from x, and vice versa
            return 3 if (0 if (px[0] >> y) & 1 else 1) == (0 if (py[0] >> x) & 1 else 1) else 2
        return 0

    def _fast(
        self,
        comp: int,
        move_adj: tuple[int, ...],
        flood_adj: dict[int, int] | tuple[int, ...],
        bridges: set[int],
        odd: set[int],
    ) -> bool:
        """Classes of one- and two-piece positions; False if a move permutes ≥ 3 pieces.

        Two one-piece positions x, y of a component of ≥ 3 vertices always make a bijective
        move (C − x and C − y meet), so their classes are the components of the moves among
        one-piece positions — a bitmask flood, no per-edge work. Only moves touching a cut
        vertex are examined one by one.
        """
        pieces, nonbij, holo = self.pieces, self.nonbij, self.holo
        big = comp.bit_count() >= 3
        plain = flood_adj is move_adj and not odd
        one = 0
        multi = []
        for x, px in pieces.items():
            if len(px) == 1:
                one |= 1 << x
            else:
                multi.append(x)
        rep: dict[int, int] = {}
        frame: dict[int, Perm] = {}
        if big:
            for cls in _flood_pieces(one, move_adj):
                r = (cls & -cls).bit_length() - 1
                for x in bits(cls):
                    rep[x] = r
                    frame[x] = ONE
        else:
            for x in bits(one):
                rep[x] = x
                frame[x] = ONE
                for y in bits(move_adj[x] & one & ~((2 << x) - 1)):
                    nonbij.append((x, y, transition_relation(pieces[x], pieces[y])))
        if not multi:
            self.rep, self.frame = rep, frame
            return True
        links: dict[int, list[tuple[int, bool]]] = {}  # bijective moves between corridor positions
        multi_mask = comp & ~one
        for x in multi:
            px = pieces[x]
            nbrs = move_adj[x] & comp & ~(multi_mask & ((2 << x) - 1))  # each multi pair once
            while nbrs:
                lw = nbrs & -nbrs
                nbrs ^= lw
                y = lw.bit_length() - 1
                py = pieces[y]
                if len(py) != len(px):
                    nonbij.append((x, y, transition_relation(px, py)) if x < y else (y, x, transition_relation(py, px)))
                    continue
                if plain or not (x in odd or y in odd or not (flood_adj[x] >> y) & 1):
                    if len(px) == 2 and ((1 << x) | lw) in bridges:
                        # the piece of C−x holding y ↔ the piece of C−y away from x, and back
                        swap = (0 if px[0] & lw else 1) == (0 if (py[0] >> x) & 1 else 1)
                    else:
                        nonbij.append((x, y, transition_relation(px, py)))
                        continue
                else:
                    sigma = match_components(px, py)
                    if sigma is None:
                        nonbij.append((x, y, transition_relation(px, py)))
                        continue
                    if len(sigma) > 2:
                        return False
                    swap = sigma == SWAP
                links.setdefault(x, []).append((y, swap))
                links.setdefault(y, []).append((x, swap))
        for r in multi:
            if r in rep:
                continue
            rep[r] = r
            frame[r] = ID2 if len(pieces[r]) == 2 else tuple(range(len(pieces[r])))
            todo = [r]
            while todo:
                v = todo.pop()
                fv = frame[v]
                for w, swap in links.get(v, ()):
                    fw = (fv[1], fv[0]) if swap else fv
                    got = frame.get(w)
                    if got is None:
                        rep[w] = r
                        frame[w] = fw
                        todo.append(w)
                    elif got != fw and v < w:
                        holo.append((v, w, SWAP if swap else ID2))
        self.rep, self.frame = rep, frame
        return True

    def _general(
        self,
        comp: int,
        move_adj: tuple[int, ...],
        flood_adj: dict[int, int] | tuple[int, ...],
        bridges: set[int],
        odd: set[int],
    ) -> None:
        pieces = self.pieces
        big = comp.bit_count() >= 3
        nbrs: dict[int, list[tuple[int, Perm, Perm]]] = {x: [] for x in pieces}
        kinds = (None, ONE, ID2, SWAP)
        for x, px in pieces.items():
            higher = move_adj[x] & comp & ~((2 << x) - 1)
            while higher:
                lw = higher & -higher
                higher ^= lw
                y = lw.bit_length() - 1
                py = pieces[y]
                sigma: Perm | None
                if x in odd or y in odd or not (flood_adj[x] >> y) & 1:
                    sigma = match_components(px, py)
                else:
                    sigma = kinds[self._kind(x, y, bridges, big)]
                if sigma is None:
                    self.nonbij.append((x, y, transition_relation(px, py)))
                else:
                    inv = sigma if len(sigma) < 3 else invert(sigma)
                    nbrs[x].append((y, sigma, inv))
                    nbrs[y].append((x, inv, sigma))
        rep: dict[int, int] = {}
        frame: dict[int, Perm] = {}
        for r in pieces:
            if r in rep:
                continue
            rep[r] = r
            frame[r] = tuple(range(len(pieces[r])))
            todo = [r]
            while todo:
                x = todo.pop()
                fx = frame[x]
                for y, sg, inv in nbrs[x]:
                    # sg: pieces of x -> pieces of y; frame[y] = frame[x] ∘ sg⁻¹
                    fy = fx if len(inv) < 2 or inv == ID2 else _compose(fx, inv)
                    if y not in rep:
                        rep[y] = r
                        frame[y] = fy
                        todo.append(y)
                    elif y > x and frame[y] != fy:
                        self.holo.append((x, y, sg))
        self.rep = rep
        self.frame = frame


_COMPOSE: dict[tuple[Perm, Perm], Perm] = {}


def _compose(a: Perm, b: Perm) -> Perm:
    got = _COMPOSE.get((a, b))
    if got is None:
        got = compose(a, b)
        if len(_COMPOSE) < 200_000:
            _COMPOSE[(a, b)] = got
    return got
