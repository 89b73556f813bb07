"""Topological-mapping benchmark (dissertation §4.3, Figs 4.9–4.10).

Runs the mapping mission in-process (:mod:`swarm_runtime.inproc`) on

* ``mapping-simple``: "simple-entrance", 100 robots (dissertation: 100 robots, 4 APGVG
  cycles, 259 deployments),
* ``mapping-office``: "office", 270 robots (dissertation: 270 robots, 3 cycles, 535
  deployments),
* two more maps with other hole counts, with the mapping-simple settings: "open-rect"
  (0 holes) and "structured" (4 holes),

the two small rooms of the tests, ``mapping-quick`` (18 robots, 3.6 m × 3 m, one hole) and
``mapping-loop`` (28 robots, 5 m × 4.5 m, one hole), and prints per run: the §4.2.3
estimate n ≈ W + βL, robots used, APGVG cycles, deployments, kept robots, robots dropped
from the map by thinning / free-loop opening / dead-end pruning / the axis phase, the axis
phase's trips, robots placed and slides, β0/β1 of the Rips
sub-complex induced by the kept robots at their true positions vs the number of holes of
the free space, how many of those loops go round holes (the rest go round free floor), the largest distance of a kept
robot to the true medial axis (in r_v), how many kept robots lie beyond r_v of it (and of
which role: gvg, link, stitch, frontier), ticks and wall time.

How the maps were rebuilt (the dissertation's figures are missing): see the map
descriptions in :mod:`swarm_maps.catalogue` and the scenario files; "simple-entrance" is a
15 m × 12 m room with three rectangular obstacles and a door at the top, "office" a
30 m × 16 m floor with ten rooms, doors and a corridor loop round two blocks.

Usage: ``python benchmarks/mapping.py [--only mapping-quick|mapping-loop|mapping-simple|mapping-office|open-rect|structured]
[--max-ticks N] [--seed S | --seeds 1,2,3] [--progress N] [--no-codec] [--picture DIR] [--set KEY=VALUE ...]``
(``--progress``: a line on stderr every N ticks, to measure ticks/s of a long run;
``--picture``: a PNG of each finished map).
"""

from __future__ import annotations

import argparse
import itertools
import sys
from collections import Counter
from typing import Any
import time

import numpy as np

DISSERTATION = {
    "mapping-simple": "100 robots, 4 cycles, 259 deployments",
    "mapping-office": "270 robots, 3 cycles, 535 deployments",
}
RUNS = [
    ("mapping-quick", {}),
    ("mapping-loop", {}),
    ("mapping-simple", {}),
    ("mapping-office", {}),
    ("mapping-simple", {"map.name": "open-rect", "robots.count": 60}),
    ("mapping-simple", {"map.name": "structured", "robots.count": 70}),
]


def register() -> None:
    """Make sure the mapping mission and behaviour are known by name."""
    from coordinator.missions import MISSIONS
    from swarm_agents.behaviours import BEHAVIOURS

    MISSIONS.setdefault("mapping", "coordinator.mapping.mission:MappingMission")
    BEHAVIOURS.setdefault("mapping", "swarm_agents.behaviours.mapping:MappingBehaviour")


def kept_topology(world_map, xy: dict[int, np.ndarray], kept: list[int], r_v: float,
                  roles: dict[str, str] | None = None) -> dict[str, Any]:
    """β0, β1 of the kept robots' Rips sub-complex (true positions, line of sight), their
    largest distance to the medial axis, and how many of each role lie beyond r_v."""
    import networkx as nx
    from shapely.geometry import LineString

    from coordinator.mapping.redundant import z2_beta1

    poly = world_map.polygon
    graph = nx.Graph()
    graph.add_nodes_from(kept)
    for a, b in itertools.combinations(kept, 2):
        if np.hypot(*(xy[a] - xy[b])) < r_v and poly.covers(LineString([tuple(xy[a]), tuple(xy[b])])):
            graph.add_edge(a, b)
    tri = [frozenset(c) for c in nx.enumerate_all_cliques(graph) if len(c) == 3]
    beta0 = nx.number_connected_components(graph) if kept else 0
    beta1 = z2_beta1(set(graph), [frozenset(e) for e in graph.edges()], tri) if kept else 0
    from world_server.truth.medial_axis import medial_axis

    # the judge's ground truth (world_server/judges.py), so the table and result.json agree
    axis = medial_axis(world_map).points
    dist = [float(np.min(np.hypot(*(axis - xy[r]).T))) for r in kept]
    far = max(dist, default=0.0)
    from world_server.truth.holes import hole_loops, hole_points

    loops = hole_loops(hole_points(world_map), {r: tuple(xy[r]) for r in graph}, graph.edges())
    beyond = Counter((roles or {}).get(str(r), "?") for r, d in zip(kept, dist) if d > r_v)
    return {"beta0": beta0, "beta1": beta1, "hole_loops": loops, "max_axis_dist": far / r_v,
            "beyond_r_v": sum(beyond.values()),
            "beyond_roles": " ".join(f"{k}:{v}" for k, v in sorted(beyond.items())) or "-",
            "_dist": dict(zip(kept, dist)), "_edges": list(graph.edges()), "_axis": axis,
            "_triangles": sorted(tuple(sorted(t)) for t in tri)}


ROLE_COLOURS = {"gvg": (200, 0, 200), "link": (240, 150, 0), "stitch": (0, 150, 0), "frontier": (0, 170, 200),
                "axis": (40, 90, 230)}
FAR_COLOUR = (230, 0, 0)
AXIS_COLOUR = (170, 170, 170)


def draw_map(path: str, world_map, xy: dict[int, np.ndarray], kept: list[int], roles: dict[str, str],
             topo: dict[str, Any], r_v: float) -> None:
    """PNG of the finished map: the free space's medial axis (grey), the kept robots at
    their true positions by role (GVG magenta, link orange, stitch green, frontier cyan;
    blue: placed by the axis phase; red: farther than r_v from the medial axis), their Rips links (magenta) and the Rips
    triangles (light pink: a loop left white bounds no triangles, one β1 counts); beside it
    a JSON of the same (positions, roles, distances, links, triangles), written atomically."""
    import os
    from pathlib import Path

    from swarm_maps.render import render_png
    from world_server.node import write_json_atomic

    axis = topo["_axis"]
    pts = np.vstack([axis.reshape(-1, 2), np.array([xy[r] for r in kept]).reshape(-1, 2)])
    colours = [AXIS_COLOUR] * len(axis) + [
        FAR_COLOUR if topo["_dist"][r] > r_v else ROLE_COLOURS.get(roles.get(str(r), ""), (0, 0, 0)) for r in kept]
    index = {r: len(axis) + k for k, r in enumerate(kept)}
    edges = np.array([(index[a], index[b]) for a, b in topo["_edges"]], dtype=int).reshape(-1, 2)
    tris = topo["_triangles"]
    render_png(world_map, path, pts, edges, point_colors=colours, edge_colors=(200, 0, 200),
               point_px=[1] * len(axis) + [4] * len(kept),
               triangles=np.array([[index[v] for v in t] for t in tris], dtype=int).reshape(-1, 3))
    doc = {"r_v": r_v, "robots": {str(r): {"xy": [float(c) for c in xy[r]], "role": roles.get(str(r), ""),
                                           "axis_dist": float(topo["_dist"][r])} for r in kept},
           "links": sorted([min(a, b), max(a, b)] for a, b in topo["_edges"]), "triangles": [list(t) for t in tris]}
    write_json_atomic(Path(os.path.splitext(path)[0] + ".json"), doc)


def run_one(name: str, overrides: dict, max_ticks: int | None, seed: int, progress: int = 0,
            codec: bool = True, picture: str = "") -> dict:
    from coordinator.mapping.estimate import estimate_robots
    from swarm_runtime.inproc import InprocRun
    from swarm_runtime.scenario import load_scenario

    sc = load_scenario(name, {**overrides, "run.seed": seed})
    run = InprocRun(sc, codec=codec)
    est = estimate_robots(run.map, r_v=float(sc["sensing"]["r_v"]))
    limit = int(max_ticks or sc["run"]["max_ticks"])
    t0 = time.monotonic()
    while run.world.tick < limit and not run.done:
        run.step()
        if progress and run.world.tick % progress == 0:
            m = run.mission
            print(f"{name} tick {run.world.tick} {time.monotonic() - t0:.0f} s cycle {m.stage} phase {m.phase} "
                  f"deployed {len(m.deployed)} deployments {m.deployments} kept {len(m.kept)} free {len(m.free)} "
                  f"trips together {dict(sorted(m.trip_batches.items()))}", file=sys.stderr, flush=True)
    wall = time.monotonic() - t0
    summary = run.mission.summary()
    st = run.world.state()
    xy = {int(i): np.asarray(p) for i, p in zip(st["ids"], st["xy"])}
    topo = kept_topology(run.map, xy, summary["kept"], float(sc["sensing"]["r_v"]), summary.get("kept_roles"))
    from world_server.truth.hexpack import hex_packing_count

    topo["hex"] = int(hex_packing_count(run.map.area, float(sc["sensing"]["r_v"])))
    if picture:
        import os

        os.makedirs(picture, exist_ok=True)
        draw_map(os.path.join(picture, f"{name}-{run.map.name}-seed{seed}.png"), run.map, xy, summary["kept"],
                 summary.get("kept_roles", {}), topo, float(sc["sensing"]["r_v"]))
    return {
        "scenario": name if "map.name" not in overrides else f"{name} ({overrides['map.name']})",
        "map": run.map.name, "holes": run.map.n_holes, "estimate": est.n,
        "robots": int(sc["robots"]["count"]), "used": summary["robots_used"],
        "cycles": summary["apgvg_cycles"], "deployments": summary["deployments"],
        "kept": len(summary["kept"]), "done": summary["done"], "ticks": run.world.tick, "wall_s": wall,
        "repairs": summary.get("link_repairs", 0),
        "batches": " ".join(f"{k}:{v}" for k, v in summary.get("trip_batches", {}).items()) or "-",
        "drops": "/".join(str(summary["map_drops"].get(k, 0)) for k in ("thinned", "free_loops", "dead_ends", "axis")),
        "axis": f"{summary.get('axis_trips', 0)}/{summary.get('axis_placed', 0)}/{summary.get('axis_slides', 0)}",
        **topo,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", help="run only this scenario name or map name")
    p.add_argument("--max-ticks", type=int, default=None)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--seeds", default="", help="comma-separated seeds (overrides --seed)")
    p.add_argument("--progress", type=int, default=0, help="print a progress line every N ticks (stderr)")
    p.add_argument("--no-codec", action="store_true",
                   help="pass messages between behaviours and mission as objects, not through the wire codec "
                        "(about 4x faster on mapping-office; the codec round trip is lossless, so results are "
                        "the same: tests/unit/test_inproc_codec.py)")
    p.add_argument("--picture", default="", metavar="DIR",
                   help="draw each finished map to DIR/<scenario>-<map>-seed<seed>.png (medial axis grey; kept "
                        "robots by role: GVG magenta, link orange, stitch green, frontier cyan, axis phase blue; red: beyond r_v; "
                        "Rips triangles light pink, so an unfilled loop shows white), and the kept map as .json beside it")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="scenario override for every run, e.g. mission.void=1.0 (repeatable)")
    args = p.parse_args(argv)
    from swarm_runtime.cli import _parse_set  # the same override syntax as `swarm run --set`

    try:
        extra = _parse_set(args.set)
    except ValueError as exc:
        p.error(str(exc))
    register()
    header = ("scenario", "seed", "holes", "W+βL", "hex", "robots", "used", "cycles", "deploy", "kept",
              "dropped thin/loops/ends/axis", "axis trips/placed/slides", "β0", "β1", "β1 round holes",
              "axis/r_v", "kept beyond r_v", "beyond by role", "done", "ticks", "wall s", "link repairs", "trips together:times", "dissertation")
    print(" | ".join(header))
    for name, ov in RUNS:
        if args.only and args.only != (ov.get("map.name") or name):
            continue
        for seed in ([int(x) for x in args.seeds.split(",")] if args.seeds else [args.seed]):
            r = run_one(name, {**ov, **extra}, args.max_ticks, seed, args.progress, not args.no_codec, args.picture)
            print(" | ".join(str(x) for x in (
                r["scenario"], seed, r["holes"], f"{r['estimate']:.0f}", r["hex"], r["robots"], r["used"], r["cycles"],
                r["deployments"], r["kept"], r["drops"], r["axis"], r["beta0"], r["beta1"], r["hole_loops"], f"{r['max_axis_dist']:.2f}", r["beyond_r_v"], r["beyond_roles"], r["done"],
                r["ticks"], f"{r['wall_s']:.0f}", r["repairs"], r["batches"], DISSERTATION.get(name, "-") if not ov else "-")))
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
