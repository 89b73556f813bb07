"""Draw a map (and optionally points, edges and discs on it) to a PNG file with pillow.

Free space is white, obstacles and the outside are dark grey, walls black; spots are marked
with a small labelled cross (``source`` green, ``base`` blue, ``pursuer_start`` orange, others
purple). The file is written atomically: to a temporary file next to ``path``, then
``os.replace``, so a reader never sees half an image.

>>> import tempfile, os
>>> from swarm_maps.catalogue import CATALOGUE
>>> d = tempfile.mkdtemp()
>>> render_png(CATALOGUE["quick-loop"][0](), os.path.join(d, "m.png"), points=[[1, 1], [4, 3]], edges=[(0, 1)])
>>> from PIL import Image; Image.open(os.path.join(d, "m.png")).size
(800, 722)
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from PIL import Image, ImageDraw

from swarm_maps.model import WorldMap

__all__ = ["render_png", "render_image"]

Color = tuple[int, int, int] | str

FREE = (255, 255, 255)
OBSTACLE = (70, 70, 70)
WALL = (0, 0, 0)
SPOT_COLORS: dict[str, Color] = {"source": (0, 150, 0), "base": (0, 90, 220), "pursuer_start": (230, 120, 0)}


def _colors(value: Color | Sequence[Color] | None, n: int, default: Color) -> list[Color]:
    if value is None:
        return [default] * n
    if isinstance(value, str) or (isinstance(value, tuple) and len(value) == 3 and all(isinstance(c, int) for c in value)):
        return [value] * n  # type: ignore[list-item]
    seq = list(value)  # type: ignore[arg-type]
    if len(seq) != n:
        raise ValueError(f"render: got {len(seq)} colours for {n} items; give one colour or one per item")
    return seq


def render_image(
    world_map: WorldMap,
    points: ArrayLike | None = None,
    edges: ArrayLike | None = None,
    *,
    point_colors: Color | Sequence[Color] | None = None,
    edge_colors: Color | Sequence[Color] | None = None,
    discs: float | None = None,
    disc_color: Color = (200, 225, 255),
    size: int = 800,
    point_px: int | Sequence[int] = 3,
    spots: bool = True,
    triangles: ArrayLike | None = None,
    triangle_color: Color = (245, 215, 245),
) -> Image.Image:
    """The picture as a pillow Image (see :func:`render_png` for the parameters)."""
    xmin, ymin, xmax, ymax = world_map.bounds
    span = max(xmax - xmin, ymax - ymin, 1e-9)
    margin = 10
    scale = (size - 2 * margin) / span
    w = int(round((xmax - xmin) * scale)) + 2 * margin
    h = int(round((ymax - ymin) * scale)) + 2 * margin

    def px(p: ArrayLike) -> list[tuple[float, float]]:
        a = np.asarray(p, dtype=float).reshape(-1, 2)
        return [(margin + (x - xmin) * scale, h - margin - (y - ymin) * scale) for x, y in a]

    img = Image.new("RGB", (w, h), OBSTACLE)
    draw = ImageDraw.Draw(img)
    draw.polygon(px(world_map.outer), fill=FREE)
    pts = None if points is None else np.asarray(points, dtype=float).reshape(-1, 2)
    if discs is not None and pts is not None:
        for x, y in px(pts):
            r = discs * scale
            draw.ellipse([x - r, y - r, x + r, y + r], fill=disc_color)
    if triangles is not None:
        t = np.asarray(triangles)
        if pts is None or t.size and (t.ndim != 2 or t.shape[1] != 3 or not np.issubdtype(t.dtype, np.integer)):
            raise ValueError("render: triangles must be (K, 3) index triples into points")
        for tri in t.reshape(-1, 3):
            draw.polygon(px(pts[tri]), fill=triangle_color)
    for hole in world_map.holes:
        draw.polygon(px(hole), fill=OBSTACLE)
    for ring in (world_map.outer, *world_map.holes):
        c = px(ring)
        draw.line(c + c[:1], fill=WALL, width=2)
    if edges is not None:
        e = np.asarray(edges)
        if e.ndim == 2 and e.shape[1] == 2 and pts is not None and np.issubdtype(e.dtype, np.integer):
            segs = np.hstack([pts[e[:, 0]], pts[e[:, 1]]])
        elif e.ndim == 2 and e.shape[1] == 4:
            segs = e.astype(float)
        else:
            raise ValueError("render: edges must be (M, 2) index pairs into points or (M, 4) segments x1, y1, x2, y2")
        for seg, col in zip(segs, _colors(edge_colors, len(segs), (40, 90, 200))):
            (a, b) = px(seg.reshape(2, 2))
            draw.line([a, b], fill=col, width=2)
    if pts is not None:
        radii = [point_px] * len(pts) if isinstance(point_px, int) else list(point_px)
        if len(radii) != len(pts):
            raise ValueError(f"render: got {len(radii)} point sizes for {len(pts)} points; give one size or one per point")
        for (x, y), col, r in zip(px(pts), _colors(point_colors, len(pts), (200, 30, 30)), radii):
            draw.ellipse([x - r, y - r, x + r, y + r], fill=col)
    if spots:
        for name, p in world_map.spots.items():
            (x, y) = px(p)[0]
            col = SPOT_COLORS.get(name, (140, 40, 160))
            draw.line([(x - 6, y), (x + 6, y)], fill=col, width=2)
            draw.line([(x, y - 6), (x, y + 6)], fill=col, width=2)
            draw.text((x + 7, y - 12), name, fill=col)
    return img


def render_png(
    world_map: WorldMap,
    path: str | os.PathLike[str],
    points: ArrayLike | None = None,
    edges: ArrayLike | None = None,
    *,
    point_colors: Color | Sequence[Color] | None = None,
    edge_colors: Color | Sequence[Color] | None = None,
    discs: float | None = None,
    disc_color: Color = (200, 225, 255),
    size: int = 800,
    point_px: int | Sequence[int] = 3,
    spots: bool = True,
    triangles: ArrayLike | None = None,
    triangle_color: Color = (245, 215, 245),
) -> None:
    """Render ``world_map`` to the PNG file ``path`` (written atomically).

    Parameters
    ----------
    world_map : WorldMap
        The map to draw.
    path : path-like
        Output file; its folder must exist.
    points : (N, 2) array, optional
        Points in metres (robots), drawn as dots.
    edges : (M, 2) int array or (M, 4) float array, optional
        Index pairs into ``points``, or segments ``x1, y1, x2, y2`` in metres.
    point_colors, edge_colors : colour or list of colours, optional
        One pillow colour for all, or one per point / edge.
    discs : float, optional
        Radius in metres of a light disc drawn under every point (visibility disks).
    size : int
        Longest side of the picture in pixels (default 800).
    point_px : int or list of int
        Dot radius in pixels, for all points or one per point.
    spots : bool
        Whether to mark the map's named spots.
    triangles : (K, 3) int array, optional
        Index triples into ``points`` drawn as filled triangles under the edges (the
        2-simplices of a complex: a loop that bounds no triangles stays unfilled).
    triangle_color : colour
        Their fill.
    """
    img = render_image(
        world_map, points, edges, point_colors=point_colors, edge_colors=edge_colors, discs=discs,
        disc_color=disc_color, size=size, point_px=point_px, spots=spots, triangles=triangles,
        triangle_color=triangle_color,
    )
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600; the file is a result to share
        with os.fdopen(fd, "wb") as fh:
            img.save(fh, format="PNG")
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
