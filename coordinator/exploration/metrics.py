"""Truth metrics of a built landmark complex: completion ρ, hole ratio κ, accuracy Acc (§5.3).

These functions are pure; the world (which knows the truth) samples free space, computes the
noise-free visible-landmark set of every sample and calls them with the complex the
coordinator published.

Definitions used here:

* **completion** ρ (§5.3.1 "the percentage of the coverage area corresponding to the
  simplices that have been observed"): the share of free-space samples p whose visible
  landmark set V(p) is non-empty and is a simplex of the built complex, i.e. a subset of one
  of its free (maximal) simplices. Samples that see no landmark count as not covered (no
  simplex can ever stand for them). With samples uniform over free space this estimates the
  area share.
* **κ** (§5.3.2) = β1(landmark complex) / number of obstacles. For an obstacle-free world
  (0 obstacles) we take κ = 1 + β1, so that a correct complex (β1 = 0) scores κ = 1 and every
  spurious hole is penalised as if one obstacle were expected.
* **Acc** = exp(−a (κ − 1)²) · ρ with a = 5 (§5.3.2).

>>> completion([{1, 2}, {2, 3}, {9}, set()], [frozenset({1, 2, 3})])
0.5
>>> round(accuracy(0.9, 1.0), 3), round(accuracy(1.0, 0.65), 2)
(0.9, 0.54)
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Sequence

__all__ = ["completion", "covered_mask", "hole_ratio", "accuracy", "free_simplices_of", "complex_beta1"]


def free_simplices_of(simplices: Iterable[Iterable[int]]) -> list[frozenset]:
    """The maximal sets among ``simplices`` (inclusion-maximal, duplicates dropped).

    >>> sorted(map(sorted, free_simplices_of([{1, 2}, {1, 2, 3}, {4}, {3, 4}])))
    [[1, 2, 3], [3, 4]]
    """
    sets = sorted({frozenset(s) for s in simplices if s}, key=len, reverse=True)
    out: list[frozenset] = []
    by_lm: dict[int, list[frozenset]] = {}
    for s in sets:
        if not _contained(s, by_lm):
            out.append(s)
            for lid in s:
                by_lm.setdefault(lid, []).append(s)
    return out


def _contained(s: frozenset, by_lm: dict[int, list[frozenset]]) -> bool:
    best = min((by_lm.get(lid, []) for lid in s), key=len)
    return any(s <= t for t in best)


def covered_mask(visible_sets: Sequence[Iterable[int]], simplices: Iterable[Iterable[int]]) -> list[bool]:
    """Per sample: is its visible set a non-empty simplex of the complex?

    Parameters
    ----------
    visible_sets : sequence of iterables of int
        Noise-free visible-landmark set of each free-space sample (from the world).
    simplices : iterable of iterables of int
        Simplices of the built complex; its free simplices suffice (any face of one is in it).
    """
    by_lm: dict[int, list[frozenset]] = {}
    for s in free_simplices_of(simplices):
        for lid in s:
            by_lm.setdefault(lid, []).append(s)
    out = []
    for v in visible_sets:
        fv = frozenset(v)
        out.append(bool(fv) and all(lid in by_lm for lid in fv) and _contained(fv, by_lm))
    return out


def completion(visible_sets: Sequence[Iterable[int]], simplices: Iterable[Iterable[int]]) -> float:
    """Completion rate ρ in [0, 1] (§5.3.1; definition in the module docstring).

    Raises ``ValueError`` for an empty sample.
    """
    if len(visible_sets) == 0:
        raise ValueError("completion: no free-space samples")
    mask = covered_mask(visible_sets, simplices)
    return sum(mask) / len(mask)


def hole_ratio(beta1: int, n_obstacles: int) -> float:
    """κ = β1 / number of obstacles (§5.3.2); κ = 1 + β1 without obstacles.

    >>> hole_ratio(3, 4), hole_ratio(0, 0), hole_ratio(2, 0)
    (0.75, 1.0, 3.0)
    """
    if beta1 < 0 or n_obstacles < 0:
        raise ValueError(f"hole_ratio: negative count (beta1={beta1}, n_obstacles={n_obstacles})")
    if n_obstacles == 0:
        return 1.0 + beta1
    return beta1 / n_obstacles


def accuracy(rho: float, kappa: float, a: float = 5.0) -> float:
    """Acc = exp(−a (κ − 1)²) ρ (§5.3.2), a = 5 by default.

    >>> accuracy(1.0, 1.0)
    1.0
    """
    return math.exp(-a * (kappa - 1.0) ** 2) * rho


def complex_beta1(lc_complex: Any) -> int:
    """β1 of a built complex via ``coordinator.topology.homology`` on its 2-skeleton.

    β1 only needs simplices up to dimension 2, so higher faces are dropped first.
    """
    from coordinator.topology.complex import SimplicialComplex
    from coordinator.topology.homology import betti_numbers

    skel = SimplicialComplex(
        [s for d in range(min(2, lc_complex.dim) + 1) for s in lc_complex.simplices(d)], max_dim=2
    )
    b = betti_numbers(skel)
    return int(b[1]) if len(b) > 1 else 0
