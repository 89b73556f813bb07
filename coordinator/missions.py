"""Coordinator missions registered by name (the scenario's ``run.mission``)."""

from __future__ import annotations

import importlib
from typing import Any, Mapping

import numpy as np

from coordinator.mission import Mission

__all__ = ["MISSIONS", "make_mission"]

# mission name -> "module:Class"; imported lazily so one mission's bug cannot break another
MISSIONS: dict[str, str] = {
    "disperse": "coordinator.mission:Mission",
    "coverage": "coordinator.coverage.mission:CoverageMission",
    "mapping": "coordinator.mapping.mission:MappingMission",
    "exploration": "coordinator.exploration.mission:ExplorationMission",
    "exploration-random": "coordinator.exploration.baseline:RandomWalkExplorationMission",
    "exploitation": "coordinator.exploration.exploitation:ExploitationMission",
}


def make_mission(name: str, config: Mapping[str, Any], robot_ids: list[int], rng: np.random.Generator) -> Mission:
    """Instantiate the coordinator side of mission ``name``."""
    try:
        path = MISSIONS[name]
    except KeyError:
        raise KeyError(f"unknown mission {name!r}; known: {', '.join(sorted(MISSIONS))}") from None
    mod, cls = path.split(":")
    return getattr(importlib.import_module(mod), cls)(config, robot_ids, rng)
