"""The finished map's clean-up of loops round covered floor when every robot of the loop
carries a spur (the mapping mission's ``final_cut``,
:meth:`~coordinator.mapping.history.PlaceHistoryMixin._open_covered_loops`), on a hand-built
case: a ring of four map robots round floor the swarm covered (a fifth place in the middle
saw all four), each ring robot with a one-robot spur."""

from __future__ import annotations

from collections import Counter

import networkx as nx
import pytest

from coordinator.mapping.covered_loops import CoveredFloor
from coordinator.mapping.free_loops import betti
from coordinator.mapping.history import PlaceHistoryMixin
from coordinator.mapping.mission import MappingMission

RING = [0, 1, 2, 3]
SPUR = {0: 10, 1: 11, 2: 12, 3: 13}


class _Probe(PlaceHistoryMixin):
    """The mixin with the attributes the clean-up reads, and a covered floor built by hand."""

    _graph = staticmethod(MappingMission._graph)

    def __init__(self) -> None:
        self.kept = {r: (1, "gvg") for r in [*RING, *SPUR.values()]}
        self.place: dict[int, int] = {}
        self.g_all = {0: 0.0, 1: 1.0, 2: 1.0, 3: 2.0} | {s: 0.0 for s in SPUR.values()}
        self.free: set[int] = set()
        self.held: set[int] = set()
        self.unholdable: set[int] = set()
        self.map_drops: Counter[str] = Counter()
        history = nx.Graph()
        history.add_edges_from(((a, 0), (b, 0)) for a, b in zip(RING, RING[1:] + RING[:1]))
        history.add_edges_from(((r, 0), (99, 0)) for r in RING)  # the middle place: four triangles
        history.add_edges_from(((r, 0), (s, 0)) for r, s in SPUR.items())
        self.floor = CoveredFloor(history)

    def _on_floor(self, graph: nx.Graph):  # the mixin's own relabels to (robot, place) too
        return nx.relabel_nodes(graph, {r: (r, 0) for r in graph}, copy=True), self.floor


WHOLE = {r: set() for r in [*RING, *SPUR.values()]}
for a, b in [*zip(RING, RING[1:] + RING[:1]), *SPUR.items()]:
    WHOLE[a].add(b)
    WHOLE[b].add(a)


def test_the_case_is_one_loop_round_covered_floor() -> None:
    p = _Probe()
    graph = MappingMission._graph(WHOLE)
    assert betti(graph) == (1, 1)
    assert p.floor.loop_rank(nx.relabel_nodes(graph, {r: (r, 0) for r in graph})) == 0  # it bounds there
    assert all(not nx.is_connected(graph.subgraph(set(graph) - {r})) for r in RING)  # every ring robot is a cut


def test_without_the_cut_rule_no_ring_robot_can_go() -> None:
    p = _Probe()
    p._open_covered_loops(WHOLE)
    assert set(p.kept) == set(WHOLE) and p.map_drops["free_loops"] == 0


@pytest.mark.parametrize(("keep", "gone"), [({12, 13}, {0, 10}), ({10, 13}, {1, 11}), ({10, 11, 12, 13}, set())])
def test_the_cut_rule_takes_the_lowest_ring_robot_whose_spur_has_no_tip(keep, gone) -> None:
    p = _Probe()
    p._open_covered_loops(WHOLE, keep=keep)
    assert set(WHOLE) - set(p.kept) == gone
    left = MappingMission._graph(WHOLE).subgraph(p.kept)
    assert betti(left) == ((1, 0) if gone else (1, 1))  # the loop opens, the map stays one piece
    assert p.free == gone


def test_final_evidence_and_cut_apply_to_the_last_clean_up_only(monkeypatch) -> None:
    import numpy as np

    cfg = {"mission": {"loop_evidence": "both", "final_evidence": "history", "final_cut": 1},
           "sensing": {"r_v": 1.0, "sigma": 0.0436, "n_touch": 8}}
    m = MappingMission(cfg, list(range(3)), np.random.default_rng(0))
    m.corner_tips, m.tips = {5}, {5, 6}
    seen: list[tuple[str, object]] = []
    monkeypatch.setattr(m, "_open_free_loops", lambda whole, frontier=frozenset(), keep=None, evidence="":
                        seen.append((evidence or m.loop_evidence, keep)))
    m._open_free_loops({})  # a cycle's clean-up
    m._final_free_loops({})
    assert seen == [("both", None), ("history", {5})]  # final_tips "corners": the corner tips
    assert m.loop_evidence == "both"  # the cycles' own evidence is untouched
    with pytest.raises(ValueError, match="final_evidence"):
        MappingMission({"mission": {"final_evidence": "truth"}, "sensing": {"r_v": 1.0}}, [1], None)  # type: ignore[arg-type]
