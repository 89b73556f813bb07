"""Loops of the map round free space, found from the swarm's placement history
(extends dissertation §4.1–4.2.2; used after Algorithm 6 ends).

The stitched APGVGs should be "a deformation retract of the environment" (§4.1), so the
map's β1 should count the obstacles. A finite swarm breaks that in ways no single cycle
can see: a ring of robots round free space that no robot entered (mapping-quick seed 5:
six robots round 1.2 m of open floor), and the joins of Algorithm 6's pieces
(:func:`coordinator.mapping.stage.connect`) closing a loop through the old map. From inside
one complex a hole of free space looks exactly like an obstacle.

The swarm does know more than its last complex. Every robot stood still at a sequence of
*places* (a new place after every motion task), and while two robots stood still the
coordinator saw their bearings to each other and what each one touched. This module

1. accumulates that history (:class:`PlacementHistory`): per place, the averaged bearing
   to every place it saw (mutual pairs only, Algorithm 2) and its touch directions;
2. lays every place out in one frame up to scale (:func:`embed_places`): frame rotations by
   angular synchronisation (as :func:`coordinator.coverage.shape.frame_offsets`, here a
   sparse power iteration from a spanning-tree start), then positions by sparse least
   squares on ``(p_b − p_a) × u_ab = 0``, with a weak pull of every link towards one
   common length so that chains, which bearings do not fix, stay open;
3. puts an *obstacle point* a little way out from every place in each direction in which
   it touched something, and evaluates every loop of the map by its crossing parity with a
   ray from each point (a Z2 cocycle; points inside a triangle of the map are dropped, so
   it is well defined on H1). A loop with parity 0 for every point goes round no obstacle
   the swarm ever touched;
4. removes map robots, lowest ``g`` first, while each removal lowers β1 of the map and
   keeps its β0 and the rank of the loops' obstacle parities (:func:`open_free_loops`).

The whole-history layout is a departure (the dissertation has no positions at all); it
uses only bearings and touch, so the coordinator still never sees a position.
"""

from __future__ import annotations

import cmath
import itertools
import math
from collections.abc import Callable, Collection, Hashable, Iterable, Mapping

import networkx as nx
import numpy as np

from coordinator.mapping.redundant import z2_beta1

__all__ = ["PlacementHistory", "embed_places", "obstacle_points", "void_points", "crossing_cochains", "cluster_points", "graph_triangles", "in_triangles", "enclosed_points", "obstacle_rank", "betti", "loop_parities", "heavy_loss", "z2_reduce",
           "open_free_loops"]

Place = tuple[int, int]  # (robot id, place number)
XY = Mapping[Hashable, tuple[float, float]]


class PlacementHistory:
    """What the coordinator saw of every place (pure data, no I/O).

    >>> h = PlacementHistory()
    >>> h.observe({1: 0, 2: 0}, {1: [(2, 0.0)], 2: [(1, math.pi)]}, {1: [math.pi / 2]})
    >>> list(h.graph().edges()), round(h.bearing((2, 0), (1, 0)), 3), h.touch[(1, 0)]
    ([((1, 0), (2, 0))], 3.142, [1.5707963267948966])
    """

    def __init__(self) -> None:
        self._sum: dict[tuple[Place, Place], list[float]] = {}
        self._edges: set[frozenset[Place]] = set()
        self.touch: dict[Place, list[float]] = {}

    def observe(self, place: Mapping[int, int], readings: Mapping[int, Iterable[tuple[int, float]]],
                touch: Mapping[int, Iterable[float]] | None = None) -> None:
        """Record one tick of the robots in ``place`` (robot → place number).

        ``readings`` holds each robot's (neighbour, bearing θ^r_n rad, own frame) pairs;
        only robots standing still belong in ``place``, and a neighbour not in ``place`` is
        ignored. ``touch`` holds each robot's remembered contact directions (own frame).
        """
        for r, row in readings.items():
            pr = place.get(r)
            if pr is None:
                continue
            a = (r, pr)
            for n, b in row:
                pn = place.get(n)
                if pn is None or n == r:
                    continue
                key = (a, (n, pn))
                acc = self._sum.setdefault(key, [0.0, 0.0])
                acc[0] += math.cos(b)
                acc[1] += math.sin(b)
                if ((n, pn), a) in self._sum:
                    self._edges.add(frozenset(key))
        for r, dirs in (touch or {}).items():
            if r in place:
                self.touch[(r, place[r])] = list(dirs)

    def size(self) -> tuple[int, int]:
        """(links, places with touch): changes whenever the layout or the points could."""
        return len(self._edges), sum(1 for d in self.touch.values() if d)

    def places(self) -> set[Place]:
        """The places that have a mutual link so far."""
        return {p for e in self._edges for p in e}

    def graph(self) -> nx.Graph:
        """Places and their mutual links."""
        g = nx.Graph()
        g.add_edges_from(tuple(sorted(e)) for e in self._edges)
        return g

    def bearing(self, a: Place, b: Place) -> float:
        """Mean bearing of place ``b`` seen from place ``a`` (rad, a's frame)."""
        c, s = self._sum[(a, b)]
        return math.atan2(s, c)


def embed_places(history: PlacementHistory, graph: nx.Graph | None = None, length_weight: float = 0.05,
                 iterations: int = 200) -> dict[Place, tuple[float, float]]:
    """Positions of the places of each connected piece up to a similarity (module step 2).

    Links come out about 1 long where the bearings leave lengths free.

    >>> import math
    >>> pos = {1: (0.0, 0.0), 2: (1.0, 0.0), 3: (0.5, 0.8), 4: (1.5, 0.8)}
    >>> rot = {1: 0.3, 2: -1.0, 3: 2.0, 4: 0.7}
    >>> h = PlacementHistory()
    >>> links = {1: [2, 3], 2: [1, 3, 4], 3: [1, 2, 4], 4: [2, 3]}
    >>> bear = lambda a, c: math.atan2(pos[c][1] - pos[a][1], pos[c][0] - pos[a][0]) - rot[a]
    >>> h.observe({r: 0 for r in pos}, {a: [(c, bear(a, c)) for c in links[a]] for a in links})
    >>> xy = embed_places(h)
    >>> d = lambda i, j: math.dist(xy[(i, 0)], xy[(j, 0)])
    >>> round(d(1, 4) / d(1, 2), 3) == round(math.dist(pos[1], pos[4]), 3)
    True
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import lsqr

    graph = history.graph() if graph is None else graph
    out: dict[Place, tuple[float, float]] = {}
    for comp in nx.connected_components(graph):
        nodes = sorted(comp)
        k = {v: i for i, v in enumerate(nodes)}
        n = len(nodes)
        if n == 1:
            out[nodes[0]] = (0.0, 0.0)
            continue
        links = sorted(tuple(sorted(e)) for e in graph.subgraph(nodes).edges())
        delta = {(a, b): history.bearing(a, b) - history.bearing(b, a) + math.pi for a, b in links}
        # frames: spanning tree start, then power iteration of the phase matrix
        phi = {nodes[0]: 0.0}
        for a, b in nx.bfs_edges(graph.subgraph(nodes), nodes[0]):
            d = delta[(a, b)] if (a, b) in delta else -delta[(b, a)]
            phi[b] = phi[a] + d
        z = np.array([cmath.exp(1j * phi[v]) for v in nodes])
        rows = [k[b] for a, b in links] + [k[a] for a, b in links]
        cols = [k[a] for a, b in links] + [k[b] for a, b in links]
        vals = [cmath.exp(1j * delta[e]) for e in links] + [cmath.exp(-1j * delta[e]) for e in links]
        hm = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        for _ in range(iterations):
            w = hm @ z
            z = w / np.where(np.abs(w) > 1e-12, np.abs(w), 1.0)
        phase = np.angle(z)
        # positions: normals of the link directions, weak unit lengths, p(first) = 0
        r_i, c_i, v_i, rhs = [], [], [], []
        row = 0
        for a, b in links:
            u = cmath.exp(1j * (phase[k[a]] + history.bearing(a, b))) - cmath.exp(1j * (phase[k[b]] + history.bearing(b, a)))
            t = cmath.phase(u)
            cx, sx = math.cos(t), math.sin(t)
            ia, ib = 2 * k[a], 2 * k[b]
            for coef, w_ in ((( -sx, cx), 1.0), ((cx, sx), length_weight)):
                r_i += [row] * 4
                c_i += [ib, ib + 1, ia, ia + 1]
                v_i += [w_ * coef[0], w_ * coef[1], -w_ * coef[0], -w_ * coef[1]]
                rhs.append(0.0 if w_ == 1.0 else length_weight)
                row += 1
        r_i += [row, row + 1]
        c_i += [0, 1]
        v_i += [1.0, 1.0]
        rhs += [0.0, 0.0]
        a_m = sp.csr_matrix((v_i, (r_i, c_i)), shape=(row + 2, 2 * n))
        p = lsqr(a_m, np.array(rhs), atol=1e-10, btol=1e-10, iter_lim=20 * n)[0].reshape(n, 2)
        out.update({v: (float(p[k[v], 0]), float(p[k[v], 1])) for v in nodes})
    return out


def obstacle_points(history: PlacementHistory, xy: XY, graph: nx.Graph, offset: float = 0.1) -> np.ndarray:
    """Points ``offset`` out from every laid-out place in each direction it touched.

    The directions are turned into the layout's frame through the place's links.
    """
    pts = []
    for place, dirs in history.touch.items():
        if not dirs or place not in xy or place not in graph:
            continue
        # the place's frame rotation in the layout: mean over its links of (layout angle − bearing)
        z = 0j
        for nb in graph.neighbors(place):
            if nb in xy:
                ang = math.atan2(xy[nb][1] - xy[place][1], xy[nb][0] - xy[place][0])
                z += cmath.exp(1j * (ang - history.bearing(place, nb)))
        if abs(z) < 1e-9:
            continue
        rot = cmath.phase(z)
        for d in dirs:
            pts.append((xy[place][0] + offset * math.cos(d + rot), xy[place][1] + offset * math.sin(d + rot)))
    return np.array(pts, float).reshape(-1, 2)


def void_points(xy: XY, graph: nx.Graph, clearance: float = 1.0, spacing: float = 0.4) -> np.ndarray:
    """Grid points of the layout farther than ``clearance`` from every place (obstacle evidence
    without a touch).

    Hole-less coverage (§3.3) leaves no point of the covered region farther than about
    r_v/√3 from a robot (a point of a triangle with sides under r_v is within its
    circumradius of a corner), and every region a map loop goes round was covered at some
    cycle. A point of the layout far from every place the swarm ever stood at is therefore
    inside an obstacle, or outside the explored region, where no loop of the map goes. Links
    are about 1 long in the layout, so a ``clearance`` of 1 is about 1.7 times that bound.
    Only the largest connected piece of the history is used (each piece has its own frame).

    >>> ring = [(math.cos(k * math.pi / 6) * 2, math.sin(k * math.pi / 6) * 2) for k in range(12)]
    >>> xy = {(k, 0): p for k, p in enumerate(ring)}
    >>> g = nx.cycle_graph([(k, 0) for k in range(12)])
    >>> pts = void_points(xy, g)
    >>> r = np.hypot(pts[:, 0], pts[:, 1])  # the middle of the ring, and the bounding box's corners
    >>> int(np.sum(r < 1.0)) > 0, bool(np.all((r < 1.0) | (r > 2.5)))
    (True, True)
    """
    from scipy.spatial import cKDTree

    pieces = [c for c in nx.connected_components(graph) if all(v in xy for v in c)]
    if not pieces:
        return np.zeros((0, 2))
    places = np.array([xy[v] for v in max(pieces, key=len)], float)
    lo, hi = places.min(axis=0), places.max(axis=0)
    gx, gy = np.meshgrid(np.arange(lo[0], hi[0] + spacing, spacing), np.arange(lo[1], hi[1] + spacing, spacing))
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    dist, _ = cKDTree(places).query(grid)
    return grid[dist > clearance]


def crossing_cochains(edges: Iterable[tuple[Hashable, Hashable]], xy: XY, points: np.ndarray) -> dict[frozenset, int]:
    """Per edge, the bitset of points whose ray towards +x the edge crosses.

    >>> xy = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (1.0, 1.0), 3: (0.0, 1.0)}
    >>> c = crossing_cochains([(0, 1), (1, 2), (2, 3), (3, 0)], xy, np.array([[0.5, 0.5], [2.0, 0.5]]))
    >>> [c[frozenset(e)] for e in [(0, 1), (1, 2), (2, 3), (3, 0)]]
    [0, 1, 0, 0]
    """
    out: dict[frozenset, int] = {}
    px, py = points[:, 0], points[:, 1]
    for a, b in edges:
        (xa, ya), (xb, yb) = xy[a], xy[b]
        straddle = (ya > py) != (yb > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = xa + (py - ya) * (xb - xa) / (yb - ya)
        hit = straddle & (xc > px)
        out[frozenset((a, b))] = int.from_bytes(np.packbits(hit, bitorder="little").tobytes(), "little")
    return out


def cluster_points(points: np.ndarray, link: float = 0.35, min_points: int = 3) -> list[int]:
    """Bitsets of the groups of points chained by gaps under ``link`` (``min_points`` or more).

    One obstacle leaves many touch points along its sides; a stray one (a bump while
    passing another robot) stands alone and is left out.

    >>> cluster_points(np.array([[0, 0], [0.2, 0], [0.4, 0], [3, 3]]))
    [7]
    """
    from scipy.spatial import cKDTree

    g = nx.Graph()
    g.add_nodes_from(range(len(points)))
    if len(points):
        g.add_edges_from(cKDTree(points).query_pairs(link))
    out = []
    for comp in sorted(nx.connected_components(g), key=min):
        if len(comp) >= min_points:
            out.append(sum(1 << i for i in comp))
    return out


def z2_reduce(v: int, pivots: Mapping[int, int]) -> int:
    """``v`` (a Z2 vector as a bitset) reduced by ``pivots`` (top bit → vector with that top bit).

    >>> z2_reduce(0b110, {2: 0b101}), z2_reduce(0b101, {2: 0b101})
    (3, 0)
    """
    while v:
        p = pivots.get(v.bit_length() - 1)
        if p is None:
            return v
        v ^= p
    return 0


def _insert(v: int, pivots: dict[int, int]) -> bool:
    v = z2_reduce(v, pivots)
    if v:
        pivots[v.bit_length() - 1] = v
    return bool(v)


def graph_triangles(graph: nx.Graph) -> list[tuple[Hashable, Hashable, Hashable]]:
    """The 3-cliques of ``graph``, each once.

    >>> len(graph_triangles(nx.complete_graph(4)))
    4
    """
    order = {v: n for n, v in enumerate(sorted(graph.nodes(), key=repr))}
    out = []
    for a in graph:
        up = [b for b in graph.neighbors(a) if order[b] > order[a]]
        out += [(a, b, c) for b, c in itertools.combinations(up, 2) if graph.has_edge(b, c)]
    return out


def in_triangles(sub: nx.Graph, cochain: Mapping[frozenset, int]) -> int:
    """Bitset of the points inside a 2-simplex of ``sub`` (no obstacle can be there).

    >>> xy = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (0.0, 1.0)}
    >>> K = nx.complete_graph(3)
    >>> in_triangles(K, crossing_cochains(K.edges(), xy, np.array([[0.2, 0.2], [0.9, 0.9]])))
    1
    """
    mask = 0
    for a, b, c in graph_triangles(sub):
        mask |= cochain[frozenset((a, b))] ^ cochain[frozenset((b, c))] ^ cochain[frozenset((a, c))]
    return mask


def enclosed_points(sub: nx.Graph, cochain: Mapping[frozenset, int], mask: int = -1) -> int:
    """Bitset of the points (in ``mask``) that some loop of ``sub`` goes round.

    A point is gone round by some Z2 combination of loops exactly when one loop of a cycle
    basis goes round it, so this does not depend on the basis.

    >>> sq = nx.cycle_graph(4)
    >>> enclosed_points(sq, {frozenset(e): (0b101 if e == (1, 2) else 0) for e in sq.edges()})
    5
    """
    out = 0
    for v in loop_parities(sub, cochain, mask):
        out |= v
    return out


def obstacle_rank(sub: nx.Graph, cochain: Mapping[frozenset, int], mask: int = -1) -> int:
    """Rank of the obstacle parities over the loops of ``sub`` (the bits in ``mask`` only):
    how many independent loops go round different sets of points.

    >>> sq = nx.cycle_graph(4)
    >>> obstacle_rank(sq, {frozenset(e): (1 if e == (1, 2) else 0) for e in sq.edges()})
    1
    """
    found: dict[int, int] = {}
    for v in loop_parities(sub, cochain, mask):
        _insert(v, found)
    return len(found)


def loop_parities(sub: nx.Graph, cochain: Mapping[frozenset, int], mask: int = -1) -> list[int]:
    """The obstacle parities (bitsets of points gone round) of the loops of a cycle basis of ``sub``.

    >>> sq = nx.cycle_graph(4)
    >>> loop_parities(sq, {frozenset(e): (0b11 if e == (1, 2) else 0) for e in sq.edges()})
    [3]
    """
    out = []
    for cycle in nx.cycle_basis(sub):
        v = 0
        for a, b in zip(cycle, cycle[1:] + cycle[:1]):
            v ^= cochain[frozenset((a, b))]
        out.append(v & mask)
    return out


def heavy_loss(before: Iterable[int], after: Iterable[int], min_lost: int = 2, max_dim: int = 14) -> bool:
    """Whether going from loops with parities ``before`` to a subset of them, ``after``,
    loses a way of going round obstacle points that no small error explains.

    The parities span spaces V' ⊆ V. Each class of V/V' other than V' itself is a set of
    loops that is lost; it counts when every loop in it goes round at least ``min_lost``
    points. Two loops round two obstacles merging into one loop round both lose the class
    of either obstacle alone (both its members are heavy), which the union of the points
    gone round does not see; a loop through the point cloud of one obstacle, which a layout
    error can draw, only splits off a light class. Above ``max_dim`` dimensions only the
    union is compared.

    >>> L, R = 0b0111, 0b111000
    >>> heavy_loss([L, R], [L ^ R]), heavy_loss([L, L ^ 0b1], [L]), heavy_loss([L], [])
    (True, False, True)
    >>> heavy_loss([0b1], [])
    False
    """
    before, after = [v for v in before if v], [v for v in after if v]
    sub: dict[int, int] = {}
    for v in after:
        _insert(v, sub)
    quotient: dict[int, int] = {}
    for v in before:
        w = z2_reduce(v, sub)
        if w:
            _insert(w, quotient)
    if not quotient:
        return False
    if len(quotient) + len(sub) > max_dim:
        union_before = union_after = 0
        for v in before:
            union_before |= v
        for v in after:
            union_after |= v
        return (union_before & ~union_after).bit_count() >= min_lost
    q, b = list(quotient.values()), list(sub.values())
    span_b = [0]
    for v in b:
        span_b += [x ^ v for x in span_b]
    for mask in range(1, 1 << len(q)):
        c = 0
        for i, v in enumerate(q):
            if mask >> i & 1:
                c ^= v
        if min((c ^ x).bit_count() for x in span_b) >= min_lost:
            return True
    return False


def betti(sub: nx.Graph) -> tuple[int, int]:
    """β0, β1 (Z2) of the clique complex of ``sub`` up to its 2-simplices.

    >>> betti(nx.cycle_graph(5)), betti(nx.complete_graph(3))
    ((1, 1), (1, 0))
    """
    tri = [frozenset(t) for t in graph_triangles(sub)]
    return nx.number_connected_components(sub), z2_beta1(set(sub), [frozenset(e) for e in sub.edges()], tri)


def open_free_loops(
    graph: nx.Graph,
    kept: Collection[Hashable],
    cochain: Mapping[frozenset, int],
    g: Mapping[Hashable, float] | None = None,
    protected: Collection[Hashable] = (),
    min_lost: int = 2,
    merge_rule: bool = False,
    allow: Callable[[nx.Graph], bool] | None = None,
) -> set[Hashable]:
    """Drop map vertices on loops that go round no obstacle point.

    A vertex goes when that keeps the map's β0, lowers its β1 and leaves fewer than
    ``min_lost`` of the points the map's loops went round outside every loop (one point
    alone is a bump or a layout error next to a map edge that hugs an obstacle: mapping-quick
    seed 5). Repeated, lowest ``g`` first, until no vertex can go.

    Parameters
    ----------
    graph : networkx.Graph
        The links among the map's robots (its clique complex is the map's Rips complex).
    kept : Collection[Hashable]
        The map's robots.
    cochain : Mapping[frozenset, int]
        :func:`crossing_cochains` of the edges of ``graph``.
    g : Mapping[Hashable, float], optional
        Wavefront distance; lower ``g`` (nearer an obstacle) is tried first.
    protected : Collection[Hashable]
        Robots never removed.
    min_lost : int
        Fewest enclosed points whose loss keeps a loop.
    merge_rule : bool
        Also keep a vertex whose removal merges loops round different obstacles into one
        (:func:`heavy_loss`); without it only points no loop goes round any more count.
    allow : callable, optional
        A further test of each removal, given the map's graph after it.

    Returns
    -------
    set
        The map's robots after the removals.

    Examples
    --------
    Two squares sharing robot 0; only the right one holds obstacle points.

    >>> xy = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1), 4: (-1, 0), 5: (-1, 1), 6: (0, 1.1)}
    >>> G = nx.Graph([(0, 1), (1, 2), (2, 3), (3, 0), (0, 4), (4, 5), (5, 6), (6, 0)])
    >>> c = crossing_cochains(G.edges(), xy, np.array([[0.5, 0.5], [0.6, 0.5]]))
    >>> sorted(open_free_loops(G, set(G), c))
    [0, 1, 2, 3, 5, 6]
    """
    dist = g or {}
    current = {v for v in kept if v in graph}
    sub = graph.subgraph(current)
    mask = ~in_triangles(sub, cochain)
    frozen = set(protected)
    beta0, beta1 = betti(sub)
    support = enclosed_points(sub, cochain, mask)
    changed = True
    while changed and beta1 > 0:
        changed = False
        for v in sorted(current - frozen, key=lambda u: (dist.get(u, 0.0), repr(u))):
            trial = graph.subgraph(current - {v})
            b0, b1 = betti(trial)
            if b0 != beta0 or b1 >= beta1:
                continue
            left = enclosed_points(trial, cochain, mask)
            if merge_rule:
                if heavy_loss(loop_parities(graph.subgraph(current), cochain, mask), loop_parities(trial, cochain, mask), min_lost):
                    continue
            elif (support & ~left).bit_count() >= min_lost:
                continue
            if allow is not None and not allow(trial):
                continue
            current, beta1, support, changed = current - {v}, b1, left, True
            break
    return current | (set(kept) - set(graph))
