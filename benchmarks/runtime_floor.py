"""Transport floor of the lockstep protocol on this machine: bare Zenoh, no swarm code.

One "world" process puts a 200-byte payload to each of N echo processes per tick and
waits until all N have put it back — one message each way per robot per tick, through
one Zenoh router in its own process, with the same session settings as the runtime
(client mode, no scouting, a one-thread-per-pool runtime). Nothing is decoded, simulated
or validated, so the ticks/s printed here bound what ``benchmarks/runtime.py`` can reach:
``swarm run`` adds physics, sensing, message validation and the behaviours on top.

Usage: ``python benchmarks/runtime_floor.py [--robots 50 300] [--ticks 1000] [--express]``
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import threading
import time

RUNTIME = ("(app: (worker_threads: 1, max_blocking_threads: 1), acc: (worker_threads: 1, max_blocking_threads: 1), "
           "tx: (worker_threads: 1, max_blocking_threads: 1), rx: (worker_threads: 1, max_blocking_threads: 1), "
           "net: (worker_threads: 1, max_blocking_threads: 1))")


def _config(mode: str, endpoint: str) -> object:
    import zenoh

    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(mode))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("transport/shared_memory/enabled", "false")
    c.insert_json5("listen/endpoints" if mode == "router" else "connect/endpoints", json.dumps([endpoint]))
    return c


def _router(endpoint: str) -> None:
    import zenoh

    _s = zenoh.open(_config("router", endpoint))
    time.sleep(1e9)


def _echo(endpoint: str, i: int, express: bool) -> None:
    import zenoh

    s = zenoh.open(_config("client", endpoint))
    pub = s.declare_publisher(f"floor/cmd/{i}", congestion_control=zenoh.CongestionControl.BLOCK, express=express)
    _sub = s.declare_subscriber(f"floor/sense/{i}", lambda sample: pub.put(sample.payload.to_bytes()))
    _tok = s.liveliness().declare_token(f"floor/alive/{i}")
    time.sleep(1e9)


def _cpu_s(pid: int) -> float:
    f = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def bench(n: int, ticks: int, express: bool, unix: bool = False) -> dict[str, float]:
    import zenoh

    if unix:
        endpoint = f"unixsock-stream//tmp/swarm-floor-{os.getpid()}.sock"
    else:
        with socket.socket() as sk:
            sk.bind(("127.0.0.1", 0))
            endpoint = f"tcp/127.0.0.1:{sk.getsockname()[1]}"
    me = [sys.executable, os.path.abspath(__file__)]
    procs = [subprocess.Popen(me + ["--role", "router", "--endpoint", endpoint])]
    try:
        time.sleep(1.0)
        agents = [subprocess.Popen(me + ["--role", "echo", "--endpoint", endpoint, "--id", str(i)]
                                   + (["--express"] if express else [])) for i in range(n)]
        procs += agents
        s = zenoh.open(_config("client", endpoint))
        cv = threading.Condition()
        got: set[int] = set()

        def on_cmd(sample: object) -> None:
            i = int(str(sample.key_expr).rsplit("/", 1)[1])  # type: ignore[attr-defined]
            with cv:
                got.add(i)
                if len(got) == n:
                    cv.notify()

        _sub = s.declare_subscriber("floor/cmd/*", on_cmd)
        pubs = [s.declare_publisher(f"floor/sense/{i}", congestion_control=zenoh.CongestionControl.BLOCK,
                                    express=express) for i in range(n)]
        while len(list(s.liveliness().get("floor/alive/*", timeout=1.0))) < n:
            time.sleep(0.2)
        time.sleep(1.0)
        payload = b"x" * 200
        cpu_a0 = sum(_cpu_s(a.pid) for a in agents)
        cpu_r0 = _cpu_s(procs[0].pid)
        cpu_w0 = time.process_time()
        t0 = time.monotonic()
        for _ in range(ticks):
            with cv:
                got.clear()
                for p in pubs:
                    p.put(payload)
                while len(got) < n:
                    cv.wait(1.0)
        wall = time.monotonic() - t0
        out = {"robots": n, "ticks_per_s": ticks / wall,
               "echo_us_per_robot_tick": (sum(_cpu_s(a.pid) for a in agents) - cpu_a0) / ticks / n * 1e6,
               "router_us_per_tick": (_cpu_s(procs[0].pid) - cpu_r0) / ticks * 1e6,
               "world_us_per_tick": (time.process_time() - cpu_w0) / ticks * 1e6}
        s.close()
        return out
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--robots", type=int, nargs="+", default=[50, 300])
    ap.add_argument("--ticks", type=int, default=1000)
    ap.add_argument("--express", action="store_true", help="unbatched puts")
    ap.add_argument("--unix", action="store_true", help="Unix-domain stream sockets instead of TCP loopback")
    ap.add_argument("--role", default="bench", choices=["bench", "router", "echo"], help=argparse.SUPPRESS)
    ap.add_argument("--endpoint", default="", help=argparse.SUPPRESS)
    ap.add_argument("--id", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    os.environ.setdefault("ZENOH_RUNTIME", RUNTIME)
    if args.role == "router":
        _router(args.endpoint)
        return 0
    if args.role == "echo":
        _echo(args.endpoint, args.id, args.express)
        return 0
    print(f"machine: {os.cpu_count()} cores; bare Zenoh lockstep, one 200-byte message each way per robot per tick")
    print(f"{'N':>5} {'ticks/s':>9} {'echo us/robot/tick':>19} {'router us/tick':>15} {'world us/tick':>14}")
    for n in args.robots:
        r = bench(n, args.ticks, args.express, args.unix)
        print(f"{n:>5} {r['ticks_per_s']:>9.1f} {r['echo_us_per_robot_tick']:>19.0f} "
              f"{r['router_us_per_tick']:>15.0f} {r['world_us_per_tick']:>14.0f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
