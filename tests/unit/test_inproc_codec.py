"""The wire codec's round trip is lossless: a run with it and a run without it are identical.

The mapping benchmark's ``--no-codec`` relies on this to run mapping-office about four
times faster (the round trip is three quarters of an in-process tick there).
"""

from __future__ import annotations

import numpy as np

from swarm_runtime.inproc import InprocRun
from swarm_runtime.scenario import load_scenario


def _run(codec: bool, ticks: int) -> InprocRun:
    run = InprocRun(load_scenario("mapping-quick", {"run.seed": 2}), codec=codec)
    while run.world.tick < ticks and not run.done:
        run.step()
    return run


def test_codec_round_trip_changes_nothing_in_a_mapping_run() -> None:
    a, b = _run(True, 1500), _run(False, 1500)
    sa, sb = a.world.state(), b.world.state()
    assert a.world.tick == b.world.tick == 1500
    assert np.array_equal(sa["ids"], sb["ids"])
    assert np.array_equal(sa["xy"], sb["xy"])  # bit for bit, not approximately
    assert np.array_equal(sa["deployed"], sb["deployed"])
    assert a.mission.summary() == b.mission.summary()
    assert len(a.mission.deployed) > 5  # the run did something worth comparing
