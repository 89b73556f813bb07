"""Saving / loading a landmark complex with its BLT, and the loader's errors."""

from __future__ import annotations

import json

import pytest

from coordinator.exploration.exploitation import ExploitationError, ExploitationMission
from coordinator.exploration.store import ComplexFileError, complex_to_dict, load_complex, save_complex
from tests.unit.test_exploration_support import StandInLandmarkComplex

OBS = [{1: 0.1, 2: 1.2, 3: 2.3}, {1: 0.1, 2: 1.2}, {3: -2.0, 4: -1.0, 2: 0.4}]


def built():
    lc = StandInLandmarkComplex()
    for o in OBS:
        lc.add_observation(o)
    return lc


@pytest.mark.parametrize("real", [False, True])
def test_round_trip_through_a_file(tmp_path, real: bool) -> None:
    factory = StandInLandmarkComplex
    if real:
        factory = pytest.importorskip("coordinator.topology.landmark_complex").LandmarkComplex
    lc = built()
    path = tmp_path / "lc.json"
    save_complex(path, lc)
    d = json.loads(path.read_text())
    assert d["free_simplices"] == [[1, 2, 3], [2, 3, 4]]
    assert [r["ids"] for r in d["blt"]] == [[1, 2, 3], [2, 3, 4]]  # free rows only
    back = load_complex(path, factory)
    assert set(back.free_simplices()) == set(lc.free_simplices())
    assert back.blt[frozenset({2, 3, 4})][4] == pytest.approx(-1.0)
    full = complex_to_dict(lc, free_only=False)
    assert len(full["blt"]) == 3


def test_loader_errors_name_the_file_and_field(tmp_path) -> None:
    with pytest.raises(ComplexFileError, match="no such file"):
        load_complex(tmp_path / "missing.json", StandInLandmarkComplex)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ComplexFileError, match="not a JSON"):
        load_complex(bad, StandInLandmarkComplex)
    bad.write_text(json.dumps({"format": "other", "blt": []}))
    with pytest.raises(ComplexFileError, match="'format'"):
        load_complex(bad, StandInLandmarkComplex)
    bad.write_text(json.dumps({"format": "landmark-complex", "blt": [{"ids": [1, 2], "bearings": [0.1]}]}))
    with pytest.raises(ComplexFileError, match=r"blt\[0\]"):
        load_complex(bad, StandInLandmarkComplex)
    assert issubclass(ComplexFileError, ValueError)


def test_exploitation_mission_rejects_bad_parameters() -> None:
    cfg = {"mission": {}, "sensing": {}, "robots": {}}
    import numpy as np

    with pytest.raises(ExploitationError, match="complex_file"):
        ExploitationMission(cfg, [0], np.random.default_rng(0), complex_factory=StandInLandmarkComplex)
    cfg["mission"] = {"complex": complex_to_dict(built()), "goal": [1, 4]}
    with pytest.raises(ExploitationError, match="mission.goal"):
        ExploitationMission(cfg, [0], np.random.default_rng(0), complex_factory=StandInLandmarkComplex)
    cfg["mission"]["goal"] = [3, 4]
    m = ExploitationMission(cfg, [0], np.random.default_rng(0), complex_factory=StandInLandmarkComplex)
    assert m.goal == frozenset({3, 4})
