"""Sparse Z2 linear algebra for boundary matrices (no dense matrices).

The homology computations of dissertation §2.1.1–2.1.2 and §3.3.3 (R. Ramaithitima) reduce
to ranks and kernels of boundary maps d_k over Z2. Two tools live here:

* :func:`reduce_columns` — the standard column reduction with columns stored as Python
  ints used as bitsets (bit ``i`` set = row ``i`` non-zero) and XOR as column addition; the
  pivot of a column is its highest set bit. Optional tracking of the column operations
  (the V matrix) yields a kernel basis.
* :func:`cycle_space` — the kernel of d_k restricted to a set of k-cells, computed by
  exact pre-elimination before any column reduction: (i) a cell with a free face (a face in
  no other live cell) is in no cycle, so it is dropped, and (ii) two cells sharing a face
  that lies in exactly those two cells have equal coefficients in every cycle, so the
  connected components of the "shares a face of degree 2" graph are merged into single
  cells (a whole component dies with any member that has a free face). Each round is
  vectorised with numpy/scipy and keeps only the incidences with faces of degree >= 3,
  so later rounds work on a compressed problem; what is left when no face of degree 1
  or 2 remains (cells around hollow tetrahedra and the like) goes to
  :func:`reduce_columns`.

>>> reduce_columns([0b011, 0b110, 0b101]).rank
2
>>> import numpy as np
>>> tetra = np.array([[0, 1, 2], [0, 3, 4], [1, 3, 5], [2, 4, 5]])  # 4 triangles, 6 edges
>>> cycle_space(tetra, 6)[0]
1
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["Reduction", "reduce_columns", "cycle_space", "components", "bits_from_indices", "indices_from_bits"]

logger = logging.getLogger(__name__)


@dataclass
class Reduction:
    """Result of :func:`reduce_columns`.

    Attributes
    ----------
    reduced : list[int]
        Reduced columns (bitsets); zero columns are kernel directions.
    pivots : dict[int, int]
        Pivot row -> index of the column that owns it.
    kernel : list[int]
        With ``track=True``: for each zero column, the bitset of original columns summing to
        zero (a kernel basis). Empty otherwise.
    """

    reduced: list[int]
    pivots: dict[int, int]
    kernel: list[int] = field(default_factory=list)

    @property
    def rank(self) -> int:
        """Rank of the matrix (number of pivots)."""
        return len(self.pivots)


def reduce_columns(columns: list[int], track: bool = False) -> Reduction:
    """Standard Z2 column reduction of a sparse matrix with bitset columns.

    Parameters
    ----------
    columns : list[int]
        Column ``j`` as a bitset of its non-zero rows.
    track : bool, optional
        Also record the column operations and return a kernel basis (default False).

    Returns
    -------
    Reduction

    Notes
    -----
    Left to right, a column is added to by the earlier column with the same pivot until its
    pivot is new or it vanishes. XOR of Python ints runs in C, so a column addition costs
    O(rows / 64) machine words.

    References
    ----------
    .. [1] H. Edelsbrunner, J. Harer, "Computational Topology", VII.1 (reduction algorithm).

    Examples
    --------
    Boundary of the hollow triangle (edges 01, 12, 02 as columns over vertices 0, 1, 2):

    >>> r = reduce_columns([0b011, 0b110, 0b101], track=True)
    >>> r.rank, r.kernel
    (2, [7])
    """
    reduced = list(columns)
    pivots: dict[int, int] = {}
    ops = [1 << j for j in range(len(columns))] if track else []
    kernel: list[int] = []
    for j, col in enumerate(reduced):
        v = ops[j] if track else 0
        while col:
            low = col.bit_length() - 1
            k = pivots.get(low)
            if k is None:
                pivots[low] = j
                break
            col ^= reduced[k]
            if track:
                v ^= ops[k]
        reduced[j] = col
        if track:
            ops[j] = v
            if not col:
                kernel.append(v)
    return Reduction(reduced, pivots, kernel)


def bits_from_indices(indices: NDArray[np.int64] | list[int], n: int) -> int:
    """Bitset (Python int) with the bits ``indices`` set; ``n`` bounds the indices."""
    mask = np.zeros(max(n, 1), dtype=bool)
    mask[np.asarray(indices, dtype=np.int64)] = True
    return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")


def indices_from_bits(bits: int) -> NDArray[np.int64]:
    """Sorted indices of the set bits of a non-negative Python int."""
    if bits <= 0:
        return np.zeros(0, dtype=np.int64)
    raw = np.frombuffer(bits.to_bytes((bits.bit_length() + 7) // 8, "little"), dtype=np.uint8)
    return np.flatnonzero(np.unpackbits(raw, bitorder="little")).astype(np.int64)


def cycle_space(
    faces: NDArray[np.int64], n_faces: int, basis: bool = False
) -> tuple[int, list[NDArray[np.int64]]]:
    """Kernel of the Z2 boundary map of a set of cells (the k-cycles supported on them).

    Parameters
    ----------
    faces : ndarray of int, shape (m, k + 1)
        Row ``i``: indices of the (k-1)-faces of cell ``i`` (distinct within a row).
    n_faces : int
        Number of (k-1)-faces (an upper bound on the indices).
    basis : bool, optional
        Also return a basis (default False: dimension only).

    Returns
    -------
    dim : int
        Dimension of ker d_k.
    cycles : list of ndarray
        With ``basis=True``: ``dim`` sorted arrays of cell indices, each a k-cycle, together
        a basis of the kernel.

    Notes
    -----
    Exact pre-elimination (see the module docstring), repeated until no face of degree 1
    or 2 is left, then :func:`reduce_columns` on the merged cells' odd-incidence faces.
    Each round is O(I log I) in numpy for I remaining incidences and strictly shrinks the
    problem; in practice (Rips complexes of swarms) two or three rounds suffice.

    Examples
    --------
    Two triangles sharing an edge have no 2-cycle; the hollow tetrahedron has one:

    >>> cycle_space(np.array([[0, 1, 2], [0, 3, 4]]), 5)
    (0, [])
    >>> dim, cyc = cycle_space(np.array([[0, 1, 2], [0, 3, 4], [1, 3, 5], [2, 4, 5]]), 6, basis=True)
    >>> dim, cyc[0].tolist()
    (1, [0, 1, 2, 3])
    """
    faces = np.asarray(faces, dtype=np.int64)
    m = len(faces)
    if m == 0:
        return 0, []
    cell = np.repeat(np.arange(m, dtype=np.int64), faces.shape[1])
    face = faces.ravel()
    owner = np.arange(m, dtype=np.int64)  # current cell of every original cell (-1: dead)
    n = m
    while True:
        deg = np.bincount(face, minlength=n_faces)[face]
        free = deg == 1
        two = deg == 2
        if not (free.any() or two.any()):
            break
        pairs = cell[two][np.argsort(face[two], kind="stable")].reshape(-1, 2)
        ncomp, label = components(n, pairs[:, 0], pairs[:, 1])
        live = np.ones(ncomp, dtype=bool)
        live[label[cell[free]]] = False
        new_id = np.where(live, np.cumsum(live) - 1, -1)[label]  # old cell -> new cell
        keep = (deg >= 3) & (new_id[cell] >= 0)
        cell, face = new_id[cell[keep]], face[keep]
        owner = np.where(owner >= 0, new_id[owner], -1)
        n = int(live.sum())
        if n == 0:
            return 0, []
    # every face left has degree >= 3; a cell's boundary is its faces of odd incidence
    key = cell * n_faces + face
    uk, kc = np.unique(key, return_counts=True)
    odd = uk[kc % 2 == 1]
    col_cell, col_face = odd // n_faces, odd % n_faces
    _, rank = np.unique(col_face, return_inverse=True)
    columns = [0] * n
    for c, r in zip(col_cell.tolist(), rank.tolist()):
        columns[c] |= 1 << r
    bounded = [c for c in range(n) if columns[c]]
    closed = [c for c in range(n) if not columns[c]]
    red = reduce_columns([columns[c] for c in bounded], track=basis)
    dim = len(closed) + sum(1 for col in red.reduced if not col)
    if not basis:
        return dim, []
    order = np.argsort(owner, kind="stable")
    starts = np.searchsorted(owner[order], np.arange(n + 1))

    def cells(groups: list[int]) -> NDArray[np.int64]:
        return np.sort(np.concatenate([order[starts[g] : starts[g + 1]] for g in groups]))

    cycles = [cells([c]) for c in closed]
    for v in red.kernel:
        cycles.append(cells([bounded[j] for j in indices_from_bits(v).tolist()]))
    return dim, cycles


def components(n: int, u: NDArray[np.int64], v: NDArray[np.int64]) -> tuple[int, NDArray[np.int32]]:
    """Connected components of the undirected graph on ``0..n-1`` with edges ``(u[i], v[i])``.

    Returns the number of components and a label per node (scipy, CSR built directly).
    """
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(u, minlength=n), out=indptr[1:])
    indices = v[np.argsort(u, kind="stable")].astype(np.int32)
    graph = csr_matrix((np.ones(len(u)), indices, indptr), shape=(n, n))
    return connected_components(graph, directed=False)  # type: ignore[no-any-return]

