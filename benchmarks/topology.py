"""Cost of the topology code on Rips complexes of 1 000 and 5 000 robots.

Swarm (synthetic, no map file): robots on a triangular lattice of spacing 1 m with Gaussian
jitter σ = 0.04 m, inside a 3 : 2 rectangle sized to hold the wanted number of robots, minus
two circular obstacles of radius 1/7 of the height (two holes, β1 = 2). Visibility radius
r_v = 1.2 m, so each robot sees its ~6 lattice neighbours. The neighbour lists (what robots
report, no positions) go through ``rips_from_neighbours`` (Algorithm 2). The fence
F = K ∪ O of §3.3.3 is the outer boundary plus the obstacle boundaries, i.e. the edges in
exactly one triangle of the lattice complex; then 5 % extra robots are dropped near
interior lattice robots (at least two hops from the fence, σ = 0.2 m) to give the
redundant-robot search something to find, and the complex is rebuilt with them.

Timed (medians over ``--repeat`` runs of process CPU time — ``time.process_time`` — so that
other load on a shared machine does not count; everything timed is single-threaded):
* ``betti`` — ``betti_numbers(K)``, on the lattice complex alone and on the complex with the
  extra robots (whose 4-cliques give many hollow tetrahedra, beta_2 > 0); ``gudhi`` —
  ``SimplexTree.compute_persistence`` (Z2,
  ``persistence_dim_max=True``) + ``betti_numbers`` on a tree already holding the same
  simplices (``gudhi+insert`` also counts inserting them); ratio = ours / gudhi.
* ``sufficient`` — ``sufficient_set(K, fence)`` (cone construction, H2(R, F) generators,
  greedy minimal cycle); ``h2 gens`` — ``relative_h2_generators`` alone; ``h1`` —
  ``h1_cycles``; ``rips`` — building the complex from the neighbour lists.

Targets (from the project brief): 1 000 robots, sufficient set < 100 ms; Betti numbers no
slower than 2 × gudhi.

Run: ``python benchmarks/topology.py [--sizes 1000 5000] [--repeat 5] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np

from coordinator.topology.complex import SimplicialComplex
from coordinator.topology.homology import betti_numbers, h1_cycles
from coordinator.topology.relative import relative_h2_generators, sufficient_set
from coordinator.topology.rips import neighbours_within, rips_from_neighbours

R_V = 1.2


def lattice_with_holes(n: int, rng: np.random.Generator) -> np.ndarray:
    """About ``n`` jittered lattice points in a 3:2 rectangle with two circular holes."""
    h = math.sqrt(n * math.sqrt(3) / 2 / 1.5 / (1 - 2 * math.pi / 49 / 1.5))
    while True:
        w = 1.5 * h
        xs, ys = np.meshgrid(np.arange(0, w, 1.0), np.arange(0, h, math.sqrt(3) / 2))
        xs = xs + (np.arange(len(ys)) % 2)[:, None] * 0.5
        pts = np.column_stack([xs.ravel(), ys.ravel()])
        rad = h / 7
        keep = (np.hypot(pts[:, 0] - w / 3, pts[:, 1] - h / 2) > rad) & (
            np.hypot(pts[:, 0] - 2 * w / 3, pts[:, 1] - h / 2) > rad
        )
        pts = pts[keep]
        if len(pts) >= n:
            break
        h *= 1.02
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))][:n]  # trim the last column
    return pts + rng.normal(0, 0.04, pts.shape)


def swarm(
    n: int, seed: int
) -> tuple[SimplicialComplex, SimplicialComplex, list[tuple[Any, Any]], dict[int, list[int]]]:
    """(lattice complex, lattice + extra robots complex, fence, neighbour lists of the latter)."""
    rng = np.random.default_rng(seed)
    pts = lattice_with_holes(n, rng)
    K0 = rips_from_neighbours(neighbours_within(pts, R_V))
    fence = [tuple(e) for e in K0.edges() if len(K0.cofaces(e)) == 1]
    hops = nx.multi_source_dijkstra_path_length(K0.graph(), {v for e in fence for v in e})
    interior = [v for v in range(n) if hops.get(v, 0) >= 2]
    pick = rng.choice(interior, size=n // 20, replace=False)
    allp = np.vstack([pts, pts[pick] + rng.normal(0, 0.2, (len(pick), 2))])
    nb = neighbours_within(allp, R_V)
    return K0, rips_from_neighbours(nb), fence, nb


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        times.append(time.process_time() - t0)
    return statistics.median(times), out


def bench(n: int, seed: int, repeat: int) -> dict[str, Any]:
    K0, K, fence, nb = swarm(n, seed)
    row: dict[str, Any] = {"robots": K.count(0), "f": K.f_vector(), "f0": K0.f_vector(), "fence": len(fence)}
    row["rips"], _ = timed(lambda: rips_from_neighbours(nb), max(1, repeat // 2))
    row["betti0"], row["b0"] = timed(lambda: betti_numbers(K0), repeat)
    row["betti"], row["b"] = timed(lambda: betti_numbers(K), repeat)
    row["gens_t"], gens = timed(lambda: relative_h2_generators(K, fence), repeat)
    row["gens"] = len(gens)
    row["sufficient"], keep = timed(lambda: sufficient_set(K, fence), repeat)
    row["kept"] = len(keep)
    row["extra"] = K.count(0) - n
    row["h1"], cyc = timed(lambda: h1_cycles(K), max(1, repeat // 2))
    row["h1_len"] = [len(c) for c in cyc]
    try:
        import gudhi
    except ImportError:
        row["gudhi"] = None
        return row
    for tag, C in (("0", K0), ("", K)):
        label = {v: i for i, v in enumerate(C.vertices())}
        simplices = [sorted(label[v] for v in s) for s in C]

        def build() -> Any:
            st = gudhi.SimplexTree()
            for s in simplices:
                st.insert(s)
            return st

        def persist(st: Any) -> list[int]:
            st.compute_persistence(homology_coeff_field=2, persistence_dim_max=True)
            return list(st.betti_numbers())

        times = []
        for _ in range(repeat):
            st = build()
            t0 = time.process_time()
            gb = persist(st)
            times.append(time.process_time() - t0)
        row["gudhi" + tag] = statistics.median(times)
        row["gudhi_b" + tag] = gb
        row["gudhi_insert" + tag], _ = timed(lambda: persist(build()), max(1, repeat // 2))
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    ok = True
    print(f"r_v = {R_V} m, lattice spacing 1 m, seed {args.seed}, CPU-time medians of {args.repeat} runs")
    for n in args.sizes:
        r = bench(n, args.seed, args.repeat)
        print(f"\n{n} robots on the lattice, f-vector {r['f0']}; with {r['extra']} extra robots {r['f']}")
        print(f"  rips from neighbour lists (with extras)  {r['rips'] * 1e3:8.2f} ms")
        for tag, what in (("0", "lattice"), ("", "with extras")):
            b = r["b" + tag]
            print(f"  betti_numbers, {what:<11} {str(b):<16} {r['betti' + tag] * 1e3:8.2f} ms")
            if r["gudhi"] is None:
                print("  gudhi not installed: no comparison")
                continue
            ratio = r["betti" + tag] / r["gudhi" + tag]
            print(
                f"    gudhi persistence {str(r['gudhi_b' + tag]):<16}      {r['gudhi' + tag] * 1e3:8.2f} ms"
                f"  ratio ours/gudhi {ratio:.2f}  (incl. insertion {r['gudhi_insert' + tag] * 1e3:.2f} ms,"
                f" ratio {r['betti' + tag] / r['gudhi_insert' + tag]:.2f})"
            )
            if b != r["gudhi_b" + tag][: len(b)]:
                print("  MISMATCH with gudhi", file=sys.stderr)
                ok = False
            if n == 1000:
                print(f"    target betti <= 2x gudhi: {'PASS' if ratio <= 2 else 'FAIL'}")
        print(f"  relative_h2_generators      {r['gens_t'] * 1e3:8.2f} ms  ({r['gens']} generators)")
        print(f"  sufficient_set              {r['sufficient'] * 1e3:8.2f} ms  (keeps {r['kept']}, {r['robots'] - r['kept']} redundant)")
        if n == 1000:
            print(f"  target sufficient < 100 ms: {'PASS' if r['sufficient'] < 0.1 else 'FAIL'}")
        print(f"  h1_cycles                   {r['h1'] * 1e3:8.2f} ms  (loop lengths {r['h1_len']})")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
