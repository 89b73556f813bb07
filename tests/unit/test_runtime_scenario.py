"""Scenario loading: every built-in scenario resolves; bad fields are named."""

from __future__ import annotations

import tomllib

import pytest

from swarm_runtime.scenario import ScenarioError, builtin_names, dump_toml, load_scenario, resolve


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_scenarios_resolve_and_their_maps_load(name):
    from coordinator.missions import MISSIONS
    from swarm_agents.behaviours import BEHAVIOURS
    from swarm_maps.loaders import load_map

    sc = load_scenario(name)
    assert sc["run"]["mission"] in MISSIONS and sc["run"]["mission"] in BEHAVIOURS
    m = sc["map"]
    wmap = load_map(m["file"] or (m["name"] if not m["params"] else {"name": m["name"], **m["params"]}))
    assert wmap.area > 0 and "source" in wmap.spots
    # the resolved scenario round-trips through the TOML we save with every run
    assert resolve(tomllib.loads(dump_toml(sc))) == sc


@pytest.mark.parametrize("raw, field", [
    ({"run": {"mission": "disperse"}}, "map"),
    ({"run": {"mission": "disperse", "seed": "one"}, "map": {"name": "x"}}, "run.seed"),
    ({"run": {"mission": "disperse", "dt": 0.0}, "map": {"name": "x"}}, "run.dt"),
    ({"run": {"mission": "disperse", "realtime": 1}, "map": {"name": "x"}}, "run.realtime"),
    ({"run": {"mission": "disperse"}, "map": {"name": "x"}, "robots": {"count": 0}}, "robots.count"),
    ({"run": {"mission": "disperse"}, "map": {"name": "x"}, "robots": {"initial": "air"}}, "robots.initial"),
    ({"run": {"mission": "disperse"}, "map": {"name": "x"}, "sensing": {"sigma": float("nan")}}, "sensing.sigma"),
    ({"run": {"mission": "disperse"}, "map": {"name": "x"}, "sensing": {"range": 1.0}}, "sensing.range"),
    ({"run": {"mission": "disperse"}, "map": {"name": "x"}, "robot": {}}, "robot"),
])
def test_bad_fields_are_named(raw, field):
    with pytest.raises(ScenarioError) as e:
        resolve(raw)
    assert str(e.value).startswith(field), str(e.value)
    assert "\n" not in str(e.value)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario"):
        load_scenario(str(tmp_path / "nope.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("[run\nmission=")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(str(bad))


def test_cli_errors_exit_2_with_one_line(capsys):
    from swarm_runtime.cli import main

    assert main(["run", "disperse", "--set", "sensing.r_v=-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "sensing.r_v" in err[0]
    assert main(["run", "disperse", "--set", "map.name=\"atlantis\""]) == 2
    assert "atlantis" in capsys.readouterr().err
    assert main(["nope"]) == 2
