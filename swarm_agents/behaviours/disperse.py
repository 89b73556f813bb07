"""The runtime's trivial mission: disperse until at most k neighbours are visible.

Each robot moves away from the mean bearing of its neighbours (unit vectors, its own
frame) at ``speed`` until it sees at most ``k`` of them; on touch it slides along the
contact. It exercises the whole pipeline before the real missions.
"""

from __future__ import annotations

import math

from swarm_msgs import BASE_ID, SensorFrame

from .base import Action, Behaviour

__all__ = ["DisperseBehaviour", "disperse_velocity"]


def disperse_velocity(bearings: list[float], k: int, speed: float) -> tuple[float, float]:
    """Velocity away from the mean neighbour direction, zero with ≤ k neighbours.

    >>> disperse_velocity([0.0, 0.0], k=1, speed=1.0)
    (-1.0, -0.0)
    >>> disperse_velocity([0.0], k=1, speed=1.0)
    (0.0, 0.0)
    """
    if len(bearings) <= k:
        return (0.0, 0.0)
    mx = sum(math.cos(b) for b in bearings)
    my = sum(math.sin(b) for b in bearings)
    n = math.hypot(mx, my)
    if n < 1e-9:
        return (0.0, 0.0)
    return (-speed * mx / n, -speed * my / n)


class DisperseBehaviour(Behaviour):
    """Agent side of ``disperse``; parameters ``k`` (default 3) and ``speed`` (m/s)."""

    def step(self, frame: SensorFrame, dt: float) -> Action:
        if not frame.deployed:
            return Action(status="depot")
        params = self.config.get("mission", {})
        k = int(params.get("k", 3))
        speed = float(params.get("speed", 0.5 * float(self.config["robots"]["max_speed"])))
        bearings = [b for j, b in frame.neighbours if j != BASE_ID]
        vx, vy = disperse_velocity(bearings, k, speed)
        n_t = len(frame.touch)
        for s, hit in enumerate(frame.touch):
            if hit:  # remove the component into the touched sector (slide)
                a = -math.pi + (s + 0.5) * 2 * math.pi / n_t
                c = vx * math.cos(a) + vy * math.sin(a)
                if c > 0:
                    vx, vy = vx - c * math.cos(a), vy - c * math.sin(a)
        moving = abs(vx) + abs(vy) > 1e-9
        return Action(vx=vx, vy=vy, status="moving" if moving else "arrived")
