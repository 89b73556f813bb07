"""``swarm maps``: list, inspect and convert maps.

    swarm maps list
    swarm maps show NAME [--out PNG]
    swarm maps convert FILE [--out PNG|TOML|JSON]

``NAME`` is anything :func:`swarm_maps.loaders.load_map` accepts (a catalogue name, ``name:k=v``,
a ROS ``.yaml``, a ``.toml``/``.json`` polygon file). ``convert`` prints the polygon-file TOML
when no ``--out`` is given. Errors print one line on stderr and return 2.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys
import tempfile
from pathlib import Path

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.errors import MapError
from swarm_maps.loaders import load_map, map_to_mapping, map_to_toml
from swarm_maps.model import WorldMap
from swarm_maps.render import render_png

__all__ = ["main", "build_parser"]

logger = logging.getLogger(__name__)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``swarm maps``."""
    ap = argparse.ArgumentParser(prog="swarm maps", description="List, inspect and convert maps.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="list the built-in maps")
    show = sub.add_parser("show", help="describe a map (catalogue name, name:k=v or file)")
    show.add_argument("name")
    show.add_argument("--out", help="also render it to this PNG file")
    conv = sub.add_parser("convert", help="convert a map file to a polygon file or a picture")
    conv.add_argument("file")
    conv.add_argument("--out", help="output .toml, .json or .png (default: TOML on stdout)")
    return ap


def _write_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600; the file is a result to share
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _describe(m: WorldMap) -> str:
    xmin, ymin, xmax, ymax = m.bounds
    hexes = m.area / (math.sqrt(3) / 2)
    lines = [
        f"name      {m.name}",
        f"bounds    x {xmin:g} .. {xmax:g} m, y {ymin:g} .. {ymax:g} m",
        f"free area {m.area:.2f} m^2 (hexagonal packing at r_v = 1 m: {hexes:.0f} robots)",
        f"obstacles {m.n_holes}",
        f"walls     {len(m.segments())} segments",
    ]
    lines += [f"spot      {k} = ({x:g}, {y:g})" for k, (x, y) in m.spots.items()]
    return "\n".join(lines)


def _output(m: WorldMap, out: str) -> str:
    path = Path(out)
    if not path.parent.is_dir():
        raise MapError(f"output folder {str(path.parent)!r} does not exist; create it first")
    suffix = path.suffix.lower()
    if suffix == ".png":
        render_png(m, path)
    elif suffix == ".toml":
        _write_text(path, map_to_toml(m))
    elif suffix == ".json":
        _write_text(path, json.dumps(map_to_mapping(m), indent=1) + "\n")
    else:
        raise MapError(f"output {out!r} has an unknown type; use .png, .toml or .json")
    return str(path)


def main(argv: list[str] | None = None) -> int:
    """Run ``swarm maps``; returns the exit code (0 ok, 2 bad input)."""
    ap = build_parser()
    try:
        args = ap.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return int(exc.code or 0)
    try:
        if args.cmd == "list":
            width = max(len(n) for n in CATALOGUE)
            for name, (_, desc) in CATALOGUE.items():
                print(f"{name:<{width}}  {desc}")
        elif args.cmd == "show":
            m = load_map(args.name)
            print(_describe(m))
            if args.out:
                print(f"wrote {_output(m, args.out)}")
        else:
            m = load_map(args.file)
            if args.out:
                print(f"wrote {_output(m, args.out)}")
            else:
                sys.stdout.write(map_to_toml(m))
    except (MapError, OSError) as exc:
        print(f"swarm maps: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
