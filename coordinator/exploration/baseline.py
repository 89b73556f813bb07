"""Random-walk baseline of landmark exploration (dissertation §5.3.1, Fig 5.13).

Every deployed robot random-walks for the whole run; the mission only folds what they
report into the landmark complex and the frontier table, exactly as the proposed method does
(:class:`.mission.LandmarkComplexBuilder`), and publishes the complex so that the world can
measure completion. The text stops the random walk "at the same completion" as the proposed
method: completion is a truth figure, so the stop is given as ``mission.target_ticks`` (stop
after that many ticks) or decided by the caller from the world's completion (the benchmark
does this); the run also ends if the frontier table empties, the proposed method's own rule.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

from swarm_msgs import Observation, Task

from ..mission import MissionOutput
from .mission import LandmarkComplexBuilder

__all__ = ["RandomWalkExplorationMission"]


class RandomWalkExplorationMission(LandmarkComplexBuilder):
    """Mission ``exploration-random``: random walks, complex accumulation, same stop rule."""

    def __init__(
        self,
        config: Mapping[str, Any],
        robot_ids: list[int],
        rng: np.random.Generator,
        complex_factory: Callable[[], Any] | None = None,
    ) -> None:
        super().__init__(config, robot_ids, rng, complex_factory)
        self.publish_every = int(self.params.get("publish_every", 50))
        self.target_ticks = int(self.params.get("target_ticks", 0))
        self._walking: set[int] = set()

    def step(self, tick: int, time: float, obs: Mapping[int, Observation]) -> MissionOutput:
        out = MissionOutput()
        self.ingest(obs)
        out.release = self.releases(tick)
        for rid in sorted(obs):
            if obs[rid].status not in ("depot", "failed") and rid not in self._walking:
                self._walking.add(rid)
                out.tasks.append(Task(rid, 1, "walk", params={"job": float(rid + 1), "duration": 0.0}))
        ended = (self.target_ticks > 0 and tick >= self.target_ticks) or (
            bool(self.frontiers.status) and len(self.frontiers) == 0
        )
        if ended:
            self.done_tick = tick
            out.done = True
            out.progress = 1.0
            out.publish["landmark_complex"] = self.published(tick, final=True)
            return out
        if self.publish_every > 0 and tick % self.publish_every == 0:
            out.publish["landmark_complex"] = self.published(tick)
        if self.target_ticks > 0:
            out.progress = min(1.0, tick / self.target_ticks)
        return out

    def summary(self) -> dict[str, Any]:
        return {"done_tick": self.done_tick, "frontiers": self.frontiers.counts(), "reports": self.n_reports}
