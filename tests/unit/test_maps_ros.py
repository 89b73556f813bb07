"""swarm_maps: ROS map_server maps (YAML + PGM/PNG) traced into polygons, and their errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from swarm_maps.errors import MapError
from swarm_maps.loaders import load_map, load_ros_map
from swarm_maps.ros_yaml import parse_flat_yaml

RES = 0.1


def room_pixels(occupied: int = 0, free: int = 254, unknown: int = 205) -> np.ndarray:
    """40 x 30 px room (4 m x 3 m at 0.1 m): 1 px wall, a 6 x 6 px pillar near the top left,
    and an unknown 5 x 5 px patch at the bottom right corner inside the wall."""
    img = np.full((30, 40), free, dtype=np.uint8)
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = occupied
    img[4:10, 5:11] = occupied  # rows 4..9 from the top = y in [2.0, 2.6], x in [0.5, 1.1]
    img[24:29, 34:39] = unknown
    return img


def write_map(tmp: Path, pixels: np.ndarray, yaml_extra: str = "", name: str = "room", suffix: str = ".pgm",
              mode: str | None = None, image_mode: str = "L") -> Path:
    Image.fromarray(pixels, image_mode).save(tmp / f"{name}{suffix}")
    text = f"image: {name}{suffix}\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\n{yaml_extra}"
    if mode:
        text += f"mode: {mode}\n"
    y = tmp / f"{name}.yaml"
    y.write_text(text)
    return y


def test_flat_yaml_reader() -> None:
    d = parse_flat_yaml("# map\nimage: 'a b.pgm'\nresolution: 0.05 # m\norigin: [-1.5, 2, 0.0]\nnegate: 0\n"
                        "spots: {source: [1, 2]}\n---\n")
    assert d == {"image": "a b.pgm", "resolution": 0.05, "origin": [-1.5, 2, 0.0], "negate": 0,
                 "spots": {"source": [1, 2]}}
    with pytest.raises(ValueError, match="nested"):
        parse_flat_yaml("origin:\n  - 1\n")


def test_trinary_map(tmp_path: Path) -> None:
    y = write_map(tmp_path, room_pixels(), "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", mode="trinary")
    m = load_map(str(y))
    assert m.name == "room"
    assert m.n_holes == 1  # the pillar; the unknown patch touches the wall: part of the boundary
    # free cells: 38 x 28 interior minus the 36-cell pillar and the 25-cell unknown patch
    assert m.area == pytest.approx((38 * 28 - 36 - 25) * RES * RES, rel=0.02)
    assert m.bounds == pytest.approx((0.1, 0.1, 3.9, 2.9), abs=1e-9)
    # image row 0 is the top: the pillar is at high y
    assert not m.contains([[0.8, 2.3]])[0] and m.contains([[0.8, 0.7]])[0]
    assert not m.contains([[3.6, 0.35]])[0]  # unknown counts as a wall
    assert m.contains([m.spots["source"]])[0]


def test_negated_png_gives_the_same_room(tmp_path: Path) -> None:
    a = load_map(str(write_map(tmp_path, room_pixels(), name="plain")))
    inverted = 255 - room_pixels(unknown=255)  # negate: white occupied, black free
    b = load_map(str(write_map(tmp_path, inverted, "negate: 1\n", name="neg", suffix=".png")))
    assert b.n_holes == 1
    # the "unknown" patch of the plain map is black (0) here, which negate=1 reads as free
    assert b.area == pytest.approx(a.area + 25 * RES * RES, rel=1e-6)
    assert not b.contains([[0.8, 2.3]])[0]


def test_scale_mode_alpha_is_unknown(tmp_path: Path) -> None:
    px = room_pixels()
    rgba = np.stack([px, px, px, np.full_like(px, 255)], axis=-1)
    rgba[14:18, 20:24, 3] = 0  # a transparent 4 x 4 px patch in the middle -> unknown -> obstacle
    m = load_map(str(write_map(tmp_path, rgba, name="alpha", suffix=".png", mode="scale", image_mode="RGBA")))
    assert m.n_holes == 2
    trinary = load_map(str(write_map(tmp_path, rgba, name="alpha2", suffix=".png", mode="trinary", image_mode="RGBA")))
    assert trinary.n_holes == 1  # trinary ignores alpha


def test_raw_mode(tmp_path: Path) -> None:
    px = room_pixels(occupied=100, free=0, unknown=255)
    m = load_map(str(write_map(tmp_path, px, name="raw", mode="raw")))
    assert m.n_holes == 1
    assert m.area == pytest.approx((38 * 28 - 36 - 25) * RES * RES, rel=0.02)


def test_origin_and_component_choice(tmp_path: Path) -> None:
    px = room_pixels()
    px[:, 20] = 0  # split the room into two closed halves
    y = write_map(tmp_path, px, "origin_note: ignored\n", name="split")
    text = y.read_text().replace("origin: [0.0, 0.0, 0.0]", "origin: [-2.0, -1.5, 0.0]")
    y.write_text(text + "source: [1.0, -0.5]\n")
    m = load_map(str(y))
    # columns 21..38 (x 2.1..3.9 m) shifted by -2 m: the half with the source is kept
    assert m.bounds[0] == pytest.approx(0.1) and m.bounds[2] == pytest.approx(1.9)
    assert m.bounds[1] == pytest.approx(-1.4) and m.bounds[3] == pytest.approx(1.4)
    assert m.spots["source"] == (1.0, -0.5)
    # without a source: the world origin is on the edge of the left half, not inside: the larger one
    y.write_text(text)
    left = load_map(str(y))
    assert left.bounds[0] == pytest.approx(-1.9) and left.bounds[2] == pytest.approx(0.0)


def test_spots_option_and_simplify(tmp_path: Path) -> None:
    y = write_map(tmp_path, room_pixels())
    m = load_map({"file": str(y), "spots": {"source": [3.0, 1.5]}, "simplify": 0.0, "min_hole_area": 1.0})
    assert m.spots["source"] == (3.0, 1.5)
    assert m.n_holes == 0  # the 0.36 m² pillar is below min_hole_area


@pytest.mark.parametrize(
    "yaml_text, fragment",
    [
        ("resolution: 0.1\norigin: [0, 0, 0]\n", "missing key 'image'"),
        ("image: room.pgm\norigin: [0, 0, 0]\n", "missing key 'resolution'"),
        ("image: room.pgm\nresolution: 0.1\n", "missing key 'origin'"),
        ("image: room.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "resolution=-1.0 must be a positive"),
        ("image: room.pgm\nresolution: fine\norigin: [0, 0, 0]\n", "must be numbers"),
        ("image: room.pgm\nresolution: 0.1\norigin: [0]\n", "origin"),
        ("image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "negate=2 must be 0 or 1"),
        ("image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n", "free_thresh < occupied_thresh"),
        ("image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n", "mode='fancy'"),
        ("image: room.pgm\nresolution: 0.1\norigin:\n  - 0\n", "nested YAML"),
        ("image: nothere.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "cannot read image"),
        ("image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nsource: [0.8, 2.3]\n", "not in free space"),
    ],
)
def test_malformed_ros_maps(tmp_path: Path, yaml_text: str, fragment: str) -> None:
    Image.fromarray(room_pixels(), "L").save(tmp_path / "room.pgm")
    y = tmp_path / "bad.yaml"
    y.write_text(yaml_text)
    with pytest.raises(MapError, match=fragment) as err:
        load_ros_map(y)
    assert "\n" not in str(err.value)


def test_unreadable_image_and_yaml(tmp_path: Path) -> None:
    (tmp_path / "junk.pgm").write_bytes(b"this is not an image")
    y = tmp_path / "junk.yaml"
    y.write_text("image: junk.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="cannot read image"):
        load_map(str(y))
    with pytest.raises(MapError, match="cannot read ROS map YAML"):
        load_map(str(tmp_path / "absent.yaml"))


def test_no_free_space(tmp_path: Path) -> None:
    y = write_map(tmp_path, np.zeros((10, 10), dtype=np.uint8), name="black")
    with pytest.raises(MapError, match="no free cells"):
        load_map(str(y))


def test_diagonal_wall_is_straightened(tmp_path: Path) -> None:
    """A 45° wall drawn in pixels is a staircase; simplification makes it a few straight edges."""
    n = 60
    px = np.full((n, n), 254, dtype=np.uint8)
    rows, cols = np.indices((n, n))
    px[cols > rows] = 0  # free lower-left triangle (image row 0 = top)
    px[0, :] = px[-1, :] = px[:, 0] = 0
    y = write_map(tmp_path, px, name="tri")
    stairs = load_map({"file": str(y), "simplify": 0.0})
    smooth = load_map(str(y))
    assert len(stairs.outer) > 50
    assert len(smooth.outer) <= 6
    assert smooth.area == pytest.approx(stairs.area, rel=0.03)
    import shapely

    assert shapely.hausdorff_distance(smooth.polygon, stairs.polygon) <= RES + 1e-9
