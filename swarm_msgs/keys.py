"""Key expressions of the wire contract, built in this one place (DESIGN §4).

Every process of a run lives under ``swarm/<run>/``. Nothing else in the code base spells a
key by hand: it calls a method of :class:`Keys`.

>>> k = Keys("demo")
>>> k.sense(3)
'swarm/demo/robot/3/sense'
>>> k.alive("agent", 3)
'swarm/demo/alive/agent/3'
>>> Keys.robot_id_of("swarm/demo/robot/17/obs")
17
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Keys", "ROOT", "valid_run_id"]

ROOT = "swarm"
_RUN_RE = re.compile(r"^[A-Za-z0-9_\-]{1,64}$")


def valid_run_id(run: str) -> bool:
    """Return True when ``run`` can be a path segment of a key and a folder name."""
    return bool(_RUN_RE.match(run))


@dataclass(frozen=True)
class Keys:
    """Builder of every key expression of one run.

    Parameters
    ----------
    run : str
        Run identifier: letters, digits, ``_`` and ``-`` only (1–64 characters).
    """

    run: str

    def __post_init__(self) -> None:
        if not valid_run_id(self.run):
            raise ValueError(f"run id {self.run!r} must match [A-Za-z0-9_-]{{1,64}}")

    @property
    def prefix(self) -> str:
        return f"{ROOT}/{self.run}"

    # world -> all
    def clock(self) -> str:
        return f"{self.prefix}/clock"

    # world -> agent
    def sense(self, robot_id: int | str) -> str:
        return f"{self.prefix}/robot/{robot_id}/sense"

    # agent -> world
    def cmd(self, robot_id: int | str) -> str:
        return f"{self.prefix}/robot/{robot_id}/cmd"

    # agent -> coordinator / neighbours
    def obs(self, robot_id: int | str) -> str:
        return f"{self.prefix}/robot/{robot_id}/obs"

    # coordinator -> agent
    def task(self, robot_id: int | str) -> str:
        return f"{self.prefix}/robot/{robot_id}/task"

    def robot_all(self, robot_id: int | str) -> str:
        return f"{self.prefix}/robot/{robot_id}/**"

    def all_cmd(self) -> str:
        return self.cmd("*")

    def all_obs(self) -> str:
        return self.obs("*")

    # coordinator's published state
    def coord(self, name: str) -> str:
        return f"{self.prefix}/coord/{name}"

    def coord_ack(self) -> str:
        """Coordinator -> world: done with tick t (lockstep participant)."""
        return f"{self.prefix}/ctl/ack"

    def coord_summary(self) -> str:
        """Queryable of the coordinator: its mission summary (the world asks at the end)."""
        return f"{self.prefix}/ctl/summary"

    def coord_all(self) -> str:
        return f"{self.prefix}/coord/**"

    # ground truth (denied to agents by the ACL)
    def truth(self, name: str) -> str:
        return f"{self.prefix}/truth/{name}"

    def truth_all(self) -> str:
        return f"{self.prefix}/truth/**"

    # control
    def register(self) -> str:
        return f"{self.prefix}/register"

    def control(self, name: str) -> str:
        """Launcher/world control channel (``stop``, ``kill``, ``done``)."""
        return f"{self.prefix}/ctl/{name}"

    def alive(self, role: str, ident: int | str) -> str:
        return f"{self.prefix}/alive/{role}/{ident}"

    def alive_role(self, role: str) -> str:
        return f"{self.prefix}/alive/{role}/*"

    def alive_all(self) -> str:
        return f"{self.prefix}/alive/**"

    def everything(self) -> str:
        return f"{self.prefix}/**"

    @staticmethod
    def robot_id_of(key: str) -> int | None:
        """Robot ID in a ``.../robot/<id>/...`` or ``.../alive/<role>/<id>`` key, else None."""
        parts = str(key).split("/")
        for marker in ("robot",):
            if marker in parts:
                i = parts.index(marker)
                if i + 1 < len(parts) and parts[i + 1].isdigit():
                    return int(parts[i + 1])
        if "alive" in parts:
            i = parts.index("alive")
            if i + 2 < len(parts) and parts[i + 2].isdigit():
                return int(parts[i + 2])
        return None

    @staticmethod
    def role_of_alive(key: str) -> str | None:
        parts = str(key).split("/")
        if "alive" in parts:
            i = parts.index("alive")
            if i + 1 < len(parts):
                return parts[i + 1]
        return None
