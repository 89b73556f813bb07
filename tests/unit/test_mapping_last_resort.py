"""When every free robot is held for a loop and the first were held and dropped before,
one of them goes anyway (the mapping mission's ``last_resort``,
:meth:`~coordinator.mapping.mission.MappingMission._last_resort`)."""

from __future__ import annotations

import numpy as np

from coordinator.mapping.mission import MappingMission


def _mission() -> MappingMission:
    cfg = {"mission": {"last_resort": 1}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(6)), np.random.default_rng(0))
    # a chain 0-1-2-3-4 with the frontier robot 0; 3 and 4 were held in this pass after
    # the clean-up had dropped them once, 5 is a map robot held long ago
    m.kept = {0: (2, "frontier"), 3: (2, "link"), 4: (2, "link"), 5: (1, "link")}
    m.held = {3, 4, 5}
    m.free = {1, 2}
    return m


WHOLE = {0: {1}, 1: {0, 2}, 2: {1, 3}, 3: {2, 4}, 4: {3, 5}, 5: {4}}


def test_the_held_again_robots_return_to_the_free_ones_and_the_first_goes() -> None:
    m = _mission()
    path = m._last_resort([4, 3], WHOLE, {0}, set())
    assert path == [4, 3, 2, 1, 0]  # from robot 4 to the frontier through the chain
    assert m.free == {1, 2, 3, 4} and m.held == {5}
    assert sorted(m.kept) == [0, 5]
    assert m.last_resorts == 1 and m.summary()["last_resorts"] == 1


def test_a_robot_cut_off_from_the_frontier_makes_no_trip() -> None:
    m = _mission()
    path = m._last_resort([4], {0: set(), 4: {5}, 5: {4}}, {0}, set())
    assert path is None and m.last_resorts == 0
    assert 4 in m.free  # back in Λ all the same: the next cycle may use it


def test_final_pockets_apply_to_the_last_clean_up_only(monkeypatch) -> None:
    cfg = {"mission": {"pocket_links": 4, "final_pockets": 8},
           "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(3)), np.random.default_rng(0))
    seen: list[tuple[int, object]] = []
    monkeypatch.setattr(m, "_open_free_loops", lambda whole, frontier=frozenset(), keep=None, evidence="": seen.append((m.pocket_links, m._floor_key)))
    m._floor_key = (3, 7)  # a covered floor cached with pockets of up to 4 links
    m._open_free_loops({})  # a cycle's clean-up: the bound of the cycles
    m._final_free_loops({})
    assert seen == [(4, (3, 7)), (8, None)]  # the last one rebuilds the floor with 8


def test_squeeze_frees_the_frontier_knot_and_keeps_the_growing_end() -> None:
    cfg = {"mission": {"squeeze": 1}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(7)), np.random.default_rng(0))
    # map chain 0-1-2; frontier knot 3, 4, 5 (a filled triangle 2-3-4 and 3-4-5) and the
    # frontier leaf 6 off robot 0; no free robot is left
    m.kept = {0: (1, "gvg"), 1: (1, "gvg"), 2: (1, "gvg")}
    m.stage_set = {3, 4, 5, 6}
    m.free = set()
    whole = {0: {1, 6}, 1: {0, 2}, 2: {1, 3, 4}, 3: {2, 4, 5}, 4: {2, 3, 5}, 5: {3, 4}, 6: {0}}
    m._squeeze(whole)
    assert m.free == {3} or m.free == {4}  # one robot of the band 3-4 goes, by the Fig 4.6 test
    assert {5, 6} <= m.stage_set and not m.free & m.stage_set  # the leaves stay on the frontier
    assert sorted(m.kept) == [0, 1, 2] and m.squeezed == len(m.free) == 1


def test_gap_first_picks_the_two_fronts_that_face_each_other_across_a_gap() -> None:
    cfg = {"mission": {"gap_first": 4.0}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(10)), np.random.default_rng(0))
    # a U of ten map robots round an obstacle, one link apart: the ends 0 and 9 stand 2
    # apart across the gap, 9 links apart along the U; 4 is the middle of the U's bottom
    u = [(0, 2), (0, 1), (0, 0), (1, -1), (2, -1), (3, -1), (4, 0), (4, 1), (4, 2), (2, 2)]
    xy = {(r, 0): p for r, p in enumerate(u)}
    m._layout = lambda: (None, xy)  # the placement history's layout, stubbed
    m.kept = {r: (1, "gvg") for r in range(10)}
    m.stage_set = set()
    whole = {r: {q for q in (r - 1, r + 1) if 0 <= q < 10} for r in range(10)}
    assert m._gap_ends(whole, {0, 4, 9}) == {0, 9}
    whole[0].add(9)
    whole[9].add(0)  # the loop is closed: no gap is left
    assert m._gap_ends(whole, {0, 4, 9}) == set()


def test_final_tips_corners_drops_the_spur_to_a_flat_wall_and_keeps_the_corner_branch() -> None:
    cfg = {"mission": {"final_tips": "corners"}, "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(9)), np.random.default_rng(0))
    # a loop 0-1-2-3 (round an obstacle); branch 3-4-5 ends at a concave corner (tip 5),
    # spur 1-6-7 runs into a flat wall (tip 7, a GVG robot on 𝒪 but at no corner), and a
    # stitch 8 hangs off 2
    m.kept = {r: (1, "gvg") for r in range(8)} | {8: (1, "stitch")}
    m.tips, m.corner_tips = {5, 7}, {5}
    whole = {0: {1, 3}, 1: {0, 2, 6}, 2: {1, 3, 8}, 3: {0, 2, 4}, 4: {3, 5}, 5: {4}, 6: {1, 7}, 7: {6}, 8: {2}}
    m._final_prune(whole, set())
    assert sorted(m.kept) == [0, 1, 2, 3, 4, 5]
    assert m.map_drops["dead_ends"] == 3 and {6, 7, 8} <= m.free
    # a knot at the spur's end: wall robots 6, 7, 9 in a filled triangle hang off 1; none
    # is a dead end until the Fig 4.6 thinning has taken one of them
    m.kept = {r: (1, "gvg") for r in range(10) if r != 8}
    m.free, m.map_drops["dead_ends"], m.map_drops["thinned"] = set(), 0, 0
    m.tips = {5, 6, 7, 9}
    knot = {**whole, 6: {1, 7, 9}, 7: {6, 9}, 9: {6, 7}, 2: {1, 3}}
    del knot[8]
    m._final_prune(knot, set())
    assert sorted(m.kept) == [0, 1, 2, 3, 4, 5], m.kept
    assert m.map_drops["thinned"] >= 1 and m.map_drops["thinned"] + m.map_drops["dead_ends"] == 3
    # with "all" (the rule before), every GVG branch and the stitch stay
    d = MappingMission({**cfg, "mission": {"final_tips": "all"}}, list(range(9)), np.random.default_rng(0))
    d.kept, d.tips, d.corner_tips = dict(m.kept) | {6: (1, "gvg"), 7: (1, "gvg"), 8: (1, "stitch")}, {5, 7}, {5}
    d._final_prune(whole, set())
    assert sorted(d.kept) == list(range(9))
