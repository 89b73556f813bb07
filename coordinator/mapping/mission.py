"""Topological mapping with a finite swarm (dissertation §4.2, Algorithm 6) as a coordinator
state machine.

APGVGCC¹ is the coverage mission of §3.3 (:class:`coordinator.coverage.mission.CoverageMission`)
run until the depot is empty (or nothing is left to cover). Each cycle then closes
(:func:`coordinator.mapping.stage.close_stage`): APGVG, new frontier 𝒦, stitch 𝒮, and the
free robots Λ. In every later cycle the complex is built from the stage's robots only —
𝒦^i and the robots deployed since — and the sides of 𝒦^i facing back are not frontier.
One free robot at a time is brought to the frontier (``trips`` > 1: several at once,
:mod:`coordinator.mapping.trips`):

1. the free robot ``t`` farthest from the frontier (Dijkstra through the 1-skeleton of the
   whole swarm, §3.3.2, cost w_O on 𝒪) goes first, along its shortest path to a frontier
   robot ``v`` (farthest first keeps the other free robots linked to the swarm);
2. if ``t`` is not yet a neighbour of ``v`` it travels along the path's chain of robots
   (``follow`` task, :mod:`swarm_agents.controllers.chain_follow`, the controller §4.2.2
   calls for along single-robot chains of the GVG) until it sees ``v`` and its partner;
3. ``t`` then goes straight to the new location of Algorithm 4 (``goto``): the apex
   desired bearings, computed in ``v``'s frame, are rotated into ``t``'s frame with the
   reciprocal bearings of ``t`` and ``v`` (DESIGN §6). ``v`` does not move, so no place of
   the map (APGVG, 𝒦) ever changes hands and every reference is static; a scale correction
   of ``t`` follows.

Algorithm 6 ends when 𝒦 or Λ is empty; the kept robots are the APGVGs, the stitches and
the last frontier. The mission never sees a position.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from typing import Any, Mapping

import networkx as nx
import numpy as np

from coordinator.coverage.fence import Fence, HalfEdge, fence_subcomplex
from coordinator.coverage.mission import CoverageMission
from coordinator.coverage.placement import apex_offset
from coordinator.coverage.planner import oriented
from coordinator.mapping.corners import GAMMA
from coordinator.mapping.export import apgvg_graph, to_json
from coordinator.mapping.free_loops import PlacementHistory
from coordinator.mapping.history import PlaceHistoryMixin
from coordinator.mapping.repair import LinkRepairMixin
from coordinator.mapping.retract import map_needs, release_free, thin_map
from coordinator.mapping.stage import close_stage, connect, in_arc
from coordinator.mapping.stitching import finished
from coordinator.mapping.tighten import AxisTightenMixin
from coordinator.mapping.trips import TripsMixin
from coordinator.mission import MissionOutput

__all__ = ["MappingMission"]

logger = logging.getLogger(__name__)


def _one_of(m: Mapping[str, Any], key: str, choices: tuple[str, ...]) -> str:
    """``m[key]`` (default: the first choice), or ValueError naming the field and the choices."""
    value = str(m.get(key, choices[0]))
    if value not in choices:
        raise ValueError(f"mission.{key}: {value!r} is not one of {', '.join(choices)}")
    return value


class MappingMission(AxisTightenMixin, TripsMixin, LinkRepairMixin, PlaceHistoryMixin, CoverageMission):
    """Coordinator of the mapping mission (dissertation §4.2, Algorithm 6).

    ``config["mission"]`` parameters, besides those of :class:`CoverageMission`: ``gamma``
    (corner threshold, rad, 3π/4), ``back_margin`` (rad, 0.3: widening of a frontier
    robot's back arc), ``min_refs`` (references in sight that end a ``follow``, 2),
    ``close_test_dist`` (m, 0.5; 0 = none: test drive of the open frontier sides before a
    cycle closes),
    ``home_tol`` (rad, 0.1: a test-driven frontier robot that lost one of its old
    neighbours, or whose bearings to them are off by more (RMS), homes back onto them), ``max_failures`` (failed trips before a free robot is given
    up, 3), ``trips`` (1: free robots travel one at a time, as in the dissertation; k: up
    to k at once, their frontier robots more than ``trip_gap``, 2, links apart,
    :mod:`coordinator.mapping.trips`), ``target_tries`` (0 = never; N: a frontier robot
    toward which N trips failed is no trip target for the rest of the cycle,
    :meth:`_live_targets`), ``crowd`` (0 = off; D: a trip's path avoids robots that see
    more than D others, :meth:`_farthest_path`), ``branch_first`` (0 = off; h: a later
    cycle's trips go to frontier robots at most h links from where the map's branches meet
    𝒦^i or from the cycle's new robots, :meth:`_near_branches`), ``seed_wave`` (0; 1: a cycle's wavefront also starts
    from the last frontier's robots with their distances and labels of the cycle before,
    :func:`~coordinator.mapping.apgvg.carry_labels`, so walls behind 𝒦^i count; the
    dissertation's cycles see their own walls only), ``follow_speed``, ``retract`` (1: free robots leave only while each leaving
    keeps the swarm complex's β0 and β1, and the finished map is thinned by the Fig 4.6
    test, :mod:`coordinator.mapping.retract`; 0: Λ exactly as Algorithm 6 computes it),
    ``thin_cycles`` (1: that thinning also at every cycle close), ``prune`` (1: the final
    map's dead ends go), ``free_loops`` (1: keep the placement history and drop the final
    map's loops round free space, :mod:`coordinator.mapping.free_loops`), ``keep_loops``
    (1: a free robot whose trip would open a loop of the swarm round touched obstacles
    stays, as a link), ``touch_depth`` (layout units, 0.25: how far inside the obstacle a
    touch point goes), ``void`` (layout units, 0 = off: also count as obstacle the parts of
    the layout farther than this from every place, :func:`~coordinator.mapping.free_loops.void_points`),
    ``clean_cycles`` (1: the final map's clean-up, loops round free space and dead ends, at
    every cycle close too, 𝒦^{i+1} held), ``trim_frontier`` (1: when mapping stops, the
    last frontier's robots that hang off the map as dead ends go; 0: 𝒦 stays whole),
    ``final_tips`` ("corners": when mapping stops, the map is thinned by Fig 4.6 and every
    chain that hangs off it goes unless it ends at a concave corner, §4.2.1 - the rest ran
    into a wall between two segments of 𝒪, off the medial axis, or joins nothing; "all":
    GVG branches, links and stitches stay, the rule before. The run is the same up to that
    point and β0, β1 stay; mapping-simple seeds 1-5 keep 2-6 robots fewer),
    ``fragile`` (0.9: links longer than this share of the longest link in the layout do
    not count as holding a loop), ``history_every`` (ticks, 5), ``merge_rule`` (0; 1: a
    map robot does not go, nor a free robot leave, when that merges loops round different
    obstacles into one, :func:`~coordinator.mapping.free_loops.heavy_loss`; the union of
    the points gone round, the test without it, does not change when two loops merge),
    ``loop_evidence`` ("layout": the touch points of the layout decide which loops go round
    an obstacle; "history": the history's clique complex does, :mod:`coordinator.mapping.covered_loops`;
    "both": a loop opens only when both say it goes round floor, and a free robot stays
    when either says it holds one), ``pocket_links`` (0: with the history's evidence,
    untouched loops of the history of up to this many links are pockets of floor; keep it
    below the smallest obstacle's perimeter over r_v), ``axis_shift`` (0 = off; N: when
    Algorithm 6 stops, up to N trips move the map's chains that lie more than ``axis_tol``
    (0.8) links from the coordinator's estimate of the medial axis toward it,
    :mod:`coordinator.mapping.tighten` with :mod:`coordinator.mapping.axis_estimate`; the
    run is the same up to there, and β0, β1 of the map stay in the coordinator's complex;
    mapping-simple seed 1: 0.87 r_v and none beyond, from 1.97 r_v and 18 beyond),
    ``axis_thin`` (links, ``axis_tol``: in that phase also the map robots beyond this
    distance go when their leaving is a collapse; measured lower, it thinned the map to
    single links), ``axis_slide`` (0 = off; N: in that phase, once no trip can go, map
    robots estimated more than ``slide_tol`` (0.5) links off the axis step toward it by up
    to ``slide_step`` (0.25) links keeping their map links, each at most N times,
    :mod:`coordinator.mapping.slide`), ``axis_walls`` (links, 0 = off: the axis estimate
    takes a disc of this radius round each touch point out of the covered floor, so the
    wall a robot touched lies where it touched it, not ``grow`` beyond), ``axis_cut``
    (links, 0 = off: the estimate's growth of the covered floor does not bridge a gap
    between places more than this many links apart in the history, so a thin wall between
    a room and the corridor stays a wall, :func:`~coordinator.mapping.axis_estimate.grown_floor`).

    Options measured and left off (figures in docs/mapping-rounds.md): ``hold_points`` (obstacle
    points a free robot's leaving must take out of every loop before it is held, 2),
    ``covered_points`` (0; 1: touch points that the layout puts inside a triangle of places
    that stood together are dropped as layout errors), ``map_loops`` (0; 1: a loop the map
    already holds, even over a long link, holds no free robot that stands away from that
    link), ``weakest_link`` (0; 1: per loop only its longest link counts as long),
    ``hold_loop`` (0; 1: a held free robot brings the rest of the loop it holds onto the
    map), ``stitch`` ("tree": Fig 4.7b; "minimal": only the joins the new APGVG does not
    already make, :func:`~coordinator.mapping.stitching.stitch`; "frontier": those joins
    with 𝒦^{i+1} counted as a new branch, so a band stage keeps one path of 𝒦^i and not
    all of it - with "tree" every robot of 𝒦^i beside the old map's last stitch is a
    terminal, and the stitches stack up band after band. mapping-simple seeds 1-7 pass 5
    of 7 either way (6 gained, 2 lost), open-rect and structured as with "tree"), ``tips`` ("all": every
    GVG robot on 𝒪 ends a branch; "corners": only those at a concave corner), ``order``
    ("farthest": the free robot farthest from the frontier goes first; "nearest": the
    nearest one that no other robot hangs on), ``covered_back`` (0; 1: in later cycles a
    frontier side whose new triangle lies in floor covered in an earlier cycle, by the
    placement history's layout, is not frontier; needs ``free_loops``; the mapping-loop,
    -simple and -office scenarios turn it on, with the behaviour's ``scale_eps`` at 0.08 m),
    ``forget_marks`` (0; 1: a free robot setting off on its trip takes the sides marked
    blocked with it out of the marks: they were its old place's, and keyed by robot IDs
    they would wall off its new one. mapping-simple turns it on: seeds 1-7 pass 5 of 7
    either way; mapping-loop 10 of 11 and mapping-quick seeds 1-10 8 of 10 with it too,
    seeds 11-20 7 of 10 instead of 8), ``blocked_fails`` (1: a placement found blocked,
    whose side goes to 𝒪, counts as a failed trip of its robot toward ``max_failures``;
    0: it does not - the robot stands at the wall unhurt. mapping-simple seed 1 ended
    with five robots given up at walls this way and its last loop four robots short; with 0 it passes (β1 = 3, 75 kept, 2.09 r_v)
    but seeds 2 and 5 fail, 4 is unchanged and 6 still fails: off), ``covered_since``
    ("any": every triangle of the history counts for ``covered_back``; "earlier": only
    triangles of places recorded before the cycle began. structured seed 1's west corridor
    was lost when the triangle of a robot whose placement there was blocked dropped the
    side beside it; with "earlier" that side stays frontier, but the run goes elsewhere and
    maps one loop of four instead of two, seed 2 two as before: "any"),
    ``rehold`` (1: a free robot held for a loop is held again in later cycles even after
    the map's clean-up dropped it; 0: once dropped it may go. mapping-simple seed 1 with 1
    stops at cycle 8 with 16 free robots held and dropped cycle after cycle and the bottom
    of the room unmapped; with 0 the whole room is mapped in 11 cycles, β1 still 1 of 3,
    and structured loses both its loops, so it stays 1), ``fragile_top`` (0; N: of the
    links past the ``fragile`` ratio only the N longest count; mapping-simple seed 1 with 5:
    the same β1 = 2, 83 robots kept instead of 64, 2.21 r_v instead of 1.45),
    ``fragile_near`` (1; 0: a free robot next to a long link is held only for the loops it
    holds itself, not for a loop that hung on that link before it left; mapping-simple seed 1:
    the run goes on to 10 cycles and 248 deployments instead of stopping with every free
    robot held, but keeps 86 robots and β1 = 1; mapping-loop 9 of 11), ``repair_links`` (0;
    1: between trips, a map robot whose map link broke goes home onto its recorded bearings,
    :mod:`coordinator.mapping.repair`, at most ``repair_tries``, 2, per cycle; mapping-quick
    8 of 10 and mapping-loop 10 of 11 as without, mapping-simple seed 1 β1 = 2 as without),
    ``nudge_max`` (m, 0.08: in the axis phase, how far a map robot may drive toward a map
    neighbour it lost with neither moved, :func:`coordinator.mapping.repair.pick_nudges`),
    ``last_resort`` (0; 1: when every free robot that could go is held for a loop, the ones
    held before and dropped by the map's clean-up since go back to Λ and the farthest makes
    the trip, :meth:`_last_resort`; a cycle that placed nothing then ends the run only if it
    dropped no held robot, or the cycle before placed nothing too; mapping-simple seeds
    1–5: the room gets mapped and 85–91 robots kept, β1 = 2, 3, 4 (all three holes and a
    ring round floor), 2, 3; mapping-quick 5 of 10, so it stays off), ``final_pockets`` (0:
    ``pocket_links``; N: the covered floor's pockets of up to N links are filled for the
    finished map's clean-up only, :meth:`_final_free_loops`; mapping-simple seed 3 with
    ``last_resort`` and 8: β1 = 3, all round the holes), ``final_evidence`` ("same":
    ``loop_evidence``; else the evidence of the finished map's clean-up only),
    ``final_cut`` (0; 1: in that clean-up with the history's evidence, a loop robot whose
    drop splits off spurs without a tip the final prune keeps goes with them,
    :meth:`_open_covered_loops`; mapping-office seed 1 with "history" and 1: β1 = 3, all
    round the holes, instead of 5), ``hold_rule`` ("swarm": a free
    robot is held whenever its leaving would open a loop of the whole swarm, as above;
    "map": only when the map would also keep it at the close, :func:`~coordinator.mapping.retract.map_needs`:
    held robots the close thinned at once had stalled the run, cycle after cycle),
    ``squeeze`` (0; 1: when Λ runs out with 𝒦 left, the frontier's knots are thinned and
    their robots go on as Λ, :meth:`_squeeze`), ``gap_first`` (0 = off; N: frontier robots
    at most N layout links apart whose path through the map is over ``gap_ratio``, 4,
    times longer go first, :meth:`_gap_ends`). Figures of the last three in docs/mapping-rounds.md.
    """

    def __init__(self, config: Mapping[str, Any], robot_ids: list[int], rng: np.random.Generator) -> None:
        super().__init__(config, robot_ids, rng)
        m = dict(config.get("mission", {}) or {})
        self.gamma = float(m.get("gamma", GAMMA))
        self.back_margin = float(m.get("back_margin", 0.3))
        self.min_refs = int(m.get("min_refs", 2))
        self.order = _one_of(m, "order", ("farthest", "nearest"))
        self.tip_rule = _one_of(m, "tips", ("all", "corners"))
        self.final_tip_rule = _one_of(m, "final_tips", ("corners", "all"))
        self.stitch_rule = _one_of(m, "stitch", ("tree", "minimal", "frontier"))
        self.max_failures = int(m.get("max_failures", 3))
        self.blocked_fails = bool(m.get("blocked_fails", 1))
        self.forget_marks = bool(m.get("forget_marks", 0))
        self.parallel = max(1, int(m.get("trips", 1)))
        self.trip_gap = int(m.get("trip_gap", 2))
        self.seed_wave = bool(m.get("seed_wave", 0))
        self.target_tries = int(m.get("target_tries", 0))
        self.crowd = int(m.get("crowd", 0))
        self.yield_free = bool(m.get("yield_free", 0))
        self.branch_first = int(m.get("branch_first", 0))
        self.branch_ends: set[int] = set()  # robots of 𝒦^i on or next to the map (branch_first)
        self.frontier_start: set[int] = set()  # 𝒦^i as the cycle began
        self.yielding: set[int] = set()  # free robots told to give way
        self.target_fail: Counter[int] = Counter()  # frontier robot -> failed trips toward it, this cycle
        self.wave_prev: dict[int, tuple[float, int]] = {}  # 𝒦's (g, label) at the last close
        self.phase_timeout = int(m.get("phase_timeout", 3000))  # trips are longer than pushes
        self.close_test_dist = float(m.get("close_test_dist", 0.5))
        self.close_tested: set[tuple[int, int, int]] = set()  # sides whose test is over
        self.close_tried: dict[tuple[int, int, int], set[int]] = {}  # side -> robots that drove it
        self.close_testing: list[tuple[int, HalfEdge]] = []
        self.close_home: dict[int, dict[int, float]] = {}
        self.close_testing_last: list[tuple[int, HalfEdge]] = []
        self.home_tol = float(m.get("home_tol", 0.1))
        self.retract = bool(m.get("retract", 1))
        self.free_loops = bool(m.get("free_loops", 1))
        self.keep_loops = bool(m.get("keep_loops", 1))
        self.rehold = bool(m.get("rehold", 1))
        self.held: set[int] = set()  # free robots held for a loop, still on the map
        self.unholdable: set[int] = set()  # held, then dropped by the map's clean-up
        self.hold_points = int(m.get("hold_points", 2))
        self.map_loops = bool(m.get("map_loops", 0))
        self.weakest_link = bool(m.get("weakest_link", 0))
        self.hold_loop = bool(m.get("hold_loop", 0))
        self._held: tuple | None = None
        self.touch_depth = float(m.get("touch_depth", 0.25))
        self.fragile = float(m.get("fragile", 0.9))
        self.fragile_top = int(m.get("fragile_top", 0))
        self.fragile_near = bool(m.get("fragile_near", 1))
        self.repair_links = bool(m.get("repair_links", 0))
        self.repair_tries = int(m.get("repair_tries", 2))
        self.nudge_max = float(m.get("nudge_max", 0.08))
        self.last_resort = bool(m.get("last_resort", 0))
        self.last_resorts = 0
        self.final_pockets = int(m.get("final_pockets", 0))
        self.hold_rule = _one_of(m, "hold_rule", ("swarm", "map"))
        self.squeeze = bool(m.get("squeeze", 0))
        self.gap_first = float(m.get("gap_first", 0.0))
        self.gap_ratio = float(m.get("gap_ratio", 4.0))
        self.gap_trips = 0
        self.squeezed = 0
        self.unheld = 0
        self.link_homes: dict[int, dict[int, float]] = {}
        self.repair_count: dict[tuple[int, ...], int] = {}
        self.repairs = 0
        self.thin_cycles = bool(m.get("thin_cycles", 1))
        self.prune = bool(m.get("prune", 1))
        self.clean_cycles = bool(m.get("clean_cycles", 1))
        self.void = float(m.get("void", 0.0))
        self.covered_points = bool(m.get("covered_points", 0))
        self.trim_frontier = bool(m.get("trim_frontier", 1))
        self.history_every = max(1, int(m.get("history_every", 5)))
        self.merge_rule = bool(m.get("merge_rule", 0))
        self.pocket_links = int(m.get("pocket_links", 0))
        self.loop_evidence = _one_of(m, "loop_evidence", ("layout", "history", "both"))
        self.final_evidence = _one_of(m, "final_evidence", ("same", "layout", "history", "both"))
        self.final_cut = bool(m.get("final_cut", 0))
        self.axis_shift = int(m.get("axis_shift", 0))
        self.axis_tol = float(m.get("axis_tol", 0.8))
        self.axis_thin = float(m.get("axis_thin", self.axis_tol))
        self.axis_slide = int(m.get("axis_slide", 0))
        self.slide_tol = float(m.get("slide_tol", 0.5))
        self.slide_step = float(m.get("slide_step", 0.25))
        self.axis_walls = float(m.get("axis_walls", 0.0))
        self.axis_cut = int(m.get("axis_cut", 0))
        self.axis_slid: Counter[int] = Counter()  # robot -> slides so far
        self.axis_sliding: set[int] = set()  # robots that slid since the last plan
        self.axis_slide_refs: dict[int, tuple[int, ...]] = {}  # their map neighbours as they went
        self.axis_slides = 0
        self.axis_good_links: set[frozenset[int]] | None = None  # the map's links when its β was last right
        self.axis_unslid = 0  # slides taken back (a map link lost)
        self.tightening = False
        self.axis_tried: set[tuple[tuple[int, int, int], int, int]] = set()  # (side, places of its ends)
        self.axis_pending: set[int] = set()
        self.axis_last: tuple[int, ...] = ()  # the side of the last trip of the axis phase
        self.axis_served: Counter[tuple[int, int]] = Counter()  # (far robot, its place) -> trips
        self.axis_passes = 0  # passes over the sides after the first
        self.axis_pass_start = 0  # robots placed when the pass began
        self.axis_beta: tuple[int, int] | None = None  # the map's β0, β1 as the phase began
        self.axis_beta_now: tuple[int, int] | None = None
        self.axis_trips = 0
        self.axis_placed = 0
        self._axis_key: tuple[int, int] | None = None
        self._axis_cache: Any = None
        self._floor_key: tuple[int, int] | None = None
        self._floor_cache: Any = None
        self.place: dict[int, int] = {}  # robot -> number of its current place (motion tasks so far)
        self.places = PlacementHistory()
        self.map_drops: Counter[str] = Counter({"thinned": 0, "free_loops": 0, "dead_ends": 0})
        self._evidence_key: tuple[int, int] | None = None
        self._layout_key: tuple[int, int] | None = None
        self._layout_cache: tuple[Any, dict] | None = None
        self._triangle_cache: np.ndarray | None = None
        self._triangle_places: list[tuple] = []
        self.covered_back = bool(m.get("covered_back", 0))
        self.covered_since = _one_of(m, "covered_since", ("any", "earlier"))
        self.places_at_start: set | None = None  # history places as the cycle began (covered_since)
        self._evidence_cache: tuple[dict, Any, list[int]] | None = None
        self.g_all: dict[int, float] = {}
        self.tips: set[int] = set()
        self.corner_tips: set[int] = set()  # GVG robots on 𝒪 at or next to a concave corner
        self.stage = 1
        self.stage_set: set[int] | None = None  # None: the first cycle uses every robot
        self.old_frontier_edges: set[frozenset[int]] = set()
        self.back_sides: set[tuple[int, int, int]] = set()
        self.back_arcs: dict[int, tuple[float, float]] = {}
        self.apgvg_prev: frozenset[int] = frozenset()
        self.kept: dict[int, tuple[int, str]] = {}  # robot -> (cycle, role)
        self.free: set[int] = set()
        self.failures: Counter[int] = Counter()
        self.deployments = 0
        self.follows = 0
        self.history: list[dict[str, Any]] = []
        self.trips: list[dict[str, Any]] = []  # the trips under way (coordinator.mapping.trips)
        self.trip_batches: Counter[int] = Counter()
        self.final = False
        self.last_edges: list[list[int]] = []

    # ------------------------------------------------------------------ complexes
    def _complex(self, bearings: Mapping[int, Mapping[int, float]]) -> tuple[Any, dict[int, set[int]]]:
        if self.stage_set is None:
            return super()._complex(bearings)
        saved = self.deployed
        self.deployed = saved & self.stage_set
        try:
            return super()._complex(bearings)
        finally:
            self.deployed = saved

    def _whole(self, bearings: Mapping[int, Mapping[int, float]]) -> tuple[Any, dict[int, set[int]]]:
        return CoverageMission._complex(self, bearings)

    def _open_sides(self, fence: Fence, bearings: Mapping[int, Mapping[int, float]]) -> list[HalfEdge]:
        """Frontier sides of the stage that do not face the region behind 𝒦^i."""
        out = []
        for h in fence.frontier_sides():
            d = h.deployment
            if h.key in self.back_sides or d.theta_i_new is None or d.theta_j_new is None:
                continue
            back = False
            for v in (h.i, h.j):
                arc = self.back_arcs.get(v)
                if arc is not None:
                    w, tv, _ = oriented(h, v)
                    if in_arc(bearings[v][w] + tv, arc, self.back_margin):
                        back = True
            if not back:
                out.append(h)
        return self._drop_covered_before(out)

    def _drop_covered_before(self, sides: list[HalfEdge]) -> list[HalfEdge]:
        """The sides whose new triangle (with Algorithm 4's apex) does not lie in floor the
        swarm covered in an earlier cycle (:meth:`_covered_before`, in the placement
        history's layout).

        The back arcs of 𝒦^i catch only the sides of 𝒦^i's own robots. A robot placed
        beside 𝒦^i has sides that face the floor the free robots left, and the next robots
        went there (open-rect seed 1: cycle 2 put a chain of robots back into the middle of
        the room, and the frontier of cycle 3 stood there). Not in the dissertation, whose
        G^i has no memory; the layout uses bearings only.
        """
        if not self.covered_back or self.stage_set is None or not self.free_loops or not sides:
            return sides
        _, xy = self._layout()
        probes: dict[tuple[int, int, int], tuple[float, float]] = {}
        for h in sides:
            v = h.i
            w, tv, tw = oriented(h, v)
            pv, pw = xy.get((v, self.place.get(v, 0))), xy.get((w, self.place.get(w, 0)))
            if pv is None or pw is None:
                continue
            try:
                dx, dy = apex_offset(math.atan2(pw[1] - pv[1], pw[0] - pv[0]), math.dist(pv, pw), tv, tw)
            except ValueError:
                continue
            apex = (pv[0] + dx, pv[1] + dy)
            # the new triangle's centre: the apex itself is often where a robot stood, a
            # corner of the old triangles rather than inside one
            probes[h.key] = ((pv[0] + pw[0] + apex[0]) / 3, (pv[1] + pw[1] + apex[1]) / 3)
        among = self.places_at_start if self.covered_since == "earlier" else None
        behind = self._covered_before(probes, among)
        if behind:
            logger.debug("cycle %d: %d frontier sides face floor covered before: %s", self.stage, len(behind), sorted(behind))
        return [h for h in sides if h.key not in behind]

    # ------------------------------------------------------------------ planning
    def _plan(self, tick: int, out: MissionOutput) -> None:
        if self.final:
            self.done = True
            self._goto_phase("final")
            return
        if self.tightening:
            self._plan_tighten(tick, out)
            return
        if self.stage == 1:
            super()._plan(tick, out)
            if self.phase == "done":  # nothing left to push with, or nothing left to cover
                self.done = False
                bearings = self._bearings()
                assert self.fence is not None
                self._test_or_close(tick, out, self._open_sides(self.fence, bearings), bearings)
            return
        bearings = self._bearings()
        R, adj = self._complex(bearings)
        fence = fence_subcomplex(adj, bearings, self.touch, beta=self.beta, marked=self.marks,
                                 touch_rule=self.touch_rule)
        self.fence = fence
        sides = self._open_sides(fence, bearings)
        self._publish_complex(out, R, fence, sides)
        usable = {r for r in self.free if r in self.deployed and self.failures[r] < self.max_failures}
        if not sides or not usable:
            self._test_or_close(tick, out, sides, bearings)
            return
        _, whole = self._whole(bearings)
        targets = all_targets = self._live_targets({v for h in sides for v in (h.i, h.j)})
        if not targets:
            logger.info("cycle %d: every frontier robot left was given up as a trip target: closing", self.stage)
            self._test_or_close(tick, out, sides, bearings)
            return
        gap: set[int] = set()
        if self.gap_first:
            gap = self._gap_ends(whole, targets)
            if gap:
                targets = gap
                self.gap_trips += 1
        if self.branch_first and not gap:
            near = self._near_branches(whole, targets)
            if near:
                targets = all_targets = near
        held_again: list[int] = []  # held in this pass after the map's clean-up dropped them
        swarm = self._graph(whole) if self.hold_rule == "map" else None  # whole is fixed in this pass
        while True:
            path = self._farthest_path(whole, usable, targets, fence.obstacle_edges)
            if path is None:
                break
            if self.order == "nearest" and self._would_split(path[0], self._graph(whole)):
                usable.discard(path[0])  # robots hang on it: it goes after them
                continue
            if (not self.rehold and path[0] in self.unholdable) or self._may_leave(path[0], whole):
                break
            if swarm is not None and not map_needs(swarm, self._map_robots(), path[0]):
                # the close would take it off the map again (dead end or Fig 4.6): holding
                # it keeps nothing and only keeps it from the frontier
                self.unheld += 1
                logger.info("cycle %d: free robot %d holds a loop of the swarm the map does not need: it goes",
                            self.stage, path[0])
                break
            # the swarm closed a loop through this free robot since Λ was computed
            # (mapping-quick seed 3: the only loop round the obstacle left with a trip)
            t = path[0]
            if self.last_resort and t in self.unholdable:
                held_again.append(t)
            logger.info("cycle %d: free robot %d holds a loop of the swarm: kept", self.stage, t)
            loop = ((self._held_loop() & self.free) - {t}) if self.hold_loop else set()
            if loop:
                logger.info("cycle %d: and the loop's other free robots with it: %s", self.stage, sorted(loop))
            self._stop_yield(out, {t} | loop)
            for r in {t} | loop:
                self.kept[r] = (self.stage, "link")
                self.free.discard(r)
                usable.discard(r)
                self.held.add(r)
        if path is None and held_again:
            path = self._last_resort(held_again, whole, targets, fence.obstacle_edges)
        if path is None:
            logger.info("no free robot can reach the frontier: closing cycle %d", self.stage)
            self._close(tick, out)
            return
        paths = [path]
        if self.parallel > 1:
            # the gap's ends go first; the trips beside it may go to any frontier robot
            paths = self._more_trips(whole, usable, all_targets, fence.obstacle_edges, path)
        self._start_trips(tick, out, paths, sides, bearings, adj)

    def _let_yield(self, out: MissionOutput, robots: set[int]) -> None:
        """Free robots wait with a ``hold`` that gives way to a touch (``yield_free``).

        Braked robots at rest (``rest_mass``) do not give way, so a free robot wedged
        among them cannot leave, and a robot on a trip through them is stopped (mapping-
        office seed 1: some 20 free robots in a pile at the end of a block after the first
        cycle, each seeing ~20 others; every trip along the block's face through it, and
        every trip of a robot in it, ended stuck there). Map robots keep their plain
        ``hold``: they are the map.
        """
        for r in sorted(robots):
            out.tasks.append(self._task(r, "hold", **{"yield": 1.0}))
            self.yielding.add(r)

    def _stop_yield(self, out: MissionOutput, robots: set[int]) -> None:
        """A plain ``hold`` for the robots of ``robots`` that were giving way (they are on
        the map now)."""
        for r in sorted(robots & self.yielding):
            out.tasks.append(self._task(r, "hold"))
        self.yielding -= robots

    @staticmethod
    def _branch_ends(frontier: set[int], on_map: set[int], adj: Mapping[int, set[int]]) -> set[int]:
        """The robots of 𝒦^{i+1} on the map or next to a map robot: where its branches
        reach the frontier (``branch_first``).

        >>> sorted(MappingMission._branch_ends({0, 1, 2, 3}, {2, 9}, {0: {1, 9}, 1: {0}, 3: {1}}))
        [0, 2]
        """
        return {r for r in frontier if r in on_map or any(u in on_map for u in adj.get(r, ()))}

    def _near_branches(self, whole: Mapping[int, set[int]], targets: set[int]) -> set[int]:
        """The frontier robots of ``targets`` at most ``branch_first`` links from where the
        map's branches meet 𝒦^i, or from a robot placed in this cycle (``branch_first``).

        Trips otherwise go to the frontier robot nearest the farthest free robot, so a later
        cycle spreads its few robots in a band one row deep along the whole of 𝒦^i
        (mapping-simple seed 1, cycles 4-9): in a band every robot is next to a wall or to
        𝒦^i, the band's GVG is no GVG, and the map there is made of the bands' stitches and
        frontiers, on the line where the frontier happened to run. Grown from the branch
        ends, a cycle's robots go on where the map goes on. Measured on mapping-simple seed
        1 with h = 2: no better (β1 = 2, 28 robots beyond r_v against 25; by cycle 4 too few
        robots are free to grow anything), so it is off by default.
        """
        anchors = self.branch_ends | ((self.stage_set or set()) - self.frontier_start)
        graph = self._graph(whole)
        sources = [a for a in anchors if a in graph]
        if not sources:
            return set()
        near = nx.multi_source_dijkstra_path_length(graph, sources, cutoff=self.branch_first)
        return {v for v in targets if v in near}

    def _live_targets(self, targets: set[int]) -> set[int]:
        """The frontier robots toward which fewer than ``target_tries`` trips of this cycle
        failed (all of them with ``target_tries`` 0).

        A trip that fails toward one frontier robot usually fails again: the farthest free
        robot's nearest frontier robot stays the same, and the chain to it is blocked or
        broken (mapping-office seed 1, cycle 2: every trip toward two of the 19 frontier
        robots ran into the follow timeout of 240 s, which held up the trips beside them).
        """
        if not self.target_tries:
            return targets
        return {v for v in targets if self.target_fail[v] < self.target_tries}

    def _last_resort(self, held_again: list[int], whole: Mapping[int, set[int]], targets: set[int],
                     obstacle_edges: set[frozenset[int]]) -> list[int] | None:
        """Every free robot that could go is held for a loop, and the first ones were held
        before and dropped by the map's clean-up (``last_resort``): they go back to Λ and
        the farthest of them makes the trip anyway.

        Without it the hold and the clean-up undo each other cycle after cycle and the run
        stops with floor unmapped (mapping-simple seed 1: the same ten robots held and
        thinned in cycles 6-10, and no robot placed in the bottom right of the room).
        """
        for r in held_again:
            self.kept.pop(r, None)
            self.held.discard(r)
            self.free.add(r)
        path = self._farthest_path(whole, {held_again[0]}, targets, obstacle_edges)
        if path is not None:
            self.last_resorts += 1
            logger.info("cycle %d: every free robot holds a loop; robot %d, dropped from the map before, goes anyway",
                        self.stage, held_again[0])
        return path

    def _gap_ends(self, whole: Mapping[int, set[int]], targets: set[int]) -> set[int]:
        """Frontier robots facing another part of the frontier across a gap (``gap_first``).

        Two frontier robots at most ``gap_first`` links apart in the layout of the placement
        history (:func:`~coordinator.mapping.free_loops.embed_places`, links about 1 long)
        whose path through the map (kept robots and the stage's) is more than ``gap_ratio``
        times longer are two fronts that will meet there and close a loop; their sides go
        first. mapping-simple seeds 1, 2, 5 with ``hold_rule`` "map": the fronts came round
        both sides of the bottom obstacle and the robots ran out 3.4-3.8 m short, after
        filling the room's corners, where a missing branch costs no loop.
        """
        if not self.free_loops:
            return set()
        _, xy = self._layout()
        pos = {r: xy[(r, self.place.get(r, 0))] for r in targets if (r, self.place.get(r, 0)) in xy}
        graph = self._graph(whole).subgraph(self._map_robots())
        out: set[int] = set()
        ids = sorted(r for r in pos if r in graph)
        for i, r in enumerate(ids):
            hops = nx.single_source_shortest_path_length(graph, r)
            for q in ids[i + 1:]:
                d = math.dist(pos[r], pos[q])
                if d <= self.gap_first and hops.get(q, math.inf) > self.gap_ratio * max(d, 1.0):
                    out |= {r, q}
        return out

    def _squeeze(self, whole: Mapping[int, set[int]]) -> None:
        """Λ ran out with 𝒦 left (``squeeze``): the Fig 4.6 thinning of the final map, run
        on the map and the new frontier with only the branch tips protected, frees the
        robots of the frontier's knots; they become Λ and the cycles go on.

        A frontier robot with a single map neighbour is a leaf, which the thinning never
        takes (a growing end stays). mapping-simple seed 1 with ``hold_rule`` "map": the
        whole room was mapped but for a 3.5 m gap under the bottom obstacle, with 22 of the
        87 kept robots on the frontier, knots of them in two corners, and no free robot.
        """
        assert self.stage_set is not None
        members = set(self.kept) | self.stage_set
        dropped = members - thin_map(self._graph(whole), members, self.g_all, self.tips)
        if not dropped:
            return
        logger.info("cycle %d: no free robot left: %d robots of the frontier's knots freed: %s",
                    self.stage - 1, len(dropped), sorted(dropped))
        self.stage_set -= dropped
        self.old_frontier_edges = {e for e in self.old_frontier_edges if not set(e) & dropped}
        self._drop_from_map(dropped & set(self.kept), "map thinned to free robots", "squeezed")
        self.free |= {r for r in dropped if self.failures[r] < self.max_failures}
        self.squeezed += len(dropped)

    def _final_free_loops(self, whole: Mapping[int, set[int]]) -> None:
        """The finished map's loops round free floor go; with ``final_pockets`` the covered
        floor's pockets are filled up to that many links for this last clean-up only.

        During the cycles the pockets decide which loops of the swarm hold free robots, and
        a larger bound there changed every trajectory of mapping-simple; at the end only the
        map's own loops are judged (seed 3 with ``last_resort``: a ring of five links round
        floor was the one loop too many). Keep it below the smallest obstacle's perimeter
        over r_v, like ``pocket_links``.
        """
        if self.final_pockets:
            self.pocket_links, self._floor_key = self.final_pockets, None
        evidence = "" if self.final_evidence == "same" else self.final_evidence
        self._open_free_loops(whole, keep=self._final_keep() if self.final_cut else None, evidence=evidence)

    def _final_keep(self) -> set[int]:
        """The map robots the final prune never takes as dead-end tips (``final_tips``;
        with ``trim_frontier`` off the last frontier too)."""
        keep = set(self.corner_tips) if self.final_tip_rule == "corners" else set(self.tips)
        if not self.trim_frontier:  # 𝒦 stays whole
            keep |= {r for r, (_, role) in self.kept.items() if role == "frontier"}
        return keep

    def _farthest_path(self, whole: Mapping[int, set[int]], usable: set[int], targets: set[int],
                       obstacle_edges: set[frozenset[int]]) -> list[int] | None:
        """Path (Dijkstra, cost w_O on 𝒪) from the free robot *farthest* from the frontier.

        Free robots leave one at a time, and a free robot may be linked to the rest of the
        swarm only through other free robots nearer the frontier: taking the farthest first
        keeps every remaining free robot linked, so it can still follow a chain of robots.

        With ``crowd`` = D > 0 a link costs (p(a) + p(b)) / 2 more, p(r) = max(0, n(r) − D) / D
        for a robot that sees n(r) others: the chain goes round a pile instead of through it.
        mapping-office seed 1 left some 20 robots in a pile at the end of a block after its
        first cycle (each seeing ~20 others, the median robot 6); trips along the chain of
        the block's face through it ended wedged in it, and each failed trip left its robot
        there too.
        """
        pen = {a: max(0.0, (len(nb) - self.crowd) / self.crowd) for a, nb in whole.items()} if self.crowd > 0 else {}
        graph = nx.Graph()
        for a, nb in whole.items():
            for b in nb:
                base = self.w_o if frozenset((a, b)) in obstacle_edges else 1.0
                graph.add_edge(a, b, weight=base + 0.5 * (pen.get(a, 0.0) + pen.get(b, 0.0)))
        sources = [t for t in targets if t in graph]
        if not sources:
            return None
        dist, paths = nx.multi_source_dijkstra(graph, sources)
        reach = [r for r in usable if r in dist]
        if not reach:
            return None
        if self.order == "nearest":
            start = min(reach, key=lambda r: (dist[r], r))
        else:
            start = max(reach, key=lambda r: (dist[r], -r))
        return list(reversed(paths[start]))

    def _phase_final(self, tick: int, out: MissionOutput) -> None:
        self.done = True

    # ------------------------------------------------------------------ cycles
    def _test_or_close(self, tick: int, out: MissionOutput, sides: list[HalfEdge],
                       bearings: Mapping[int, Mapping[int, float]]) -> None:
        """Before a cycle closes, test-drive (§3.3.1 case iv) its untested frontier sides.

        With the robots used up, many sides along walls are still frontier only because no
        robot touched the wall; they would be kept as 𝒦 and the wall would be no source of
        the wavefront. A side found blocked goes to 𝒪.
        """
        movers: dict[int, HalfEdge] = {}
        for h in sides:
            if h.key in self.close_tested:
                continue
            # one robot per side; no two neighbours in one round, and each mover keeps two
            # standing neighbours to home back on (one bearing does not fix a place: a robot
            # of mapping-quick seed 4 came back 0.5 m off and the map fell apart)
            tried = self.close_tried.get(h.key, set())
            for v in (h.i, h.j):
                nbrs = set(bearings.get(v, {}))
                if (v not in tried and v in self.deployed and v not in movers and not nbrs & set(movers)
                        and len(nbrs - set(movers)) >= 2):
                    movers[v] = h
                    break
        if not self.close_test_dist or not movers:
            # a side blocked from one end whose other end found no round to drive in
            self.marks |= {k for k in self.close_tried if k not in self.close_tested}
            self._close(tick, out)
            return
        self.close_testing = []
        # where each mover stood before its first test of the cycle, as the bearings of the
        # robots that stay (for homing back; later rounds start from a possibly drifted spot)
        for v in movers:
            if v not in self.close_home:
                self.close_home[v] = {n: b for n, b in bearings[v].items() if n not in movers}
        for v, h in sorted(movers.items()):
            w, tv, _ = oriented(h, v)
            direction = math.remainder(bearings[v][w] + tv, 2 * math.pi)
            out.tasks.append(self._task(v, "openloop", dir=direction, dist=self.close_test_dist, test=1.0, speed=0.15))
            self.close_tried.setdefault(h.key, set()).add(v)
            self.close_testing.append((v, h))
        self._goto_phase("closetesting")

    def _phase_closetesting(self, tick: int, out: MissionOutput) -> None:
        if self._busy():
            return
        for v, h in self.close_testing:
            o = self.obs.get(v)
            if o is None or o.info.get("blocked", 0.0) <= 0.0:
                self.close_tested.add(h.key)  # open: stays frontier
                continue
            # Blocked. A robot next to an obstacle corner bumps the corner while the side
            # it shares with its partner faces open floor (mapping-loop seed 1: the side
            # below the unexplored left of the obstacle went to 𝒪, the loop never closed),
            # so the side goes to 𝒪 only when its other end is blocked too, or cannot drive.
            other = h.j if v == h.i else h.i
            if other in self.close_tried.get(h.key, set()) or other not in self.deployed:
                self.marks.add(h.key)
                self.close_tested.add(h.key)
        self.close_testing_last, self.close_testing = self.close_testing, []
        # The drive back is by odometry, which slides and bumps make inexact: a frontier
        # robot holds links of the map near r_v, so it homes back onto its old bearings.
        homing = False
        moved = {v for v, _ in self.close_testing_last}
        for v, home in sorted(self.close_home.items()):
            o = self.obs.get(v)
            if v not in moved or o is None or v not in self.deployed or len(home) < 2:
                continue
            now = dict(o.neighbours)
            err = [math.remainder(now[n] - b, 2 * math.pi) ** 2 if n in now else math.inf for n, b in home.items()]
            if math.sqrt(sum(err) / len(err)) > self.home_tol:
                out.tasks.append(self._task(v, "goto", waypoints=(tuple(sorted(home.items())),)))
                homing = True
        self._goto_phase("closehoming" if homing else "settle")

    def _phase_closehoming(self, tick: int, out: MissionOutput) -> None:
        if not self._busy():
            self._goto_phase("settle")

    def _close(self, tick: int, out: MissionOutput) -> None:
        """End of APGVGCC^{stage}: Algorithm 6, lines 3–6."""
        bearings = self._bearings()
        R, adj = self._complex(bearings)
        fence = fence_subcomplex(adj, bearings, self.touch, beta=self.beta, marked=self.marks,
                                 touch_rule=self.touch_rule)
        sides = [h.key for h in self._open_sides(fence, bearings)]
        _, whole = self._whole(bearings)
        res = close_stage(adj, R.triangles(), bearings, fence.obstacle_edges, sides,
                          self.old_frontier_edges, set(self.kept) | set(self.apgvg_prev), self.touch,
                          self.n_touch, self.gamma, context_adj=whole, minimal_stitch=self.stitch_rule == "minimal",
                          stitch_to_frontier=self.stitch_rule == "frontier",
                          seeds=self.wave_prev if self.seed_wave else None)
        if self.seed_wave:
            wave = res.gvg.wavefront
            self.wave_prev = {r: (wave.g[r], wave.label[r]) for r in res.frontier if r in wave.g}
        cycle = self.stage
        for r in res.gvg.vertices:
            self.kept.setdefault(r, (cycle, "gvg"))
        for r in res.links:
            self.kept.setdefault(r, (cycle, "link"))
        for r in res.stitch:
            self.kept.setdefault(r, (cycle - 1, "stitch"))
        for r in res.free:
            self.kept.pop(r, None)
        joins = self._join_map(whole, set(res.frontier), res.gvg.wavefront.g)
        for r in joins:
            self.kept.setdefault(r, (cycle, "link"))
        self.g_all.update({r: float(x) for r, x in res.gvg.wavefront.g.items()})
        self.tips |= self._tips(res.gvg, adj, self.tip_rule)
        self.corner_tips |= self._tips(res.gvg, adj, "corners")
        leftover = {r for r in self.free if r not in adj}
        free = (set(res.free) | leftover) - joins
        if self.retract:
            free, needed = release_free(self._graph(whole), set(self.kept) | set(res.frontier), free, self.g_all)
            if needed:
                logger.info("cycle %d: %d free robots kept to keep the map's topology: %s", cycle, len(needed), sorted(needed))
            for r in needed:
                self.kept[r] = (cycle, "link")
        if self.retract and self.thin_cycles:
            # Fig 4.6 on the map so far at every cycle, not only at the end: the bands the
            # stitches and links leave would otherwise hold robots the next cycles need
            frontier = set(res.frontier)
            thin = thin_map(self._graph(whole), set(self.kept) | frontier, self.g_all, self.tips | frontier)
            dropped = set(self.kept) - thin
            self._drop_from_map(dropped, f"cycle {cycle}: map thinned", "thinned")
            free |= dropped
        if self.clean_cycles:
            # the final clean-up at every cycle, 𝒦^{i+1} held: the robots on loops round free
            # floor and on dead ends are what the later cycles run short of (mapping-simple)
            before = set(self.kept)
            if self.free_loops:
                self._open_free_loops(whole, set(res.frontier))
            if self.prune:
                self._prune_dead_ends(whole, set(res.frontier))
            free |= before - set(self.kept)
        self.free = {r for r in free if self.failures[r] < self.max_failures}
        if self.yield_free:
            self._let_yield(out, self.free - self.yielding)
        placed = self.deployments + (self.cycles if cycle == 1 else 0) - sum(h["placed"] for h in self.history)
        stage_count = len(adj) if self.stage_set is not None else len(self.deployed)
        self.history.append({
            "cycle": cycle, "robots": stage_count, "apgvg": len(res.gvg.vertices),
            "corners": len(res.gvg.corners), "segments": len(res.gvg.segments),
            "frontier": len(res.frontier), "stitch": len(res.stitch), "free": len(res.free),
            "placed": placed,
        })
        if cycle == 1:
            self.deployments += self.cycles
        logger.info("APGVGCC %d closed: %s", cycle, self.history[-1])
        self.stage += 1
        self.stage_set = set(res.frontier)
        self.frontier_start = set(res.frontier)
        self.places_at_start = self.places.places()
        self.branch_ends = self._branch_ends(set(res.frontier), set(self.kept), adj)  # after the clean-up
        self._stop_yield(out, set(self.kept) | self.stage_set)
        self.old_frontier_edges = set(res.frontier_edges)
        self.back_sides = set(res.back_sides)
        self.back_arcs = dict(res.back_arcs)
        self.apgvg_prev = res.gvg.vertices
        self.close_home = {}
        self.target_fail.clear()
        self.redundant = set()
        if self.squeeze and self.retract and res.frontier and not self.free and placed:
            self._squeeze(whole)
        # a cycle that placed nothing ends the run, unless robots it held were dropped by
        # this close: under ``last_resort`` they go in the next cycle (once: two idle
        # cycles in a row end it)
        idle_before = len(self.history) > 1 and self.history[-2]["placed"] == 0
        retry = (self.last_resort and placed == 0 and not idle_before
                 and bool(self.free & self.unholdable & self.deployed))
        if finished(self.stage_set, self.free) or (placed == 0 and not retry):
            for r in self.stage_set:
                self.kept.setdefault(r, (cycle, "frontier"))
            if self.retract:
                thin = thin_map(self._graph(whole), set(self.kept), self.g_all, self.tips)
                self._drop_from_map(set(self.kept) - thin, "final map thinned", "thinned")
            if self.free_loops:
                self._final_free_loops(whole)
            if self.prune:
                self._final_prune(whole, set(res.frontier))
            if not self._start_tighten():
                self.final = True
                self.done = True
                self._goto_phase("final")
        else:
            self._goto_phase("settle")
        self.last_edges = sorted(sorted((a, b)) for a in whole for b in whole[a] if a < b)
        out.publish["apgvg"] = self._apgvg_blob()

    def _final_prune(self, whole: Mapping[int, set[int]], frontier: set[int]) -> None:
        """The last dead-end prune, when mapping has stopped (``trim_frontier``, ``final_tips``)."""
        if self.final_tip_rule == "corners":
            # every chain that hangs off the map goes unless it ends at a concave corner,
            # where the true GVG meets the walls. A branch to anywhere else ran into a wall
            # at a gap between two segments of 𝒪 (or is a 𝒦, join or stitch chain that
            # joins nothing): off the medial axis. Removing a robot with one map neighbour
            # is a collapse, so β0 and β1 stay; the run up to here is that of "all". The
            # Fig 4.6 thinning goes first with only the corner tips protected: a knot of
            # wall robots at a spur's end is no dead end until it is thinned.
            keep = self._final_keep()
            if self.retract:
                thin = thin_map(self._graph(whole), set(self.kept), self.g_all, keep)
                self._drop_from_map(set(self.kept) - thin, "final map thinned to the corners", "thinned")
            self._prune_dead_ends(whole, set(), keep, tips=False)
        elif self.trim_frontier:
            # the last frontier is no growing end any more, so chains of 𝒦 robots that
            # hang off the map go (GVG branches stay)
            self._prune_dead_ends(whole, set(), {r for r, (_, role) in self.kept.items() if role != "frontier"})
        else:
            self._prune_dead_ends(whole, frontier)

    @staticmethod
    def _tips(gvg: Any, adj: Mapping[int, set[int]], rule: str) -> set[int]:
        """GVG robots on 𝒪 (g = 0) that end a branch of the map.

        ``tips = "corners"``: only those at or next to a concave corner of §4.2.1, where a
        branch of the true GVG meets the walls. Elsewhere two segments of 𝒪 meet at a
        gap in the obstacle subcomplex (a stretch of wall no robot touched), and the branch
        to that spot runs into the wall, off the medial axis. ``"all"``: every one.
        """
        on_wall = {r for r in gvg.vertices if gvg.wavefront.g.get(r) == 0.0}
        if rule == "all":
            return on_wall
        corners = set(gvg.corners)
        return {r for r in on_wall if r in corners or corners & set(adj.get(r, ()))}

    @staticmethod
    def _graph(whole: Mapping[int, set[int]]) -> Any:
        graph = nx.Graph()
        graph.add_nodes_from(whole)
        graph.add_edges_from((a, b) for a, nb in whole.items() for b in nb if b in whole)
        return graph

    def _join_map(self, whole: Mapping[int, set[int]], frontier: set[int], g: Mapping[int, float]) -> set[int]:
        """Robots that must stay so that the map (kept robots and 𝒦) is one piece.

        ``close_stage`` joins the pieces inside the stage's complex only. A stage's robots
        are placed next to 𝒦^i, and the trailing ends of 𝒦^i are freed, so the old map and
        the new stage can be linked only through robots about to be freed (and a free
        robot that leaves takes the link with it: the map falls apart and Algorithm 6
        continues on one piece). Here the pieces of kept ∪ 𝒦^{i+1} are joined in the
        1-skeleton of the whole swarm by :func:`~coordinator.mapping.stage.connect`, so
        Λ^{i+1} holds only robots whose leaving cannot disconnect the map.
        """
        graph = self._graph(whole)
        persistent = {r for r in set(self.kept) | frontier if r in graph}
        added = connect(persistent, graph, g) - persistent
        if added:
            logger.info("cycle %d: %d robots kept to join the map: %s", self.stage, len(added), sorted(added))
        return added

    def _apgvg_blob(self) -> dict[str, Any]:
        g = apgvg_graph(self.kept, self.last_edges, stage={r: c for r, (c, _) in self.kept.items()},
                        role={r: role for r, (_, role) in self.kept.items()})
        data = to_json(g)
        data["cycles"] = self.stage - 1
        data["final"] = self.final
        return data

    def _publish_complex(self, out: MissionOutput, R: Any, fence: Fence, sides: list[HalfEdge]) -> None:
        out.publish["complex"] = {
            "cycle": self.stage,
            "vertices": sorted(int(v) for v in R.vertices()),
            "edges": sorted(sorted(e) for e in R.edges()),
            "frontier": sorted({tuple(sorted(h.edge)) for h in sides}),
            "obstacle": sorted(sorted(e) for e in fence.obstacle_edges),
            "kept": sorted(self.kept),
        }

    def summary(self) -> dict[str, Any]:
        base = super().summary()
        base.update({
            "robots_used": len(self.deployed | self.failed),
            "apgvg_cycles": self.stage - 1,
            "deployments": self.deployments if self.stage > 1 else self.cycles,
            "follows": self.follows,
            "link_repairs": self.repairs,
            "last_resorts": self.last_resorts,
            "unheld": self.unheld,
            "squeezed": self.squeezed,
            "gap_trips": self.gap_trips,
            "trip_batches": {str(k): v for k, v in sorted(self.trip_batches.items())},
            "axis_trips": self.axis_trips,
            "axis_placed": self.axis_placed,
            "axis_slides": self.axis_slides,
            "axis_slides_back": self.axis_unslid,
            "map_drops": dict(self.map_drops),
            "kept": sorted(self.kept),
            "kept_roles": {str(r): role for r, (_, role) in sorted(self.kept.items())},
            "free": sorted(self.free),
            "history": self.history,
            "apgvg": self._apgvg_blob(),
            "done": self.final,
        })
        return base
