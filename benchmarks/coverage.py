"""Benchmark of the coverage mission (dissertation §3.3–3.4) in-process.

Runs the coverage scenarios with :mod:`swarm_runtime.inproc` (same lockstep semantics as
the distributed run) and prints true coverage, robots used, the hexagonal-packing count
of the free area, their ratio, deployment cycles and wall time, next to the
dissertation's figures (Fig 3.10: 98 robots vs ~78 hexagonal; Fig 3.11: 106 deployment
cycles vs 82 robots ideal). Maps are the catalogue's "open-rect" (9.5 m × 7.1 m, rebuilt
from the 78-robot caption) and "structured" (10 m × 8.7 m, four rectangles, rebuilt from
the 82-robot caption).

``coverage_by_necessary`` is the world's true coverage by the robots the coordinator did
not call redundant (§3.3.3), the check behind ``ratio_necessary``.

Options: ``--scenarios`` (default quick, open, structured), ``--sigma`` list of bearing
noise values (rad; default the scenario's), ``--kill`` fraction of robots killed after
coverage, after which the run continues until the hole is refilled (§3.4.1);
``--kill-from necessary`` picks them among the non-redundant robots only.

    python benchmarks/coverage.py --scenarios coverage-quick --sigma 0 0.0436 0.0873 --kill 0.1
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any

import numpy as np

PAPER = {
    "coverage-open": "98 robots vs ~78 hexagonal (1.26)",
    "coverage-structured": "106 deployment cycles vs 82 robots ideal",
    "coverage-quick": "-",
}


def _register() -> None:
    """Register the mission and behaviour if the registries do not list them yet."""
    from coordinator.missions import MISSIONS
    from swarm_agents.behaviours import BEHAVIOURS

    MISSIONS.setdefault("coverage", "coordinator.coverage.mission:CoverageMission")
    BEHAVIOURS.setdefault("coverage", "swarm_agents.behaviours.coverage:CoverageBehaviour")


def run_one(name: str, sigma: float | None, kill: float, seed: int, max_ticks: int | None,
            codec: bool = False, kill_from: str = "all") -> dict[str, Any]:
    from swarm_runtime.inproc import InprocRun
    from swarm_runtime.scenario import load_scenario

    over: dict[str, Any] = {"run.seed": seed}
    if sigma is not None:
        over["sensing.sigma"] = sigma
    if max_ticks is not None:
        over["run.max_ticks"] = max_ticks
    sc = load_scenario(name, over)
    t0 = time.perf_counter()
    run = InprocRun(sc, codec=codec)
    limit = int(sc["run"]["max_ticks"])
    while run.world.tick < limit and not run.done:
        run.step()
    res = _result(run)
    out: dict[str, Any] = {"scenario": name, "sigma": float(sc["sensing"]["sigma"]), "done": run.done,
                           "ticks": run.world.tick, **_figures(res), "spacing": spacing(run),
                           "coverage_necessary": necessary_coverage(run, res)}
    if kill > 0 and run.done:
        rng = np.random.default_rng(seed)
        st = run.world.state()
        live = [int(r) for r, d, f in zip(st["ids"], st["deployed"], st["failed"]) if d and not f]
        n_kill = max(1, int(round(kill * len(live))))
        if kill_from == "necessary":
            # Only robots the coordinator did not call redundant: every one of them leaves a hole.
            redundant = set(res.get("coordinator", {}).get("redundant", []))
            live = [r for r in live if r not in redundant]
        victims = rng.choice(live, size=min(n_kill, len(live)), replace=False)
        for r in victims:
            run.kill(int(r))
        run.done = False
        after_kill = _result(run)["coverage"]
        t_kill = run.world.tick
        grace = 40  # ticks: the mission notices silent robots after 3 and re-checks K
        while run.world.tick < t_kill + limit:
            if run.world.tick < t_kill + grace:
                run.done = False
            elif run.done:
                break
            run.step()
        res2 = _result(run)
        out.update({"killed": len(victims), "coverage_after_kill": after_kill,
                    "refill_ticks": run.world.tick - t_kill, "refill_done": run.done,
                    **{k + "_refilled": v for k, v in _figures(res2).items()}})
    out["wall_s"] = time.perf_counter() - t0
    return out


def _result(run: Any) -> dict[str, Any]:
    """The judge's verdict; while the world's truth package is missing, a local raster."""
    try:
        res = run.result()
        return {**res.get("metrics", {}), "coordinator": res.get("coordinator", {})}
    except ModuleNotFoundError:
        pass
    sc, wm = run.sc, run.map
    r_v = float(sc["sensing"]["r_v"])
    st = run.world.state()
    mask = np.asarray(st["deployed"]) & ~np.asarray(st["failed"])
    xy = np.asarray(st["xy"])[mask]
    ids = np.asarray(st["ids"])[mask]
    summary = run.mission.summary() if run.mission is not None else {}
    hexn = int(round(wm.area / (math.sqrt(3) / 2 * r_v * r_v)))
    redundant = set(summary.get("redundant", []))
    necessary = len([i for i in ids if int(i) not in redundant])
    return {"coverage": _coverage(wm, xy, r_v), "robots_used": len(ids), "robots_necessary": necessary,
            "hex_packing_count": hexn, "ratio_used_to_hex": len(ids) / hexn,
            "ratio_necessary_to_hex": necessary / hexn, "coordinator": summary}


def necessary_coverage(run: Any, res: dict[str, Any]) -> float:
    """True coverage by the robots the coordinator did not call redundant (§3.3.3).

    The check behind ``ratio_necessary``: the world's truth judges the swarm without the
    redundant robots, so a redundancy set that opened a hole shows here.
    """
    redundant = set(res.get("coordinator", {}).get("redundant", []))
    st = run.world.state()
    keep = [k for k, (i, d, f) in enumerate(zip(st["ids"], st["deployed"], st["failed"]))
            if d and not f and int(i) not in redundant]
    xy = np.asarray(st["xy"])[keep]
    r_v = float(run.sc["sensing"]["r_v"])
    try:
        from world_server.truth.coverage import coverage_fraction

        return float(coverage_fraction(run.map, xy, r_v))
    except ModuleNotFoundError:
        return _coverage(run.map, xy, r_v)


def _coverage(wm: Any, xy: np.ndarray, r_v: float, res: float = 0.05) -> float:
    """Fraction of free raster cells within r_v of a robot with a clear line of sight."""
    import shapely

    x0, y0, x1, y1 = wm.bounds
    gx, gy = np.meshgrid(np.arange(x0 + res / 2, x1, res), np.arange(y0 + res / 2, y1, res))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    pts = pts[wm.contains(pts)]
    seen = np.zeros(len(pts), dtype=bool)
    holes = [shapely.Polygon(h) for h in wm.holes]
    for p in xy:
        d = np.hypot(*(pts - p).T)
        cand = np.flatnonzero((d <= r_v) & ~seen)
        if not len(cand):
            continue
        lines = shapely.linestrings(np.stack([np.repeat(p[None, :], len(cand), 0), pts[cand]], axis=1))
        ok = np.ones(len(cand), dtype=bool)
        for h in holes:
            ok &= ~shapely.crosses(lines, h) & ~shapely.within(lines, h)
        seen[cand[ok]] = True
    return float(seen.mean()) if len(pts) else 0.0


def spacing(run: Any) -> dict[str, float]:
    """Spacing of the deployed robots from the world's truth, in units of r_v.

    ``nn``: each robot's distance to its nearest visible robot; ``edge``: the length of every
    visibility link (a 1-simplex of the true Rips complex). A triangular lattice at spacing
    r_v − ε has both close to 1; clutter shows as a low ``nn``.
    """
    r_v = float(run.sc["sensing"]["r_v"])
    st = run.world.state()
    live = np.asarray(st["deployed"]) & ~np.asarray(st["failed"])
    pos = {int(i): np.asarray(p) for i, p, k in zip(st["ids"], st["xy"], live) if k}
    frames = run.world.frames()
    nn: list[float] = []
    edge: list[float] = []
    for i, p in pos.items():
        d = {j: float(np.hypot(*(pos[j] - p))) / r_v for j, _ in frames[i].neighbours if j in pos}
        if d:
            nn.append(min(d.values()))
            edge += [x for j, x in d.items() if j > i]
    if not nn:
        return {}
    q = np.quantile(edge, [0.1, 0.5, 0.9]) if edge else [float("nan")] * 3
    return {"nn_mean": float(np.mean(nn)), "nn_p10": float(np.quantile(nn, 0.1)), "edge_mean": float(np.mean(edge)),
            "edge_p10": float(q[0]), "edge_median": float(q[1]), "edge_p90": float(q[2])}


def _figures(res: dict[str, Any]) -> dict[str, Any]:
    c = res.get("coordinator", {})
    return {
        "coverage": res.get("coverage", float("nan")),
        "robots_used": res.get("robots_used"),
        "robots_necessary": res.get("robots_necessary"),
        "hex": res.get("hex_packing_count"),
        "ratio": res.get("ratio_used_to_hex"),
        "ratio_necessary": res.get("ratio_necessary_to_hex"),
        "cycles": c.get("cycles"),
        "reallocations": c.get("reallocations"),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="+", default=["coverage-quick", "coverage-open", "coverage-structured"])
    ap.add_argument("--sigma", nargs="+", type=float, default=[None])
    ap.add_argument("--kill", type=float, default=0.0)
    ap.add_argument("--kill-from", choices=["all", "necessary"], default="all",
                    help="kill among all deployed robots or only the non-redundant ones")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-ticks", type=int, default=None)
    args = ap.parse_args(argv)
    _register()
    for name in args.scenarios:
        for sigma in args.sigma:
            try:
                r = run_one(name, sigma, args.kill, args.seed, args.max_ticks, kill_from=args.kill_from)
            except (KeyError, ValueError) as exc:
                print(f"{name}: {exc}", file=sys.stderr)
                return 2
            print(f"{name} sigma={r['sigma']:.4f} done={r['done']} ticks={r['ticks']} "
                  f"coverage={r['coverage']:.4f} robots={r['robots_used']} necessary={r['robots_necessary']} "
                  f"hex={r['hex']} ratio={r['ratio']:.3f} ratio_necessary={r['ratio_necessary']:.3f} "
                  f"coverage_by_necessary={r['coverage_necessary']:.4f} "
                  f"cycles={r['cycles']} reallocations={r['reallocations']} wall={r['wall_s']:.1f}s "
                  f"| dissertation: {PAPER.get(name, '-')}")
            sp = r.get("spacing", {})
            if sp:
                print("  spacing / r_v: nearest neighbour mean {nn_mean:.3f} (p10 {nn_p10:.3f}), link length mean "
                      "{edge_mean:.3f} (p10 {edge_p10:.3f}, median {edge_median:.3f}, p90 {edge_p90:.3f})".format(**sp))
            if "killed" in r:
                print(f"  killed {r['killed']}: coverage {r['coverage_after_kill']:.4f} -> "
                      f"{r['coverage_refilled']:.4f} after {r['refill_ticks']} ticks "
                      f"(done={r['refill_done']}, robots {r['robots_used_refilled']})")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
