"""The agent-side mission interface: a pure state machine per robot (no I/O).

An agent process (``swarm_agents.node``) owns one :class:`Behaviour`. Each lockstep tick it
hands the behaviour the tasks the coordinator sent (in order) and the sensor frame, and
publishes what the behaviour returns: a velocity in the robot's own frame and a status.
The behaviour sees nothing else: no position, no range, no map (DESIGN §2).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from swarm_msgs import SensorFrame, Task

__all__ = ["Behaviour", "Action"]


@dataclass(frozen=True)
class Action:
    """What a behaviour decides for one tick.

    ``vx, vy`` are m/s in the robot's own frame; ``status`` is one of
    :data:`swarm_msgs.STATUSES`; ``info`` carries a few numbers for the coordinator
    (e.g. the task sequence number that was finished); ``report`` False skips the
    observation message this tick (e.g. exploration reports only when its landmark set
    changes) — lockstep then still needs the coordinator to hear a heartbeat, so the node
    sends a minimal observation anyway when the coordinator is in the wait set.
    """

    vx: float = 0.0
    vy: float = 0.0
    status: str = "idle"
    info: dict[str, float] = field(default_factory=dict)
    report: bool = True


class Behaviour:
    """Base class: hold still, report ``idle``. Missions subclass it.

    Parameters
    ----------
    robot_id : int
        This robot's ID.
    config : Mapping[str, Any]
        The agent section of the resolved scenario: ``sensing`` (r_v, n_touch, sigma,
        compass), ``robots`` (max_speed, radius), ``mission`` (mission parameters).
    rng : numpy.random.Generator
        This robot's generator, derived from the run seed and the robot ID.
    """

    def __init__(self, robot_id: int, config: Mapping[str, Any], rng: np.random.Generator) -> None:
        self.robot_id = robot_id
        self.config = config
        self.rng = rng
        self.task: Task | None = None

    def on_task(self, task: Task) -> None:
        """Accept a new task (replaces the current one)."""
        self.task = task

    def step(self, frame: SensorFrame, dt: float) -> Action:
        """Map one sensor frame to an action."""
        return Action(status="idle" if frame.deployed else "depot")
