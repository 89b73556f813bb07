"""Agent process: one robot. Thin glue: decode -> Behaviour -> encode -> publish.

The agent registers with the world's ``register`` queryable (asking for ``--robot-id`` or
for any free ID), receives its configuration there (mission, sensing parameters, seed —
never a map or a position), declares its liveliness token and then, every tick:

1. waits for its sensor frame for a new tick (latest wins);
2. applies, in order, every task issued to it up to ``frame.task_seq`` (waiting briefly
   for tasks still in flight, which keeps lockstep runs deterministic);
3. calls :meth:`Behaviour.step` and publishes its Observation (when a coordinator takes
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
    """Mailboxes filled by Zenoh callbacks and drained by the control loop."""

    def __init__(self, bus: Bus, rid: int) -> None:
        self.bus, self.rid = bus, rid
        self.cv = threading.Condition()
        self.frame: SensorFrame | None = None
        self.tasks: dict[int, Task] = {}
        self.stopped = False

    def on_sense(self, key: str, f: SensorFrame) -> None:
        if f.robot_id != self.rid:
            self.bus.bad.bad(key, "frame for another robot")
            return
        with self.cv:
            if self.frame is None or f.tick > self.frame.tick:
                self.frame = f
                self.cv.notify_all()

    def on_task(self, key: str, t: Task) -> None:
        if t.robot_id != self.rid:
            self.bus.bad.bad(key, "task for another robot")
            return
        with self.cv:
            self.tasks.setdefault(t.seq, t)
            self.cv.notify_all()

    def on_stop(self, key: str, b: Blob) -> None:
        with self.cv:
            self.stopped = True
            self.cv.notify_all()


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
    node = AgentNode(bus, rid)
    k = bus.keys
    bus.subscribe(k.sense(rid), SensorFrame, node.on_sense)
    bus.subscribe(k.task(rid), Task, node.on_task)
    bus.subscribe(k.control("stop"), Blob, node.on_stop)
    bus.token("agent", rid)
    with_coord = bool(config.get("coordinator", True))
    dt = float(run["dt"])
    task_wait = float(run.get("lockstep_timeout", 5.0)) * 0.5
    last_tick = -1
    applied = 0
    while not stop:
        with node.cv:
            node.cv.wait_for(lambda: node.stopped or bool(stop) or (node.frame is not None and node.frame.tick > last_tick), timeout=0.5)
            if node.stopped:
                break
            frame = node.frame
            if frame is None or frame.tick <= last_tick:
                continue
            if frame.task_seq > applied:
                node.cv.wait_for(lambda: all(s in node.tasks for s in range(applied + 1, frame.task_seq + 1)), timeout=task_wait)
            pending = [node.tasks[s] for s in sorted(node.tasks) if applied < s <= frame.task_seq]
        for t in pending:
            behaviour.on_task(t)
            applied = max(applied, t.seq)
        act = behaviour.step(frame, dt)
        last_tick = frame.tick
        if with_coord:
            info = dict(act.info)
            info["report"] = 1.0 if act.report else 0.0
            info["bad_samples"] = float(bus.bad.total)
            bus.put(k.obs(rid), Observation(
                robot_id=rid, tick=frame.tick, neighbours=frame.neighbours, touch=frame.touch,
                landmarks=frame.landmarks, status=act.status, task_seq=applied,
                compass=frame.compass, info=info))
        bus.put(k.cmd(rid), Command(robot_id=rid, tick=frame.tick, vx=float(act.vx), vy=float(act.vy)))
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
