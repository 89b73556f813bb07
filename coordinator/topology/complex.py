"""Abstract simplicial complexes over hashable vertex IDs.

Implements Definition 1 of the dissertation (R. Ramaithitima, "Sensor-Based Topological
Coverage and Mapping Algorithms for Resource-Constrained Robot Swarms", dissertation §2.1.1):
a collection of finite vertex sets closed under taking faces. Vertices are any hashables
(robot IDs, landmark IDs, observations). Every simplex is stored once per dimension with an
integer index, the indices of its codimension-1 faces and of its codimension-1 cofaces, so
"which triangles contain this edge" is a list lookup and the homology code
(:mod:`coordinator.topology.homology`) works on integer arrays without hashing.

>>> K = SimplicialComplex([(1, 2, 3), (3, 4)])
>>> K.dim, len(K.vertices()), len(K.edges()), len(K.triangles())
(2, 4, 4, 1)
>>> K.cofaces((1, 2))
[frozenset({1, 2, 3})]
>>> frozenset({2, 3}) in K, (1, 4) in K
(True, False)
"""

from __future__ import annotations

import itertools
import logging
from array import array
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInput

__all__ = ["SimplicialComplex", "Simplex"]

logger = logging.getLogger(__name__)

Simplex = frozenset  # a simplex is the frozenset of its vertices


def _ordered(simplex: Iterable[Hashable]) -> tuple[Hashable, ...]:
    """Vertices of ``simplex`` without repeats, in the order given (deterministic faces)."""
    if isinstance(simplex, (str, bytes)):
        raise InvalidInput(f"simplex {simplex!r} is a string; pass an iterable of vertex IDs")
    try:
        verts = tuple(dict.fromkeys(simplex))
    except TypeError as exc:  # not iterable, or unhashable vertices
        raise InvalidInput(f"simplex {simplex!r} is not an iterable of hashable vertex IDs") from exc
    if not verts:
        raise InvalidInput("empty simplex: a simplex needs at least one vertex")
    return verts


class SimplicialComplex:
    """A finite abstract simplicial complex, closed under faces (dissertation §2.1.1, Def. 1).

    Parameters
    ----------
    simplices : iterable of iterables of hashable, optional
        Simplices to insert; each is closed under faces on insertion.
    max_dim : int or None, optional
        Truncation dimension. A simplex of higher dimension contributes its faces of
        dimension ``max_dim`` (the ``max_dim``-skeleton of its closure). ``None`` (default)
        keeps every dimension.

    Notes
    -----
    Storage per dimension ``k``: the list of simplices (insertion order), a dict from simplex
    to index, a flat array of face indices (``k + 1`` per simplex, into dimension ``k - 1``)
    and a list of coface indices (into dimension ``k + 1``). Insertion of a ``k``-simplex costs
    O(2^(k+1)) dict look-ups at worst, a coface query O(number of cofaces).

    Examples
    --------
    >>> K = SimplicialComplex([("a", "b", "c", "d")], max_dim=2)
    >>> K.f_vector(), K.euler_characteristic()
    ([4, 6, 4], 2)
    """

    def __init__(self, simplices: Iterable[Iterable[Hashable]] = (), max_dim: int | None = None) -> None:
        if max_dim is not None and (not isinstance(max_dim, int) or max_dim < 0):
            raise InvalidInput(f"max_dim={max_dim!r}: use None or an integer >= 0")
        self._max_dim = max_dim
        self._simp: list[list[frozenset[Any]]] = []
        self._idx: list[dict[frozenset[Any], int]] = []
        self._faces: list[array[int]] = []
        self._cof: list[list[list[int]]] = []
        for s in simplices:
            self.add(s)

    # ------------------------------------------------------------------ building
    def _ensure_dim(self, k: int) -> None:
        while len(self._simp) <= k:
            self._simp.append([])
            self._idx.append({})
            self._faces.append(array("q"))
            self._cof.append([])

    def _append(self, k: int, fs: frozenset[Any], fids: Sequence[int]) -> int:
        """Store a new ``k``-simplex whose faces (indices ``fids``) are already present."""
        idx = len(self._simp[k])
        self._simp[k].append(fs)
        self._idx[k][fs] = idx
        self._cof[k].append([])
        if k:
            self._faces[k].extend(fids)
            cof = self._cof[k - 1]
            for f in fids:
                cof[f].append(idx)
        return idx

    def _insert(self, verts: tuple[Hashable, ...]) -> int:
        k = len(verts) - 1
        fs = frozenset(verts)
        self._ensure_dim(k)
        idx = self._idx[k].get(fs)
        if idx is not None:
            return idx
        fids = [self._insert(verts[:i] + verts[i + 1 :]) for i in range(k + 1)] if k else []
        return self._append(k, fs, fids)

    def add(self, simplex: Iterable[Hashable]) -> None:
        """Insert ``simplex`` and all its faces (no-op for simplices already present).

        Parameters
        ----------
        simplex : iterable of hashable
            Vertex IDs; repeats are ignored. Above ``max_dim`` only the ``max_dim``-faces
            are inserted.

        Raises
        ------
        InvalidInput
            If ``simplex`` is empty, a string, or holds unhashable items.
        """
        verts = _ordered(simplex)
        if self._max_dim is not None and len(verts) > self._max_dim + 1:
            for sub in itertools.combinations(verts, self._max_dim + 1):
                self._insert(sub)
        else:
            self._insert(verts)

    @classmethod
    def _from_cliques(
        cls,
        labels: Sequence[Hashable],
        higher: Sequence[set[int]],
        max_dim: int | None,
        accept: Callable[[tuple[int, ...]], bool] | None = None,
    ) -> SimplicialComplex:
        """Clique (flag) complex of a graph given by forward adjacency (bulk construction).

        ``labels[i]`` is vertex ``i``; ``higher[i]`` holds the neighbours ``j > i``. Simplices of
        dimension >= 2 are kept only if ``accept(indices)`` is true (all if ``accept`` is None)
        and all their faces were kept.
        """
        K = cls(max_dim=max_dim)
        top = max_dim if max_dim is not None else len(labels)
        K._ensure_dim(0)
        level: dict[tuple[int, ...], int] = {}
        for i, v in enumerate(labels):
            level[(i,)] = K._append(0, frozenset((v,)), ())
        lab = labels.__getitem__
        k = 1
        while level and k <= top:
            nxt: dict[tuple[int, ...], int] = {}
            K._ensure_dim(k)
            simp, index, faces, cof, cof_below = K._simp[k], K._idx[k], K._faces[k], K._cof[k], K._cof[k - 1]
            check = accept if k >= 2 else None
            for t, tid in level.items():
                cand = higher[t[0]].intersection(*[higher[u] for u in t[1:]]) if k > 1 else higher[t[0]]
                for w in sorted(cand):
                    s = t + (w,)
                    if check is not None and not check(s):
                        continue
                    if k == 1:  # vertex i has index i
                        fids = [w, tid]
                    elif k == 2:
                        fids = [level.get((t[1], w)), level.get((t[0], w)), tid]
                    else:
                        fids = [level.get(s[:i] + s[i + 1 :]) for i in range(k)] + [tid]
                    if None in fids:
                        continue
                    fs = frozenset(map(lab, s))
                    idx = len(simp)
                    simp.append(fs)
                    index[fs] = idx
                    cof.append([])
                    faces.extend(fids)  # type: ignore[arg-type]
                    for f in fids:
                        cof_below[f].append(idx)  # type: ignore[index]
                    nxt[s] = idx
            level = nxt
            k += 1
        while K._simp and not K._simp[-1]:
            K._simp.pop(), K._idx.pop(), K._faces.pop(), K._cof.pop()
        return K

    @classmethod
    def from_graph_cliques(cls, G: nx.Graph, max_dim: int | None = 2) -> SimplicialComplex:
        """Clique (flag) complex of a networkx graph: every ``k+1``-clique is a ``k``-simplex.

        Parameters
        ----------
        G : networkx.Graph
            Undirected graph; nodes become vertices, self-loops are ignored.
        max_dim : int or None, optional
            Highest dimension built (default 2, as the Rips complex of dissertation §3.2).

        Returns
        -------
        SimplicialComplex

        Examples
        --------
        >>> SimplicialComplex.from_graph_cliques(nx.complete_graph(4)).f_vector()
        [4, 6, 4]
        """
        labels = list(G.nodes)
        pos = {v: i for i, v in enumerate(labels)}
        higher: list[set[int]] = [set() for _ in labels]
        for a, b in G.edges:
            i, j = pos[a], pos[b]
            if i != j:
                higher[min(i, j)].add(max(i, j))
        return cls._from_cliques(labels, higher, max_dim)

    def copy(self) -> SimplicialComplex:
        """Independent copy of the complex."""
        return self.induced(self.vertices())

    # ------------------------------------------------------------------ queries
    @property
    def max_dim(self) -> int | None:
        """Truncation dimension given at construction (None: untruncated)."""
        return self._max_dim

    @property
    def dim(self) -> int:
        """Dimension of the complex (largest simplex dimension; -1 when empty)."""
        for k in range(len(self._simp) - 1, -1, -1):
            if self._simp[k]:
                return k
        return -1

    def vertices(self) -> list[Hashable]:
        """Vertex IDs in insertion order."""
        return [next(iter(s)) for s in self._simp[0]] if self._simp else []

    def simplices(self, dim: int) -> list[frozenset[Any]]:
        """All ``dim``-simplices in index order (an empty list beyond ``self.dim``)."""
        return list(self._simp[dim]) if 0 <= dim < len(self._simp) else []

    def edges(self) -> list[frozenset[Any]]:
        """All 1-simplices."""
        return self.simplices(1)

    def triangles(self) -> list[frozenset[Any]]:
        """All 2-simplices."""
        return self.simplices(2)

    def count(self, dim: int) -> int:
        """Number of ``dim``-simplices."""
        return len(self._simp[dim]) if 0 <= dim < len(self._simp) else 0

    def f_vector(self) -> list[int]:
        """Numbers of simplices per dimension ``0..dim``."""
        return [self.count(k) for k in range(self.dim + 1)]

    def euler_characteristic(self) -> int:
        """Alternating sum of the f-vector."""
        return sum((-1) ** k * n for k, n in enumerate(self.f_vector()))

    def __contains__(self, simplex: object) -> bool:
        try:
            fs = frozenset(simplex)  # type: ignore[call-overload]
        except TypeError:
            return False
        k = len(fs) - 1
        return 0 <= k < len(self._idx) and fs in self._idx[k]

    def __len__(self) -> int:
        return sum(len(s) for s in self._simp)

    def __iter__(self) -> Iterator[frozenset[Any]]:
        for level in self._simp:
            yield from level

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SimplicialComplex):
            return NotImplemented
        return self.f_vector() == other.f_vector() and all(
            set(self._idx[k]) == set(other._idx[k]) for k in range(self.dim + 1)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"SimplicialComplex(f_vector={self.f_vector()}, max_dim={self._max_dim})"

    def index(self, simplex: Iterable[Hashable]) -> int:
        """Index of ``simplex`` within ``self.simplices(dim)``.

        Raises
        ------
        KeyError
            If the simplex is not in the complex.
        """
        fs = frozenset(simplex)
        k = len(fs) - 1
        if 0 <= k < len(self._idx) and fs in self._idx[k]:
            return self._idx[k][fs]
        raise KeyError(f"simplex {set(fs)!r} is not in the complex")

    def faces(self, simplex: Iterable[Hashable]) -> list[frozenset[Any]]:
        """Codimension-1 faces of ``simplex`` (empty for a vertex)."""
        fs = frozenset(simplex)
        k = len(fs) - 1
        i = self.index(fs)
        if k == 0:
            return []
        return [self._simp[k - 1][f] for f in self._faces[k][i * (k + 1) : (i + 1) * (k + 1)]]

    def cofaces(self, simplex: Iterable[Hashable], dim: int | None = None) -> list[frozenset[Any]]:
        """Simplices of dimension ``dim`` that contain ``simplex``.

        Parameters
        ----------
        simplex : iterable of hashable
            A simplex of the complex.
        dim : int, optional
            Dimension of the cofaces wanted (default: one more than the simplex's). For
            ``dim`` equal to the simplex's own dimension the result is ``[simplex]``.

        Returns
        -------
        list of frozenset
            The cofaces, in index order; ``[]`` when there are none.

        Raises
        ------
        KeyError
            If ``simplex`` is not in the complex.

        Examples
        --------
        >>> K = SimplicialComplex([(0, 1, 2), (0, 1, 3)])
        >>> sorted(sorted(t) for t in K.cofaces((0, 1)))
        [[0, 1, 2], [0, 1, 3]]
        >>> len(K.cofaces((0,), dim=2))
        2
        """
        fs = frozenset(simplex)
        k = len(fs) - 1
        ids = [self.index(fs)]
        target = k + 1 if dim is None else dim
        if target < k:
            raise InvalidInput(f"dim={dim}: cofaces of a {k}-simplex have dimension >= {k}")
        for d in range(k, target):
            if d >= len(self._cof):
                return []
            cof = self._cof[d]
            ids = sorted({c for i in ids for c in cof[i]})
            if not ids:
                return []
        return [self._simp[target][i] for i in ids]

    def coface_indices(self, dim: int, i: int) -> list[int]:
        """Indices (into dimension ``dim + 1``) of the cofaces of the ``i``-th ``dim``-simplex."""
        return list(self._cof[dim][i])

    def coface_index_lists(self, dim: int) -> list[list[int]]:
        """Coface indices of every ``dim``-simplex (the internal lists: read them, do not mutate)."""
        return self._cof[dim] if 0 <= dim < len(self._cof) else []

    def face_index_array(self, dim: int) -> NDArray[np.int64]:
        """Face indices of every ``dim``-simplex as an ``(count(dim), dim + 1)`` int64 array.

        Row ``i`` lists the indices, in ``simplices(dim - 1)``, of the faces of the ``i``-th
        ``dim``-simplex. Used by the homology code; ``dim`` must be >= 1.
        """
        if dim < 1:
            raise InvalidInput(f"dim={dim}: face arrays exist for dimensions >= 1")
        if dim >= len(self._faces):
            return np.zeros((0, dim + 1), dtype=np.int64)
        return np.frombuffer(self._faces[dim], dtype=np.int64).copy().reshape(-1, dim + 1)

    def maximal_simplices(self) -> list[frozenset[Any]]:
        """Simplices that are faces of no other simplex (free / maximal simplices)."""
        return [s for k, level in enumerate(self._simp) for i, s in enumerate(level) if not self._cof[k][i]]

    # ------------------------------------------------------------------ derived complexes
    def induced(self, vertices: Iterable[Hashable]) -> SimplicialComplex:
        """Full subcomplex on ``vertices``: every simplex whose vertices all lie in the set.

        Examples
        --------
        >>> K = SimplicialComplex([(1, 2, 3), (3, 4)])
        >>> K.induced([1, 2, 4]).f_vector()
        [3, 1]
        """
        keep = set(vertices)
        L = SimplicialComplex(max_dim=self._max_dim)
        maps: list[dict[int, int]] = []
        for k, level in enumerate(self._simp):
            L._ensure_dim(k)
            mp: dict[int, int] = {}
            faces = self._faces[k]
            for i, s in enumerate(level):
                if k == 0:
                    if next(iter(s)) in keep:
                        mp[i] = L._append(0, s, ())
                    continue
                fids = [maps[k - 1].get(f) for f in faces[i * (k + 1) : (i + 1) * (k + 1)]]
                if all(f is not None for f in fids):
                    mp[i] = L._append(k, s, fids)  # type: ignore[arg-type]
            maps.append(mp)
        while L._simp and not L._simp[-1]:
            L._simp.pop(), L._idx.pop(), L._faces.pop(), L._cof.pop()
        return L

    def skeleton(self, dim: int) -> SimplicialComplex:
        """The ``dim``-skeleton (all simplices of dimension <= ``dim``)."""
        L = self.induced(self.vertices())
        del L._simp[dim + 1 :], L._idx[dim + 1 :], L._faces[dim + 1 :]
        del L._cof[dim + 1 :]
        if L._cof:
            L._cof[-1] = [[] for _ in L._cof[-1]]
        return L

    def graph(self) -> nx.Graph:
        """The 1-skeleton as a :class:`networkx.Graph` (nodes = vertices, edges = 1-simplices).

        Examples
        --------
        >>> G = SimplicialComplex([(1, 2, 3)]).graph()
        >>> G.number_of_nodes(), G.number_of_edges()
        (3, 3)
        """
        G = nx.Graph()
        G.add_nodes_from(self.vertices())
        G.add_edges_from(tuple(e) for e in self.edges())
        return G
