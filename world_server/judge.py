"""Ground-truth judging of a run (DESIGN §9): the "loop functions" that see everything.

The judge reads the world's true state and the coordinator's published outputs
(``coord/<name>`` blobs: robot IDs and landmark IDs only) and computes the figures that
go into ``result.json``. Nothing here is ever sent to an agent or the coordinator.

Per mission:

* ``disperse``: mean number of visible neighbours, share of robots with ≤ k neighbours;
* ``coverage``: true coverage fraction of free space (raster, line of sight), robots used
  vs the hexagonal-packing count for the same free area and spacing r_v;
* ``mapping``: the kept robots' induced Rips sub-complex — connected, β1 vs the free
  space's number of holes — and their distance to the true medial axis;
* ``exploration``: completion ρ, κ = β1 / holes, Acc (§5.3.2);
* ``pursuit``: worst-case contamination of a free-space raster.
"""

from __future__ import annotations

import hashlib
import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

log = logging.getLogger(__name__)

__all__ = ["Judge"]


class Judge:
    """Mission-aware ground-truth metrics.

    Parameters
    ----------
    scenario : dict
        The resolved scenario.
    world_map : WorldMap
        The true map.
    world : World
        The pure world (for its robot IDs and parameters).
    """

    def __init__(self, scenario: Mapping[str, Any], world_map: Any, world: Any) -> None:
        self.sc = scenario
        self.map = world_map
        self.mission = scenario["run"]["mission"]
        self.r_v = float(scenario["sensing"]["r_v"])
        self._plugin = _plugin_for(self.mission, scenario, world_map)

    # ------------------------------------------------------------------ per tick
    def metrics(self, world: Any, coord: Mapping[str, Any], frames: Mapping[int, Any] | None = None) -> dict[str, Any]:
        st = world.state()
        deployed = np.asarray(st["deployed"])
        failed = np.asarray(st["failed"])
        out: dict[str, Any] = {
            "tick": int(world.tick),
            "sim_time": float(world.time),
            "deployed": int((deployed & ~failed).sum()),
            "failed": int(failed.sum()),
        }
        if frames:
            counts = [len(f.neighbours) for f in frames.values() if f.deployed]
            out["mean_neighbours"] = float(np.mean(counts)) if counts else 0.0
        if self._plugin is not None:
            out.update(self._plugin.metrics(world, coord))
        return out

    def headline(self, metrics: Mapping[str, Any]) -> dict[str, Any]:
        """The one or two figures the progress bar shows."""
        keys = ("coverage", "deployed", "completion", "contaminated", "mean_neighbours")
        return {k: metrics[k] for k in keys if k in metrics}

    # ------------------------------------------------------------------ end of run
    def final(self, world: Any, coord: Mapping[str, Any]) -> dict[str, Any]:
        frames = world.frames()
        out: dict[str, Any] = {"mission": self.mission, "ok": True}
        out["metrics"] = self.metrics(world, coord, frames)
        out["state_digest"] = state_digest(world)
        if self.mission == "disperse":
            k = int(self.sc["mission"].get("k", 3))
            counts = [len(f.neighbours) for f in frames.values() if f.deployed]
            out["metrics"]["share_le_k"] = float(np.mean([c <= k for c in counts])) if counts else 0.0
        if self._plugin is not None:
            out["metrics"].update(self._plugin.final(world, coord))
            out["ok"] = bool(self._plugin.ok(out["metrics"]))
        return out

    def export(self, out_dir: Path, coord: Mapping[str, Any], world: Any) -> None:
        """Write the mission's exported maps (GraphML / JSON) into the run folder."""
        if self._plugin is not None and hasattr(self._plugin, "export"):
            try:
                self._plugin.export(out_dir, coord, world)
            except Exception:  # pragma: no cover - export must not lose result.json
                log.exception("export failed")


def state_digest(world: Any) -> str:
    """SHA-256 of the exact final robot poses: equal digests mean identical runs."""
    st = world.state()
    h = hashlib.sha256()
    for key in ("ids", "xy", "heading", "deployed", "failed"):
        h.update(np.ascontiguousarray(st[key]).tobytes())
    return h.hexdigest()


def _plugin_for(mission: str, scenario: Mapping[str, Any], world_map: Any) -> Any:
    from world_server import judges

    cls = judges.JUDGES.get(mission)
    return cls(scenario, world_map) if cls is not None else None

