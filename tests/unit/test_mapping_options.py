"""Small options of the mapping mission (coordinator.mapping.mission), on hand-built cases:
which free robot goes first (``order``) and which GVG robots end a branch (``tips``)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from coordinator.mapping.mission import MappingMission


def _probe(**kw: object) -> SimpleNamespace:
    return SimpleNamespace(w_o=2.0, order="farthest", tip_rule="all", crowd=0, **kw)


@pytest.mark.parametrize(("order", "first"), [("farthest", 5), ("nearest", 3)])
def test_order_picks_the_farthest_or_the_nearest_free_robot(order: str, first: int) -> None:
    # a chain 0-1-...-6 with the frontier robot 0; robots 3 and 5 are free
    whole = {k: {k - 1, k + 1} & set(range(7)) for k in range(7)}
    probe = _probe()
    probe.order = order
    path = MappingMission._farthest_path(probe, whole, {3, 5}, {0}, set())
    assert path is not None and path[0] == first and path[-1] == 0
    assert path == list(range(first, -1, -1))  # along the chain to the frontier


def test_tips_at_corners_only_drop_wall_robots_away_from_a_corner() -> None:
    # GVG robots 1, 2, 3 on the wall (g = 0), 4 inside; robot 9 is a concave corner next to 1
    gvg = SimpleNamespace(vertices=frozenset({1, 2, 3, 4}), corners=frozenset({9}),
                          wavefront=SimpleNamespace(g={1: 0.0, 2: 0.0, 3: 0.0, 4: 1.0}))
    adj = {1: {9, 4}, 2: {4}, 3: {2}, 4: {1, 2}}
    assert MappingMission._tips(gvg, adj, "all") == {1, 2, 3}
    assert MappingMission._tips(gvg, adj, "corners") == {1}


def test_a_bad_choice_names_the_field_and_the_choices() -> None:
    with pytest.raises(ValueError, match=r"mission\.stitch: 'least' is not one of tree, minimal"):
        MappingMission({"mission": {"stitch": "least"}, "sensing": {"r_v": 1.0}}, [1, 2], None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"mission\.loop_evidence: 'touch' is not one of layout, history, both"):
        MappingMission({"mission": {"loop_evidence": "touch"}, "sensing": {"r_v": 1.0}}, [1, 2], None)  # type: ignore[arg-type]
