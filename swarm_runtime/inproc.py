"""In-process runner: World + behaviours + mission in one loop, same lockstep semantics.

For developing and unit-testing mission logic and for quick parameter sweeps. It is **not**
the distributed system — integration tests use :mod:`swarm_runtime.launcher` with real
processes over Zenoh — but each tick does exactly what the processes do, in the same
order (frames of t → tasks up to ``task_seq`` → ``Behaviour.step`` → observations →
``Mission.step`` → releases and commands take effect → physics), and messages pass
through the wire codec, so a mission that works here works in the distributed run.

>>> from swarm_runtime.scenario import load_scenario
>>> r = run_inproc(load_scenario("disperse", {"run.max_ticks": 5}))
>>> r["metrics"]["tick"]
5
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import Any, Callable, Mapping

from swarm_msgs import Observation, decode, encode
from swarm_runtime.node_common import ROLE_STREAM, rng_for

log = logging.getLogger(__name__)

__all__ = ["run_inproc", "InprocRun"]


class InprocRun:
    """One in-process run; :meth:`step` advances one tick, :meth:`result` judges it."""

    def __init__(self, scenario: Mapping[str, Any], *, coordinator: bool | None = None, codec: bool = True) -> None:
        from coordinator.missions import make_mission
        from swarm_agents.behaviours import make_behaviour
        from world_server.judge import Judge
        from world_server.node import agent_config, build_world

        self.sc = scenario
        self.world, self.map = build_world(dict(scenario))
        self.with_coord = bool(scenario["run"]["coordinator"]) if coordinator is None else coordinator
        cfg = agent_config(dict(scenario), self.with_coord)
        seed = int(scenario["run"]["seed"])
        ids = list(self.world.robot_ids)
        self.behaviours = {r: make_behaviour(scenario["run"]["mission"], r, cfg, rng_for(seed, ROLE_STREAM["agent"], r)) for r in ids}
        self.mission = make_mission(scenario["run"]["mission"], scenario, ids, rng_for(seed, ROLE_STREAM["coordinator"])) if self.with_coord else None
        self.judge = Judge(scenario, self.map, self.world)
        self.codec = codec
        self.seq: dict[int, int] = {}
        self.coord: dict[str, Any] = {}
        self.done = False
        self.success = True
        self.progress = 0.0
        self.dead: set[int] = set()
        self.frames: dict[int, Any] = {}

    def _wire(self, msg: Any) -> Any:
        return decode(encode(msg), type(msg)) if self.codec else msg

    def kill(self, rid: int) -> None:
        """A robot process dies: its body becomes inert and it leaves the wait set."""
        self.dead.add(rid)
        self.world.fail(rid)

    def step(self) -> None:
        dt = float(self.sc["run"]["dt"])
        t = self.world.tick
        frames = self.world.frames()
        self.frames = frames
        cmds: dict[int, tuple[float, float]] = {}
        obs: dict[int, Observation] = {}
        for rid, beh in self.behaviours.items():
            if rid in self.dead or rid not in frames:
                continue
            f = self._wire(frames[rid])
            act = beh.step(f, dt)
            cmds[rid] = (float(act.vx), float(act.vy))
            if self.mission is not None:
                info = dict(act.info)
                info["report"] = 1.0 if act.report else 0.0
                obs[rid] = self._wire(Observation(robot_id=rid, tick=t, neighbours=f.neighbours, touch=f.touch,
                                                  landmarks=f.landmarks, status=act.status,
                                                  task_seq=self.seq.get(rid, 0), compass=f.compass, info=info))
        release: list[int] = []
        if self.mission is not None and not self.done:
            out = self.mission.step(t, self.world.time, obs)
            for task in out.tasks:
                s = self.seq.get(task.robot_id, 0) + 1
                self.seq[task.robot_id] = s
                if task.robot_id in self.behaviours and task.robot_id not in self.dead:
                    self.behaviours[task.robot_id].on_task(self._wire(replace(task, seq=s)))
            for name, data in out.publish.items():
                self.coord[name] = data
            release = list(out.release)
            self.done, self.success, self.progress = out.done, out.success, out.progress
            if self.done:
                self.coord["summary"] = self.mission.summary()
        self.world.step(cmds)
        for rid in release:
            self.world.release(rid)

    def result(self) -> dict[str, Any]:
        if self.mission is not None and "summary" not in self.coord:
            self.coord["summary"] = self.mission.summary()
        res = self.judge.final(self.world, self.coord)
        res["ok"] = bool(res.get("ok", True)) and self.success
        res["mission_done"] = self.done
        res["coordinator"] = self.coord.get("summary", {})
        return res


def run_inproc(scenario: Mapping[str, Any], *, max_ticks: int | None = None,
               on_tick: Callable[[InprocRun], None] | None = None, coordinator: bool | None = None) -> dict[str, Any]:
    """Run a resolved scenario in-process to completion (or ``max_ticks``) and judge it.

    Parameters
    ----------
    scenario : Mapping
        A resolved scenario (:func:`swarm_runtime.scenario.load_scenario`).
    max_ticks : int, optional
        Override of ``run.max_ticks``.
    on_tick : callable, optional
        Called after every tick with the :class:`InprocRun` (fault injection, tracing).
    """
    run = InprocRun(scenario, coordinator=coordinator)
    limit = int(max_ticks if max_ticks is not None else scenario["run"]["max_ticks"])
    while run.world.tick < limit and not run.done:
        run.step()
        if on_tick is not None:
            on_tick(run)
    return run.result()
