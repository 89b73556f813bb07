"""Mission-specific ground-truth plugins of :class:`world_server.judge.Judge`.

Each plugin has ``metrics(world, coord) -> dict`` (cheap, every ``truth_every`` ticks),
``final(world, coord) -> dict`` and ``ok(metrics) -> bool`` (did the mission succeed by
the truth?), optionally ``export(out_dir, coord)``.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

__all__ = ["JUDGES", "CoverageJudge"]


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


JUDGES: dict[str, type] = {"coverage": CoverageJudge}
