"""The embedded Zenoh router: a Python zenoh session in router mode (DESIGN §3).

``swarm router --listen tcp/127.0.0.1:7447`` runs until SIGINT/SIGTERM. Routers of
several hosts link with ``--connect tcp/<other-host>:7447`` (the pattern ROS 2's Zenoh
middleware uses: one router per host, clients talk to their host's router). Any other
Zenoh router (``zenohd``) works as well: point the processes' ``--connect`` at it.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time

from swarm_runtime.bus import Bus, add_bus_args, bus_config_from_args
from swarm_runtime.node_common import StopFlag, setup_logging

log = logging.getLogger(__name__)

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="swarm router", description="Embedded Zenoh router for a swarm run.")
    p.add_argument("--run", default="router", help="run id, only used for the router's liveliness token")
    p.add_argument("--log-level", default="INFO")
    add_bus_args(p)
    args = p.parse_args(argv)
    setup_logging(args.log_level, "router")
    if not args.listen:
        args.listen = ["tcp/127.0.0.1:7447"]
    try:
        cfg = bus_config_from_args(args, mode="router")
    except ValueError as exc:
        print(f"swarm router: {exc}", file=sys.stderr)
        return 2
    stop = StopFlag()
    try:
        bus = Bus(cfg, args.run)
    except Exception as exc:  # zenoh raises ZError for a busy port or a bad endpoint
        print(f"swarm router: cannot listen on {', '.join(cfg.listen)}: {exc}", file=sys.stderr)
        return 2
    log.info("router listening on %s", ", ".join(cfg.listen))
    try:
        while not stop:
            time.sleep(0.2)
    finally:
        bus.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
