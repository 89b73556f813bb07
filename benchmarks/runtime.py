"""Runtime benchmark: lockstep ticks/s, start-up time and PSS per agent process.

Runs ``swarm run disperse`` with N agent processes over real Zenoh (embedded router,
no coordinator, no recording), robots scattered over an open room sized for about four
robots per m² (about a dozen neighbours each within r_v = 1 m), and prints, per N:

* start-up: launcher start to every agent alive and registered (the world's wait);
* lockstep ticks per second over the run (one sense frame and one command per robot
  per tick);
* PSS per agent process (``/proc/<pid>/smaps_rollup``), sampled mid-run.

Usage: ``python benchmarks/runtime.py [--robots 50 150 300] [--ticks 300]``
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def pss_kb(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def bench(n: int, ticks: int, out: Path) -> dict[str, float]:
    run_id = f"bench-{n}"
    argv = [sys.executable, "-m", "swarm_runtime", "run", "disperse", "--robots", str(n), "--max-ticks", str(ticks),
            "--no-coordinator", "--no-record", "--quiet", "--out", str(out), "--run-id", run_id,
            "--set", "mission.k=1000", "--set", "run.startup_timeout=600", "--set", "run.truth_every=100000",
            # robots scattered over a room sized for ~4 robots per m²: ~12 neighbours each
            "--set", "robots.initial=\"scatter\"", "--set", "map.name=\"open-rect\"",
            "--set", f"map.params={{\"width\": {max(4.0, (n / 4) ** 0.5 * 1.2):.2f}, \"height\": {max(3.0, (n / 4) ** 0.5 / 1.2):.2f}}}"]
    t0 = time.monotonic()
    p = subprocess.Popen(argv, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    pids_file = out / run_id / "pids.json"
    pss: list[int] = []
    while p.poll() is None:
        # sample every half second once every process is up; keep the last sample that
        # found all N agents (a short run may end before a single fixed-delay sample)
        if pids_file.exists():
            try:
                pids = json.loads(pids_file.read_text())
            except ValueError:
                pids = {}
            now = [v for k, pid in pids.items() if k.startswith("agent") and (v := pss_kb(pid)) is not None]
            if len(now) == n:
                pss = now
        time.sleep(0.5)
    wall = time.monotonic() - t0
    err = p.stderr.read().decode() if p.stderr else ""
    res = json.loads((out / run_id / "result.json").read_text())
    timing = res.get("timing", {})
    return {
        "robots": n,
        "exit": p.returncode,
        # launcher start to the world's first tick: every agent forked, registered, alive
        "startup_s": float(res.get("processes", {}).get("to_first_tick_s") or float("nan")),
        "ticks_per_s": float(timing.get("ticks_per_s", 0.0)),
        "pss_mb_mean": (sum(pss) / len(pss) / 1024) if pss else float("nan"),
        "missed_cmds": res.get("runtime", {}).get("missed_cmds", -1),
        "total_wall_s": wall,
        "stderr_tail": err.strip().splitlines()[-1:] if p.returncode else [],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--robots", type=int, nargs="+", default=[50, 150, 300])
    ap.add_argument("--ticks", type=int, default=300)
    args = ap.parse_args(argv)
    print(f"machine: {os.cpu_count()} cores; targets: N=300 start < 5 s, <= 8 MB PSS/agent, >= 60 ticks/s; N=50 >= 300 ticks/s")
    print(f"{'N':>5} {'startup s':>10} {'ticks/s':>9} {'PSS MB/agent':>13} {'missed':>7} {'exit':>5}")
    with tempfile.TemporaryDirectory() as d:
        for n in args.robots:
            r = bench(n, args.ticks, Path(d))
            print(f"{r['robots']:>5} {r['startup_s']:>10.2f} {r['ticks_per_s']:>9.1f} {r['pss_mb_mean']:>13.2f} {r['missed_cmds']:>7} {r['exit']:>5} {r['stderr_tail']}")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
