"""The ``swarm`` command: ``run`` a scenario, or run one role for multi-host / compose use.

::

    swarm run SCENARIO [--robots N] [--seed S] [--no-coordinator] [--realtime] [--viewer]
                       [--out DIR] [--set section.key=value ...]
    swarm router | world | agent | coordinator ...   one role each
    swarm maps list | show NAME | convert FILE       the map catalogue and loaders
    swarm pursuit plan MAP_OR_GRAPH ...              pursuit–evasion planning
    swarm scenarios                                  the built-in scenarios
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any, Callable

from swarm_runtime.node_common import StopFlag, setup_logging

__all__ = ["main", "ROLES"]


def _role(module: str) -> Callable[[list[str]], int]:
    def run(argv: list[str]) -> int:
        mod = __import__(module, fromlist=["main"])
        return int(mod.main(argv) or 0)

    return run


ROLES: dict[str, tuple[str, str]] = {
    "router": ("swarm_runtime.router", "embedded Zenoh router"),
    "world": ("world_server.node", "world process (physics, sensing, clock, truth)"),
    "agent": ("swarm_agents.node", "one robot process"),
    "coordinator": ("coordinator.node", "optional coordinator process"),
    "maps": ("swarm_maps.cli", "map catalogue: list, show, convert"),
    "pursuit": ("coordinator.pursuit.cli", "pursuit-evasion planning"),
}


def _parse_set(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise ValueError(f"--set {item!r}: expected section.key=value, e.g. sensing.sigma=0.02")
        k, v = item.split("=", 1)
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            out[k] = v
    return out


def run_main(argv: list[str]) -> int:
    from swarm_runtime.bus import BusConfig
    from swarm_runtime.launcher import RunOptions, launch
    from swarm_runtime.scenario import ScenarioError, builtin_names, load_scenario

    p = argparse.ArgumentParser(prog="swarm run", description="Run a scenario: router, world, coordinator and one process per robot.",
                                epilog=f"built-in scenarios: {', '.join(builtin_names())}")
    p.add_argument("scenario", help="built-in scenario name or path to a scenario TOML")
    p.add_argument("--robots", type=int, help="number of robots (overrides robots.count)")
    p.add_argument("--seed", type=int, help="run seed (overrides run.seed)")
    p.add_argument("--max-ticks", type=int, help="tick limit (overrides run.max_ticks)")
    p.add_argument("--no-coordinator", action="store_true", help="run without the coordinator process")
    p.add_argument("--realtime", action="store_true", help="step at the wall rate 1/dt instead of lockstep")
    p.add_argument("--viewer", nargs="?", const="rerun+http://127.0.0.1:9876/proxy", default="",
                   metavar="URL", help="stream the world to a live rerun viewer (default URL: a local `rerun`)")
    p.add_argument("--out", default="runs", help="folder for run folders (default: runs)")
    p.add_argument("--run-id", default="", help="run id (default: <scenario>-s<seed>-<time>)")
    p.add_argument("--router", default="", metavar="ENDPOINT", help="use this existing router instead of starting one")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="override any scenario field")
    p.add_argument("--no-record", action="store_true", help="do not write .rrd recordings")
    p.add_argument("--log-agents", action="store_true", help="agents log at INFO into logs/agents.log")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--log-level", default="WARNING")
    sec = p.add_argument_group("security and faults (docker/README.md)")
    sec.add_argument("--secure", action="store_true",
                     help="per-run passwords and a default-deny access-control list on the router")
    sec.add_argument("--tls", action="store_true", help="with --secure: mutual TLS on every link (per-run CA)")
    sec.add_argument("--net-fault", default="", metavar="SPEC",
                     help="hurt the agents' links in-process, e.g. loss=0.1,delay=0.1,jitter=0.02,seed=1,partition=10:30")
    args = p.parse_args(argv)
    setup_logging(args.log_level, "launcher")
    try:
        overrides = _parse_set(args.set)
        if args.robots is not None:
            overrides["robots.count"] = args.robots
        if args.seed is not None:
            overrides["run.seed"] = args.seed
        if args.max_ticks is not None:
            overrides["run.max_ticks"] = args.max_ticks
        if args.realtime:
            overrides["run.realtime"] = True
        scenario = load_scenario(args.scenario, overrides)
        from swarm_msgs.keys import valid_run_id

        if args.run_id and not valid_run_id(args.run_id):
            raise ValueError(f"--run-id {args.run_id!r}: use letters, digits, '_' and '-' only")
        _check_runnable(scenario)
        if args.tls and not args.secure:
            raise ValueError("--tls: needs --secure")
        if args.secure and args.router:
            raise ValueError("--secure: starts its own router with the run's credentials; drop --router")
        if args.net_fault:
            from swarm_runtime.netem import parse_fault

            parse_fault(args.net_fault)
    except (ScenarioError, ValueError) as exc:
        print(f"swarm run: {exc}", file=sys.stderr)
        return 2
    stop = StopFlag()
    opts = RunOptions(scenario=scenario, out_root=Path(args.out), run_id=args.run_id, router=args.router,
                      coordinator=not args.no_coordinator, viewer=args.viewer, record=not args.no_record,
                      log_agents=args.log_agents, progress=not args.quiet, bus_extra=BusConfig(),
                      secure=args.secure, tls=args.tls, agent_fault=args.net_fault)
    return launch(opts, stop)


def _check_runnable(scenario: dict[str, Any]) -> None:
    """Fail fast (exit 2) on an unknown mission or a bad map, before starting processes."""
    from swarm_agents.behaviours import BEHAVIOURS

    mission = scenario["run"]["mission"]
    if mission not in BEHAVIOURS:
        raise ValueError(f"run.mission: unknown mission {mission!r} (known: {', '.join(sorted(BEHAVIOURS))})")
    from swarm_maps.errors import MapError
    from swarm_maps.loaders import load_map

    m = scenario["map"]
    try:
        load_map(m["file"] or (m["name"] if not m["params"] else {"name": m["name"], **m["params"]}))
    except MapError as exc:
        raise ValueError(str(exc)) from None
    _check_mission_params(scenario)


def _check_mission_params(scenario: dict[str, Any]) -> None:
    """Build the mission's coordinator and one robot's behaviour from the scenario, so that a
    bad ``[mission]`` value fails here (exit 2) instead of crashing a process mid-run.

    Both are pure constructors (no I/O) that read and convert their parameters; a generator
    seeded 0 stands in for the run's streams, which this does not touch.
    """
    import numpy as np

    from coordinator.missions import make_mission
    from swarm_agents.behaviours import make_behaviour

    name = scenario["run"]["mission"]
    try:
        make_mission(name, scenario, list(range(int(scenario["robots"]["count"]))), np.random.default_rng(0))
        make_behaviour(name, 0, scenario, np.random.default_rng(0))
    except (ValueError, TypeError, KeyError) as exc:
        msg = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
        if "mission." not in msg:
            # name the field whose value the converter choked on ("could not convert ...: 'abc'")
            bad = [k for k, v in (scenario.get("mission") or {}).items() if repr(v) in msg or str(v) in msg.split()]
            msg = f"mission.{bad[0]} = {scenario['mission'][bad[0]]!r}: {msg}" if len(bad) == 1 else f"[mission] of {name!r}: {msg}"
        raise ValueError(msg) from None


def scenarios_main(argv: list[str]) -> int:
    from swarm_runtime.scenario import builtin_names, load_scenario

    for name in builtin_names():
        sc = load_scenario(name)
        print(f"{name:24s} mission={sc['run']['mission']:12s} map={sc['map']['name'] or sc['map']['file']:18s} robots={sc['robots']['count']}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = {"run": ("run a scenario end to end", run_main), "scenarios": ("list built-in scenarios", scenarios_main)}
    commands.update({k: (d, _role(m)) for k, (m, d) in ROLES.items()})
    if not argv or argv[0] in ("-h", "--help"):
        lines = ["usage: swarm COMMAND [ARGS...]", "", "Distributed emulator of resource-constrained robot swarms.", "", "commands:"]
        lines += [f"  {k:12s} {d}" for k, (d, _) in commands.items()]
        lines += ["", "`swarm COMMAND --help` for each command's options."]
        print("\n".join(lines), file=sys.stdout if argv else sys.stderr)
        return 0 if argv else 2
    cmd, rest = argv[0], argv[1:]
    if cmd not in commands:
        print(f"swarm: unknown command {cmd!r} (commands: {', '.join(commands)})", file=sys.stderr)
        return 2
    try:
        return commands[cmd][1](rest)
    except SystemExit as exc:  # argparse exits 2 on bad arguments
        return int(exc.code) if isinstance(exc.code, int) else 2
    except KeyboardInterrupt:
        logging.getLogger(__name__).warning("interrupted")
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
