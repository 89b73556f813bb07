"""Drawing a PE graph and snapshots of a strategy (dissertation Fig 6.12–6.13 style).

Returns a :class:`PIL.Image.Image`; writing it is the caller's job (this module does no I/O).
Each panel shows the free space (when known), the graph, contaminated vertices in red,
clear ones in green and pursuers as blue rings, at evenly spaced steps of the strategy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import networkx as nx
from PIL import Image, ImageDraw

from .graph import PursuitGraph
from .strategy import Strategy
from .transition import evader_components, update_contamination

__all__ = ["draw_strategy", "layout"]

RED, GREEN, BLUE, GREY, WALL = (214, 48, 49), (39, 174, 96), (41, 98, 255), (190, 190, 190), (60, 60, 60)


def layout(graph: PursuitGraph) -> list[tuple[float, float]]:
    """Vertex positions: the graph's own, else a seeded spring layout."""
    if graph.positions is not None:
        return [tuple(p) for p in graph.positions]
    pos = nx.spring_layout(graph.to_networkx(), seed=0)
    return [tuple(map(float, pos[v])) for v in range(graph.n)]


def _contamination(graph: PursuitGraph, steps: Sequence[Sequence[int]]) -> list[int]:
    out = []
    c = 0
    for t, cfg in enumerate(steps):
        occ = 0
        for v in cfg:
            occ |= 1 << v
        comps = evader_components(graph, occ)
        c = graph.full & ~occ if t == 0 else update_contamination(c, comps)
        out.append(c)
    return out


def draw_strategy(
    graph: PursuitGraph,
    strategy: Strategy | None = None,
    *,
    polygon: object | None = None,
    panels: int = 8,
    size: int = 360,
) -> Image.Image:
    """Image of the graph, with ``panels`` snapshots of ``strategy`` if given.

    Parameters
    ----------
    graph : PursuitGraph
    strategy : Strategy, optional
    polygon : shapely Polygon, optional
        Free space to draw behind the graph [m].
    panels : int
        Maximum number of snapshots.
    size : int
        Panel width in pixels.
    """
    pos = layout(graph)
    xs = [p[0] for p in pos]
    ys = [p[1] for p in pos]
    if polygon is not None and hasattr(polygon, "bounds"):
        xmin, ymin, xmax, ymax = polygon.bounds
    else:
        xmin, xmax, ymin, ymax = min(xs), max(xs), min(ys), max(ys)
    span = max(xmax - xmin, ymax - ymin, 1e-9)
    pad = 16
    w = size
    h = max(60, int((size - 2 * pad) * (ymax - ymin) / span) + 2 * pad + 18)
    scale = (size - 2 * pad) / span

    def px(p: Sequence[float]) -> tuple[float, float]:
        return (pad + (p[0] - xmin) * scale, h - pad - (p[1] - ymin) * scale)

    if strategy is None or not strategy.steps:
        picks: list[int] = [-1]
        cont: list[int] = []
    else:
        cont = _contamination(graph, strategy.steps)
        total = len(strategy.steps)
        k = max(1, min(panels, total))
        picks = sorted({round(i * (total - 1) / max(1, k - 1)) for i in range(k)})
    cols = min(4, len(picks))
    rows = math.ceil(len(picks) / cols)
    img = Image.new("RGB", (cols * w, rows * h), "white")
    r = max(2.0, min(6.0, size / 60))
    for n, t in enumerate(picks):
        ox, oy = (n % cols) * w, (n // cols) * h
        d = ImageDraw.Draw(img)

        def at(p: Sequence[float]) -> tuple[float, float]:
            x, y = px(p)
            return (ox + x, oy + y)

        if polygon is not None and hasattr(polygon, "exterior"):
            for ring in (polygon.exterior, *polygon.interiors):
                d.line([at(c) for c in ring.coords], fill=WALL, width=2)
        for u, v in graph.edges():
            d.line([at(pos[u]), at(pos[v])], fill=GREY, width=1)
        c = cont[t] if t >= 0 else 0
        occupied = list(strategy.steps[t]) if t >= 0 and strategy is not None else []
        for v in range(graph.n):
            x, y = at(pos[v])
            col = RED if (c >> v) & 1 else (GREEN if t >= 0 else GREY)
            d.ellipse([x - r, y - r, x + r, y + r], fill=col)
            if v in occupied:
                d.ellipse([x - 2 * r, y - 2 * r, x + 2 * r, y + 2 * r], outline=BLUE, width=3)
                if occupied.count(v) > 1:  # stacked pursuers
                    d.text((x + 2 * r, y - 3 * r), f"x{occupied.count(v)}", fill=BLUE)
        if t >= 0:
            d.text((ox + 4, oy + 2), f"step {t}: {bin(c).count('1')} contaminated", fill=(0, 0, 0))
    return img
