"""world_server.landmarks: generation with a target dispersion, kinds, IDs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from swarm_maps.catalogue import CATALOGUE
from world_server.landmarks import Landmarks, free_raster, generate_landmarks, measure_dispersion


@pytest.mark.parametrize("name, delta", [("quick-room", 0.5), ("structured", 1 / math.sqrt(3)), ("quick-loop", 0.3)])
def test_dispersion_meets_the_target(name: str, delta: float) -> None:
    m = CATALOGUE[name][0]()
    lm = generate_landmarks(m, delta, np.random.default_rng(1))
    assert lm.dispersion is not None and lm.dispersion <= delta + 1e-9
    # independent check on a finer, shifted raster: within the raster's own error
    grid = free_raster(m, delta / 23) + delta / 97
    grid = grid[m.contains(grid)]
    d, _ = cKDTree(lm.xy[lm.kind != "edge"]).query(grid)
    assert d.max() <= delta + delta / 10
    assert m.contains(lm.xy[lm.kind == "free"]).all()
    # not wastefully dense: a triangular lattice with dispersion delta has 2/(3√3 δ²) points per m²
    lattice = m.area * 2 / (3 * math.sqrt(3) * delta * delta)
    assert len(lm) < 4 * lattice + len(m.vertices())


def test_ids_kinds_and_determinism() -> None:
    m = CATALOGUE["structured"][0]()
    a = generate_landmarks(m, 0.6, np.random.default_rng(5), kinds=("free", "corner", "edge"))
    b = generate_landmarks(m, 0.6, np.random.default_rng(5), kinds=("free", "corner", "edge"))
    c = generate_landmarks(m, 0.6, np.random.default_rng(6), kinds=("free", "corner", "edge"))
    assert np.array_equal(a.xy, b.xy) and not np.array_equal(a.xy, c.xy)
    assert a.ids.tolist() == list(range(len(a)))
    kinds = a.kind.tolist()
    assert kinds.count("corner") == len(m.vertices()) == 20 and kinds.count("edge") == 20
    assert kinds == sorted(kinds, key=("free", "corner", "edge").index)
    assert np.isnan(a.ends[a.kind != "edge"]).all() and not np.isnan(a.ends[a.kind == "edge"]).any()
    inner = generate_landmarks(m, None, np.random.default_rng(0), kinds=("corner",), include_outer=False)
    assert len(inner) == 16


def test_measure_dispersion_of_a_single_point() -> None:
    m = CATALOGUE["quick-room"][0]()  # 3 x 2.5 room: the farthest point from its centre is a corner
    d = measure_dispersion(m, np.array([[1.5, 1.25]]), step=0.01)
    assert d == pytest.approx(math.hypot(1.5, 1.25), abs=0.01)


def test_landmarks_validation() -> None:
    with pytest.raises(ValueError, match="unique"):
        Landmarks(np.array([1, 1]), np.zeros((2, 2)), np.array(["free", "free"]))
    with pytest.raises(ValueError, match="unknown kind"):
        generate_landmarks(CATALOGUE["quick-room"][0](), 0.5, np.random.default_rng(0), kinds=("tree",))
    with pytest.raises(ValueError, match="positive"):
        generate_landmarks(CATALOGUE["quick-room"][0](), -1.0, np.random.default_rng(0))
