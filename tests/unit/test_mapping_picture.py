"""The mapping benchmark's picture of a finished map and the JSON beside it
(``benchmarks/mapping.py --picture``), on a hand-placed map: a filled triangle with a tail."""

from __future__ import annotations

import importlib.util
import json
import os
import sys
from pathlib import Path

import numpy as np

from swarm_maps.catalogue import CATALOGUE

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("mapping_bench", ROOT / "benchmarks" / "mapping.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["mapping_bench"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_picture_and_json_of_a_kept_map(tmp_path):
    bench = _bench()
    world = CATALOGUE["quick-loop"][0]()
    xy = {1: np.array([0.4, 0.4]), 2: np.array([1.2, 0.4]), 3: np.array([0.8, 1.1]), 4: np.array([1.9, 0.6])}
    roles = {"1": "gvg", "2": "gvg", "3": "link", "4": "frontier"}
    topo = bench.kept_topology(world, xy, [1, 2, 3, 4], 1.0, roles)
    assert topo["beta0"] == 1 and topo["beta1"] == 0  # the triangle 1-2-3 is filled
    png = tmp_path / "m.png"
    bench.draw_map(str(png), world, xy, [1, 2, 3, 4], roles, topo, 1.0)
    assert png.stat().st_size > 0
    doc = json.loads((tmp_path / "m.json").read_text())
    assert doc["triangles"] == [[1, 2, 3]]
    assert doc["links"] == [[1, 2], [1, 3], [2, 3], [2, 4]]
    assert doc["robots"]["3"]["role"] == "link" and doc["robots"]["4"]["xy"] == [1.9, 0.6]
    assert all(d["axis_dist"] >= 0 for d in doc["robots"].values())
    assert sorted(os.listdir(tmp_path)) == ["m.json", "m.png"]  # no temporary file left
