"""``swarm run SCENARIO``: start, supervise and collect one run (DESIGN §3, §10).

Starts the embedded router (unless ``--router`` names an existing one), the world, the
optional coordinator and N agent processes (one OS process per robot, forked from a
pre-imported fork server), shows a progress bar fed by the world's ``truth/progress``,
and on the world's exit merges the process table into ``runs/<run>/result.json``
(written atomically). Ctrl-C or SIGTERM stops everything; every child carries a
parent-death signal, so even a SIGKILLed launcher leaves no process behind.

Exit codes: 0 the mission succeeded by the world's truth; 1 it failed, or a process
exited with an error; 2 bad scenario or arguments; 130 interrupted.
"""

from __future__ import annotations

import json
import logging
import os
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarm_msgs import Blob
from swarm_runtime.bus import DEFAULT_RUNTIME, Bus, BusConfig
from swarm_runtime.procs import AgentForkServer, Child, spawn_subprocess, terminate_all
from swarm_runtime.scenario import dump_toml

log = logging.getLogger(__name__)

__all__ = ["RunOptions", "launch", "free_port"]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass
class RunOptions:
    """Everything ``swarm run`` was asked for, after the scenario has been resolved."""

    scenario: dict[str, Any]
    out_root: Path = Path("runs")
    run_id: str = ""
    router: str = ""
    coordinator: bool = True
    viewer: str = ""
    record: bool = True
    log_agents: bool = False
    progress: bool = True
    bus_extra: BusConfig = field(default_factory=BusConfig)
    secure: bool = False
    tls: bool = False
    agent_fault: str = ""


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


class Progress:
    """A one-line progress bar on stderr (a plain line every ~10 % when not a TTY)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = max(1, total)
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self._last_pct = -10
        self._lock = threading.Lock()

    def update(self, data: dict[str, Any]) -> None:
        if not self.enabled:
            return
        tick = int(data.get("tick", 0))
        frac = max(float(data.get("progress", 0.0)), tick / self.total)
        pct = int(100 * min(1.0, frac))
        extra = "  ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                          for k, v in data.items() if k not in ("tick", "progress", "max_ticks"))
        line = f"[{'#' * (pct // 4):<25}] {pct:3d}%  tick {tick}  {extra}"
        with self._lock:
            if self.tty:
                sys.stderr.write("\r" + line[:150].ljust(150))
                sys.stderr.flush()
            elif pct >= self._last_pct + 10:
                self._last_pct = pct
                sys.stderr.write(line + "\n")

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")


def launch(opts: RunOptions, stop: Any) -> int:
    """Run one scenario to the end; returns the exit code (see module doc)."""
    sc = opts.scenario
    run_id = opts.run_id or f"{sc['run']['name'] or 'run'}-s{sc['run']['seed']}-{time.strftime('%Y%m%d-%H%M%S')}"
    out = opts.out_root / run_id
    (out / "logs").mkdir(parents=True, exist_ok=True)
    scen_path = out / "scenario.toml"
    _write_atomic(scen_path, dump_toml(sc))
    if opts.record or opts.viewer:
        from swarm_runtime.recording import disable_analytics

        disable_analytics()  # rerun's usage analytics off for the viewer that opens these files
    endpoint = opts.router or f"tcp/127.0.0.1:{free_port()}"
    sec = None
    if opts.secure:  # per-run credentials, ACL and (with tls) certificates: swarm_runtime.security
        from swarm_runtime.security import generate_secrets

        sec = generate_secrets(out / "secrets", run_id, range(int(sc["robots"]["count"])), tls=opts.tls)
        endpoint = opts.router or sec.endpoint("127.0.0.1", free_port())

    def role_args(ident: str) -> list[str]:
        return ["--zenoh-config", str(sec.config_for(ident))] if sec is not None else []

    env = dict(os.environ)
    env.setdefault("ZENOH_RUNTIME", DEFAULT_RUNTIME)
    os.environ.setdefault("ZENOH_RUNTIME", DEFAULT_RUNTIME)
    py = sys.executable
    bus_args = ["--connect", endpoint] + _extra_args(opts.bus_extra)
    children: list[Child] = []
    logs = out / "logs"
    n = int(sc["robots"]["count"])
    with_coord = opts.coordinator and bool(sc["run"]["coordinator"])
    t_start = time.monotonic()
    t_start_unix = time.time()
    bus: Bus | None = None
    server: AgentForkServer | None = None
    progress = Progress(int(sc["run"]["max_ticks"]), opts.progress)
    code = 1
    try:
        if not opts.router:
            children.append(spawn_subprocess("router", [py, "-m", "swarm_runtime", "router", "--listen", endpoint,
                                                        "--run", run_id] + _extra_args(opts.bus_extra, router=True)
                                             + role_args("router"),
                                             env, str(logs / "router.log")))
        world_argv = [py, "-m", "world_server", "--run", run_id, "--scenario", str(scen_path), "--out", str(out)] + bus_args
        world_argv += role_args("world")
        if not with_coord:
            world_argv.append("--no-coordinator")
        if opts.viewer:
            world_argv += ["--viewer", opts.viewer]
        if not opts.record:
            world_argv.append("--no-record")
        children.append(spawn_subprocess("world", world_argv, env, str(logs / "world.log")))
        if with_coord:
            children.append(spawn_subprocess("coordinator", [py, "-m", "coordinator", "--run", run_id,
                                                             "--scenario", str(scen_path)] + bus_args
                                             + role_args("coordinator"),
                                             env, str(logs / "coordinator.log")))
        from swarm_agents.behaviours import BEHAVIOURS

        # numpy.random is a lazily imported submodule: left out, every agent pays ~20 ms
        # of CPU importing it on its first rng_for() call
        preload = ["swarm_agents.node", "swarm_msgs", "numpy", "numpy.random", "zenoh"]
        beh = BEHAVIOURS.get(sc["run"]["mission"])
        if beh:
            preload.append(beh.split(":")[0])
        server = AgentForkServer(preload)
        agent_log = str(logs / "agents.log")
        for i in range(n):
            if stop:
                break
            children.append(server.start(f"agent-{i}", "swarm_agents.node:main",
                                         ["--run", run_id, "--robot-id", str(i), "--log-level",
                                          "INFO" if opts.log_agents else "WARNING"] + bus_args
                                         + role_args(f"robot-{i}")
                                         + (["--net-fault", opts.agent_fault] if opts.agent_fault else []), agent_log))
        started_s = time.monotonic() - t_start
        _write_atomic(out / "pids.json", json.dumps({c.name: c.pid for c in children}))
        bus = Bus(BusConfig(mode="client", connect=[endpoint], user=opts.bus_extra.user,
                            password=opts.bus_extra.password, extra=opts.bus_extra.extra,
                            config_file=str(sec.config_for("launcher")) if sec is not None else ""), run_id)
        bus.subscribe(bus.keys.truth("progress"), Blob, lambda k, b: progress.update(b.data))
        world = next(c for c in children if c.name == "world")
        critical = [c for c in children if c.name in ("router", "coordinator")]
        crashed: list[str] = []
        while not stop:
            if world.poll() is not None:
                break
            # a clean exit (0) after the world's stop message is normal; anything else is a crash
            dead = [c.name for c in critical if c.poll() not in (None, 0)]
            if dead:
                log.error("%s exited early; stopping the run", ", ".join(dead))
                crashed += dead
                break
            time.sleep(0.1)
        progress.close()
        interrupted = bool(stop)
        if interrupted:
            log.warning("interrupted: stopping %d processes", len(children))
            world.signal(15)
            world.wait(10.0)
        codes = terminate_all([c for c in children if c.name != "world"] + [world], grace=5.0)
        result_path = out / "result.json"
        try:
            result = json.loads(result_path.read_text())
        except (OSError, json.JSONDecodeError):
            result = {"ok": False, "reason": "the world wrote no result"}
        errors = {k: v for k, v in codes.items() if v not in (0, None) and v > 0}
        killed = {k: v for k, v in codes.items() if v is not None and v < 0 and k.startswith("agent")}
        result["processes"] = {
            "count": len(children),
            "startup_s": round(started_s, 3),
            # launcher start to the world's first tick (every agent registered and alive)
            "to_first_tick_s": round(float(result.get("timing", {}).get("first_tick_unix", t_start_unix))
                                     - t_start_unix, 3) if "first_tick_unix" in result.get("timing", {}) else None,
            "errors": errors,
            "killed_by_signal": sorted(killed),
            "crashed": crashed,
        }
        result["run_id"] = run_id
        _write_atomic(result_path, json.dumps(result, indent=2, sort_keys=True))
        if interrupted:
            code = 130
        else:
            code = 0 if result.get("ok") and not errors and not crashed else 1
        _summary(result, out, code)
        return code
    finally:
        if bus is not None:
            bus.close()
        terminate_all(children, grace=3.0)
        if server is not None:
            server.stop()


def _extra_args(cfg: BusConfig, router: bool = False) -> list[str]:
    args: list[str] = []
    if cfg.user:
        args += ["--zenoh-user", cfg.user, "--zenoh-password", cfg.password]
    for k, v in cfg.extra.items():
        args += ["--zenoh-cfg", f"{k}={json.dumps(v)}"]
    return args


def _summary(result: dict[str, Any], out: Path, code: int) -> None:
    m = result.get("metrics", {})
    figures = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in m.items()
                        if isinstance(v, (int, float)) and not isinstance(v, bool))
    sys.stderr.write(f"run {result.get('run_id')}: {'ok' if code == 0 else 'FAILED'}  {figures}\n"
                     f"  results: {out / 'result.json'}\n  recording: rerun {out}/*.rrd\n")
