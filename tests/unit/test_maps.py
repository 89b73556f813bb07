"""swarm_maps: model validation, the built-in catalogue, specs and polygon files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.errors import MapError
from swarm_maps.loaders import load_map, load_polygon_file, map_to_mapping, map_to_toml, parse_spec
from swarm_maps.model import WorldMap, base_spot

SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]
HOLE = [[1, 1], [2, 1], [2, 2], [1, 2]]

# obstacles each built-in map is meant to have (counted by hand from its construction)
EXPECTED_OBSTACLES = {
    "open-rect": 0, "structured": 4, "simple-entrance": 3, "office": 3, "random-rect": None,
    "pe-tree": 0, "pe-ladder": 2, "pe-grid": 12, "pe-hallway": 3, "quick-room": 0, "quick-loop": 1,
}


# ---------------------------------------------------------------- model
def test_model_orients_rings_and_computes_geometry() -> None:
    m = WorldMap("m", tuple(map(tuple, reversed(SQUARE))), (tuple(map(tuple, HOLE)),), {"source": (3, 3)})
    assert shapely.LinearRing(m.outer).is_ccw
    assert not shapely.LinearRing(m.holes[0]).is_ccw
    assert m.area == pytest.approx(15.0)
    assert m.bounds == (0.0, 0.0, 4.0, 4.0)
    assert m.n_holes == 1
    seg = m.segments()
    assert seg.shape == (8, 4)
    # free space lies to the left of every wall segment (outer CCW, holes CW)
    mid = (seg[:, :2] + seg[:, 2:]) / 2
    d = seg[:, 2:] - seg[:, :2]
    left = mid + 1e-3 * np.column_stack([-d[:, 1], d[:, 0]]) / np.hypot(d[:, 0], d[:, 1])[:, None]
    assert m.contains(left).all()
    assert m.contains([[0.5, 0.5], [1.5, 1.5], [5, 5]]).tolist() == [True, False, False]
    assert m.clearance([[2, 3]])[0] == pytest.approx(1.0)


def test_closing_vertex_is_optional() -> None:
    a = WorldMap("a", tuple(map(tuple, SQUARE + [SQUARE[0]])), (), {})
    assert len(a.outer) == 4


@pytest.mark.parametrize(
    "outer, holes, spots, fragment",
    [
        ([[0, 0], [1, 1]], [], {}, "open or degenerate"),
        ([[0, 0], [1, 1], [2, 2]], [], {}, "open or degenerate"),
        ([[0, 0], [2, 2], [2, 0], [0, 2]], [], {}, "intersects itself"),
        (SQUARE, [[[3, 3], [5, 3], [5, 5], [3, 5]]], {}, "not strictly inside"),
        (SQUARE, [HOLE, [[1.5, 1.5], [3, 1.5], [3, 3], [1.5, 3]]], {}, "overlap or touch"),
        (SQUARE, [HOLE], {"source": (1.5, 1.5)}, "inside an obstacle"),
        (SQUARE, [], {"source": (9, 9)}, "outside the outer wall"),
        ([[0, 0], ["a", 0], [1, 1]], [], {}, "expected a pair"),
        ([[0, 0], [math.nan, 0], [1, 1]], [], {}, "not finite"),
    ],
)
def test_model_rejects_bad_geometry(outer, holes, spots, fragment) -> None:
    with pytest.raises(MapError, match=fragment) as err:
        WorldMap("bad", outer, holes, spots)
    assert "\n" not in str(err.value)


def test_base_spot_defaults_behind_the_source() -> None:
    m = WorldMap("m", tuple(map(tuple, SQUARE)), (), {"source": (3.7, 2.0)})
    b = base_spot(m)
    assert b == pytest.approx((3.9, 2.0))
    far = WorldMap("m", tuple(map(tuple, SQUARE)), (), {"source": (2.0, 1.5)})
    assert base_spot(far) == pytest.approx((2.0, 1.2))  # 0.3 m towards the nearest wall
    assert base_spot(CATALOGUE["open-rect"][0]()) == (9.4, 3.55)  # explicit spot wins


# ---------------------------------------------------------------- catalogue
@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_catalogue_maps_are_valid(name: str) -> None:
    m = load_map(name)
    assert m.name == name
    assert "source" in m.spots and "base" in m.spots
    assert m.contains(np.array(list(m.spots.values()))).all()
    if name.startswith("pe-"):
        assert "pursuer_start" in m.spots
    expected = EXPECTED_OBSTACLES[name]
    if expected is not None:
        assert m.n_holes == expected
    # the base beacon sees the source (the first robot keeps a reference, §3.3)
    s, b = np.array(m.spots["source"]), np.array(m.spots["base"])
    assert 0 < np.hypot(*(s - b)) < 1.0
    assert not shapely.intersects(shapely.LineString([s, b]), m.polygon.boundary)


def test_paper_sizes() -> None:
    hexa = math.sqrt(3) / 2
    assert round(load_map("open-rect").area / hexa) == 78  # Fig 3.10
    assert round(load_map("structured").area / hexa) == 82  # Fig 3.11
    assert 8 <= load_map("quick-room").area / hexa <= 12


def test_random_rect_parameters() -> None:
    a = load_map("random-rect:d=1.0,o=0.3,seed=3")
    b = load_map("random-rect:d=1.0,o=0.3,seed=3")
    c = load_map("random-rect:d=1.0,o=0.3,seed=4")
    assert a.holes == b.holes and a.holes != c.holes
    occupied = 1 - a.area / (6.4 * 4.0)
    assert 0.25 <= occupied <= 0.4
    assert a.bounds == (0.0, 0.0, 6.4, 4.0)
    # obstacles keep the gap from each other: free space stays connected with one hole each
    from world_server.truth import betti_numbers

    assert betti_numbers(a) == (1, a.n_holes)


@pytest.mark.parametrize("k", [2, 3, 5])
def test_pe_ladder_has_k_minus_one_loops(k: int) -> None:
    assert load_map(f"pe-ladder:k={k}").n_holes == k - 1


# ---------------------------------------------------------------- specs
def test_parse_spec() -> None:
    assert parse_spec("pe-tree") == ("pe-tree", {})
    assert parse_spec("pe-tree:k=3, w=2.5") == ("pe-tree", {"k": 3, "w": 2.5})
    with pytest.raises(MapError, match="not key=value"):
        parse_spec("pe-tree:k")


@pytest.mark.parametrize(
    "spec, fragment",
    [
        ("nowhere", "unknown map name 'nowhere'"),
        ("pe-tree:q=1", "no parameter 'q'"),
        ("pe-tree:k=1.5", "must be an integer"),
        ("pe-tree:w=wide", "must be a number"),
        ("open-rect:width=-1", "positive"),
        ("missing.toml", "cannot read map file"),
        ("map.png", "unknown map name"),
        ({"params": {}}, "needs 'name'"),
        ({"name": "open-rect", "colour": 1}, "no parameter 'colour'"),
        ({"file": "x.toml", "colour": 1}, "unknown key 'colour'"),
        ({"outer": SQUARE, "colour": 1}, "unknown key 'colour'"),
        ({"name": "open-rect", "params": 3}, "'params' must be a table"),
        ("", "must be a catalogue name"),
    ],
)
def test_bad_specs(spec, fragment) -> None:
    with pytest.raises(MapError, match=fragment) as err:
        load_map(spec)
    assert "\n" not in str(err.value)


def test_mapping_specs() -> None:
    m = load_map({"name": "open-rect", "params": {"width": 5.0}, "spots": {"source": [1, 1]}})
    assert m.bounds[2] == 5.0 and m.spots["source"] == (1.0, 1.0)
    inline = load_map({"outer": SQUARE, "holes": [HOLE], "spots": {"source": [3, 3]}})
    assert inline.n_holes == 1
    flat = load_map({"name": "pe-ladder", "k": 4, "file": ""})  # parameters next to the name
    assert flat.n_holes == 3 and flat.name == "pe-ladder:k=4"


# ---------------------------------------------------------------- polygon files
def test_polygon_file_round_trip(tmp_path) -> None:
    m = load_map("quick-loop")
    p = tmp_path / "loop.toml"
    p.write_text(map_to_toml(m))
    back = load_map(str(p))
    assert back.outer == m.outer and back.holes == m.holes and back.spots == m.spots
    j = tmp_path / "loop.json"
    j.write_text(json.dumps(map_to_mapping(m)))
    assert load_polygon_file(j).holes == m.holes


def test_polygon_file_without_source_gets_one(tmp_path) -> None:
    p = tmp_path / "room.toml"
    p.write_text("outer = [[0, 0], [4, 0], [4, 2], [0, 2]]\n")
    m = load_map(str(p))
    assert m.name == "room"
    assert m.clearance([m.spots["source"]])[0] == pytest.approx(1.0, abs=0.05)  # the widest place


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("outer = [[0, 0], [1, 0]]\n", "open or degenerate"),
        ("outer = [[0, 0], [2, 2], [2, 0], [0, 2]]\n", "intersects itself"),
        ("outer = [[0,0],[4,0],[4,4],[0,4]]\nholes = [[[1,1],[2,1],[2,2],[1,2]]]\n[spots]\nsource = [1.5, 1.5]\n",
         "inside an obstacle"),
        ("outer = [[0,0],[4,0],[4,4],[0,4]]\nwalls = 1\n", "unknown key 'walls'"),
        ("holes = []\n", "missing key 'outer'"),
        ("outer = [[0,0],[4,0],[4,4],[0,4]]\n[spots]\nsource = [1]\n", "expected \\[x, y\\]"),
        ("outer = [[0,0],[4,0],[4,4],[0,4]\n", "not valid TOML"),
        ("outer = 3\n", "must be a list"),
    ],
)
def test_bad_polygon_files(tmp_path, text, fragment) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(MapError, match=fragment) as err:
        load_map(str(p))
    assert "\n" not in str(err.value)


def test_bad_json_file(tmp_path) -> None:
    p = tmp_path / "bad.json"
    p.write_text("{outer: }")
    with pytest.raises(MapError, match="not valid JSON"):
        load_map(str(p))


def test_render_takes_one_dot_size_per_point_and_names_a_wrong_count(tmp_path):
    import pytest

    from swarm_maps.catalogue import CATALOGUE
    from swarm_maps.render import render_image

    m = CATALOGUE["quick-loop"][0]()
    small = render_image(m, [[1, 1], [4, 3]], point_px=[1, 6], spots=False)
    big = render_image(m, [[1, 1], [4, 3]], point_px=6, spots=False)
    red = lambda img: int((np.asarray(img) == (200, 30, 30)).all(axis=-1).sum())  # noqa: E731
    assert 0 < red(small) < red(big)
    with pytest.raises(ValueError, match="3 point sizes for 2 points"):
        render_image(m, [[1, 1], [4, 3]], point_px=[1, 2, 3])


def test_a_rendered_png_is_readable_by_others(tmp_path):
    """The atomic write goes through mkstemp, whose files are 0600; a picture is a result."""
    import os

    from swarm_maps.catalogue import CATALOGUE
    from swarm_maps.render import render_png

    render_png(CATALOGUE["quick-loop"][0](), tmp_path / "m.png")
    assert os.stat(tmp_path / "m.png").st_mode & 0o044 == 0o044


def test_render_fills_the_triangles_it_is_given_and_names_bad_ones():
    import pytest

    from swarm_maps.catalogue import CATALOGUE
    from swarm_maps.render import render_image

    m = CATALOGUE["quick-loop"][0]()
    pts = [[0.3, 0.3], [1.3, 0.3], [0.8, 1.2]]
    tint = (245, 215, 245)
    filled = render_image(m, pts, triangles=[[0, 1, 2]], spots=False)
    bare = render_image(m, pts, spots=False)
    count = lambda img: int((np.asarray(img) == tint).all(axis=-1).sum())  # noqa: E731
    assert count(filled) > 100 and count(bare) == 0
    with pytest.raises(ValueError, match="index triples"):
        render_image(m, pts, triangles=[[0, 1]])
