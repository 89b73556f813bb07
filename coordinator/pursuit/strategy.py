"""A strategy on the graph and its JSON form (dissertation §6.1.1, Definitions 4 and 7).

Planners work on multisets (sorted tuples). :meth:`Strategy.from_configs` assigns the moves
to individual pursuers: at every step the one multiset element that changes, u → w, is given
to the lowest-numbered pursuer standing on u. The result is π: {0..T} → V^N with exactly one
pursuer moving along one edge per step.

When the graph comes from a map, each move u → w is executed along τ_uw (§6.1.1), so the
JSON carries waypoints in metres next to the vertex sequences.

>>> s = Strategy.from_configs([(0, 0), (0, 1), (1, 1)])
>>> s.per_pursuer(), s.moves()
([[0, 1, 1], [0, 0, 1]], [(1, 0, 0, 1), (2, 1, 0, 1)])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from .configuration import moved_vertex
from .errors import PursuitInputError
from .graph import Point, PursuitGraph

__all__ = ["Strategy"]


@dataclass(frozen=True)
class Strategy:
    """Per-pursuer trajectories on G.

    Attributes
    ----------
    steps : tuple of tuple of int
        ``steps[t][i]`` = vertex of pursuer i after step t; ``steps[0]`` is p_I.
    """

    steps: tuple[tuple[int, ...], ...]

    @property
    def n_pursuers(self) -> int:
        return len(self.steps[0]) if self.steps else 0

    @property
    def length(self) -> int:
        """Number of moves T."""
        return max(0, len(self.steps) - 1)

    @classmethod
    def from_configs(cls, configs: Sequence[Sequence[int]], start: Sequence[int] | None = None) -> "Strategy":
        """Assign a multiset sequence (one pursuer move per step) to individual pursuers."""
        if not configs:
            raise PursuitInputError("strategy: no configurations")
        cur = list(start) if start is not None else list(configs[0])
        if sorted(cur) != sorted(configs[0]):
            raise PursuitInputError("strategy: start does not match the first configuration")
        out = [tuple(cur)]
        for t in range(1, len(configs)):
            mv = moved_vertex(tuple(sorted(configs[t - 1])), tuple(sorted(configs[t])))
            if mv is None:
                raise PursuitInputError(f"strategy: step {t} is not a single-pursuer move")
            u, w = mv
            cur[cur.index(u)] = w
            out.append(tuple(cur))
        return cls(tuple(out))

    def per_pursuer(self) -> list[list[int]]:
        """Vertex sequence of every pursuer (one entry per step)."""
        return [[cfg[i] for cfg in self.steps] for i in range(self.n_pursuers)]

    def moves(self) -> list[tuple[int, int, int, int]]:
        """(step, pursuer, from, to) for every step that moves a pursuer."""
        out = []
        for t in range(1, len(self.steps)):
            a, b = self.steps[t - 1], self.steps[t]
            for i in range(len(a)):
                if a[i] != b[i]:
                    out.append((t, i, a[i], b[i]))
        return out

    def waypoints(self, graph: PursuitGraph) -> list[list[Point]]:
        """Waypoints [m] of every pursuer: its start, then τ of each of its moves (§6.1.1)."""
        if graph.positions is None:
            raise PursuitInputError("strategy: graph has no positions for waypoints")
        pos = graph.positions
        out: list[list[Point]] = [[pos[v]] for v in self.steps[0]]
        for _, i, u, w in self.moves():
            out[i].extend(path_between(graph, u, w)[1:])
        return out

    def to_json(self, graph: PursuitGraph) -> dict[str, Any]:
        """JSON-ready dict: vertex labels per pursuer and, when known, waypoints in metres."""
        lab = [_jsonable(x) for x in graph.labels]
        doc: dict[str, Any] = {
            "pursuers": self.n_pursuers,
            "steps": self.length,
            "vertices": [[lab[v] for v in seq] for seq in self.per_pursuer()],
            "moves": [],
        }
        for t, i, u, w in self.moves():
            mv: dict[str, Any] = {"step": t, "pursuer": i, "from": lab[u], "to": lab[w]}
            if graph.positions is not None:
                mv["path_m"] = [[round(x, 4), round(y, 4)] for x, y in path_between(graph, u, w)]
            doc["moves"].append(mv)
        if graph.positions is not None:
            doc["waypoints_m"] = [[[round(x, 4), round(y, 4)] for x, y in wp] for wp in self.waypoints(graph)]
        return doc


def path_between(graph: PursuitGraph, u: int, w: int) -> tuple[Point, ...]:
    """τ_uw as waypoints from u to w (straight segment when no path is stored)."""
    assert graph.positions is not None
    if (u, w) in graph.paths:
        return tuple(graph.paths[(u, w)])
    if (w, u) in graph.paths:
        return tuple(reversed(graph.paths[(w, u)]))
    return (graph.positions[u], graph.positions[w])


def _jsonable(x: Any) -> Any:
    if isinstance(x, (int, float, str, bool)) or x is None:
        return x
    if isinstance(x, (frozenset, set)):
        return sorted((_jsonable(y) for y in x), key=repr)
    if isinstance(x, tuple):
        return [_jsonable(y) for y in x]
    return str(x)
