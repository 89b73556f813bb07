"""The lockstep retransmission timer (swarm_runtime.rto): RFC 6298 arithmetic by hand."""

from __future__ import annotations

import doctest

import pytest

import swarm_runtime.rto as rto_mod
from swarm_runtime.rto import RetransmitTimer


def test_doctests():
    assert doctest.testmod(rto_mod).failed == 0


def test_rfc6298_first_and_second_sample_by_hand():
    t = RetransmitTimer(lo=0.01, hi=10.0, initial=3.0)
    assert t.rto == 3.0  # no sample yet
    t.sample(0.4)  # srtt = R, rttvar = R/2
    assert t.srtt == pytest.approx(0.4) and t.rttvar == pytest.approx(0.2)
    assert t.rto == pytest.approx(0.4 + 4 * 0.2)
    t.sample(0.2)  # rttvar = 3/4 0.2 + 1/4 |0.4 - 0.2|, srtt = 7/8 0.4 + 1/8 0.2
    assert t.rttvar == pytest.approx(0.2)
    assert t.srtt == pytest.approx(0.375)
    assert t.rto == pytest.approx(0.375 + 0.8)


def test_bimodal_round_trips_are_covered():
    # a TCP link with 200 ms stalls on a third of the ticks: the timeout learns to wait them out
    t = RetransmitTimer(lo=0.05, hi=5.0)
    for i in range(300):
        t.sample(0.4 if i % 3 == 0 else 0.2)
    assert t.rto > 0.4


def test_clamped_and_spurious_rule():
    t = RetransmitTimer(lo=0.2, hi=0.5, initial=9.0)
    assert t.rto == 0.5
    for _ in range(20):
        t.sample(0.001)
    assert t.rto == 0.2
    assert t.answers_original(0.0005) and not t.answers_original(0.001)
    with pytest.raises(ValueError):
        RetransmitTimer(lo=0.0)
