"""Built-in environments, rebuilt from the dissertation's figures and captions.

The figures of the dissertation are missing from the text, so each map is rebuilt from what the
captions and results state (robot counts, vertex counts, number of obstacles). Every factory
returns a :class:`~swarm_maps.model.WorldMap` in metres with a ``"source"`` spot (where robots
are released, §3.3), a ``"base"`` spot (the base beacon just behind the source, next to the
wall) and, for pursuit–evasion maps, a ``"pursuer_start"`` spot.

How each map was rebuilt:

``open-rect``        Fig 3.10: obstacle-free rectangle. 9.5 m × 7.1 m = 67.45 m², so a
                     hexagonal packing with spacing r_v = 1 m needs 67.45 / (√3/2) ≈ 78 robots,
                     the caption's figure. Source near the middle of the right short wall
                     ("robots deployed from the source on the right").
``structured``       Fig 3.11: 10 m × 8.65 m with four rectangular obstacles; free area
                     70.95 m² ≈ 82 robots in the ideal tessellation (the caption's 82).
``simple-entrance``  Fig 4.9: a 15 m × 12 m room with three obstacles and a 2 m wide entrance
                     corridor at the top where robots come in; free area ≈ 164 m², about 190
                     hexagonal robots (the text: ~259 deployments to cover, 100 robots build
                     the GVG).
``office``           Fig 4.10: 30 m × 16 m floor, five rooms above and five below two
                     corridors, doors 1 m wide, a corridor loop around two core blocks split by
                     a cross corridor, one table; three obstacles; too large for 270 robots to
                     fill (the text).
``random-rect``      §5.3.2 benchmark generator: 6.4 m × 4 m (the 640 × 400 px maps), random
                     axis-aligned rectangles of average diameter ``d`` until the occupied
                     ratio reaches ``o``, kept ``gap`` apart from each other and the walls.
``pe-tree``          §6.4.1 tree: a horizontal corridor with ``k`` vertical branches of
                     width ``w``.
``pe-ladder``        §6.4.1 ladder: two horizontal rails joined by ``k`` vertical steps of
                     width ``w`` (k − 1 loops).
``pe-grid``          §6.4.1 "3 × 4 grid with all narrow passages": 3 × 4 blocks separated by
                     narrow corridors.
``pe-hallway``       §6.4.1 "curved hallway with varying passage size": a closed curved
                     hallway whose width varies between 0.6 m and 2.6 m, with two pillars in
                     the wide parts (three obstacles).
``quick-room``       3 m × 2.5 m empty room (≈ 9 robots at r_v = 1 m), for fast tests.
``quick-loop``       5 m × 4.5 m room with one 1.2 m square obstacle, for mapping tests.

>>> sorted(CATALOGUE)[:3]
['office', 'open-rect', 'pe-grid']
>>> m = CATALOGUE["open-rect"][0]()
>>> round(m.area, 2), m.n_holes
(67.45, 0)
"""

from __future__ import annotations

import logging
import math
from typing import Callable

import numpy as np
import shapely
from shapely.geometry import Polygon, box

from swarm_maps.errors import MapError
from swarm_maps.model import Point, Ring, WorldMap

__all__ = ["CATALOGUE", "Factory"]

logger = logging.getLogger(__name__)

Factory = Callable[..., WorldMap]


def _rect(x0: float, y0: float, x1: float, y1: float) -> Ring:
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _spots(source: Point, base: Point, **extra: Point) -> dict[str, Point]:
    return {"source": source, "base": base, **extra}


def _positive(name: str, **values: float) -> None:
    for key, v in values.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise MapError(f"map {name!r}: parameter {key}={v!r} must be a positive number")


def open_rect(width: float = 9.5, height: float = 7.1) -> WorldMap:
    """Obstacle-free rectangle of Fig 3.10 (dissertation §3.4.2); source on the right wall."""
    _positive("open-rect", width=width, height=height)
    return WorldMap(
        "open-rect",
        _rect(0, 0, width, height),
        (),
        _spots((width - 0.3, height / 2), (width - 0.1, height / 2)),
    )


def structured() -> WorldMap:
    """Rectangle with four rectangular obstacles of Fig 3.11 (dissertation §3.4.2)."""
    holes = (
        _rect(1.5, 5.0, 3.5, 7.0),
        _rect(5.0, 1.5, 8.0, 3.0),
        _rect(1.5, 1.2, 3.0, 3.7),
        _rect(6.0, 4.8, 7.5, 7.0),
    )
    return WorldMap("structured", _rect(0, 0, 10.0, 8.65), holes, _spots((9.7, 4.3), (9.9, 4.3)))


def simple_entrance() -> WorldMap:
    """Room with three obstacles and an entrance at the top, Fig 4.9 (dissertation §4.3)."""
    outer = ((0, 0), (15, 0), (15, 12), (8.5, 12), (8.5, 13.5), (6.5, 13.5), (6.5, 12), (0, 12))
    holes = (
        _rect(3.0, 7.0, 5.5, 9.5),
        _rect(9.5, 7.0, 12.0, 9.5),
        _rect(6.0, 2.5, 9.0, 4.5),
    )
    return WorldMap("simple-entrance", outer, holes, _spots((7.5, 13.1), (7.5, 13.4)))


def office() -> WorldMap:
    """Office floor with rooms, doors and a corridor loop, like Fig 4.10 (dissertation §4.3)."""
    W, H, t, door = 30.0, 16.0, 0.2, 1.0
    y_bot, y_top = 4.5, 11.5  # front walls of the bottom and top room rows
    walls = []
    for y in (y_bot, y_top):  # front walls with one door per room
        for x0 in np.arange(0.0, W, 6.0):
            xc = x0 + 3.0
            walls.append(box(x0, y - t / 2, xc - door / 2, y + t / 2))
            walls.append(box(xc + door / 2, y - t / 2, x0 + 6.0, y + t / 2))
    for x in (6.0, 12.0, 18.0, 24.0):  # dividers between rooms
        walls.append(box(x - t / 2, 0.0, x + t / 2, y_bot))
        walls.append(box(x - t / 2, y_top, x + t / 2, H))
    blocks = [box(2.0, 6.5, 14.0, 9.5), box(16.0, 6.5, 28.0, 9.5), box(26.0, 13.5, 27.5, 14.5)]
    free = box(0, 0, W, H).difference(shapely.union_all(walls + blocks))
    if not isinstance(free, Polygon):  # pragma: no cover - construction invariant
        raise MapError("map 'office': construction produced a disconnected free space")
    free = shapely.simplify(free, 1e-9)
    return WorldMap.from_polygon("office", free, _spots((1.0, 8.0), (0.15, 8.0)))


def random_rect(
    d: float = 1.3,
    o: float = 0.3,
    seed: int = 0,
    width: float = 6.4,
    height: float = 4.0,
    gap: float = 0.2,
) -> WorldMap:
    """Random rectangular obstacles of the §5.3.2 benchmark (dissertation §5.3.2, Fig 5.14).

    Obstacle sizes are drawn until their total area reaches ``o`` of the rectangle, then placed
    largest first at uniformly random positions that keep ``gap`` from the walls, from the
    other obstacles and 0.8 m from the source; sizes that find no place are redrawn (up to
    20 rounds). Obstacles never touch, so the free space is connected and has one hole per
    obstacle.

    Parameters
    ----------
    d : float
        Average obstacle diameter (diagonal) in metres; each obstacle's is d·U(0.75, 1.25) with
        aspect ratio log-uniform in [1/2, 2].
    o : float
        Target ratio of occupied area to the whole rectangle, in [0, 0.7).
    seed : int
        Seed of the generator.
    width, height : float
        Size of the environment in metres (6.4 × 4, the 640 × 400 px maps).
    gap : float
        Minimum free gap in metres between obstacles and to the walls.
    """
    _positive("random-rect", d=d, width=width, height=height, gap=gap)
    if not 0.0 <= o < 0.7:
        raise MapError(f"map 'random-rect': parameter o={o!r} must be in [0, 0.7)")
    rng = np.random.default_rng(int(seed))
    sx, sy = 0.3, height / 2
    target = o * width * height
    placed = np.zeros((0, 4))
    occupied = 0.0
    for _ in range(20):
        sizes: list[tuple[float, float]] = []
        total = 0.0
        while occupied + total < target:
            diag = d * rng.uniform(0.75, 1.25)
            aspect = math.exp(rng.uniform(math.log(0.5), math.log(2.0)))
            w, h = diag * aspect / math.sqrt(1 + aspect * aspect), diag / math.sqrt(1 + aspect * aspect)
            sizes.append((w, h))
            total += w * h
        if not sizes:
            break
        for w, h in sorted(sizes, key=lambda s: -s[0] * s[1]):
            placed, area = _place_rect(rng, placed, w, h, width, height, gap, (sx, sy))
            occupied += area
            if occupied >= target:
                break
    if occupied < target:
        logger.warning("random-rect: reached occupied ratio %.3f of %.3f", occupied / (width * height), o)
    holes = tuple(_rect(*map(float, r)) for r in placed)
    return WorldMap("random-rect", _rect(0, 0, width, height), holes, _spots((sx, sy), (0.1, sy)))


def _place_rect(
    rng: np.random.Generator,
    placed: np.ndarray,
    w: float,
    h: float,
    width: float,
    height: float,
    gap: float,
    source: Point,
    tries: int = 4000,
) -> tuple[np.ndarray, float]:
    """Try ``tries`` random positions of a w × h box at once; return the boxes and area added."""
    swap = rng.random(tries) < 0.5
    ww, hh = np.where(swap, h, w), np.where(swap, w, h)
    ok = (ww + 2 * gap < width) & (hh + 2 * gap < height)
    x0 = gap + rng.random(tries) * np.maximum(width - 2 * gap - ww, 0.0)
    y0 = gap + rng.random(tries) * np.maximum(height - 2 * gap - hh, 0.0)
    x1, y1 = x0 + ww, y0 + hh
    dx = np.maximum(np.maximum(x0 - source[0], source[0] - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - source[1], source[1] - y1), 0.0)
    ok &= np.hypot(dx, dy) > 0.8
    if len(placed):
        p = placed[None, :, :]
        overlap = (
            (x0[:, None] < p[..., 2] + gap)
            & (p[..., 0] < x1[:, None] + gap)
            & (y0[:, None] < p[..., 3] + gap)
            & (p[..., 1] < y1[:, None] + gap)
        )
        ok &= ~overlap.any(axis=1)
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return placed, 0.0
    i = int(idx[0])
    return np.vstack([placed, [x0[i], y0[i], x1[i], y1[i]]]), float(ww[i] * hh[i])


def pe_tree(k: int = 2, w: float = 1.0, length: float = 4.0, spacing: float = 3.0) -> WorldMap:
    """Tree of §6.4.1: a corridor with ``k`` vertical branches of width ``w`` (no loops)."""
    _positive("pe-tree", k=k, w=w, length=length, spacing=spacing)
    if spacing <= w:
        raise MapError(f"map 'pe-tree': spacing={spacing} must exceed the width w={w}")
    k = int(k)
    parts = [box(0, 0, (k + 1) * spacing, w)]
    for i in range(1, k + 1):
        x = i * spacing
        parts.append(box(x - w / 2, 0, x + w / 2, w + length))
    free = shapely.simplify(shapely.union_all(parts), 1e-9)
    start = (w / 2, w / 2)
    return WorldMap.from_polygon("pe-tree", free, _spots(start, (0.1, w / 2), pursuer_start=start))


def pe_ladder(k: int = 3, w: float = 1.0, length: float = 4.0, spacing: float = 3.0) -> WorldMap:
    """Ladder of §6.4.1: two rails joined by ``k`` vertical steps of width ``w`` (k − 1 loops)."""
    _positive("pe-ladder", k=k, w=w, length=length, spacing=spacing)
    k = int(k)
    if k < 2 or spacing <= w:
        raise MapError(f"map 'pe-ladder': need k >= 2 (got {k}) and spacing > w (got {spacing} <= {w})")
    total_w = (k - 1) * spacing + w
    holes = tuple(_rect(i * spacing + w, w, (i + 1) * spacing, w + length) for i in range(k - 1))
    start = (w / 2, w / 2)
    return WorldMap(
        "pe-ladder", _rect(0, 0, total_w, 2 * w + length), holes, _spots(start, (0.1, w / 2), pursuer_start=start)
    )


def pe_grid(rows: int = 3, cols: int = 4, block: float = 1.5, passage: float = 0.8) -> WorldMap:
    """``rows`` × ``cols`` blocks separated by narrow passages (§6.4.1, Fig 6.12)."""
    _positive("pe-grid", rows=rows, cols=cols, block=block, passage=passage)
    rows, cols = int(rows), int(cols)
    p, b = passage, block
    holes = tuple(
        _rect(p + j * (b + p), p + i * (b + p), p + j * (b + p) + b, p + i * (b + p) + b)
        for i in range(rows)
        for j in range(cols)
    )
    outer = _rect(0, 0, cols * b + (cols + 1) * p, rows * b + (rows + 1) * p)
    start = (p / 2, p / 2)
    return WorldMap("pe-grid", outer, holes, _spots(start, (0.1, p / 2), pursuer_start=start))


def pe_hallway(n: int = 120) -> WorldMap:
    """Closed curved hallway of varying width with two pillars (§6.4.1, Fig 6.13).

    Inner wall r_i(φ) = 3 + 0.6 sin 2φ, width w(φ) = 1.6 + sin(3φ + 0.7) ∈ [0.6, 2.6] m,
    centred at (6, 6); pillars of radius 0.35 m in two of the three widest places.
    """
    phi = np.linspace(0.0, 2 * np.pi, int(n), endpoint=False)
    r_in = 3.0 + 0.6 * np.sin(2 * phi)
    r_out = r_in + 1.6 + np.sin(3 * phi + 0.7)
    c = np.array([6.0, 6.0])
    circ = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    outer = tuple(map(tuple, c + circ * r_out[:, None]))
    inner = tuple(map(tuple, c + circ * r_in[:, None]))
    holes: list[Ring] = [inner]
    for f in ((np.pi / 2 - 0.7) / 3, (np.pi / 2 - 0.7) / 3 + 2 * np.pi / 3):
        ri = 3.0 + 0.6 * np.sin(2 * f)
        mid = c + np.array([np.cos(f), np.sin(f)]) * (ri + 1.3)
        holes.append(tuple(tuple(q) for q in np.asarray(shapely.Point(mid).buffer(0.35, 4).exterior.coords)[:-1]))
    f0 = np.pi
    ri0 = 3.0 + 0.6 * np.sin(2 * f0)
    wi0 = 1.6 + np.sin(3 * f0 + 0.7)
    u = np.array([np.cos(f0), np.sin(f0)])
    start = tuple(c + u * (ri0 + wi0 / 2))
    base = tuple(c + u * (ri0 + wi0 - 0.1))
    return WorldMap("pe-hallway", outer, tuple(holes), _spots(start, base, pursuer_start=start))


def quick_room(width: float = 3.0, height: float = 2.5) -> WorldMap:
    """Small empty room for fast tests (≈ 9 robots at r_v = 1 m)."""
    _positive("quick-room", width=width, height=height)
    return WorldMap(
        "quick-room", _rect(0, 0, width, height), (), _spots((width - 0.3, height / 2), (width - 0.1, height / 2))
    )


def quick_loop() -> WorldMap:
    """Small room with one square obstacle, for mapping tests (one hole)."""
    return WorldMap(
        "quick-loop", _rect(0, 0, 5.0, 4.5), (_rect(1.9, 1.65, 3.1, 2.85),), _spots((4.7, 2.25), (4.9, 2.25))
    )


CATALOGUE: dict[str, tuple[Factory, str]] = {
    "open-rect": (open_rect, "obstacle-free 9.5 m x 7.1 m rectangle, ~78 robots hexagonal (Fig 3.10)"),
    "structured": (structured, "10 m x 8.65 m with 4 rectangular obstacles, ~82 robots (Fig 3.11)"),
    "simple-entrance": (simple_entrance, "15 m x 12 m room, 3 obstacles, entrance at the top (Fig 4.9)"),
    "office": (office, "30 m x 16 m office: 10 rooms, doors, corridor loop, 3 obstacles (Fig 4.10)"),
    "random-rect": (random_rect, "6.4 m x 4 m random rectangles; params d, o, seed (sec 5.3.2)"),
    "pe-tree": (pe_tree, "pursuit-evasion tree: corridor with k branches of width w (sec 6.4.1)"),
    "pe-ladder": (pe_ladder, "pursuit-evasion ladder: k steps of width w, k-1 loops (sec 6.4.1)"),
    "pe-grid": (pe_grid, "pursuit-evasion 3 x 4 grid of blocks with narrow passages (sec 6.4.1)"),
    "pe-hallway": (pe_hallway, "pursuit-evasion curved hallway of varying width, 3 obstacles (sec 6.4.1)"),
    "quick-room": (quick_room, "3 m x 2.5 m empty room for fast tests (~9 robots)"),
    "quick-loop": (quick_loop, "5 m x 4.5 m room with one square obstacle, for mapping tests"),
}
"""Map name -> (factory(**params) -> WorldMap, one-line description)."""
