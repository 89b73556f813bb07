"""The coordinator-side mission interface: a pure state machine (no I/O).

The coordinator process (``coordinator.node``) owns one :class:`Mission`. Each lockstep
tick it passes the mission the observations every live robot published for that tick and
publishes what the mission returns: tasks for robots, robots to release from the depot,
state to publish under ``coord/<name>``, and whether the mission is done. A mission sees
only what agents publish (IDs, bearings, touch, landmark IDs, status) — never positions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from swarm_msgs import Observation, Task

__all__ = ["Mission", "MissionOutput"]


@dataclass
class MissionOutput:
    """Result of one mission step.

    ``tasks`` are sent to their robots (the node assigns sequence numbers, so a mission
    may build Tasks with ``seq=1``); ``release`` lists robots the world takes out of the
    depot and places at the source; ``publish`` maps a state name (e.g. ``"complex"``) to
    a JSON-like dict published under ``coord/<name>`` (the world draws it at true
    positions); ``progress`` in [0, 1] feeds the launcher's progress bar.
    """

    tasks: list[Task] = field(default_factory=list)
    release: list[int] = field(default_factory=list)
    publish: dict[str, dict[str, Any]] = field(default_factory=dict)
    done: bool = False
    success: bool = True
    progress: float = 0.0


class Mission:
    """Base class: do nothing, never finish (the run ends at ``max_ticks``).

    Parameters
    ----------
    config : Mapping[str, Any]
        The resolved scenario (``mission``, ``sensing``, ``robots`` sections; the map only
        for pursuit–evasion on a given map, DESIGN §2).
    robot_ids : list[int]
        IDs of every robot of the run (deployed or in the depot).
    rng : numpy.random.Generator
        The coordinator's generator, derived from the run seed.
    """

    def __init__(self, config: Mapping[str, Any], robot_ids: list[int], rng: np.random.Generator) -> None:
        self.config = config
        self.robot_ids = list(robot_ids)
        self.rng = rng

    def step(self, tick: int, time: float, obs: Mapping[int, Observation]) -> MissionOutput:
        return MissionOutput()

    def summary(self) -> dict[str, Any]:
        """Figures for result.json (the coordinator's own view; truth comes from the world)."""
        return {}
