"""Load a :class:`~swarm_maps.model.WorldMap` from a catalogue name, a ROS map or a polygon file.

Accepted specs (:func:`load_map`):

- ``"open-rect"`` — a name of :data:`swarm_maps.catalogue.CATALOGUE`;
- ``"random-rect:d=1.0,o=0.3,seed=4"`` — a name with factory parameters;
- ``"maps/lab.yaml"`` — a ROS map_server map (YAML + PGM/PNG image), see :func:`load_ros_map`;
- ``"maps/lab.toml"`` or ``"maps/lab.json"`` — a polygon file, format below;
- a mapping (the ``[map]`` section of a scenario): ``{"name": ..., "params": {...}}`` (or the
  parameters as keys next to ``name``), ``{"file": ...}`` or an inline polygon
  ``{"outer": ..., "holes": ..., "spots": ...}``; any of them may add ``"spots"`` to add or
  move named spots, a ROS file may add ``"simplify"`` and ``"min_hole_area"``.

Polygon file format (TOML; JSON has the same keys)::

    name = "lab"                                   # optional, default: the file name
    outer = [[0, 0], [6, 0], [6, 4], [0, 4]]       # outer wall, metres, any orientation
    holes = [                                      # obstacles, each a list of [x, y]
      [[2, 1], [3, 1], [3, 2], [2, 2]],
    ]
    [spots]                                        # named points of free space
    source = [5.5, 2.0]                            # where robots are released (required
    base = [5.9, 2.0]                              #  by the world; placed automatically
    pursuer_start = [0.5, 0.5]                     #  at the widest point when missing)

Rings list their vertices in order around the boundary; the closing edge is implicit and
repeating the first vertex at the end is allowed. A ring needs three non-collinear vertices;
rings may not cross themselves or each other; obstacles must be strictly inside the outer
wall; every spot must lie in free space. Any violation raises :class:`MapError`.

>>> load_map("quick-room").n_holes
0
>>> load_map("pe-ladder:k=4").n_holes
3
>>> load_map({"outer": [[0, 0], [2, 0], [2, 2], [0, 2]], "spots": {"source": [1, 1]}}).area
4.0
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import logging
import math
import tomllib
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from PIL import Image, UnidentifiedImageError

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.errors import MapError
from swarm_maps.model import WorldMap, ring_of
from swarm_maps.raster import free_polygon, max_clearance_point
from swarm_maps.ros_yaml import parse_flat_yaml

__all__ = [
    "load_map",
    "parse_spec",
    "load_ros_map",
    "load_polygon_file",
    "map_from_mapping",
    "map_to_mapping",
    "map_to_toml",
]

logger = logging.getLogger(__name__)

_POLY_KEYS = {"name", "outer", "holes", "spots"}
_SPEC_KEYS = {"name", "params", "file", "spots", "simplify", "min_hole_area", "outer", "holes"}
_KIND = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
ROS_DEFAULTS: dict[str, Any] = {"negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}


def _coerce(value: str) -> Any:
    low = value.strip().lower()
    if low in ("true", "yes", "on"):
        return True
    if low in ("false", "no", "off"):
        return False
    for cast in (int, float):
        try:
            return cast(value)
        except ValueError:
            pass
    return value.strip()


def parse_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """Split ``"name:k=v,k=v"`` into the name and a dict of parameters (numbers parsed).

    >>> parse_spec("pe-tree:k=3,w=2.0")
    ('pe-tree', {'k': 3, 'w': 2.0})
    """
    name, _, rest = spec.partition(":")
    params: dict[str, Any] = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise MapError(f"map spec {spec!r}: parameter {item!r} is not key=value; write e.g. {name}:k=3")
        params[key.strip()] = _coerce(value)
    return name.strip(), params


def _from_catalogue(name: str, params: Mapping[str, Any]) -> WorldMap:
    if name not in CATALOGUE:
        raise MapError(
            f"unknown map name {name!r}; choose one of {', '.join(sorted(CATALOGUE))} "
            "(`swarm maps list`) or give a .yaml/.toml/.json file"
        )
    factory = CATALOGUE[name][0]
    sig = inspect.signature(factory)
    bad = sorted(set(params) - set(sig.parameters))
    if bad:
        allowed = ", ".join(sig.parameters) or "none"
        raise MapError(f"map {name!r} has no parameter {bad[0]!r}; allowed: {allowed}")
    kwargs: dict[str, Any] = {}
    for key, value in params.items():
        default = sig.parameters[key].default
        try:
            if isinstance(default, bool):
                kwargs[key] = bool(value)
            elif isinstance(default, int):
                if float(value) != int(float(value)):
                    raise ValueError
                kwargs[key] = int(float(value))
            elif isinstance(default, float):
                kwargs[key] = float(value)
            else:
                kwargs[key] = value
        except (TypeError, ValueError):
            raise MapError(
                f"map {name!r}: parameter {key}={value!r} must be {_KIND.get(type(default), 'a value')}"
            ) from None
    world_map = factory(**kwargs)
    label = name + (":" + ",".join(f"{k}={v}" for k, v in params.items()) if params else "")
    return dataclasses.replace(world_map, name=label)


def _spots_of(value: Any, where: str) -> dict[str, tuple[float, float]]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise MapError(f"{where}: 'spots' must be a table name = [x, y], got {type(value).__name__}")
    out: dict[str, tuple[float, float]] = {}
    for key, p in value.items():
        try:
            x, y = (float(p[0]), float(p[1]))
            if len(p) != 2 or not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError
        except (TypeError, ValueError, IndexError):
            raise MapError(f"{where}: spot {key!r} is {p!r}, expected [x, y] in metres") from None
        out[str(key)] = (x, y)
    return out


def _with_source(world_map: WorldMap) -> WorldMap:
    if "source" in world_map.spots:
        return world_map
    source = max_clearance_point(world_map.polygon)
    logger.info("map %r has no 'source' spot; placed it at (%.2f, %.2f)", world_map.name, *source)
    return world_map.with_spots({"source": source})


def map_from_mapping(data: Mapping[str, Any], name: str = "polygon", where: str | None = None) -> WorldMap:
    """Build a map from a polygon mapping ``{"outer", "holes", "spots", "name"}``."""
    where = where or f"map {name!r}"
    unknown = sorted(set(data) - _POLY_KEYS)
    if unknown:
        raise MapError(f"{where}: unknown key {unknown[0]!r}; allowed keys: name, outer, holes, spots")
    if "outer" not in data:
        raise MapError(f"{where}: missing key 'outer'; give the outer wall as [[x, y], ...]")
    name = str(data.get("name", name))
    outer = data["outer"]
    holes = data.get("holes", [])
    if not isinstance(outer, (list, tuple)) or not isinstance(holes, (list, tuple)):
        raise MapError(f"{where}: 'outer' must be a list of [x, y] and 'holes' a list of such lists")
    outer_ring = ring_of(outer, f"{where}: outer wall")
    hole_rings = tuple(ring_of(h, f"{where}: obstacle {k}") for k, h in enumerate(holes))
    spots = _spots_of(data.get("spots"), where)
    return _with_source(WorldMap(name, outer_ring, hole_rings, spots))


def load_polygon_file(path: str | Path) -> WorldMap:
    """Load a polygon file (``.toml`` or ``.json``, format in the module docstring)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise MapError(f"cannot read map file {str(p)!r} ({exc.strerror}); check the path") from None
    try:
        data = tomllib.loads(text) if p.suffix.lower() == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise MapError(f"map file {str(p)!r} is not valid {p.suffix[1:].upper()}: {exc}") from None
    if not isinstance(data, dict):
        raise MapError(f"map file {str(p)!r} must hold a table with 'outer', 'holes', 'spots'")
    data.setdefault("name", p.stem)
    return map_from_mapping(data, name=p.stem, where=f"map file {str(p)!r}")


def _image_free(path: Path, cfg: Mapping[str, Any], where: str) -> np.ndarray:
    try:
        with Image.open(path) as im:
            im.load()
            alpha = np.asarray(im.getchannel("A")) if "A" in im.getbands() else None
            gray = np.asarray(im.convert("RGB"), dtype=np.float64).mean(axis=2)
    except (OSError, UnidentifiedImageError) as exc:
        raise MapError(f"{where}: cannot read image {str(path)!r} ({exc}); give a readable PGM/PNG") from None
    mode = cfg["mode"]
    shade = gray / 255.0
    if mode == "raw":
        value = np.rint(gray)
        occ = np.where(value <= 100, value / 100.0, np.nan)  # > 100 is unknown
    else:
        occ = shade if cfg["negate"] else 1.0 - shade
        if mode == "scale" and alpha is not None:
            occ = np.where(alpha == 255, occ, np.nan)
    with np.errstate(invalid="ignore"):
        return np.asarray(occ < cfg["free_thresh"], dtype=bool)


def _ros_config(raw: Mapping[str, Any], where: str) -> dict[str, Any]:
    missing = [k for k in ("image", "resolution", "origin") if k not in raw]
    if missing:
        raise MapError(f"{where}: missing key {missing[0]!r}; a ROS map YAML needs image, resolution, origin")
    cfg = {**ROS_DEFAULTS, **raw}
    try:
        cfg["resolution"] = float(cfg["resolution"])
        origin = [float(v) for v in cfg["origin"]]
        cfg["negate"] = int(cfg["negate"])
        cfg["occupied_thresh"] = float(cfg["occupied_thresh"])
        cfg["free_thresh"] = float(cfg["free_thresh"])
    except (TypeError, ValueError):
        raise MapError(
            f"{where}: resolution, thresholds must be numbers, negate 0 or 1 and origin [x, y, yaw]"
        ) from None
    if not (cfg["resolution"] > 0 and math.isfinite(cfg["resolution"])):
        raise MapError(f"{where}: resolution={cfg['resolution']} must be a positive number of metres per cell")
    if len(origin) not in (2, 3) or not all(math.isfinite(v) for v in origin):
        raise MapError(f"{where}: origin={cfg['origin']!r} must be [x, y, yaw] in metres and radians")
    if cfg["negate"] not in (0, 1):
        raise MapError(f"{where}: negate={cfg['negate']} must be 0 or 1")
    if not 0.0 <= cfg["free_thresh"] < cfg["occupied_thresh"] <= 1.0:
        raise MapError(f"{where}: need 0 <= free_thresh < occupied_thresh <= 1")
    if cfg["mode"] not in ("trinary", "scale", "raw"):
        raise MapError(f"{where}: mode={cfg['mode']!r} must be trinary, scale or raw")
    cfg["origin"] = origin
    return cfg


def load_ros_map(
    path: str | Path,
    *,
    spots: Mapping[str, Any] | None = None,
    simplify: float | None = None,
    min_hole_area: float | None = None,
) -> WorldMap:
    """Load a ROS map_server map: a YAML file naming a PGM/PNG occupancy image.

    YAML keys (map_server): ``image`` (path relative to the YAML file), ``resolution``
    (m/cell), ``origin`` ([x, y, yaw] of the lower-left pixel), ``negate`` (0/1, default 0),
    ``occupied_thresh`` (default 0.65), ``free_thresh`` (default 0.196), ``mode``
    (``trinary`` default, ``scale``, ``raw``). Extension keys: ``source: [x, y]`` and
    ``spots: {name: [x, y], ...}``.

    A pixel of shade s = value/255 (mean of RGB) has occupancy p = s if negate else 1 − s; in
    raw mode p = value/100 (values above 100 are unknown); in scale mode a transparent pixel
    is unknown. A cell is free when p < free_thresh; occupied and unknown cells are walls.
    Free cells are traced into a polygon (:func:`swarm_maps.raster.free_polygon`, simplified
    with tolerance ``simplify``, default one cell); the component containing the source (or
    the world origin, or else the largest) is kept and its holes of at least
    ``min_hole_area`` (default 4 cells) become obstacles.
    """
    p = Path(path)
    where = f"ROS map {str(p)!r}"
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise MapError(f"cannot read ROS map YAML {str(p)!r} ({exc.strerror}); check the path") from None
    try:
        raw = parse_flat_yaml(text)
    except ValueError as exc:
        raise MapError(f"{where}: {exc}") from None
    cfg = _ros_config(raw, where)
    free = _image_free((p.parent / str(cfg["image"])).resolve(), cfg, where)
    all_spots = _spots_of(raw.get("spots"), where)
    if "source" in raw:
        all_spots.update(_spots_of({"source": raw["source"]}, where))
    all_spots.update(_spots_of(spots, where))
    res = cfg["resolution"]
    poly = free_polygon(
        free,
        res,
        cfg["origin"],
        simplify=simplify,
        keep=all_spots.get("source"),
        min_hole_area=4 * res * res if min_hole_area is None else float(min_hole_area),
        name=str(p),
    )
    return _with_source(WorldMap.from_polygon(p.stem, poly, all_spots))


def _load_file(path: str, options: Mapping[str, Any]) -> WorldMap:
    suffix = Path(path).suffix.lower()
    if suffix in (".yaml", ".yml"):
        return load_ros_map(
            path, spots=options.get("spots"), simplify=options.get("simplify"),
            min_hole_area=options.get("min_hole_area"),
        )
    if suffix in (".toml", ".json"):
        world_map = load_polygon_file(path)
        extra = _spots_of(options.get("spots"), f"map file {path!r}")
        return world_map.with_spots(extra) if extra else world_map
    raise MapError(f"map file {path!r} has an unknown type; use .yaml (ROS map), .toml or .json (polygons)")


def load_map(spec: str | Mapping[str, Any]) -> WorldMap:
    """Load a map from a catalogue name, ``name:k=v`` spec, file path or mapping (see module doc).

    Raises
    ------
    MapError
        With one line naming the problem and the fix.
    """
    if isinstance(spec, Mapping):
        if "outer" in spec:
            unknown = sorted(set(spec) - _POLY_KEYS)
            if unknown:
                raise MapError(f"map section: unknown key {unknown[0]!r}; an inline map has outer, holes, spots, name")
            return map_from_mapping(dict(spec), name=str(spec.get("name", "inline")))
        extra = _spots_of(spec.get("spots"), "map section")
        if "file" in spec and spec["file"]:
            unknown = sorted(set(spec) - _SPEC_KEYS - {"name", "params"})
            if unknown:
                raise MapError(f"map section: unknown key {unknown[0]!r} for a map file; use file, spots, simplify, min_hole_area")
            return _load_file(str(spec["file"]), spec)
        if "name" not in spec:
            raise MapError("map section needs 'name' (a catalogue map) or 'file' (a .yaml/.toml/.json map)")
        params = spec.get("params") or {}
        if not isinstance(params, Mapping):
            raise MapError("map section: 'params' must be a table of factory parameters")
        # any other key is a factory parameter too: {"name": "pe-tree", "k": 3}
        loose = {k: v for k, v in spec.items() if k not in _SPEC_KEYS}
        name, more = parse_spec(str(spec["name"]))
        world_map = _from_catalogue(name, {**more, **loose, **params})
        return world_map.with_spots(extra) if extra else world_map
    if not isinstance(spec, str) or not spec.strip():
        raise MapError(f"map spec {spec!r} must be a catalogue name, a file path or a table")
    spec = spec.strip()
    if Path(spec).suffix.lower() in (".yaml", ".yml", ".toml", ".json"):
        return _load_file(spec, {})
    name, params = parse_spec(spec)
    return _from_catalogue(name, params)


def map_to_mapping(world_map: WorldMap) -> dict[str, Any]:
    """The polygon-file mapping of a map (JSON-ready; inverse of :func:`map_from_mapping`)."""
    return {
        "name": world_map.name,
        "outer": [list(p) for p in world_map.outer],
        "holes": [[list(p) for p in h] for h in world_map.holes],
        "spots": {k: list(v) for k, v in world_map.spots.items()},
    }


def map_to_toml(world_map: WorldMap) -> str:
    """The polygon-file TOML text of a map (round-trips through :func:`load_polygon_file`)."""

    def ring(r: tuple[tuple[float, float], ...]) -> str:
        return "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in r) + "]"

    lines = [f"name = {json.dumps(world_map.name)}", f"outer = {ring(world_map.outer)}", "holes = ["]
    lines += [f"  {ring(h)}," for h in world_map.holes]
    lines += ["]", "", "[spots]"]
    lines += [f"{json.dumps(k)} = [{x!r}, {y!r}]" for k, (x, y) in world_map.spots.items()]
    return "\n".join(lines) + "\n"
