"""Pursuit–evasion benchmark: the dissertation's maps (§6.4), framework vs belief-space baseline.

    python benchmarks/pursuit.py [--quick] [--cap SECONDS] [--only SUBSTRING]

How each map was rebuilt (the figures are missing, reading note 7). All use the
``swarm_maps`` catalogue and the §6.1.1 construction of ``coordinator.pursuit.map_graph``
with disc footprints of r = 1 m and line of sight (§6.4.1: "a disc sensor footprint with a
radius of one meter"); widths are in metres, so "width w" = corridors w footprint radii wide.

* Trees (Fig 6.9a, 6.10): ``pe-tree:k=K,w=W`` — a horizontal corridor with K vertical dead-end
  branches of width W m (default length 4 m, spacing 3 m); K = 1..4 give 7–19 vertices for
  w = 1 m and 12–35 for the w = 2 rows (the text: 8–48). "w = 2" is rebuilt as 1.5 m
  corridors (the widths that reproduce the text's counts, see the notes) and, for
  comparison, as 2.0 m. Table 6.1's "tree with 1 / 2 branches" are K = 1, 2.
* Ladders (Fig 6.9b, 6.11): ``pe-ladder:k=K,w=W,length=L`` — two rails joined by K steps
  (K − 1 loops). L = 10 m for w = 1 (16–34 vertices), L = 8 / 6 m for the w = 2 rows
  (26–34 vertices): the text's 30–52. Table 6.1's 14-vertex "ladder with 2 steps" is K = 2,
  L = 8 m (14 vertices).
* 3 × 4 grid with narrow passages (Fig 6.12): ``pe-grid`` — 3 × 4 blocks of 1.5 m, passages
  0.8 m wide (43 vertices; the text: 46).
* Curved hallway with varying passage size (Fig 6.13): ``pe-hallway`` (a closed curved hallway
  0.6–2.6 m wide with two pillars) scaled by 1.45 about the origin (≈ 53 vertices, as the
  text).
* Reach (§6.4.3, "a few hundred vertices for N = 2"): ``pe-ladder:k=2,length=96,spacing=100``,
  a single 400 m loop (302 vertices).

Times are wall-clock seconds on this machine (CPU seconds in brackets); the dissertation's
are its C++ figures. The baseline runs under a wall-clock cap and is reported as "> cap" when
it does not finish.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass

import shapely.affinity

from coordinator.pursuit.baseline import baseline_min_pursuers, baseline_plan
from coordinator.pursuit.checker import check_strategy
from coordinator.pursuit.map_graph import graph_from_map
from coordinator.pursuit.partition import forward_search
from coordinator.pursuit.partition_grouped import partition_grouped
from coordinator.pursuit.planning import plan_abstract
from coordinator.pursuit.strategy import Strategy
from coordinator.pursuit.synthesis import synthesize
from swarm_maps.loaders import load_map


@dataclass(frozen=True)
class Case:
    label: str
    spec: str
    scale: float = 1.0
    diss_v: str = "—"
    diss_n: str = "—"
    diss_fw: str = "—"
    diss_base: str = "—"
    baseline: bool = False
    max_n: int = 5
    quick: bool = True


CASES = [
    Case("tree k=1 w=1 (Table 6.1)", "pe-tree:k=1", diss_v="8", diss_n="2", diss_fw="0.014", diss_base="0.04", baseline=True),
    Case("tree k=2 w=1 (Table 6.1)", "pe-tree:k=2", diss_v="13", diss_n="2", diss_fw="0.034", diss_base="49.95", baseline=True),
    Case("tree k=3 w=1", "pe-tree:k=3", diss_v="8-48", diss_n="2", baseline=True),
    Case("tree k=4 w=1", "pe-tree:k=4", diss_v="8-48", diss_n="2", baseline=True),
    Case("tree k=1 w=2 (1.5 m)", "pe-tree:k=1,w=1.5", diss_v="8-48", diss_n="3", baseline=True),
    Case("tree k=2 w=2 (1.5 m)", "pe-tree:k=2,w=1.5", diss_v="8-48", diss_n="3", baseline=True),
    Case("tree k=4 w=2 (1.5 m)", "pe-tree:k=4,w=1.5", diss_v="8-48", diss_n="3", baseline=True, quick=False),
    Case("tree k=2 w=2 (2.0 m)", "pe-tree:k=2,w=2", diss_v="8-48", diss_n="3", baseline=True),
    Case("ladder k=2 w=1 (Table 6.1)", "pe-ladder:k=2,length=8", diss_v="14", diss_n="2", diss_fw="0.018", diss_base="1082.77", baseline=True),
    Case("ladder k=2 w=1", "pe-ladder:k=2,length=10", diss_v="30-52", diss_n="2", baseline=True),
    Case("ladder k=3 w=1", "pe-ladder:k=3,length=10", diss_v="30-52", diss_n="3", baseline=True),
    Case("ladder k=4 w=1", "pe-ladder:k=4,length=10", diss_v="30-52", diss_n="3", baseline=True, quick=False),
    Case("ladder k=2 w=2 (1.5 m)", "pe-ladder:k=2,w=1.5,length=8", diss_v="30-52", diss_n="3", baseline=True),
    Case("ladder k=3 w=2 (1.5 m)", "pe-ladder:k=3,w=1.5,length=6", diss_v="30-52", diss_n="4", baseline=True, quick=False),
    Case("ladder k=2 w=2 (2.0 m)", "pe-ladder:k=2,w=2,length=8", diss_v="30-52", diss_n="3", baseline=True, quick=False),
    Case("3x4 grid, narrow passages", "pe-grid", diss_v="46", diss_n="4", diss_fw="105.59 (N=4)", baseline=True),
    Case("curved hallway (x1.45)", "pe-hallway", scale=1.45, diss_v="53", diss_n="5", diss_fw="4076.32 (N=5)", quick=False),
]

NOTES = """
Notes
* Times: wall-clock s on this shared 2-core machine [CPU s]; "framework" = Algorithm 10 from
  N = 1 up to the N found (partition + abstract planning + refinement for every N), so it
  includes proving N - 1 insufficient. Per-N figures are on the line below each map.
* 46 V / 4 pursuers: the grid's N = 4 attempt (partition + planning, a proof that 4 do not
  suffice here) vs the dissertation's 105.59 s; 53 V / 5 pursuers: the hallway's N = 5 attempt
  vs 4076.32 s. Their figures are C++; ours are Python.
* Baseline: the same action/observation model, breadth-first over (multiset, contamination
  bitmask), stopped at the cap. It is far faster than the dissertation's figures because
  contamination is always a union of evader components of the current configuration, so few
  belief states are reachable, and a plan is often found early; it blows up when it has to
  prove that N - 1 pursuers do not suffice on larger maps (the grid), which the abstraction
  does with a few hundred abstract states.
* Pursuers found vs the dissertation:
  - w = 1 trees and ladders, the hallway: equal.
  - w = 2 read as 2.0 m corridors: one more pursuer than the text (4 vs 3). Two-metre
    corridors are sampled as two rows of footprints (a triangulated strip); no single
    footprint spans the corridor, so every cut costs two pursuers. The text's "+1 pursuer
    for w = 2" everywhere means one of its pursuers still blocks a w = 2 corridor; with
    1.5 m corridors our sampling behaves that way and the trees and the one-loop ladder
    match (3); the two-loop ladder still needs 5 (text: 4).
  - grid: 5 vs 4. The pure 4 x 5 lattice of intersections needs 4 in this model (checked:
    grid_2d_graph(4, 5) -> 4), but the Čech graph of our passages has several samples and
    diagonal footprint overlaps at each crossing (lines of sight across a crossing), which
    widens the cuts; a map reconstruction effect, not a planner one (the baseline agrees on
    every map it finishes).
"""

REACH = Case("single 400 m loop (reach, N=2)", "pe-ladder:k=2,length=96,spacing=100", diss_v="few hundred", diss_n="2")


class Timer:
    def __enter__(self) -> "Timer":
        self.w, self.c = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall, self.cpu = time.perf_counter() - self.w, time.process_time() - self.c

    def __str__(self) -> str:
        return f"{self.wall:.2f} [{self.cpu:.2f}]"


def build(case: Case):
    world = load_map(case.spec)
    poly = world.polygon
    start_xy = world.spots.get("pursuer_start")
    if case.scale != 1.0:
        poly = shapely.affinity.scale(poly, case.scale, case.scale, origin=(0, 0))
        start_xy = (start_xy[0] * case.scale, start_xy[1] * case.scale) if start_xy else None
    mg = graph_from_map(poly, 1.0)
    start = mg.nearest_vertex(start_xy) if start_xy else 0
    return mg, start


def row(cells: list[str], widths: list[int]) -> str:
    return " | ".join(c.ljust(w) for c, w in zip(cells, widths))


def run_case(case: Case, cap: float, widths: list[int], max_n: int | None = None) -> dict[str, object]:
    if max_n is not None:
        case = Case(**{**case.__dict__, "max_n": min(max_n, case.max_n)})
    with Timer() as tb:
        mg, start = build(case)
    g = mg.graph
    with Timer() as tf:
        res = synthesize(g, start_vertex=start, max_pursuers=case.max_n, clock=time.perf_counter)
    ok = check_strategy(g, res.strategy.steps).ok if res.strategy else False
    found = str(res.n_pursuers) if res.n_pursuers else f">{case.max_n}"
    states = res.attempts[-1].abstract_states if res.attempts else 0
    per_n = ", ".join(f"N={a.n}: {a.t_partition + a.t_planning + a.t_refinement:.2f}" for a in res.attempts)
    base = "—"
    if case.baseline:
        t0 = time.perf_counter()
        with Timer() as tbl:
            b = baseline_min_pursuers(g, start, max_pursuers=case.max_n, should_stop=lambda: time.perf_counter() - t0 > cap)
        if b.status == "cleared":
            base = f"{tbl.wall:.2f} (N={b.n_pursuers}, {b.beliefs} beliefs)"
            assert b.n_pursuers == res.n_pursuers, "framework and baseline disagree"
            assert check_strategy(g, Strategy.from_configs(list(b.configs)).steps).ok
        else:
            base = f"> {cap:.0f} (cap)" if b.status == "aborted" else f"{tbl.wall:.2f} (no N<={case.max_n})"
    print(
        row(
            [case.label, f"{g.n}/{case.diss_v}", f"{len(g.edges())}", f"{found}/{case.diss_n}", str(states),
             f"{tf}", case.diss_fw, base, case.diss_base, "ok" if ok else "-"],
            widths,
        ),
        flush=True,
    )
    print(f"    built in {tb} s; per N [s]: {per_n}; strategy {res.strategy.length if res.strategy else '-'} moves", flush=True)
    return {"case": case, "graph": g, "result": res, "start": start}


def reach(widths: list[int]) -> None:
    with Timer() as tb:
        mg, start = build(REACH)
    g = mg.graph
    with Timer() as t2:
        ab = partition_grouped(g, 2)
        plan = plan_abstract(ab, (start, start))
    print(
        row([REACH.label, f"{g.n}/{REACH.diss_v}", str(len(g.edges())), f"{'2' if plan else '>2'}/2", str(ab.n_states),
             f"{t2}", "—", "—", "—", "-"], widths),
        flush=True,
    )
    print(f"    built in {tb} s; N=2 partition + planning {t2} s (target < 60 s)", flush=True)


def savings(cap: float) -> None:
    """What multisets save over the dissertation's ordered tuples (and the grouped engine)."""
    print("\nMultisets (sorted tuples) vs ordered tuples (the dissertation's configuration space):")
    w = [34, 2, 20, 18, 20, 14, 26, 20]
    print(row(["graph", "N", "configs ord/multi", "states ord/multi", "Alg 9 s ord/multi", "grouped s", "baseline beliefs ord/multi", "baseline s ord/multi"], w))
    for spec, n in (("pe-tree:k=2", 2), ("pe-ladder:k=2,length=8", 2), ("pe-ladder:k=3,length=10", 3), ("pe-tree:k=2,w=1.5", 3)):
        mg, start = build(Case(spec, spec))
        g = mg.graph
        t = time.perf_counter()
        fo = forward_search(g, n, ordered=True)
        t_fo = time.perf_counter() - t
        t = time.perf_counter()
        fm = forward_search(g, n)
        t_fm = time.perf_counter() - t
        t = time.perf_counter()
        partition_grouped(g, n)
        t_gr = time.perf_counter() - t
        res = []
        for ordered in (True, False):
            t = time.perf_counter()
            b = baseline_plan(g, n, (start,) * n, ordered=ordered, should_stop=lambda: time.perf_counter() - t > cap)
            res.append((b, time.perf_counter() - t))
        (bo, t_bo), (bm, t_bm) = res
        capped = " (cap)" if "aborted" in (bo.status, bm.status) else ""
        print(row([f"{spec} ({g.n} V)", str(n), f"{fo.n_configs}/{fm.n_configs}", f"{fo.n_states}/{fm.n_states}",
                   f"{t_fo:.2f}/{t_fm:.2f}", f"{t_gr:.2f}", f"{bo.beliefs}/{bm.beliefs}{capped}", f"{t_bo:.2f}/{t_bm:.2f}"], w), flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small maps only, N <= 4 (about a minute)")
    ap.add_argument("--cap", type=float, default=None, help="baseline wall-clock cap [s] (default 30, quick 10)")
    ap.add_argument("--only", default=None, help="run the cases whose label contains this text")
    args = ap.parse_args(argv)
    cap = args.cap if args.cap is not None else (10.0 if args.quick else 30.0)
    widths = [30, 9, 5, 7, 8, 20, 14, 34, 9, 5]
    print(row(["map", "V ours/diss", "E", "N ours/diss", "states", "framework s [cpu]", "diss framework", "baseline s (ours)", "diss base", "check"], widths))
    t0 = time.perf_counter()
    for case in CASES:
        if args.only and args.only not in case.label:
            continue
        if args.quick and not case.quick:
            continue
        run_case(case, cap, widths, max_n=4 if args.quick else None)
    if not args.only and not args.quick:
        reach(widths)
    if not args.only:
        savings(cap)
    print(NOTES)
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
