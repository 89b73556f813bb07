"""The world's rerun view: truth drawn on the sim-time timeline (a sink, no logic).

* ``world/map``: walls, logged once as static;
* ``world/robots``: true positions coloured by role (deployed, depot hidden, failed grey);
* ``world/links``: visibility links of the current frames;
* ``world/landmarks``: landmarks, static;
* ``world/coord/<name>``: the coordinator's topological outputs (robot-ID edges and
  vertex sets) drawn at true positions — only the world knows them (DESIGN §2);
* ``metrics/<name>``: ground-truth metrics as time series.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

__all__ = ["WorldViz", "ROLE_COLOURS"]

ROLE_COLOURS = {
    "deployed": (40, 110, 220),
    "failed": (150, 150, 150),
    "base": (230, 160, 0),
}
SET_COLOURS = {
    "frontier": (0, 200, 220),  # K in cyan
    "kept": (220, 0, 220),
    "obstacle": (140, 90, 40),  # O in brown
    "redundant": (230, 60, 60),
    "gvg": (220, 0, 220),  # APGVG in magenta
    "path": (60, 200, 60),
    "entering": (250, 200, 0),
}


class WorldViz:
    """Log the world's truth to a :class:`swarm_runtime.recording.Recorder`."""

    def __init__(self, rec: Any, world_map: Any, world: Any, every: int = 1) -> None:
        self.rec = rec
        self.every = max(1, every)
        if not rec.enabled:
            return
        import rerun as rr

        self.rr = rr
        segs = np.asarray(world_map.segments(), dtype=float)
        rec.log("world/map", rr.LineStrips2D(segs.reshape(-1, 2, 2), colors=[(30, 30, 30)]), static=True)
        base = getattr(world, "base_xy", None)
        if base is not None:
            rec.log("world/base", rr.Points2D([base], colors=[ROLE_COLOURS["base"]], radii=[0.08]), static=True)
        lm = getattr(world, "landmarks", None)
        if lm is not None and getattr(lm, "xy", None) is not None and len(lm.xy):
            rec.log("world/landmarks", rr.Points2D(np.asarray(lm.xy), colors=[(0, 160, 0)], radii=[0.02]), static=True)

    def tick(self, world: Any, frames: Mapping[int, Any], coord: Mapping[str, Any], metrics: Mapping[str, Any]) -> None:
        if not self.rec.enabled or world.tick % self.every:
            return
        rr = self.rr
        st = world.state()
        ids = np.asarray(st["ids"])
        xy = np.asarray(st["xy"], dtype=float)
        dep = np.asarray(st["deployed"])
        failed = np.asarray(st["failed"])
        self.rec.set_time(world.tick, world.time)
        show = dep | failed
        cols = np.where(failed[show, None], ROLE_COLOURS["failed"], ROLE_COLOURS["deployed"])
        self.rec.log("world/robots", rr.Points2D(xy[show], colors=cols, radii=[0.05],
                                                 labels=[str(int(i)) for i in ids[show]]))
        pos = {int(i): xy[k] for k, i in enumerate(ids)}
        strips = []
        for rid, f in frames.items():
            if not f.deployed:
                continue
            for j, _ in f.neighbours:
                if j in pos and rid < j:
                    strips.append([pos[rid], pos[j]])
        self.rec.log("world/links", rr.LineStrips2D(np.asarray(strips).reshape(-1, 2, 2) if strips else np.zeros((0, 2, 2)),
                                                    colors=[(200, 120, 220)], radii=[0.005]))
        for name, data in coord.items():
            self._coord(name, data, pos)
        for k, v in metrics.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                self.rec.scalar(f"metrics/{k}", float(v))

    def _coord(self, name: str, data: Mapping[str, Any], pos: Mapping[int, np.ndarray]) -> None:
        """Draw a coordinator blob at true positions.

        Any list of ID pairs (``edges``, ``frontier``, ``obstacle`` ...) becomes line strips,
        any list of IDs (``redundant``, ``kept`` ...) becomes points, coloured by key name
        (K cyan, O brown, APGVG magenta, redundant red). Landmark-ID blobs are skipped.
        """
        if name in ("landmark_complex", "summary"):
            return
        rr = self.rr
        for key, value in data.items():
            if not isinstance(value, list) or not value or key == "vertices":
                continue
            col = SET_COLOURS.get("gvg" if name == "apgvg" and key == "edges" else key, (150, 150, 150))
            if all(isinstance(e, list) and len(e) == 2 for e in value):
                strips = [[pos[a], pos[b]] for a, b in value if a in pos and b in pos]
                arr = np.asarray(strips, dtype=float).reshape(-1, 2, 2)
                self.rec.log(f"world/coord/{name}/{key}", rr.LineStrips2D(arr, colors=[col], radii=[0.012]))
            elif all(isinstance(v, int) for v in value):
                pts = np.asarray([pos[i] for i in value if i in pos], dtype=float).reshape(-1, 2)
                self.rec.log(f"world/coord/{name}/{key}", rr.Points2D(pts, colors=[col], radii=[0.07]))
