"""Simplicial complexes and Z2 homology for the swarm (dissertation ch. 2, §3.2–3.3.3, §5.2.2).

Modules (one algorithm each, R. Ramaithitima's dissertation names):

* :mod:`.complex` — :class:`SimplicialComplex` over hashable vertex IDs (Definition 1).
* :mod:`.rips` — Rips complex from neighbour lists with the mutual-visibility rule (Algorithm 2).
* :mod:`.cech` — Čech complex of equal discs (Definition 2).
* :mod:`.reduction` — sparse Z2 boundary-matrix algebra (bitset columns, pre-elimination).
* :mod:`.homology` — Betti numbers and representative H1 cycles.
* :mod:`.relative` — H2(R, F) by the cone construction, redundant robots (§3.3.3).
* :mod:`.landmark_complex` — landmark complex, BLT, navigation graph (Algorithm 8, eq. 5.1).
"""

from __future__ import annotations

from .cech import cech_complex, discs_have_common_point
from .complex import SimplicialComplex
from .errors import InvalidInput, LandmarkFileError
from .homology import betti_numbers, h1_cycles
from .landmark_complex import LandmarkComplex
from .relative import relative_h2_generators, sufficient_set
from .rips import rips_from_neighbours, rips_from_points

__all__ = [
    "SimplicialComplex",
    "rips_from_neighbours",
    "rips_from_points",
    "cech_complex",
    "discs_have_common_point",
    "betti_numbers",
    "h1_cycles",
    "relative_h2_generators",
    "sufficient_set",
    "LandmarkComplex",
    "InvalidInput",
    "LandmarkFileError",
]
