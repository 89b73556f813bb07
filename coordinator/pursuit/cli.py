"""``swarm pursuit plan``: synthesise a pursuit–evasion strategy (dissertation ch. 6).

::

    swarm pursuit plan MAP_OR_GRAPH [--pursuers N|auto] [--baseline] [--radius R]
                                    [--out FILE] [--png FILE] [--max-pursuers K]
                                    [--start V] [--baseline-cap S]

MAP_OR_GRAPH is a map (catalogue name such as ``pe-grid`` or ``pe-tree:k=3,w=2``, a ROS
``.yaml``, a polygon ``.toml``/``.json``) — then the graph is built from the map with disc
footprints of radius R and line of sight (§6.1.1) — or a graph (``.graphml``, ``.gml``,
``.edgelist``, a JSON edge list, or a landmark complex JSON whose navigation graph is used,
§6.1.2). The strategy is written as JSON (per-pursuer vertex sequences; waypoints in metres
when a map was given), atomically. Exit status: 0 planned, 1 the graph cannot be cleared with
the allowed number of pursuers, 2 malformed input.

Also runnable as ``python -m coordinator.pursuit.cli``.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .baseline import baseline_min_pursuers, baseline_plan
from .checker import check_strategy
from .errors import PursuitInputError
from .graph import PursuitGraph
from .loaders import graph_from_json, is_graph_document, load_graph
from .strategy import Strategy
from .synthesis import synthesize

__all__ = ["main"]

logger = logging.getLogger(__name__)


def _atomic_write(path: str, data: bytes) -> None:
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600; the file is a result to share
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _resolve(spec: str, radius: float) -> tuple[PursuitGraph, Any, int, dict[str, Any]]:
    """(graph, map graph or None, start vertex, description) for MAP_OR_GRAPH."""
    path = Path(spec)
    suffix = path.suffix.lower()
    if suffix in (".graphml", ".gml", ".edgelist", ".txt"):
        return load_graph(path), None, 0, {"graph_file": spec}
    if suffix == ".json" and path.is_file():
        try:
            doc = json.loads(path.read_text())
        except ValueError as exc:
            raise PursuitInputError(f"file {spec!r}: not valid JSON ({exc})") from exc
        if is_graph_document(doc):
            return graph_from_json(doc, f"graph file {spec!r}"), None, 0, {"graph_file": spec}
    from swarm_maps.loaders import load_map

    from .map_graph import graph_from_map

    world = load_map(spec)  # MapError (a ValueError) names the problem
    mg = graph_from_map(world, radius)
    start = mg.nearest_vertex(world.spots["pursuer_start"]) if "pursuer_start" in world.spots else 0
    info = {"map": spec, "radius_m": radius, "construction": mg.info.__dict__}
    return mg.graph, mg, start, info


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="swarm pursuit", description="pursuit-evasion planning (dissertation ch. 6)")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plan", help="synthesise a strategy for a map or a graph")
    p.add_argument("source", metavar="MAP_OR_GRAPH", help="catalogue map, map file or graph file")
    p.add_argument("--pursuers", default="auto", help="number of pursuers N, or 'auto' for the minimum (default)")
    p.add_argument("--max-pursuers", type=int, default=8, help="largest N tried by 'auto' (default 8)")
    p.add_argument("--baseline", action="store_true", help="use the brute-force belief-space planner (§6.1.3)")
    p.add_argument("--baseline-cap", type=float, default=None, help="wall-clock cap for the baseline [s]")
    p.add_argument("--radius", type=float, default=1.0, help="footprint radius r for maps [m] (default 1)")
    p.add_argument("--start", type=int, default=None, help="start vertex index (default: map's pursuer_start)")
    p.add_argument("--out", default=None, help="write the strategy JSON here")
    p.add_argument("--png", default=None, help="draw the graph and the strategy's steps here")
    p.add_argument("--log-level", default="WARNING")
    return ap


def _plan(args: argparse.Namespace) -> int:
    if args.pursuers == "auto":
        fixed = None
    else:
        try:
            fixed = int(args.pursuers)
        except ValueError:
            raise PursuitInputError(f"--pursuers: {args.pursuers!r} is not a number; use N or 'auto'") from None
        if fixed < 1:
            raise PursuitInputError(f"--pursuers: need N >= 1, got {fixed}")
    if args.max_pursuers < 1:
        raise PursuitInputError(f"--max-pursuers: need >= 1, got {args.max_pursuers}")
    if not args.radius > 0:
        raise PursuitInputError(f"--radius: need a positive radius in metres, got {args.radius}")
    t0 = time.perf_counter()
    graph, mg, start, desc = _resolve(args.source, args.radius)
    if not graph.is_connected():
        raise PursuitInputError(f"{args.source}: the graph is disconnected; pursuit needs one connected graph")
    if args.start is not None:
        if not 0 <= args.start < graph.n:
            raise PursuitInputError(f"--start: vertex {args.start} not in 0..{graph.n - 1}")
        start = args.start
    t_graph = time.perf_counter() - t0
    print(f"graph: {graph.n} vertices, {len(graph.edges())} edges, {len(graph.blockers)} blockers ({t_graph:.2f} s)")
    doc: dict[str, Any] = {"input": desc, "graph": {"vertices": graph.n, "edges": len(graph.edges()), "blockers": len(graph.blockers)}}
    top = fixed if fixed is not None else min(args.max_pursuers, graph.n)
    if args.baseline:
        cap = args.baseline_cap
        stop = (lambda: time.perf_counter() - t1 > cap) if cap else None
        t1 = time.perf_counter()
        if fixed is None:
            res = baseline_min_pursuers(graph, start, max_pursuers=top, should_stop=stop)
        else:
            res = baseline_plan(graph, fixed, (start,) * fixed, should_stop=stop)
        dt = time.perf_counter() - t1
        print(f"baseline: {res.status} with N={res.n_pursuers} after {res.beliefs} belief states ({dt:.2f} s)")
        doc.update(planner="baseline", belief_states=res.beliefs, times_s={"graph": t_graph, "planning": dt})
        if res.status == "aborted":
            print(f"baseline stopped by the cap of {cap} s before an answer", file=sys.stderr)
            return 1
        if res.status != "cleared":
            print(f"cannot be cleared with N <= {top} pursuers", file=sys.stderr)
            return 1
        n_found, configs = res.n_pursuers, list(res.configs)
    else:
        result = synthesize(graph, fixed, start_vertex=start, max_pursuers=top, clock=time.perf_counter)
        for a in result.attempts:
            verdict = "plan found" if a.solved else "no plan"
            print(
                f"N={a.n}: {a.abstract_states} abstract states over {a.configurations} configurations, "
                f"partition {a.t_partition:.2f} s, planning {a.t_planning:.2f} s, refinement {a.t_refinement:.2f} s: {verdict}"
            )
        doc.update(
            planner="abstraction",
            attempts=[a.__dict__ for a in result.attempts],
            abstract_states=result.attempts[-1].abstract_states if result.attempts else 0,
        )
        if result.n_pursuers is None:
            print(f"cannot be cleared with N <= {top} pursuers", file=sys.stderr)
            if args.out:
                doc["pursuers"] = None
                _atomic_write(args.out, json.dumps(doc, indent=1).encode())
            return 1
        n_found, configs = result.n_pursuers, list(result.configs)
    strategy = Strategy.from_configs(configs, (start,) * n_found)
    report = check_strategy(graph, strategy.steps)
    print(
        f"pursuers: {n_found}; strategy: {strategy.length} moves; checker: "
        + (f"clear at step {report.cleared_at}" if report.ok else f"NOT clear ({report.error or 'contaminated'})")
        + (f", recontamination at step {report.first_recontamination}" if report.recontaminations else "")
    )
    doc.update(
        pursuers=n_found,
        strategy=strategy.to_json(graph),
        check={"ok": report.ok, "cleared_at": report.cleared_at, "first_recontamination": report.first_recontamination},
        total_s=time.perf_counter() - t0,
    )
    if args.out:
        _atomic_write(args.out, json.dumps(doc, indent=1).encode())
        print(f"strategy written to {args.out}")
    if args.png:
        from io import BytesIO

        from .draw import draw_strategy

        img = draw_strategy(graph, strategy, polygon=mg.polygon if mg is not None else None)
        buf = BytesIO()
        img.save(buf, format="PNG")
        _atomic_write(args.png, buf.getvalue())
        print(f"drawing written to {args.png}")
    return 0 if report.ok else 1


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (0 ok, 1 not clearable, 2 bad input)."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # argparse: --help is 0, usage errors are 2
        return int(exc.code or 0)
    logging.basicConfig(level=getattr(logging, str(args.log_level).upper(), logging.WARNING))
    try:
        return _plan(args)
    except ValueError as exc:  # PursuitInputError, MapError, topology InvalidInput
        print(f"swarm pursuit: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
