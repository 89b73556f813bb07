"""Wire codec: round trips for every message; anything malformed raises only DecodeError."""

from __future__ import annotations

import math

import msgpack
import pytest
from hypothesis import given, settings, strategies as st

from swarm_msgs import (
    BASE_ID, MAX_LIST, MAX_ROBOTS, STATUSES, TASK_KINDS, Blob, Clock, Command, CoordAck, DecodeError,
    Observation, RegisterReply, RegisterRequest, SensorFrame, Task, decode, decode_any, encode,
)

ids = st.integers(0, MAX_ROBOTS - 1)
seen = st.integers(0, BASE_ID)
ticks = st.integers(0, 2**40)
bearing = st.floats(-math.pi, math.pi, allow_nan=False)
fin = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
pos = st.floats(0, 1e6, allow_nan=False, allow_infinity=False)
pairs = st.lists(st.tuples(seen, bearing), max_size=20).map(tuple)
lpairs = st.lists(st.tuples(st.integers(0, 10**6), bearing), max_size=20).map(tuple)
touch = st.lists(st.booleans(), max_size=16).map(tuple)
numdict = st.dictionaries(st.text(min_size=1, max_size=10), fin, max_size=5)
json_val = st.recursive(st.none() | st.booleans() | st.integers(-10**9, 10**9) | fin | st.text(max_size=10),
                        lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=6), c, max_size=4), max_leaves=20)

MESSAGES = st.one_of(
    st.builds(Clock, tick=ticks, time=pos, dt=st.floats(1e-3, 1.0), live=st.lists(ids, max_size=30).map(tuple), realtime=st.booleans()),
    st.builds(SensorFrame, robot_id=ids, tick=ticks, time=pos, neighbours=pairs, touch=touch, landmarks=lpairs,
              compass=st.none() | bearing, deployed=st.booleans(), task_seq=st.integers(0, 10**6)),
    st.builds(Command, robot_id=ids, tick=ticks, vx=fin, vy=fin),
    st.builds(Observation, robot_id=ids, tick=ticks, neighbours=pairs, touch=touch, landmarks=lpairs,
              status=st.sampled_from(STATUSES), task_seq=st.integers(0, 10**6), compass=st.none() | bearing, info=numdict),
    st.builds(Task, robot_id=ids, seq=st.integers(1, 10**6), kind=st.sampled_from(TASK_KINDS),
              waypoints=st.lists(lpairs, max_size=4).map(tuple), ids=st.lists(st.integers(0, 10**6), max_size=5).map(tuple), params=numdict),
    st.builds(CoordAck, tick=ticks, seqs=st.lists(st.tuples(ids, st.integers(1, 10**6)), max_size=5).map(tuple),
              release=st.lists(ids, max_size=5).map(tuple), done=st.booleans(), success=st.booleans(), progress=st.floats(0, 1)),
    st.builds(Blob, kind=st.text(max_size=20), tick=ticks, data=st.dictionaries(st.text(max_size=8), json_val, max_size=5)),
    st.builds(RegisterRequest, wanted=st.integers(-1, MAX_ROBOTS - 1), host=st.text(max_size=20)),
    st.builds(RegisterReply, robot_id=st.integers(-1, MAX_ROBOTS - 1), config=st.dictionaries(st.text(max_size=8), json_val, max_size=5), reason=st.text(max_size=20)),
)


@settings(max_examples=300, deadline=None)
@given(MESSAGES)
def test_round_trip(msg):
    data = encode(msg)
    assert decode(data, type(msg)) == msg
    assert decode_any(data) == msg


@settings(max_examples=500, deadline=None)
@given(st.binary(max_size=200), st.sampled_from([Clock, SensorFrame, Command, Observation, Task, CoordAck, Blob, RegisterReply]))
def test_arbitrary_bytes_raise_only_decode_error(data, cls):
    try:
        decode(data, cls)
    except DecodeError:
        pass


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(["v", "t", "robot_id", "tick", "vx", "vy", "neighbours", "x"]),
                       json_val | st.floats(), max_size=8))
def test_arbitrary_maps_raise_only_decode_error(d):
    data = msgpack.packb(d)
    for cls in (Command, SensorFrame, Observation):
        try:
            decode(data, cls)
        except DecodeError:
            pass


def _raw(**fields):
    return msgpack.packb({"v": 1, **fields})


@pytest.mark.parametrize("payload, cls, why", [
    (_raw(t="Command", robot_id=1, tick=0, vx=float("nan"), vy=0.0), Command, "not finite"),
    (_raw(t="Command", robot_id=1, tick=0, vx=float("inf"), vy=0.0), Command, "not finite"),
    (_raw(t="Command", robot_id=MAX_ROBOTS, tick=0), Command, "outside"),
    (_raw(t="Command", robot_id=True, tick=0), Command, "expected int"),
    (_raw(t="Command", robot_id=1, tick=-1), Command, "outside"),
    (_raw(t="Command", robot_id=1), Command, "missing field 'tick'"),
    (_raw(t="SensorFrame", robot_id=1, tick=0, time=0.0, neighbours=[[1, 4.0]]), SensorFrame, "outside"),
    (_raw(t="SensorFrame", robot_id=1, tick=0, time=0.0, neighbours=[[1, 0.1]] * (MAX_LIST + 1)), SensorFrame, "cap"),
    (_raw(t="Observation", robot_id=1, tick=0, status="dancing"), Observation, "not one of"),
    (_raw(t="Clock", tick=0, time=0.0, dt=0.1, live=[1, 2], extra=3), Clock, "unknown fields"),
    (msgpack.packb({"v": 99, "t": "Command", "robot_id": 1, "tick": 0}), Command, "schema version"),
    (_raw(t="SensorFrame", robot_id=1, tick=0, time=0.0), Command, "message type"),
    (b"", Command, "not msgpack"),
    (msgpack.packb([1, 2]), Command, "not a msgpack map"),
])
def test_out_of_contract_fields_are_named(payload, cls, why):
    with pytest.raises(DecodeError, match=why):
        decode(payload, cls)
