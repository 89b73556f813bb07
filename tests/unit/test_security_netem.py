"""The fault switches of swarm_runtime.netem: parsing, deterministic loss, delays, the TCP relay."""

from __future__ import annotations

import asyncio
import math

import pytest

from swarm_runtime.netem import FaultInjector, FaultSpec, LinkProxy, parse_fault


def test_parse_round_trip_and_errors():
    f = parse_fault("loss=0.1, delay=0.1,jitter=0.02,seed=3,partition=10:30")
    assert f == FaultSpec(loss=0.1, delay=0.1, jitter=0.02, seed=3, partition_at=10.0, partition_for=30.0)
    assert parse_fault(f.to_spec()) == f
    assert parse_fault("") == FaultSpec()
    for bad, word in [("loss=1.5", "loss"), ("delay=-1", "delay"), ("colour=red", "colour"), ("loss", "loss"),
                      ("seed=x", "seed"), ("partition=5", "partition")]:
        with pytest.raises(ValueError, match=word):
            parse_fault(bad)


def drops(spec: FaultSpec, keys: list[str], n: int) -> list[bool]:
    inj = FaultInjector(spec)
    return [inj.decide("out:", k) is None for _ in range(n) for k in keys]


def test_loss_is_deterministic_and_near_the_rate():
    spec = FaultSpec(loss=0.1, seed=4)
    a = drops(spec, ["k/0", "k/1"], 5000)
    assert a == drops(spec, ["k/0", "k/1"], 5000)  # same seed, same pattern
    assert a != drops(FaultSpec(loss=0.1, seed=5), ["k/0", "k/1"], 5000)
    # per-key counters: the pattern of one key does not depend on traffic on another
    only0 = drops(spec, ["k/0"], 5000)
    assert only0 == a[0::2]
    n, p = len(a), 0.1
    sd = math.sqrt(n * p * (1 - p))
    assert abs(sum(a) - n * p) < 5 * sd  # binomial: 5 standard deviations
    assert not any(drops(FaultSpec(loss=0.0), ["k"], 1000))


def test_delays_stay_in_the_jitter_band():
    inj = FaultInjector(FaultSpec(delay=0.1, jitter=0.02, seed=1))
    ds = [inj.decide("out:", "k") for _ in range(2000)]
    assert all(0.08 - 1e-12 <= d <= 0.12 + 1e-12 for d in ds)
    assert max(ds) - min(ds) > 0.035  # the band is actually used
    assert abs(sum(ds) / len(ds) - 0.1) < 0.002


def test_partition_window_with_a_fake_clock():
    now = [100.0]
    inj = FaultInjector(FaultSpec(partition_at=10.0, partition_for=5.0), clock=lambda: now[0])
    out = []
    for t in (0.0, 9.9, 10.0, 12.0, 14.99, 15.0, 20.0):
        now[0] = 100.0 + t
        out.append(inj.decide("in:", "k") is None)
    assert out == [False, False, True, True, True, False, False]
    assert inj.stats["partitioned"] == 3


def test_delayed_messages_are_all_delivered_once():
    import threading

    inj = FaultInjector(FaultSpec(delay=0.01, jitter=0.005, seed=2))
    got: list[int] = []
    done = threading.Event()

    def send(i: int):
        def f() -> None:
            got.append(i)
            if len(got) == 50:
                done.set()

        return f

    for i in range(50):
        inj.outgoing("k", True, send(i))
    assert done.wait(10.0)
    inj.close()
    assert sorted(got) == list(range(50))


def test_link_proxy_keeps_bytes_in_order_stalls_and_partitions():
    async def scenario() -> tuple[bytes, dict, bool, bytes]:
        received = bytearray()

        async def sink(r: asyncio.StreamReader, w: asyncio.StreamWriter) -> None:
            while data := await r.read(65536):
                received.extend(data)
                w.write(data)  # echo
                await w.drain()
            w.close()

        server = await asyncio.start_server(sink, "127.0.0.1", 0)
        port = server.sockets[0].getsockname()[1]
        proxy = LinkProxy(("127.0.0.1", 0), ("127.0.0.1", port), FaultSpec(loss=0.3, delay=0.002, rto=0.01, seed=1))
        pserver = await asyncio.start_server(proxy._handle, "127.0.0.1", 0)
        pport = pserver.sockets[0].getsockname()[1]
        r, w = await asyncio.open_connection("127.0.0.1", pport)
        sent = b"".join(i.to_bytes(4, "little") for i in range(2000))
        echoed = bytearray()
        for i in range(0, len(sent), 400):
            w.write(sent[i:i + 400])
            await w.drain()
            await asyncio.sleep(0.001)
        while len(echoed) < len(sent):
            echoed.extend(await asyncio.wait_for(r.read(65536), 10.0))
        # partition: nothing crosses until it heals, then everything does
        proxy.set_partition(True)
        w.write(b"held")
        await w.drain()
        try:
            early = await asyncio.wait_for(r.read(10), 0.5)
        except asyncio.TimeoutError:
            early = b""
        held_back = early == b""
        proxy.set_partition(False)
        late = await asyncio.wait_for(r.readexactly(4), 10.0)
        w.close()
        server.close()
        pserver.close()
        return bytes(echoed) == sent and bytes(received[:len(sent)]) == sent, proxy.stats, held_back, late

    ok, stats, held_back, late = asyncio.run(scenario())
    assert ok
    assert stats["stalled"] > 0 and stats["connections"] == 1
    assert held_back and late == b"held"
