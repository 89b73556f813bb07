"""Mission-specific ground-truth plugins of :class:`world_server.judge.Judge`.

Each plugin has ``metrics(world, coord) -> dict`` (cheap, every ``truth_every`` ticks),
``final(world, coord) -> dict`` and ``ok(metrics) -> bool`` (did the mission succeed by
the truth?), optionally ``export(out_dir, coord)``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping

import numpy as np

__all__ = ["JUDGES", "CoverageJudge"]


def _write(path: Any, text: str) -> None:
    """Write atomically: a crash never leaves half a file under the final name."""
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


def _live_xy(world: Any) -> tuple[np.ndarray, np.ndarray]:
    st = world.state()
    mask = np.asarray(st["deployed"]) & ~np.asarray(st["failed"])
    return np.asarray(st["ids"])[mask], np.asarray(st["xy"])[mask]


class CoverageJudge:
    """Coverage (ch. 3): true coverage fraction and robots vs hexagonal packing."""

    def __init__(self, scenario: Mapping[str, Any], world_map: Any) -> None:
        self.map = world_map
        self.r_v = float(scenario["sensing"]["r_v"])
        self.target = float(scenario["mission"].get("target_coverage", 0.99))

    def metrics(self, world: Any, coord: Mapping[str, Any]) -> dict[str, Any]:
        from world_server.truth.coverage import coverage_fraction

        _, xy = _live_xy(world)
        return {"coverage": float(coverage_fraction(self.map, xy, self.r_v))}

    def final(self, world: Any, coord: Mapping[str, Any]) -> dict[str, Any]:
        from world_server.truth.hexpack import hex_packing_count

        ids, xy = _live_xy(world)
        m = self.metrics(world, coord)
        hexn = int(hex_packing_count(self.map.area, self.r_v))
        summary = coord.get("summary", {})
        redundant = set(summary.get("redundant", []))
        used = int(len(ids))
        necessary = int(len([i for i in ids if int(i) not in redundant]))
        m.update({
            "robots_used": used,
            "robots_necessary": necessary,
            "hex_packing_count": hexn,
            "ratio_used_to_hex": used / hexn if hexn else float("nan"),
            "ratio_necessary_to_hex": necessary / hexn if hexn else float("nan"),
            "free_area_m2": float(self.map.area),
        })
        return m

    def ok(self, metrics: Mapping[str, Any]) -> bool:
        return float(metrics.get("coverage", 0.0)) >= self.target


class MappingJudge(CoverageJudge):
    """Mapping (ch. 4): is the APGVG of kept robots topologically right and near the medial axis?

    * the sub-complex of the **true** visibility Rips complex induced by the kept robots is
      connected and its β1 equals the number of holes of the free space, and as many
      independent loops of it go round holes (not one round free floor in place of one
      round an obstacle);
    * every kept robot lies within r_v of the free space's medial axis;
    * fewer robots were used than full coverage of the map needs (hexagonal packing).
    """

    def final(self, world: Any, coord: Mapping[str, Any]) -> dict[str, Any]:
        from coordinator.topology.homology import betti_numbers
        from coordinator.topology.rips import rips_from_neighbours
        from world_server.truth.hexpack import hex_packing_count
        from world_server.truth.holes import hole_count, hole_loops, hole_points
        from world_server.truth.medial_axis import distance_to_medial_axis

        summary = coord.get("summary", {})
        kept = {int(r) for r in summary.get("kept", [])}
        frames = world.frames()
        nbrs = {r: [j for j, _ in frames[r].neighbours if j in kept] for r in kept if r in frames}
        K = rips_from_neighbours(nbrs, max_dim=2)
        betti = betti_numbers(K) if nbrs else [0, 0]
        holes = int(hole_count(self.map))
        st = world.state()
        pos = {int(i): xy for i, xy in zip(st["ids"], st["xy"])}
        kept_xy = np.array([pos[r] for r in sorted(kept) if r in pos]).reshape(-1, 2)
        dist = distance_to_medial_axis(self.map, kept_xy) if len(kept_xy) else np.zeros(0)
        used = int(summary.get("robots_used", int(np.sum(st["deployed"]))))
        hexn = int(hex_packing_count(self.map.area, self.r_v))
        m = super().metrics(world, coord)
        m.update({
            "kept_robots": len(kept),
            "kept_beta0": int(betti[0]) if betti else 0,
            "kept_beta1": int(betti[1]) if len(betti) > 1 else 0,
            "holes": holes,
            # the loops that go round holes (the rest of β1 goes round free floor)
            "kept_hole_loops": hole_loops(hole_points(self.map), pos,
                                          [(a, b) for a, nb in nbrs.items() for b in nb if a < b]) if holes else 0,
            "max_dist_to_medial_axis": float(dist.max()) if len(dist) else float("nan"),
            "share_within_rv_of_medial_axis": float(np.mean(dist <= self.r_v)) if len(dist) else 0.0,
            "robots_used": used,
            "hex_packing_count": hexn,
            "apgvg_cycles": summary.get("apgvg_cycles"),
            "deployments": summary.get("deployments"),
            # the axis phase after Algorithm 6 (coordinator/mapping/tighten.py)
            "axis_trips": summary.get("axis_trips", 0),
            "axis_placed": summary.get("axis_placed", 0),
            "axis_slides": summary.get("axis_slides", 0),
        })
        return m

    def ok(self, metrics: Mapping[str, Any]) -> bool:
        return (metrics.get("kept_beta0") == 1 and metrics.get("kept_beta1") == metrics.get("holes")
                and metrics.get("kept_hole_loops", metrics.get("holes")) == metrics.get("holes")
                and metrics.get("share_within_rv_of_medial_axis", 0.0) == 1.0)

    def export(self, out_dir: Any, coord: Mapping[str, Any], world: Any) -> None:
        """The APGVG as a graph of robot IDs (JSON and GraphML) in the run folder, with the
        true positions added as drawing hints ``x``, ``y`` (the world knows them)."""
        from coordinator.mapping.export import from_json, to_graphml, to_json

        data = coord.get("apgvg") or coord.get("summary", {}).get("apgvg")
        if not data:
            return
        g = from_json(data)
        st = world.state()
        for rid, xy in zip(st["ids"], st["xy"]):
            if int(rid) in g:
                g.nodes[int(rid)]["x"], g.nodes[int(rid)]["y"] = float(xy[0]), float(xy[1])
        _write(out_dir / "apgvg.json", json.dumps(to_json(g), indent=1))
        _write(out_dir / "apgvg.graphml", to_graphml(g))


class ExplorationJudge:
    """Exploration (ch. 5): completion ρ, κ = β1 / obstacles and Acc of the built complex.

    ρ is the share of free-space samples (a 0.1 m grid) whose noise-free visible landmark
    set is a non-empty face of the complex the coordinator published
    (:func:`coordinator.exploration.metrics.completion`).
    """

    def __init__(self, scenario: Mapping[str, Any], world_map: Any) -> None:
        self.map = world_map
        self.sc = scenario
        self.target = float(scenario["mission"].get("target_completion", 0.9))
        self._visible: list[set[int]] | None = None

    def visible_sets(self, world: Any, spacing: float = 0.1) -> list[set[int]]:
        if self._visible is not None:
            return self._visible
        from dataclasses import replace

        from world_server.sensing import Sensor

        b = self.map.bounds
        xs = np.arange(b[0] + spacing / 2, b[2], spacing)
        ys = np.arange(b[1] + spacing / 2, b[3], spacing)
        pts = np.array([(x, y) for y in ys for x in xs])
        pts = pts[self.map.contains(pts)]
        params = replace(world.sensor.params, sigma=0.0, p_miss=0.0, p_confuse=0.0)
        sensor = Sensor(self.map, params, landmarks=world.landmarks)
        out: list[set[int]] = []
        rng = np.random.default_rng(0)
        for k in range(0, len(pts), 2000):
            chunk = pts[k:k + 2000]
            n = len(chunk)
            r = sensor.sense(np.arange(n), chunk, np.zeros(n), np.zeros(n, bool), {}, rng,
                             observers=np.ones(n, bool))
            out += [{int(lid) for lid, _ in r[i].landmarks} if i in r else set() for i in range(n)]
        self._visible = out
        return out

    def _free(self, coord: Mapping[str, Any]) -> list[list[int]]:
        return (coord.get("landmark_complex") or {}).get("free_simplices", [])

    def metrics(self, world: Any, coord: Mapping[str, Any]) -> dict[str, Any]:
        from coordinator.exploration.metrics import completion

        return {"completion": float(completion(self.visible_sets(world), self._free(coord)))}

    def final(self, world: Any, coord: Mapping[str, Any]) -> dict[str, Any]:
        from coordinator.exploration.metrics import accuracy, hole_ratio
        from coordinator.topology.complex import SimplicialComplex
        from coordinator.topology.homology import betti_numbers
        from world_server.truth.holes import hole_count

        m = self.metrics(world, coord)
        K = SimplicialComplex([tuple(s) for s in self._free(coord)], max_dim=2)
        betti = betti_numbers(K) if K.vertices() else [0, 0]
        beta1 = int(betti[1]) if len(betti) > 1 else 0
        holes = int(hole_count(self.map))
        kappa = hole_ratio(beta1, holes)
        m.update({"beta1": beta1, "holes": holes, "kappa": float(kappa),
                  "accuracy": float(accuracy(m["completion"], kappa)),
                  "landmarks": int(len(world.landmarks.ids)) if world.landmarks is not None else 0,
                  "iterations": int(world.tick)})
        return m

    def ok(self, metrics: Mapping[str, Any]) -> bool:
        return float(metrics.get("completion", 0.0)) >= self.target

    def export(self, out_dir: Any, coord: Mapping[str, Any], world: Any) -> None:
        """The built landmark complex with its bearing lookup table (for exploitation)."""
        data = coord.get("landmark_complex")
        if data:
            _write(out_dir / "landmark_complex.json", json.dumps(data, indent=1))


JUDGES: dict[str, type] = {
    "coverage": CoverageJudge,
    "mapping": MappingJudge,
    "exploration": ExplorationJudge,
    "exploration-random": ExplorationJudge,
    "exploitation": ExplorationJudge,
}
