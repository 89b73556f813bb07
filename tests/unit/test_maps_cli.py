"""swarm_maps: PNG rendering and the `swarm maps` command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.cli import main
from swarm_maps.loaders import load_map
from swarm_maps.render import render_png


def test_render_colours_free_space_obstacles_and_points(tmp_path: Path) -> None:
    m = CATALOGUE["quick-loop"][0]()  # 5 x 4.5 m, obstacle x 1.9..3.1, y 1.65..2.85
    out = tmp_path / "m.png"
    render_png(m, out, points=[[1.0, 1.0]], edges=np.array([[0.5, 4.0, 4.5, 4.0]]), point_colors=(255, 0, 0),
               edge_colors="blue", discs=0.5, size=510)
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    h, w, _ = img.shape
    scale = (510 - 20) / 5.0

    def at(x: float, y: float) -> tuple[int, ...]:
        return tuple(img[int(round(h - 10 - y * scale)), int(round(10 + x * scale))])

    assert at(4.0, 0.5) == (255, 255, 255)  # free
    assert at(2.5, 2.25)[0] < 100  # obstacle
    assert at(1.0, 1.0) == (255, 0, 0)  # the point
    assert at(2.0, 4.0) == (0, 0, 255)  # the edge
    assert at(1.3, 1.0) == (200, 225, 255)  # its disc
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind


def test_render_edges_by_index_and_bad_input(tmp_path: Path) -> None:
    m = CATALOGUE["quick-room"][0]()
    render_png(m, tmp_path / "a.png", points=[[0.5, 0.5], [2.5, 2.0]], edges=[(0, 1)])
    with pytest.raises(ValueError, match="edges"):
        render_png(m, tmp_path / "b.png", edges=[(0, 1, 2)])
    with pytest.raises(ValueError, match="colours"):
        render_png(m, tmp_path / "c.png", points=[[1, 1]], point_colors=["red", "blue"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]


def test_cli_list(capsys) -> None:
    assert main(["list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == list(CATALOGUE)


def test_cli_show_and_convert(tmp_path: Path, capsys) -> None:
    assert main(["show", "pe-ladder:k=4", "--out", str(tmp_path / "l.png")]) == 0
    text = capsys.readouterr().out
    assert "obstacles 3" in text and (tmp_path / "l.png").exists()
    assert main(["convert", "quick-loop", "--out", str(tmp_path / "q.toml")]) == 0
    assert load_map(str(tmp_path / "q.toml")).holes == load_map("quick-loop").holes
    assert main(["convert", str(tmp_path / "q.toml"), "--out", str(tmp_path / "q.json")]) == 0
    assert json.loads((tmp_path / "q.json").read_text())["name"] == "quick-loop"
    capsys.readouterr()
    assert main(["convert", "quick-room"]) == 0
    assert capsys.readouterr().out.startswith('name = "quick-room"')


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["show", "atlantis"], "unknown map name 'atlantis'"),
        (["convert", "nothere.yaml"], "cannot read ROS map YAML"),
        (["convert", "quick-room", "--out", "x.bmp"], "unknown type"),
        (["convert", "quick-room", "--out", "/no/such/dir/x.png"], "does not exist"),
        (["frobnicate"], "invalid choice"),
        ([], "required"),
    ],
)
def test_cli_errors_are_one_line_and_exit_2(argv, fragment, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert fragment in err[-1]
    if argv and argv[0] in ("show", "convert"):
        assert len(err) == 1 and err[0].startswith("swarm maps: error:")
