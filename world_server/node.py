"""World process: the lockstep clock, physics and sensing, ground truth (DESIGN §3, §5).

Thin glue around :class:`world_server.world.World` and :mod:`world_server.judge`:

1. publish ``clock`` for tick t and one ``sense`` frame per live robot;
2. wait until every live agent sent its ``cmd`` for t and, when a coordinator takes part,
   its ``coord/ack`` for t — or until ``run.lockstep_timeout`` (a miss: zero velocity);
3. release robots the coordinator asked for, step physics, compute truth, record, repeat.

A command for an earlier tick is counted as late and ignored. An agent whose liveliness
token vanishes is dropped from the wait set at once and its body becomes inert. With
``--realtime`` the world steps at the wall rate ``1/dt`` with the latest commands.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

from swarm_msgs import (
    Blob,
    Clock,
    Command,
    CoordAck,
    RegisterReply,
    RegisterRequest,
    Task,
    DecodeError,
    decode,
    encode,
)
from swarm_runtime.bus import Bus, add_bus_args, bus_config_from_args
from swarm_runtime.node_common import ConfigError, StopFlag, add_common_args, setup_logging
from swarm_runtime.rto import RetransmitTimer
from swarm_runtime.scenario import ScenarioError, load_scenario

log = logging.getLogger(__name__)


def agent_config(scenario: dict[str, Any], coordinator: bool) -> dict[str, Any]:
    """What an agent is told at registration: never the map, never positions.

    Same shape as the scenario (``run``, ``robots``, ``sensing``, ``mission``) minus the
    map section and the robot count, plus ``coordinator`` (does one take part).
    """
    run = scenario["run"]
    return {
        "run": {k: run[k] for k in ("mission", "seed", "dt", "lockstep_timeout", "realtime")},
        "mission": scenario["mission"],
        "sensing": scenario["sensing"],
        "robots": {k: scenario["robots"][k] for k in ("radius", "max_speed")},
        "coordinator": coordinator,
    }


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=float))
    os.replace(tmp, path)


class WorldNode:
    """State shared between the Zenoh callbacks and the tick loop."""

    def __init__(self, bus: Bus, scenario: dict[str, Any], world: Any, judge: Any,
                 viz: Any, expect_coordinator: bool, stop: StopFlag) -> None:
        self.bus, self.sc, self.world, self.judge, self.viz = bus, scenario, world, judge, viz
        self.k = bus.keys
        self.stop = stop
        self.expect_coordinator = expect_coordinator
        self.cv = threading.Condition()
        self.cmds: dict[int, tuple[float, float]] = {}
        self.waiting: set[int] = set()
        self.tick = 0
        self.alive: set[int] = set()
        self.gone: set[int] = set()
        self.assigned: set[int] = set()
        self.coord_alive = False
        self.ack: CoordAck | None = None
        self.task_seq: dict[int, int] = {}
        self.seen_tasks: dict[int, int] = {}
        self.coord_state: dict[str, Blob] = {}
        self.stats: dict[str, Any] = {"late_cmds": 0, "missed_cmds": 0, "missed_acks": 0, "ticks": 0,
                                      "drop_latency_s": {}, "resends": 0, "resent_frames": 0,
                                      "missed_ticks": 0, "missed_by_robot": {}}
        # retransmission timers (swarm_runtime.rto): frame -> command round trip, and
        # last command -> coordinator ack; Karn's rule: no sample from the answer of a
        # robot whose frame was re-sent, unless a duplicate shows the re-send was spurious
        timeout = float(scenario["run"]["lockstep_timeout"])
        lo, hi = min(0.2, timeout / 5), max(min(0.2, timeout / 5), timeout / 4)
        self.rtt_cmd = RetransmitTimer(lo=lo, hi=hi, initial=hi)
        self.rtt_ack = RetransmitTimer(lo=min(0.05, lo), hi=hi, initial=min(0.05, lo))
        self.sent_at = 0.0
        self.resent: dict[int, float] = {}  # robot -> when its frame was first re-sent this tick
        # round trips not sampled because a re-send was pending, kept until a duplicate
        # answer shows the re-send was spurious (RFC 3708-style detection): (tick, robot) -> s
        self.unsampled: dict[tuple[int, int], float] = {}
        # the timer gets one sample per tick, the slowest valid round trip (a tick waits
        # for its slowest robot; per-robot samples would wash out the variance at once)
        self.tick_rtt: dict[int, float] = {}
        self.all_cmds_at: float | None = None
        self.ack_resent = False
        self.last_cmd_wall: dict[int, float] = {}
        self.done = False
        self.finished = False
        self.success = True
        self.progress = 0.0
        self.robot_ids = list(world.robot_ids)
        self.world_ids = set(self.robot_ids)

    # ---------------------------------------------------------------- callbacks
    def on_cmd(self, key: str, cmd: Command) -> None:
        rid = bus_rid(key)
        if rid is None or rid != cmd.robot_id or rid not in self.world_ids:
            self.bus.bad.bad(key, "command for another or unknown robot")
            return
        with self.cv:
            if cmd.tick < self.tick:
                self.stats["late_cmds"] += 1
                self._spurious(cmd.tick, rid)
                return
            if cmd.tick == self.tick:
                now = time.monotonic()
                self.cmds[rid] = (cmd.vx, cmd.vy)
                self.last_cmd_wall[rid] = now
                if rid in self.waiting:
                    self.waiting.discard(rid)
                    again = self.resent.get(rid)
                    if again is None or self.rtt_cmd.answers_original(now - again):
                        self._rtt(cmd.tick, now - self.sent_at)
                    else:
                        self.unsampled[(cmd.tick, rid)] = now - self.sent_at
                    if not self.waiting:  # wake the tick loop once, not once per robot
                        self.all_cmds_at = now
                        self.cv.notify_all()
                else:
                    self._spurious(cmd.tick, rid)

    def _spurious(self, tick: int, rid: int) -> None:
        """A second answer for (tick, rid): the first one answered the original frame, so
        the re-send was spurious and the first answer's round trip is a valid sample (the
        stall of a TCP link is sampled; the estimate grows and spurious re-sends stop)."""
        rtt = self.unsampled.pop((tick, rid), None)
        if rtt is not None:
            self._rtt(tick, rtt)

    def _rtt(self, tick: int, rtt: float) -> None:
        self.tick_rtt[tick] = max(rtt, self.tick_rtt.get(tick, 0.0))
        self.rtt_cmd.min_rtt = min(self.rtt_cmd.min_rtt, rtt)  # per robot: the spurious-re-send test

    def on_ack(self, key: str, ack: CoordAck) -> None:
        with self.cv:
            if ack.tick == self.tick and self.ack is None:
                self.ack = ack
                if not self.ack_resent:  # an ack ahead of the last command: the coordinator kept up
                    self.rtt_ack.sample(0.0 if self.all_cmds_at is None else time.monotonic() - self.all_cmds_at)
                self.cv.notify_all()

    def on_task(self, key: str, task: Task) -> None:
        with self.cv:
            self.seen_tasks[task.robot_id] = max(self.seen_tasks.get(task.robot_id, 0), task.seq)

    def on_coord(self, key: str, blob: Blob) -> None:
        with self.cv:
            self.coord_state[blob.kind] = blob

    def on_alive(self, key: str, alive: bool) -> None:
        role = self.k.role_of_alive(key)
        rid = self.k.robot_id_of(key)
        with self.cv:
            if role == "coordinator":
                self.coord_alive = alive
            elif role == "agent" and rid is not None and rid in self.world_ids:
                if alive:
                    self.alive.add(rid)
                    self.gone.discard(rid)
                else:
                    if rid in self.alive and not self.finished:
                        lat = time.monotonic() - self.last_cmd_wall.get(rid, time.monotonic())
                        self.stats["drop_latency_s"][str(rid)] = round(lat, 3)
                        log.warning("robot %d lost its liveliness token (%.3f s after its last command): failed", rid, lat)
                    self.alive.discard(rid)
                    self.waiting.discard(rid)
                    self.gone.add(rid)
            self.cv.notify_all()

    def on_register(self, payload: bytes) -> bytes:
        try:
            req = decode(payload, RegisterRequest)
        except DecodeError as exc:
            self.bus.bad.bad(self.k.register(), str(exc))
            return encode(RegisterReply(robot_id=-1, reason="malformed request"))
        with self.cv:
            if req.wanted >= 0:
                if req.wanted not in self.world_ids:
                    return encode(RegisterReply(robot_id=-1, reason=f"robot id {req.wanted} not in this run"))
                if req.wanted in self.alive:
                    return encode(RegisterReply(robot_id=-1, reason=f"robot id {req.wanted} is taken"))
                rid = req.wanted
            else:
                free = [r for r in self.robot_ids if r not in self.assigned and r not in self.alive]
                if not free:
                    return encode(RegisterReply(robot_id=-1, reason="no free robot id"))
                rid = free[0]
            self.assigned.add(rid)
        return encode(RegisterReply(robot_id=rid, config=agent_config(self.sc, self.expect_coordinator)))

    # ---------------------------------------------------------------- loop
    def wait_for_start(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        with self.cv:
            while not self.stop:
                # every robot has joined, or joined and already failed (§3.4.1 robustness)
                joined = self.alive | self.gone
                ready = joined >= set(self.robot_ids) and (self.coord_alive or not self.expect_coordinator)
                if ready:
                    return True
                left = deadline - time.monotonic()
                if left <= 0:
                    log.error("startup: %d of %d agents alive, coordinator %s after %.0f s",
                              len(self.alive), len(self.robot_ids), self.coord_alive, timeout)
                    return False
                self.cv.wait(min(left, 0.2))
        return False

    def run(self) -> dict[str, Any]:
        sc = self.sc["run"]
        timeout = float(sc["lockstep_timeout"])
        realtime = bool(sc["realtime"])
        dt = float(sc["dt"])
        max_ticks = int(sc["max_ticks"])
        truth_every = int(sc["truth_every"])
        metrics: dict[str, Any] = {}
        next_wall = time.monotonic()
        while not self.stop and self.world.tick < max_ticks and not self.done:
            t = self.world.tick
            with self.cv:
                self.tick = t
                self.cmds = {}
                self.ack = None
                self.waiting = set(self.alive)
                self.resent = {}
                for key in [key for key in self.unsampled if key[0] < t - 2]:
                    del self.unsampled[key]
                for tk in sorted(tk for tk in self.tick_rtt if tk < t):
                    self.rtt_cmd.sample(self.tick_rtt.pop(tk))
                self.all_cmds_at = None if self.waiting else time.monotonic()
                self.ack_resent = False
                for rid in list(self.gone):
                    self.world.fail(rid)
                    self.gone.discard(rid)
                live = tuple(sorted(self.alive))
            frames = self.world.frames()
            clock = Clock(tick=t, time=self.world.time, dt=dt, live=live, realtime=realtime)
            sent = {rid: _with_seq(frames[rid], self.task_seq.get(rid, 0)) for rid in live if rid in frames}
            with self.cv:
                self.sent_at = time.monotonic()
            self.bus.put(self.k.clock(), clock)
            for rid, f in sent.items():
                self.bus.put(self.k.sense(rid), f)
            if realtime:
                next_wall += dt
                time.sleep(max(0.0, next_wall - time.monotonic()))
            else:
                self._wait_tick(timeout, lambda: self._resend(clock, sent))
            with self.cv:
                cmds = dict(sorted(self.cmds.items()))  # arrival order must not matter
                ack = self.ack
                missing = [r for r in self.alive if r not in cmds]
            if not realtime and missing:  # lockstep timeouts: counted per tick and per robot
                self.stats["missed_cmds"] += len(missing)
                self.stats["missed_ticks"] += 1
                by = self.stats["missed_by_robot"]
                for rid in missing:
                    by[str(rid)] = by.get(str(rid), 0) + 1
            if self.expect_coordinator:
                if ack is None:
                    self.stats["missed_acks"] += 1
                else:
                    for rid, seq in ack.seqs:
                        self.task_seq[rid] = max(self.task_seq.get(rid, 0), seq)
                    self.done, self.success, self.progress = ack.done, ack.success, ack.progress
            self.world.step(cmds)
            if ack is not None:
                for rid in ack.release:
                    self.world.release(rid)
            self.stats["ticks"] = self.world.tick
            if self.world.tick % truth_every == 0 or self.done:
                metrics = self.judge.metrics(self.world, self._coord_data(), frames)
                self.bus.put(self.k.truth("metrics"), Blob(kind="metrics", tick=self.world.tick, data=metrics), reliable=False)
                self.bus.put(self.k.truth("progress"), Blob(kind="progress", tick=self.world.tick, data={
                    "tick": self.world.tick, "alive": len(self.alive), "progress": self.progress,
                    "max_ticks": max_ticks, **self.judge.headline(metrics)}), reliable=False)
            self.viz.tick(self.world, frames, self._coord_data(), metrics)
        self.finished = True
        self.stats["rtt_cmd"], self.stats["rtt_ack"] = self.rtt_cmd.snapshot(), self.rtt_ack.snapshot()
        coord = self._coord_data()
        coord["summary"] = self.final_summary()
        final = self.judge.final(self.world, coord)
        final["coordinator"] = coord["summary"]
        return final

    def _wait_tick(self, timeout: float, resend: Any) -> None:
        """Wait for every command (and the ack), re-sending on a timer scaled to the round trip.

        Over a lossy link a frame, a command, an observation, a task or an ack can be lost.
        After ``rtt_cmd.rto`` without a robot's command the world re-sends the clock and that
        robot's frame (the agent answers a repeated frame with its cached command and
        observation, the coordinator a repeated clock with its cached ack or the tasks a
        silent robot has not confirmed); after ``rtt_ack.rto`` with every command in but no
        ack, it re-sends the clock and every frame (an observation was lost on the way to the
        coordinator). Each re-send stretches the next wait by 1.25 (a gentler back-off than
        RFC 6298's doubling: loss here is not congestion), so a loss costs about one round
        trip, a slow peer is not flooded, and a tick is given up only after ``timeout``.
        Re-sends are idempotent, so the result does not depend on them.
        """
        start = time.monotonic()
        deadline = start + timeout
        next_cmd, next_ack = start + self.rtt_cmd.rto, None
        b_cmd = b_ack = 1.0
        with self.cv:
            while not self.stop:
                cmds_ok = not self.waiting
                ack_ok = (not self.expect_coordinator) or self.ack is not None or not self.coord_alive
                if cmds_ok and ack_ok:
                    return
                now = time.monotonic()
                if now >= deadline:
                    return
                if not cmds_ok:
                    due = next_cmd
                else:
                    if next_ack is None:
                        next_ack = (self.all_cmds_at or now) + self.rtt_ack.rto
                    due = next_ack
                if now >= due:
                    if not cmds_ok:
                        b_cmd = min(b_cmd * 1.25, 8.0)
                        next_cmd = now + self.rtt_cmd.rto * b_cmd
                    else:  # the repair of a lost observation takes a round trip
                        b_ack = min(b_ack * 1.25, 8.0)
                        next_ack = now + max(self.rtt_cmd.rto, self.rtt_ack.rto) * b_ack
                    self.cv.release()
                    try:
                        resend()
                    finally:
                        self.cv.acquire()
                    continue
                self.cv.wait(min(deadline, due) - now)

    def _resend(self, clock: Clock, sent: dict[int, Any]) -> None:
        with self.cv:
            silent = sorted(r for r in self.waiting if r in sent)
            need_ack = self.expect_coordinator and self.ack is None and self.coord_alive
            if not silent and need_ack:
                # every command is in but the ack is not: an observation (or the ack) was
                # lost; the world cannot tell whose, so every robot re-sends its answer
                silent = sorted(r for r in sent if r in self.alive)
                self.ack_resent = True
                # their next answers are answers to this re-send: nothing left to learn
                for key in [key for key in self.unsampled if key[0] == clock.tick]:
                    del self.unsampled[key]
            now = time.monotonic()
            for rid in silent:
                self.resent.setdefault(rid, now)
        if not silent and not need_ack:
            return
        self.stats["resends"] += 1
        self.stats["resent_frames"] += len(silent)
        self.bus.put(self.k.clock(), clock)
        for rid in silent:
            self.bus.put(self.k.sense(rid), sent[rid])

    def final_summary(self) -> dict[str, Any]:
        """Ask the coordinator for its summary (mission figures, malformed-sample counts)."""
        if not self.expect_coordinator:
            return {}
        for payload in self.bus.query(self.k.coord_summary(), b"", timeout=3.0):
            try:
                return decode(payload, Blob).data
            except DecodeError as exc:
                self.bus.bad.bad(self.k.coord_summary(), str(exc))
        return self._coord_data().get("summary", {})

    def _coord_data(self) -> dict[str, Any]:
        with self.cv:
            return {k: b.data for k, b in self.coord_state.items()}


def bus_rid(key: str) -> int | None:
    from swarm_msgs import Keys

    return Keys.robot_id_of(key)


def _with_seq(frame: Any, seq: int) -> Any:
    from dataclasses import replace

    return replace(frame, task_seq=seq) if frame.task_seq != seq else frame


def build_world(scenario: dict[str, Any]) -> tuple[Any, Any]:
    """The pure World and the map from a resolved scenario (raises ConfigError)."""
    from swarm_maps.errors import MapError
    from swarm_maps.loaders import load_map
    from world_server.sensing import SensingParams
    from world_server.world import World

    m = scenario["map"]
    try:
        wmap = load_map(m["file"] or (m["name"] if not m["params"] else {"name": m["name"], **m["params"]}))
    except MapError as exc:
        raise ConfigError(str(exc)) from None
    s = scenario["sensing"]
    params = SensingParams(r_v=s["r_v"], sigma=s["sigma"], n_touch=s["n_touch"],
                           landmark_range=s["landmark_range"], compass=s["compass"],
                           p_miss=s["p_miss"], p_confuse=s["p_confuse"])
    r = scenario["robots"]
    world = World(wmap, robot_ids=list(range(r["count"])), robot_radius=r["radius"],
                  max_speed=r["max_speed"], dt=scenario["run"]["dt"], sensing=params,
                  seed=scenario["run"]["seed"], initial=r["initial"],
                  landmark_delta=s["landmark_delta"] or None, rest_mass=r["rest_mass"])
    return world, wmap


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="swarm world", description="World process: physics, sensing, lockstep clock, ground truth.")
    add_common_args(p)
    p.add_argument("--scenario", required=True, help="scenario name or TOML file (resolved)")
    p.add_argument("--out", default="", help="run folder for result.json and world.rrd (default: none)")
    p.add_argument("--no-coordinator", action="store_true", help="do not wait for a coordinator")
    p.add_argument("--viewer", default="", metavar="URL", help="stream to a live rerun viewer instead of a file")
    p.add_argument("--no-record", action="store_true", help="do not write world.rrd")
    add_bus_args(p)
    args = p.parse_args(argv)
    setup_logging(args.log_level, "world")
    stop = StopFlag()
    try:
        scenario = load_scenario(args.scenario)
        world, wmap = build_world(scenario)
        cfg = bus_config_from_args(args)
    except (ScenarioError, ConfigError, ValueError) as exc:
        print(f"swarm world: {exc}", file=sys.stderr)
        return 2
    from world_server.judge import Judge
    from world_server.viz import WorldViz
    from swarm_runtime.recording import Recorder

    out = Path(args.out) if args.out else None
    expect_coord = bool(scenario["run"]["coordinator"]) and not args.no_coordinator
    rec = Recorder(args.run, "world", None if (args.no_record or out is None) else out, args.viewer or None)
    viz = WorldViz(rec, wmap, world)
    judge = Judge(scenario, wmap, world)
    bus = Bus(cfg, args.run)
    node = WorldNode(bus, scenario, world, judge, viz, expect_coord, stop)
    code = 0
    try:
        bus.queryable(bus.keys.register(), node.on_register)
        bus.subscribe(bus.keys.all_cmd(), Command, node.on_cmd)
        bus.subscribe(bus.keys.coord_ack(), CoordAck, node.on_ack)
        bus.subscribe(bus.keys.task("*"), Task, node.on_task)
        bus.subscribe(bus.keys.coord("*"), Blob, node.on_coord)
        bus.watch_alive(bus.keys.alive_all(), node.on_alive)
        bus.token("world", 0)
        t0 = time.monotonic()
        started = node.wait_for_start(float(scenario["run"]["startup_timeout"]))
        startup_s = time.monotonic() - t0
        if not started:
            code = 1 if not stop else 0
            result = {"ok": False, "reason": "startup timeout" if not stop else "stopped"}
        else:
            t1 = time.monotonic()
            first_tick_unix = time.time()  # the launcher's start-up figure ends here
            result = node.run()
            wall = time.monotonic() - t1
            result.setdefault("ok", True)
            result["ok"] = bool(result["ok"]) and node.success and not stop
            result["runtime"] = {**node.stats, "bad_samples": bus.bad.snapshot(),
                                 "bad_samples_total": bus.bad.total}
            result["timing"] = {"startup_s": round(startup_s, 3), "wall_s": round(wall, 3),
                                "ticks_per_s": round(node.world.tick / wall, 2) if wall > 0 else 0.0,
                                "first_tick_unix": round(first_tick_unix, 3)}
            result["mission_done"] = node.done
        result["run_id"] = args.run
        result["scenario"] = scenario
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            write_json_atomic(out / "result.json", result)
            judge.export(out, node._coord_data(), world)
        bus.put(bus.keys.truth("result"), Blob(kind="result", tick=node.world.tick, data=_jsonable(result)))
        bus.put(bus.keys.control("stop"), Blob(kind="stop", tick=node.world.tick, data={}))
        time.sleep(0.2)
    finally:
        rec.close()
        bus.close()
    return code


def _jsonable(d: Any) -> Any:
    return json.loads(json.dumps(d, default=float))


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
