"""Per-tick cost of the world (physics + sensing) for 100 / 300 / 1000 robots.

Maps: 40 m × 25 m versions of the §5.3.2 generator with 20 % occupied, obstacles of average
diameter 2.5 m (66 obstacles, 268 wall segments) and 1.5 m (193 obstacles, 776 wall segments,
gaps of 0.2 m: robots are near walls everywhere, the worst case). Robots stand on a jittered
triangular lattice of spacing 0.8 m around the map centre (each sees about 6–10 others
within r_v = 1 m, a coverage-like density), with random headings, and get random velocity
commands every tick. Sensing includes bearing noise and touch, and in the second row of each
size ~2 300 landmarks (free points with dispersion δ = r/√3 plus obstacle corners).
Columns (CPU time of this process, ``time.process_time``; the machine is shared, so CPU time
is the figure, wall time is shown too): "physics" is ``World.step`` (commands, pymunk
substeps, tunnelling guard); "sensing" is ``World.detections`` (contacts, k-d-tree pairs,
lines of sight, bearings, noise, touch, landmarks — all as arrays); "packing" turns them into
one ``Reading`` per robot (Python lists of (id, bearing)); "phys+sens" is the CPU time of the
three together, the per-tick cost of the world; "mean" is its mean (it includes the rare
full garbage collections that the median hides); "wall" is the wall-clock time of the same
span; "frames" is ``World.frames`` from the same detections (``SensorFrame`` messages for the
wire; the nodes use this instead of "packing"; building and freeing them: otherwise the
previous tick's frames would be freed inside "physics"). Figures are medians over the timed
ticks, then the median over ``--repeat`` fresh runs.

Run: ``python benchmarks/world.py [--ticks 100] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

import numpy as np

from swarm_maps.loaders import load_map
from world_server.landmarks import generate_landmarks
from world_server.sensing import SensingParams
from world_server.world import World

MAPS = (
    "random-rect:width=40,height=25,d=2.5,o=0.2,seed=1",  # 66 obstacles, 268 wall segments
    "random-rect:width=40,height=25,d=1.5,o=0.2,seed=1",  # 193 obstacles, 776 wall segments
)
MAP = MAPS[1]


def lattice_positions(world, n: int, rng: np.random.Generator) -> np.ndarray:
    m = world.world_map
    s = 0.8
    xmin, ymin, xmax, ymax = m.bounds
    xs = np.arange(xmin + 0.2, xmax, s)
    ys = np.arange(ymin + 0.2, ymax, s * math.sqrt(3) / 2)
    gx, gy = np.meshgrid(xs, ys)
    gx = gx + (np.arange(len(ys)) % 2)[:, None] * s / 2
    pts = np.column_stack([gx.ravel(), gy.ravel()]) + rng.uniform(-0.1, 0.1, (gx.size, 2))
    pts = pts[m.contains(pts) & (m.clearance(pts) > 0.08)]
    centre = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2])
    order = np.argsort(np.hypot(*(pts - centre).T))
    return pts[order[:n]]


def bench(n: int, ticks: int, world_map, landmarks) -> dict[str, float]:
    rng = np.random.default_rng(n)
    w = World(world_map, robot_ids=list(range(n)), sensing=SensingParams(), seed=1, landmarks=landmarks)
    for rid, p in zip(range(n), lattice_positions(w, n, rng)):
        w.physics.place(rid, (float(p[0]), float(p[1])))
    cpu = time.process_time
    phys, geom, pack, frames, total, wall = [], [], [], [], [], []
    for t in range(ticks + 5):
        cmd = rng.uniform(-0.3, 0.3, (n, 2))
        commands = {i: (float(cmd[i, 0]), float(cmd[i, 1])) for i in range(n)}
        w0 = time.perf_counter()
        c0 = cpu()
        w.step(commands)
        c1 = cpu()
        w.detections()
        c2 = cpu()
        w.readings()
        c3 = cpu()
        w1 = time.perf_counter()
        w._frames = None
        w.frames()
        w._frames = None  # freed here, not inside the next step
        c4 = cpu()
        if t >= 5:
            phys.append(c1 - c0)
            geom.append(c2 - c1)
            pack.append(c3 - c2)
            frames.append(c4 - c3)
            total.append(c3 - c0)
            wall.append(w1 - w0)
    neigh = np.mean([len(f.neighbours) for f in w.frames().values()])
    lms = np.mean([len(f.landmarks) for f in w.frames().values()])
    med = statistics.median
    return {
        "physics_ms": 1e3 * med(phys),
        "geometry_ms": 1e3 * med(geom),
        "packing_ms": 1e3 * med(pack),
        "total_ms": 1e3 * med(total),
        "mean_ms": 1e3 * statistics.fmean(total),
        "wall_ms": 1e3 * med(wall),
        "frames_ms": 1e3 * med(frames),
        "neighbours": float(neigh),
        "landmarks": float(lms),
    }


def bench_repeated(n: int, ticks: int, repeat: int, world_map, landmarks) -> dict[str, float]:
    """Median over ``repeat`` fresh runs of every figure of :func:`bench`."""
    runs = [bench(n, ticks, world_map, landmarks) for _ in range(repeat)]
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="*", default=[100, 300, 1000])
    ap.add_argument("--maps", nargs="*", default=list(MAPS))
    ap.add_argument("--no-landmarks", action="store_true", help="skip the rows with landmarks")
    args = ap.parse_args(argv)
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} at start; CPU ms per tick, medians over "
          f"{args.ticks} ticks, median of {args.repeat} runs")
    for spec in args.maps:
        world_map = load_map(spec)
        landmarks = generate_landmarks(world_map, 1.0 / math.sqrt(3), np.random.default_rng(0))
        print(f"\nmap {spec}: {len(world_map.segments())} wall segments, {world_map.n_holes} obstacles, "
              f"{len(landmarks)} landmarks (dispersion {landmarks.dispersion:.3f} m)")
        print(f"{'robots':>6} {'landmarks':>9} {'physics':>8} {'sensing':>8} {'packing':>8} {'phys+sens':>9} "
              f"{'mean':>6} {'wall':>6} {'frames':>7} {'nb/robot':>8} {'lm/robot':>8}")
        for n in args.sizes:
            for lm in (None,) if args.no_landmarks else (None, landmarks):
                r = bench_repeated(n, args.ticks, args.repeat, world_map, lm)
                print(f"{n:>6} {'yes' if lm is not None else 'no':>9} {r['physics_ms']:>8.2f} "
                      f"{r['geometry_ms']:>8.2f} {r['packing_ms']:>8.2f} {r['total_ms']:>9.2f} {r['mean_ms']:>6.2f} "
                      f"{r['wall_ms']:>6.2f} {r['frames_ms']:>7.2f} {r['neighbours']:>8.1f} {r['landmarks']:>8.1f}",
                      flush=True)
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
