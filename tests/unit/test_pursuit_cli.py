"""``swarm pursuit plan`` (coordinator.pursuit.cli.main)."""

from __future__ import annotations

import json

import networkx as nx
import pytest

from coordinator.pursuit.checker import check_strategy
from coordinator.pursuit.cli import main
from coordinator.pursuit.graph import PursuitGraph


@pytest.fixture()
def cycle_file(tmp_path):
    p = tmp_path / "cycle.json"
    p.write_text(json.dumps({"edges": [[i, (i + 1) % 6] for i in range(6)]}))
    return p


def test_plan_graph_auto(cycle_file, tmp_path, capsys) -> None:
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    assert main(["plan", str(cycle_file), "--out", str(out), "--png", str(png)]) == 0
    text = capsys.readouterr().out
    assert "abstract states" in text and "pursuers: 2" in text
    doc = json.loads(out.read_text())
    assert doc["pursuers"] == 2 and doc["check"]["ok"]
    steps = list(zip(*doc["strategy"]["vertices"]))
    assert check_strategy(PursuitGraph.from_networkx(nx.cycle_graph(6)), steps).ok
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_baseline_flag(cycle_file, capsys) -> None:
    assert main(["plan", str(cycle_file), "--baseline"]) == 0
    assert "baseline: cleared with N=2" in capsys.readouterr().out


def test_too_few_pursuers_exits_1(cycle_file, tmp_path, capsys) -> None:
    assert main(["plan", str(cycle_file), "--pursuers", "1", "--out", str(tmp_path / "x.json")]) == 1
    assert "cannot be cleared" in capsys.readouterr().err
    assert main(["plan", str(cycle_file), "--pursuers", "1", "--baseline"]) == 1


@pytest.mark.parametrize(
    "args,needle",
    [
        (["plan", "no-such-map"], "unknown map"),
        (["plan", "{file}", "--pursuers", "two"], "--pursuers"),
        (["plan", "{file}", "--radius", "-1"], "--radius"),
        (["plan", "{bad}"], "edges"),
        (["plan", "{disc}"], "disconnected"),
    ],
)
def test_malformed_input_exits_2(args, needle, cycle_file, tmp_path, capsys) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"edges": [[1, 2, 3]]}))
    disc = tmp_path / "disc.json"
    disc.write_text(json.dumps({"edges": [[0, 1], [2, 3]]}))
    argv = [a.format(file=cycle_file, bad=bad, disc=disc) for a in args]
    assert main(argv) == 2
    assert needle in capsys.readouterr().err


def test_plan_from_catalogue_map_has_waypoints(tmp_path) -> None:
    out = tmp_path / "tree.json"
    assert main(["plan", "pe-tree:k=1", "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["pursuers"] == 2 and "waypoints_m" in doc["strategy"]
    assert all(len(p[0]) == 2 for p in doc["strategy"]["waypoints_m"])
