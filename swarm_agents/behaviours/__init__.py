"""Agent behaviours per mission, registered by name (the scenario's ``run.mission``)."""

from __future__ import annotations

import importlib
from typing import Any, Mapping

import numpy as np

from .base import Action, Behaviour

__all__ = ["BEHAVIOURS", "make_behaviour", "Action", "Behaviour"]

# mission name -> "module:Class"; imported lazily so one mission's bug cannot break another
BEHAVIOURS: dict[str, str] = {
    "disperse": "swarm_agents.behaviours.disperse:DisperseBehaviour",
    "coverage": "swarm_agents.behaviours.coverage:CoverageBehaviour",
    "mapping": "swarm_agents.behaviours.mapping:MappingBehaviour",
    "exploration": "swarm_agents.behaviours.exploration:ExplorationBehaviour",
    "exploration-random": "swarm_agents.behaviours.exploration:ExplorationBehaviour",
    "exploitation": "swarm_agents.behaviours.exploration:ExplorationBehaviour",
}


def make_behaviour(mission: str, robot_id: int, config: Mapping[str, Any], rng: np.random.Generator) -> Behaviour:
    """Instantiate the behaviour of ``mission`` (unknown missions raise KeyError)."""
    try:
        path = BEHAVIOURS[mission]
    except KeyError:
        raise KeyError(f"unknown mission {mission!r}; known: {', '.join(sorted(BEHAVIOURS))}") from None
    mod, cls = path.split(":")
    return getattr(importlib.import_module(mod), cls)(robot_id, config, rng)
