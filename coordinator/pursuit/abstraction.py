"""Abstract state space S = P/∼, γ, labelled frames and the adjacency M (dissertation §6.2).

Both partition engines (:mod:`.partition`, Algorithm 9 as written, and
:mod:`.partition_grouped`, the same partition computed group by group) report every
one-pursuer move p → q they examine as either

* *bijective*: ρ_{p,q} (Definition 9) is a bijection, given as a permutation σ from the local
  frame of p (its components sorted by lowest vertex) to that of q; or
* *non-bijective*: ρ_{p,q} as index pairs.

:func:`build_abstraction` turns those into the abstraction:

* γ (abstract state of every configuration) = connected components of the bijective moves
  (Definition 10; the conflict merging of Algorithm 9 line 12 is exactly this union);
* a labelling φ_p of the components of every p into the labels 0..k_s−1 of its state s,
  transported along a breadth-first spanning tree of the bijective moves;
* the monodromy group H_s: going round a loop of bijective moves can permute the components
  (e.g. two pursuers half-way round a cycle swap its two arcs; multisets make this common).
  The dissertation's labels are only defined up to H_s; planning works on H_s-orbits of label
  sets, which keeps it exact. Generators are g = φ_q ∘ σ ∘ φ_p⁻¹ ≠ id over all bijective moves;
* M: for every non-bijective move, ρ in labels (pairs (φ_p(i), φ_q(j))) stored once per
  (s, s′, ρ) — "the transition relation might not be unique if G consists of cycles".

Configurations are indexed by :class:`~.configuration.ConfigurationSpace` ranks; per-config
arrays are numpy (int32), and the heavy steps (components, spanning forest, de-duplication)
run in scipy / numpy.
"""

from __future__ import annotations

import logging
from array import array
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from .configuration import ConfigurationSpace
from .graph import PursuitGraph

__all__ = ["Abstraction", "MoveSink", "build_abstraction", "compose", "invert"]

logger = logging.getLogger(__name__)

Perm = tuple[int, ...]


def compose(a: Perm, b: Perm) -> Perm:
    """(a ∘ b)[i] = a[b[i]]."""
    return tuple(a[i] for i in b)


def invert(a: Perm) -> Perm:
    """Inverse permutation."""
    out = [0] * len(a)
    for i, j in enumerate(a):
        out[j] = i
    return tuple(out)


class MoveSink:
    """Collects the moves examined by a partition engine (interned permutations/relations)."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.perms: list[Perm] = []
        self.perm_id: dict[Perm, int] = {}
        self.rels: list[tuple[tuple[int, int], ...]] = []
        self.rel_id: dict[tuple[tuple[int, int], ...], int] = {}
        self.bp, self.bq, self.bs = array("q"), array("q"), array("i")
        self.np_, self.nq, self.nr = array("q"), array("q"), array("i")
        self.ncomp = array("h", [0]) * size

    def pid(self, perm: Perm) -> int:
        i = self.perm_id.get(perm)
        if i is None:
            i = self.perm_id[perm] = len(self.perms)
            self.perms.append(perm)
        return i

    def rid(self, rel: tuple[tuple[int, int], ...]) -> int:
        i = self.rel_id.get(rel)
        if i is None:
            i = self.rel_id[rel] = len(self.rels)
            self.rels.append(rel)
        return i


@dataclass
class Abstraction:
    """The abstraction of G^N (§6.2): γ, frames, M and monodromy.

    Attributes
    ----------
    graph : PursuitGraph
    n : int
        Number of pursuers N.
    space : ConfigurationSpace
    n_states : int
        |S|.
    gamma : numpy.ndarray (P,) int32
        Abstract state of every configuration rank.
    phi : numpy.ndarray (P,) int32
        Id (into ``perms``) of φ_p: local component index → label of γ(p).
    perms : list of tuple
        Interned permutations.
    k : numpy.ndarray (|S|,) int
        Number of components (labels) of every state.
    generators : dict[int, list[tuple]]
        Non-trivial monodromy generators (label permutations) per state.
    transitions : list of list of (int, int)
        ``transitions[s]`` = unique (s′, ρ id) of M(s, ·).
    rhos : list of tuple
        ρ in labels: ``rhos[id][i]`` = bitmask of the labels of s′ that label i of s meets.
    moves : dict of numpy arrays
        Non-bijective moves ``p``, ``q`` (ranks) with ``fwd``/``rev`` ρ ids, for refinement.
    stats : dict
    witnesses : dict[int, list[tuple[int, int]]]
        A few bijective moves (ranks) per state whose transport is a non-trivial monodromy
        element, used by refinement to build loops.
    """

    graph: PursuitGraph
    n: int
    space: ConfigurationSpace
    n_states: int
    gamma: np.ndarray
    phi: np.ndarray
    perms: list[Perm]
    k: np.ndarray
    generators: dict[int, list[Perm]]
    transitions: list[list[tuple[int, int]]]
    rhos: list[tuple[int, ...]]
    moves: dict[str, np.ndarray]
    stats: dict[str, float] = field(default_factory=dict)
    witnesses: dict[int, list[tuple[int, int]]] = field(default_factory=dict)

    def state_of(self, config: tuple[int, ...]) -> int:
        """γ(p) for a sorted tuple."""
        return int(self.gamma[self.space.rank(tuple(sorted(config)))])

    def labels_of(self, config: tuple[int, ...], comps: tuple[int, ...], contaminated: int) -> int:
        """Label set (bitmask) of the contaminated components of ``config`` in its state's frame."""
        phi = self.perms[int(self.phi[self.space.rank(tuple(sorted(config)))])]
        out = 0
        for i, m in enumerate(comps):
            if m & contaminated:
                out |= 1 << phi[i]
        return out


def _spanning_frames(
    size: int, bp: np.ndarray, bq: np.ndarray, bs: np.ndarray, labels: np.ndarray, perms: list[Perm], ncomp: np.ndarray, pid
) -> np.ndarray:
    """φ for every configuration by breadth-first transport from one root per state."""
    n_states = int(labels.max()) + 1 if size else 0
    _, roots = np.unique(labels, return_index=True)
    super_root = size
    rows = np.concatenate([bp, np.full(n_states, super_root, dtype=np.int64)])
    cols = np.concatenate([bq, roots.astype(np.int64)])
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(size + 1, size + 1)).tocsr()
    order, pred = breadth_first_order(graph, super_root, directed=False, return_predecessors=True)
    phi = np.empty(size, dtype=np.int32)
    ident_cache: dict[int, int] = {}
    for r in roots:
        k = int(ncomp[r])
        if k not in ident_cache:
            ident_cache[k] = pid(tuple(range(k)))
        phi[r] = ident_cache[k]
    order = order[1:]  # drop the super root
    par = pred[order]
    child_mask = par != super_root
    kids = order[child_mask].astype(np.int64)
    pars = par[child_mask].astype(np.int64)
    if len(kids):
        # tree edge (parent -> child): look it up among the stored moves, either orientation
        key_f = bp * size + bq
        key_r = bq * size + bp
        keys = np.concatenate([key_f, key_r])
        vals = np.concatenate([bs.astype(np.int64), -bs.astype(np.int64) - 1])
        srt = np.argsort(keys, kind="stable")
        keys, vals = keys[srt], vals[srt]
        q = pars * size + kids
        hit = np.searchsorted(keys, q)
        tree = vals[hit]
        del keys, vals, srt
        inv_cache: dict[int, int] = {}
        comp_cache: dict[tuple[int, int], int] = {}
        phi_l = phi.tolist()
        for child, parent, t in zip(kids.tolist(), pars.tolist(), tree.tolist()):
            if t >= 0:  # stored parent -> child as sigma: phi_child = phi_parent ∘ sigma^-1
                back = inv_cache.get(t)
                if back is None:
                    back = inv_cache[t] = pid(invert(perms[t]))
            else:  # stored child -> parent as sigma: phi_child = phi_parent ∘ sigma
                back = -t - 1
            a = phi_l[parent]
            key = (a, back)
            c = comp_cache.get(key)
            if c is None:
                c = comp_cache[key] = pid(compose(perms[a], perms[back]))
            phi_l[child] = c
        phi = np.asarray(phi_l, dtype=np.int32)
    return phi


def _unique_triples(a: np.ndarray, b: np.ndarray, c: np.ndarray, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique rows of (a, b, c) (non-negative ids < bound) and the inverse index."""
    a, b, c = a.astype(np.int64), b.astype(np.int64), c.astype(np.int64)
    bound = max(bound, 1)
    if bound ** 3 < 2**62:
        key = (a * bound + b) * bound + c
        uk, inverse = np.unique(key, return_inverse=True)
        uniq = np.stack([uk // (bound * bound), (uk // bound) % bound, uk % bound], axis=1)
        return uniq, inverse.reshape(-1)
    uniq, inverse = np.unique(np.stack([a, b, c], axis=1), axis=0, return_inverse=True)
    return uniq, inverse.reshape(-1)


def build_abstraction(graph: PursuitGraph, n: int, space: ConfigurationSpace, sink: MoveSink) -> Abstraction:
    """Partition, frames, monodromy and M from the moves a partition engine reported."""
    size = space.size
    bp = np.frombuffer(sink.bp, dtype=np.int64) if len(sink.bp) else np.zeros(0, np.int64)
    bq = np.frombuffer(sink.bq, dtype=np.int64) if len(sink.bq) else np.zeros(0, np.int64)
    bs = np.frombuffer(sink.bs, dtype=np.int32) if len(sink.bs) else np.zeros(0, np.int32)
    g = coo_matrix((np.ones(len(bp), dtype=np.int8), (bp, bq)), shape=(size, size)).tocsr()
    n_states, labels = connected_components(g, directed=False)
    del g
    labels = labels.astype(np.int32)
    perms = sink.perms
    phi = _spanning_frames(size, bp, bq, bs, labels, perms, np.frombuffer(sink.ncomp, dtype=np.int16), sink.pid)
    k = np.zeros(n_states, dtype=np.int64)
    ncomp = np.frombuffer(sink.ncomp, dtype=np.int16) if size else np.zeros(0, np.int16)
    k[labels] = ncomp
    # monodromy: g = phi_q ∘ sigma ∘ phi_p^-1 over every bijective move
    generators: dict[int, list[Perm]] = {}
    witnesses: dict[int, list[tuple[int, int]]] = {}
    if len(bp):
        uniq, inverse = _unique_triples(phi[bp], bs, phi[bq], len(perms))
        gen_id = np.full(len(uniq), -1, dtype=np.int64)
        gens: list[Perm] = []
        for u, (a, s, b) in enumerate(uniq.tolist()):
            pa, ps, pb = perms[a], perms[s], perms[b]
            gen = [0] * len(pa)
            for i in range(len(pa)):
                gen[pa[i]] = pb[ps[i]]
            if any(j != i for i, j in enumerate(gen)):
                gen_id[u] = len(gens)
                gens.append(tuple(gen))
        per_edge = gen_id[inverse]
        hit = per_edge >= 0
        if hit.any():
            idx = np.flatnonzero(hit)
            st_of = labels[bp[idx]]
            order = np.argsort(st_of, kind="stable")
            for e in idx[order].tolist():
                lst = witnesses.setdefault(int(labels[bp[e]]), [])
                if len(lst) < 8:
                    lst.append((int(bp[e]), int(bq[e])))
            pairs = np.unique(np.stack([labels[bp[hit]].astype(np.int64), per_edge[hit]], axis=1), axis=0)
            for st, gi in pairs.tolist():
                lst = generators.setdefault(int(st), [])
                if gens[gi] not in lst:
                    lst.append(gens[gi])
    # M: non-bijective moves in labels
    np_ = np.frombuffer(sink.np_, dtype=np.int64) if len(sink.np_) else np.zeros(0, np.int64)
    nq = np.frombuffer(sink.nq, dtype=np.int64) if len(sink.nq) else np.zeros(0, np.int64)
    nr = np.frombuffer(sink.nr, dtype=np.int32) if len(sink.nr) else np.zeros(0, np.int32)
    rho_id: dict[tuple[int, ...], int] = {}
    rhos: list[tuple[int, ...]] = []

    def intern(masks: tuple[int, ...]) -> int:
        i = rho_id.get(masks)
        if i is None:
            i = rho_id[masks] = len(rhos)
            rhos.append(masks)
        return i

    fwd = np.zeros(len(np_), dtype=np.int32)
    rev = np.zeros(len(np_), dtype=np.int32)
    if len(np_):
        uniq, inverse = _unique_triples(phi[np_], nr, phi[nq], max(len(perms), len(sink.rels)))
        f_ids = np.empty(len(uniq), dtype=np.int32)
        r_ids = np.empty(len(uniq), dtype=np.int32)
        for u, (a, r, b) in enumerate(uniq.tolist()):
            pa, pb = perms[a], perms[b]
            rel = sink.rels[r]
            kf = [0] * len(pa)
            kr = [0] * len(pb)
            for i, j in rel:
                kf[pa[i]] |= 1 << pb[j]
                kr[pb[j]] |= 1 << pa[i]
            f_ids[u] = intern(tuple(kf))
            r_ids[u] = intern(tuple(kr))
        fwd = f_ids[inverse]
        rev = r_ids[inverse]
    gp, gq = labels[np_], labels[nq]
    rows = np.concatenate([np.stack([gp, gq, fwd], axis=1), np.stack([gq, gp, rev], axis=1)]) if len(np_) else np.zeros((0, 3), np.int64)
    transitions: list[list[tuple[int, int]]] = [[] for _ in range(n_states)]
    if len(rows):
        for s, s2, r in np.unique(rows, axis=0).tolist():
            transitions[s].append((s2, r))
    moves = {"p": np_, "q": nq, "fwd": fwd, "rev": rev, "gp": gp, "gq": gq}
    stats = {
        "configurations": float(size),
        "bijective_moves": float(len(bp)),
        "nonbijective_moves": float(len(np_)),
        "abstract_states": float(n_states),
        "abstract_transitions": float(sum(len(t) for t in transitions)),
        "monodromy_states": float(len(generators)),
    }
    ab = Abstraction(graph, n, space, int(n_states), labels, phi, perms, k, generators, transitions, rhos, moves, stats)
    ab.witnesses = witnesses
    return ab
