"""Agent process: one robot. Thin glue: decode -> Behaviour -> encode -> publish.

The agent registers with the world's ``register`` queryable (asking for ``--robot-id`` or
for any free ID), receives its configuration there (mission, sensing parameters, seed —
never a map or a position), declares its liveliness token and then, for every sensor frame of a new tick:

1. applies, in order, every task issued to it up to ``frame.task_seq`` (a frame whose
   tasks are still in flight waits for them, which keeps lockstep runs deterministic);
2. calls :meth:`Behaviour.step` and publishes its Observation (when a coordinator takes
   part) and its Command for that tick.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import time
from typing import Any

from swarm_msgs import (
    Blob,
    Command,
    DecodeError,
    Observation,
    RegisterReply,
    RegisterRequest,
    SensorFrame,
    Task,
    decode,
    encode,
)
from swarm_runtime.bus import Bus, add_bus_args, bus_config_from_args
from swarm_runtime.node_common import ROLE_STREAM, StopFlag, add_common_args, rng_for, setup_logging

log = logging.getLogger(__name__)


class AgentNode:
    """Event-driven control: a frame (or the task it waits for) triggers one step at once.

    Stepping inside the Zenoh callback saves a thread hand-off per tick, which is most of
    an agent's cost at hundreds of ticks per second. A frame whose tasks are still in
    flight waits in ``pending``; the task's arrival steps it, or the watchdog does after
    ``task_wait`` seconds with the tasks that did arrive.
    """

    def __init__(self, bus: Bus, rid: int, behaviour: Any, config: dict[str, Any]) -> None:
        self.bus, self.rid, self.behaviour = bus, rid, behaviour
        self.lock = threading.RLock()
        self.tasks: dict[int, Task] = {}
        self.pending: SensorFrame | None = None
        self.pending_since = 0.0
        self.last_tick = -1
        self.applied = 0
        self.stopped = threading.Event()
        run = config["run"]
        self.dt = float(run["dt"])
        self.task_wait = float(run.get("lockstep_timeout", 5.0)) * 0.5
        self.with_coord = bool(config.get("coordinator", True))
        k = bus.keys
        self.k_obs, self.k_cmd = k.obs(rid), k.cmd(rid)
        self.sent: list[tuple[str, Any]] = []

    def on_sense(self, key: str, f: SensorFrame) -> None:
        if f.robot_id != self.rid:
            self.bus.bad.bad(key, "frame for another robot")
            return
        with self.lock:
            if f.tick == self.last_tick and self.sent:
                for key, msg in self.sent:  # the world re-sent the frame: our answer was lost
                    self.bus.put(key, msg)
                return
            if f.tick <= self.last_tick or (self.pending is not None and f.tick <= self.pending.tick):
                return
            self.pending, self.pending_since = f, time.monotonic()
            self._try_step(force=False)

    def on_task(self, key: str, t: Task) -> None:
        if t.robot_id != self.rid:
            self.bus.bad.bad(key, "task for another robot")
            return
        with self.lock:
            if t.seq > self.applied:
                self.tasks.setdefault(t.seq, t)
            self._try_step(force=False)

    def on_stop(self, key: str, b: Blob) -> None:
        self.stopped.set()

    def watchdog(self) -> None:
        """Step a frame whose tasks did not all arrive in time (called from the main thread)."""
        with self.lock:
            if self.pending is not None and time.monotonic() - self.pending_since > self.task_wait:
                log.warning("tick %d: tasks up to %d did not arrive; acting without them",
                            self.pending.tick, self.pending.task_seq)
                self._try_step(force=True)

    def _try_step(self, force: bool) -> None:
        f = self.pending
        if f is None or self.stopped.is_set():
            return
        if not force and any(s not in self.tasks for s in range(self.applied + 1, f.task_seq + 1)):
            return
        for s in sorted(self.tasks):
            if s <= f.task_seq:
                self.behaviour.on_task(self.tasks.pop(s))
                self.applied = max(self.applied, s)
        self.pending = None
        self.last_tick = f.tick
        act = self.behaviour.step(f, self.dt)
        self.sent = []
        if self.with_coord:
            info = dict(act.info)
            info["report"] = 1.0 if act.report else 0.0
            info["bad_samples"] = float(self.bus.bad.total)
            self.sent.append((self.k_obs, Observation(
                robot_id=self.rid, tick=f.tick, neighbours=f.neighbours, touch=f.touch,
                landmarks=f.landmarks, status=act.status, task_seq=self.applied,
                compass=f.compass, info=info)))
        self.sent.append((self.k_cmd, Command(robot_id=self.rid, tick=f.tick, vx=float(act.vx), vy=float(act.vy))))
        for key, msg in self.sent:
            self.bus.put(key, msg)


def register(bus: Bus, wanted: int, stop: StopFlag, timeout: float = 120.0) -> RegisterReply:
    """Ask the world for an ID and the configuration, retrying until it answers."""
    deadline = time.monotonic() + timeout
    req = encode(RegisterRequest(wanted=wanted))
    while not stop and time.monotonic() < deadline:
        for payload in bus.query(bus.keys.register(), req, timeout=1.0):
            try:
                rep = decode(payload, RegisterReply)
            except DecodeError as exc:
                bus.bad.bad(bus.keys.register(), str(exc))
                continue
            return rep
        time.sleep(0.2)
    return RegisterReply(robot_id=-1, reason="the world did not answer the register query")


def run_agent(bus: Bus, rid: int, config: dict[str, Any], stop: StopFlag) -> int:
    from swarm_agents.behaviours import make_behaviour

    run = config["run"]
    behaviour = make_behaviour(run["mission"], rid, config, rng_for(int(run["seed"]), ROLE_STREAM["agent"], rid))
    node = AgentNode(bus, rid, behaviour, config)
    k = bus.keys
    bus.subscribe(k.control("stop"), Blob, node.on_stop)
    bus.subscribe(k.task(rid), Task, node.on_task)
    bus.subscribe(k.sense(rid), SensorFrame, node.on_sense)
    bus.token("agent", rid)
    while not stop and not node.stopped.wait(0.2):
        node.watchdog()
    node.stopped.set()
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="swarm agent", description="One robot: sees only its own sensors, talks over Zenoh.")
    add_common_args(p)
    p.add_argument("--robot-id", type=int, default=-1, help="this robot's ID (default: ask the world for a free one)")
    add_bus_args(p)
    args = p.parse_args(argv)
    setup_logging(args.log_level, f"agent-{args.robot_id}")
    stop = StopFlag()
    try:
        cfg = bus_config_from_args(args)
    except ValueError as exc:
        print(f"swarm agent: {exc}", file=sys.stderr)
        return 2
    bus = Bus(cfg, args.run)
    try:
        rep = register(bus, args.robot_id, stop)
        if rep.robot_id < 0:
            if stop:
                return 0
            print(f"swarm agent: registration refused: {rep.reason}", file=sys.stderr)
            return 2
        return run_agent(bus, rep.robot_id, rep.config, stop)
    finally:
        bus.close()


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
