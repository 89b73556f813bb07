"""Messages of the wire contract (DESIGN §4): frozen dataclasses, SI units, no I/O.

Units: metres, seconds, radians counter-clockwise; a robot's local frame has x forward.
Bearings are in [-π, π]. Robot IDs are ``0 ≤ id < MAX_ROBOTS``; the base beacon of §3.3 is
reported by bearing sensors like a robot under the reserved ID :data:`BASE_ID`.

Which process sends what:

=================  ================================  ==========================
message            key                               sender -> receiver
=================  ================================  ==========================
:class:`Clock`     ``clock``                         world -> all
:class:`SensorFrame` ``robot/<id>/sense``            world -> agent <id>
:class:`Command`   ``robot/<id>/cmd``                agent -> world
:class:`Observation` ``robot/<id>/obs``              agent -> coordinator
:class:`Task`      ``robot/<id>/task``               coordinator -> agent (world watches)
:class:`CoordAck`  ``coord/ack``                     coordinator -> world
:class:`Blob`      ``coord/<name>``, ``truth/<name>`` state, metrics, results
:class:`RegisterRequest` / :class:`RegisterReply`  ``register`` queryable of the world
=================  ================================  ==========================
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "SCHEMA_VERSION",
    "MAX_ROBOTS",
    "MAX_LANDMARKS",
    "MAX_LIST",
    "BASE_ID",
    "STATUSES",
    "TASK_KINDS",
    "Clock",
    "SensorFrame",
    "Command",
    "Observation",
    "Task",
    "CoordAck",
    "Blob",
    "RegisterRequest",
    "RegisterReply",
    "MESSAGE_TYPES",
]

SCHEMA_VERSION = 1
MAX_ROBOTS = 4096
MAX_LANDMARKS = 1_000_000
MAX_LIST = 4096
"""Size cap for any list inside a message (neighbours, landmarks, waypoints ...)."""
BASE_ID = MAX_ROBOTS
"""Reserved ID under which the base/source beacon appears in bearing lists (§3.3)."""

STATUSES = ("idle", "depot", "moving", "arrived", "stuck", "exploring", "done", "failed")
TASK_KINDS = (
    "hold",  # stay where you are
    "release",  # leave the depot: the world places the body at the source
    "goto",  # visual homing / bearing control to the desired bearings of waypoints[-1]
    "follow",  # follow a sequence of waypoints (bearing sets), skipping ahead when possible
    "openloop",  # drive along a direction relative to one reference bearing for a time
    "explore",  # exploration phase 2 at a frontier (ids = the frontier's landmarks)
    "walk",  # biased/unbiased random walk
    "scale",  # scale correction: move out until a link breaks, drive back until it returns
    "disperse",  # trivial mission of the runtime
)


@dataclass(frozen=True)
class Clock:
    """Tick announcement. ``live`` is the set of robots the world waits for."""

    tick: int
    time: float
    dt: float
    live: tuple[int, ...] = ()
    realtime: bool = False


@dataclass(frozen=True)
class SensorFrame:
    """Everything robot ``robot_id`` senses at ``tick``, in its own frame.

    ``neighbours`` and ``landmarks`` are ``(id, bearing)`` pairs; ``touch`` has one flag per
    sector (sector k spans bearings [-π + 2πk/N_T, -π + 2π(k+1)/N_T)); ``compass`` is the
    heading in the world frame only where the scenario grants a compass, else None.
    ``task_seq`` is the number of tasks issued to this robot so far: the agent applies them
    all before acting, which keeps lockstep runs deterministic.
    """

    robot_id: int
    tick: int
    time: float
    neighbours: tuple[tuple[int, float], ...] = ()
    touch: tuple[bool, ...] = ()
    landmarks: tuple[tuple[int, float], ...] = ()
    compass: float | None = None
    deployed: bool = True
    task_seq: int = 0


@dataclass(frozen=True)
class Command:
    """Velocity command in the robot's own frame (m/s), for ``tick``."""

    robot_id: int
    tick: int
    vx: float = 0.0
    vy: float = 0.0


@dataclass(frozen=True)
class Observation:
    """What an agent reports: its sensing plus status. No positions, no ranges."""

    robot_id: int
    tick: int
    neighbours: tuple[tuple[int, float], ...] = ()
    touch: tuple[bool, ...] = ()
    landmarks: tuple[tuple[int, float], ...] = ()
    status: str = "idle"
    task_seq: int = 0
    compass: float | None = None
    info: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Task:
    """Instruction from the coordinator to one robot.

    ``waypoints`` is a sequence of bearing sets: each a tuple of ``(reference_id, desired
    bearing)``; the bearings are in the frame named by ``params['frame']`` semantics of the
    mission (the receiving robot's own frame unless the task says ``world``/compass).
    ``ids`` carries IDs the task refers to (frontier landmarks, references to avoid).
    """

    robot_id: int
    seq: int
    kind: str
    waypoints: tuple[tuple[tuple[int, float], ...], ...] = ()
    ids: tuple[int, ...] = ()
    params: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class CoordAck:
    """The coordinator is done with ``tick``.

    ``seqs`` lists ``(robot_id, task_seq)`` for every robot that got a task this tick;
    ``release`` lists robots to take out of the depot and place at the source; ``done``
    ends the mission; ``progress`` in [0, 1] feeds the launcher's progress bar.
    """

    tick: int
    seqs: tuple[tuple[int, int], ...] = ()
    release: tuple[int, ...] = ()
    done: bool = False
    success: bool = True
    progress: float = 0.0


@dataclass(frozen=True)
class Blob:
    """Free-form but size-capped state: coordinator outputs, truth metrics, results."""

    kind: str
    tick: int
    data: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RegisterRequest:
    """Ask the world for a robot ID (``wanted`` = -1 for any free one)."""

    wanted: int = -1
    host: str = ""


@dataclass(frozen=True)
class RegisterReply:
    """The world's answer: an ID (-1 when none is free) and the agent's configuration."""

    robot_id: int
    config: dict[str, Any] = field(default_factory=dict)
    reason: str = ""


MESSAGE_TYPES: dict[str, type] = {
    cls.__name__: cls
    for cls in (
        Clock,
        SensorFrame,
        Command,
        Observation,
        Task,
        CoordAck,
        Blob,
        RegisterRequest,
        RegisterReply,
    )
}
