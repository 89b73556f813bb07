"""Coordinator process: the dissertation's centralised parts, as a lockstep participant.

Thin glue around a :class:`coordinator.mission.Mission`: for every ``clock`` tick t it
waits for the Observation of tick t of every robot the clock lists as live (or a
timeout), calls ``Mission.step``, numbers and publishes the tasks, publishes the
mission's state under ``coord/<name>`` (best effort), and acknowledges the tick to the
world with the task sequence numbers and the robots to release. It never receives
ground truth (and never imports ``world_server``); the map only for pursuit–evasion.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import time
from collections import deque
from dataclasses import replace
from typing import Any

from swarm_msgs import Blob, Clock, CoordAck, Observation, encode
from swarm_runtime.bus import Bus, add_bus_args, bus_config_from_args
from swarm_runtime.node_common import ROLE_STREAM, StopFlag, add_common_args, rng_for, setup_logging
from swarm_runtime.scenario import ScenarioError, load_scenario

log = logging.getLogger(__name__)


class CoordinatorNode:
    """Observation mailboxes per tick and the queue of clock ticks."""

    def __init__(self, bus: Bus, robot_ids: list[int]) -> None:
        self.bus = bus
        self.ids = set(robot_ids)
        self.cv = threading.Condition()
        self.obs: dict[int, dict[int, Observation]] = {}
        self.clocks: deque[Clock] = deque()
        self.stopped = False
        self.seq: dict[int, int] = {}
        self.last_tick = -1
        self.current = -1  # the tick whose observations are being waited for
        self.resent_tasks = 0
        self.agent_bad: dict[int, int] = {}
        self.last_ack: CoordAck | None = None
        self.announced: dict[int, int] = {}
        self.sent_tasks: dict[int, dict[int, Any]] = {}

    def on_obs(self, key: str, o: Observation) -> None:
        rid = bus_rid(key)
        if rid != o.robot_id or rid not in self.ids:
            self.bus.bad.bad(key, "observation for another or unknown robot")
            return
        with self.cv:
            if o.tick <= self.last_tick:
                return
            self.obs.setdefault(o.tick, {})[rid] = o
            self.agent_bad[rid] = int(o.info.get("bad_samples", 0))
            lost = [t for s, t in sorted(self.sent_tasks.get(rid, {}).items()) if s > o.task_seq]
            for s in [s for s in self.sent_tasks.get(rid, {}) if s <= o.task_seq]:
                del self.sent_tasks[rid][s]
            announced = self.announced.get(rid, 0)
            self.cv.notify_all()
        # tasks the agent has not applied although its frame announced them were lost: re-send
        for t in lost:
            if t.seq <= announced:
                self.bus.put(self.bus.keys.task(rid), t)

    def on_clock(self, key: str, c: Clock) -> None:
        """Queue a new tick; answer a repeated clock (the world is missing an answer).

        A repeat of the tick already acknowledged re-sends the ack; a repeat of the tick
        being waited for re-sends the unconfirmed tasks of the robots whose observation
        has not arrived (a lost task keeps an agent from acting); anything else old is
        ignored — queueing a repeat would step the mission twice for one tick.
        """
        resend: list[Any] = []
        with self.cv:
            if c.tick == self.last_tick:
                if self.last_ack is not None and self.last_ack.tick == c.tick:
                    resend.append((self.bus.keys.coord_ack(), self.last_ack))
            elif c.tick == self.current:
                have = self.obs.get(c.tick, {})
                for rid in sorted(set(c.live) - set(have)):
                    announced = self.announced.get(rid, 0)
                    resend += [(self.bus.keys.task(rid), t) for s, t in sorted(self.sent_tasks.get(rid, {}).items())
                               if s <= announced]
                self.resent_tasks += len(resend)
            elif c.tick > self.last_tick and all(c.tick != q.tick for q in self.clocks):
                self.clocks.append(c)
                self.cv.notify_all()
        for key_, msg in resend:
            self.bus.put(key_, msg)

    def on_stop(self, key: str, b: Blob) -> None:
        with self.cv:
            self.stopped = True
            self.cv.notify_all()


def bus_rid(key: str) -> int | None:
    from swarm_msgs import Keys

    return Keys.robot_id_of(key)


def run_coordinator(bus: Bus, scenario: dict[str, Any], stop: StopFlag) -> int:
    from coordinator.missions import make_mission

    ids = list(range(int(scenario["robots"]["count"])))
    mission = make_mission(scenario["run"]["mission"], scenario, ids,
                           rng_for(int(scenario["run"]["seed"]), ROLE_STREAM["coordinator"]))
    node = CoordinatorNode(bus, ids)
    k = bus.keys
    bus.subscribe(k.all_obs(), Observation, node.on_obs)
    bus.subscribe(k.clock(), Clock, node.on_clock)
    bus.subscribe(k.control("stop"), Blob, node.on_stop)
    bus.queryable(k.coord_summary(), lambda _: encode(Blob(kind="summary", tick=max(0, node.last_tick),
                                                           data=_summary(mission, node))))
    bus.token("coordinator", 0)
    timeout = float(scenario["run"]["lockstep_timeout"]) * 0.8
    done = False
    while not stop:
        with node.cv:
            node.cv.wait_for(lambda: node.stopped or bool(stop) or bool(node.clocks), timeout=0.5)
            if node.stopped:
                break
            if not node.clocks:
                continue
            clock = node.clocks.popleft()
            node.current = clock.tick
            live = set(clock.live)
            node.cv.wait_for(lambda: node.stopped or live <= set(node.obs.get(clock.tick, {})), timeout=timeout)
            obs = dict(node.obs.pop(clock.tick, {}))
            node.last_tick = clock.tick
            for t in [t for t in node.obs if t <= clock.tick]:
                del node.obs[t]
        if done:
            out_tasks, release, finished, success, progress, publish = [], [], True, True, 1.0, {}
        else:
            # sorted by robot ID: arrival order must not leak into the mission (determinism)
            out = mission.step(clock.tick, clock.time, {r: obs[r] for r in sorted(obs) if r in live})
            out_tasks, release, publish = out.tasks, out.release, out.publish
            finished, success, progress = out.done, out.success, out.progress
        seqs: dict[int, int] = {}
        for t in out_tasks:
            s = node.seq.get(t.robot_id, 0) + 1
            node.seq[t.robot_id] = s
            seqs[t.robot_id] = s
            task = replace(t, seq=s)
            with node.cv:
                node.sent_tasks.setdefault(t.robot_id, {})[s] = task
            bus.put(k.task(t.robot_id), task)
        for name, data in publish.items():
            bus.put(k.coord(name), Blob(kind=name, tick=clock.tick, data=data), reliable=False)
        if finished and not done:
            done = True
            bus.put(k.coord("summary"), Blob(kind="summary", tick=clock.tick, data=_summary(mission, node)))
        ack = CoordAck(tick=clock.tick, seqs=tuple(sorted(seqs.items())), release=tuple(release),
                       done=finished, success=success, progress=min(1.0, max(0.0, float(progress))))
        with node.cv:
            node.last_ack = ack
            for rid, s in seqs.items():  # frames of the next tick announce these
                node.announced[rid] = s
        bus.put(k.coord_ack(), ack)
    if not done:
        bus.put(k.coord("summary"), Blob(kind="summary", tick=max(0, node.last_tick), data=_summary(mission, node)))
        time.sleep(0.1)
    return 0


def _summary(mission: Any, node: CoordinatorNode) -> dict[str, Any]:
    """The mission's summary plus the malformed-sample counts of the coordinator and agents."""
    return {**mission.summary(), "bad_samples": node.bus.bad.total,
            "agent_bad_samples": int(sum(node.agent_bad.values())), "resent_tasks": node.resent_tasks}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="swarm coordinator",
                                description="Optional coordinator: centralised homology, planning and assignment.")
    add_common_args(p)
    p.add_argument("--scenario", required=True, help="scenario name or TOML file (resolved)")
    add_bus_args(p)
    args = p.parse_args(argv)
    setup_logging(args.log_level, "coordinator")
    stop = StopFlag()
    try:
        scenario = load_scenario(args.scenario)
        cfg = bus_config_from_args(args)
        from coordinator.missions import MISSIONS

        if scenario["run"]["mission"] not in MISSIONS:
            raise ScenarioError(f"run.mission: unknown mission {scenario['run']['mission']!r} (known: {', '.join(sorted(MISSIONS))})")
    except (ScenarioError, ValueError) as exc:
        print(f"swarm coordinator: {exc}", file=sys.stderr)
        return 2
    bus = Bus(cfg, args.run)
    try:
        return run_coordinator(bus, scenario, stop)
    finally:
        bus.close()


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
