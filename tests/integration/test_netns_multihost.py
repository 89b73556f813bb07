"""Two emulated hosts (network namespaces): world + coordinator side and agents side.

Host A runs a router, the world and (optionally) the coordinator; host B runs its own router,
linked to A's over mutual TLS, and the agents, which talk only to B's router. Links between
the hosts can be hurt: delay, jitter and loss (kernel netem where the kernel has it, else the
TCP link emulator of swarm_runtime.netem between the routers), and a partition that heals
(host B's cable unplugged, then plugged back).
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from swarm_runtime.hosts import NetnsLab, netns_unavailable, swarm_argv
from swarm_runtime.netem import FaultSpec, apply_tc_netem, tc_netem_available
from swarm_runtime.scenario import dump_toml, load_scenario
from swarm_runtime.security import generate_secrets

pytestmark = [pytest.mark.netns, pytest.mark.timeout(300)]

WHY = netns_unavailable()
if WHY:
    pytestmark.append(pytest.mark.skip(reason=WHY))

PORT = 7447
PROXY_PORT = 7448


@pytest.fixture
def lab():
    with NetnsLab(2) as lab_:
        yield lab_


@dataclass
class TwoHostRun:
    world: subprocess.Popen
    out: Path
    run: str


def start_two_host_run(procs, lab: NetnsLab, tmp: Path, run: str, *, robots: int, max_ticks: int,
                       coordinator: bool = False, link_fault: FaultSpec | None = None,
                       lockstep_timeout: float = 5.0, router_lease_ms: int = 1000,
                       sets: dict | None = None, scenario: str = "disperse") -> TwoHostRun:
    """Host A: router, world, coordinator; every other host of ``lab``: a router linked to
    A's and robots ``i`` with ``i % (hosts - 1) == j`` (TLS on every link)."""
    a, *agent_hosts = lab.hosts
    sec = generate_secrets(tmp / "secrets", run, range(robots), tls=True,
                           hosts=["127.0.0.1", "localhost", *(h.addr for h in lab.hosts)])
    router_cfg = json.loads(sec.config_for("router").read_text())
    router_cfg["transport"]["link"]["tx"] = {"lease": router_lease_ms}
    rcfg = tmp / "secrets" / "router-lease.json"
    rcfg.write_text(json.dumps(router_cfg))
    overrides = {"robots.count": robots, "run.max_ticks": max_ticks, "run.coordinator": coordinator,
                 "run.lockstep_timeout": lockstep_timeout, **(sets or {})}
    sc = load_scenario(scenario, overrides)
    scen = tmp / "scenario.toml"
    scen.write_text(dump_toml(sc))
    out = tmp / run
    ep_a = sec.endpoint(a.addr, PORT)
    quiet = ["--log-level", "WARNING"]
    procs.start(swarm_argv(a, "router", "--listen", ep_a, "--zenoh-config", str(rcfg), *quiet),
                stdout=subprocess.DEVNULL, stderr=open(tmp / "router-a.log", "wb"))
    for j, h in enumerate(agent_hosts):
        uplink = ep_a
        if link_fault is not None:
            if tc_netem_available(h.netns):
                apply_tc_netem(h.netns, h.dev, link_fault)
            else:  # no sch_netem in this kernel: the TCP link emulator between the routers
                log = "proxy.log" if j == 0 else f"proxy-{j}.log"
                procs.start(a.argv([sys.executable, "-m", "swarm_runtime.netem", "proxy", "--listen",
                                    f"{a.addr}:{PROXY_PORT + j}", "--target", f"{a.addr}:{PORT}",
                                    "--fault", link_fault.to_spec(), "--stats-every", "10"]),
                            stdout=subprocess.DEVNULL, stderr=open(tmp / log, "wb"))
                uplink = sec.endpoint(a.addr, PROXY_PORT + j)
        procs.start(swarm_argv(h, "router", "--listen", sec.endpoint(h.addr, PORT), "--listen",
                               sec.endpoint("127.0.0.1", PORT), "--connect", uplink,
                               "--zenoh-config", str(rcfg), *quiet),
                    stdout=subprocess.DEVNULL, stderr=open(tmp / f"router-{h.name.lower()}.log", "wb"))
    world_args = ["--run", run, "--scenario", str(scen), "--out", str(out), "--no-record",
                  "--connect", ep_a, "--zenoh-config", str(sec.config_for("world")), *quiet]
    if not coordinator:
        world_args.append("--no-coordinator")
    world = procs.start(swarm_argv(a, "world", *world_args), stdout=subprocess.DEVNULL,
                        stderr=open(tmp / "world.log", "wb"))
    if coordinator:
        procs.start(swarm_argv(a, "coordinator", "--run", run, "--scenario", str(scen), "--connect", ep_a,
                               "--zenoh-config", str(sec.config_for("coordinator")), *quiet),
                    stdout=subprocess.DEVNULL, stderr=open(tmp / "coordinator.log", "wb"))
    ep_local = sec.endpoint("127.0.0.1", PORT)
    for i in range(robots):
        h = agent_hosts[i % len(agent_hosts)]
        procs.start(swarm_argv(h, "agent", "--run", run, "--robot-id", str(i), "--connect", ep_local,
                               "--log-level", "WARNING", "--zenoh-config", str(sec.config_for(f"robot-{i}"))),
                    stdout=subprocess.DEVNULL, stderr=open(tmp / f"agent-{i}.log", "wb"))
    return TwoHostRun(world=world, out=out, run=run)


def finish(r: TwoHostRun, tmp: Path, timeout: float = 240) -> dict:
    try:
        r.world.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        r.world.kill()
        raise AssertionError("the world did not finish: " + (tmp / "world.log").read_text()[-2000:])
    assert r.world.returncode == 0, (tmp / "world.log").read_text()[-2000:]
    return json.loads((r.out / "result.json").read_text())


def proxy_stats(tmp: Path) -> dict:
    """The link emulator's last logged counters (chunks relayed, chunks stalled as lost)."""
    lines = [ln for ln in (tmp / "proxy.log").read_text().splitlines() if "proxy stats:" in ln]
    if not lines:
        return {}
    import ast

    return ast.literal_eval(lines[-1].split("proxy stats:", 1)[1].strip())


def one_host_reference(procs, tmp: Path, run: str, timeout: float) -> dict:
    """The same scenario file run fault-free on one host (``swarm run --secure``)."""
    return one_host_result(start_one_host(procs, tmp, run), tmp, run, timeout)


def start_one_host(procs, tmp: Path, run: str) -> subprocess.Popen:
    """Start :func:`one_host_reference`'s run in the background (read it with one_host_result)."""
    return procs.swarm("run", str(tmp / "scenario.toml"), "--out", str(tmp / "one"), "--run-id", run, "--quiet",
                       "--no-record", "--secure", stdout=subprocess.DEVNULL, stderr=open(tmp / "one-host.log", "wb"))


def one_host_result(p: subprocess.Popen, tmp: Path, run: str, timeout: float) -> dict:
    try:
        p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    ref = json.loads((tmp / "one" / run / "result.json").read_text())
    assert ref["ok"] is True, (tmp / "one-host.log").read_text()[-2000:]
    return ref


def test_disperse_agents_on_another_host_over_mtls(procs, lab, tmp_path):
    r = start_two_host_run(procs, lab, tmp_path, "nets", robots=6, max_ticks=120, coordinator=True)
    res = finish(r, tmp_path)
    assert res["ok"] is True, res.get("reason")
    assert res["metrics"]["tick"] == 120
    assert res["metrics"]["failed"] == 0
    rt = res["runtime"]
    assert rt["missed_cmds"] == 0 and rt["missed_acks"] == 0 and rt["bad_samples_total"] == 0
    # the same run on one host gives the same result: the two-host transport changes nothing
    ref = one_host_reference(procs, tmp_path, "nets", timeout=240)
    assert ref["state_digest"] == res["state_digest"]


@pytest.mark.timeout(900)
def test_coverage_quick_with_agents_on_another_host_over_mtls(procs, lab, tmp_path):
    """The coverage mission across two hosts with TLS on every link: full true coverage."""
    sc = load_scenario("coverage-quick")
    r = start_two_host_run(procs, lab, tmp_path, "netcov", robots=sc["robots"]["count"],
                           max_ticks=sc["run"]["max_ticks"], coordinator=True, scenario="coverage-quick")
    res = finish(r, tmp_path, timeout=850)
    assert res["ok"] is True and res["mission_done"] is True
    assert res["metrics"]["coverage"] >= 0.99
    assert res["runtime"]["missed_cmds"] == 0 and res["runtime"]["bad_samples_total"] == 0


def test_lossy_delayed_link_still_terminates(procs, lab, tmp_path):
    fault = FaultSpec(loss=0.10, delay=0.100, jitter=0.020, seed=5)
    r = start_two_host_run(procs, lab, tmp_path, "lossy", robots=4, max_ticks=50, link_fault=fault,
                           lockstep_timeout=3.0)
    t0 = time.monotonic()
    res = finish(r, tmp_path)
    wall = time.monotonic() - t0
    assert res["ok"] is True and res["metrics"]["tick"] == 50
    assert res["metrics"]["failed"] == 0
    # every tick crossed the hurt link twice: the delay is really there (≥ 2 × 80 ms a tick)
    assert res["timing"]["wall_s"] >= 50 * 2 * 0.080, res["timing"]
    assert wall < 200
    print("lossy link:", res["timing"], res["runtime"])


@pytest.fixture
def lab3():
    with NetnsLab(3) as lab_:
        yield lab_


@pytest.mark.slow  # ~60 s (8 s cut) and ~110 s (30 s cut); test_netns_faults.py has a quick in-process one
@pytest.mark.parametrize("cut_s", [pytest.param(8.0, id="8s"), pytest.param(30.0, id="30s")])
def test_partition_of_agent_host_heals(procs, lab3, tmp_path, cut_s):
    """Agent host C (of hosts B and C) is unplugged for cut_s, then plugged back.

    The routers' lease outlasts the cut, so nobody is declared failed: the world waits
    out a lockstep timeout per tick for C's robots only (counted per robot), B's robots
    and the coordinator carry on, and after the heal C's robots answer again.
    """
    robots, timeout, max_ticks = 4, 1.0, 300
    # a 50 ms link paces the run at <= 10 ticks/s, so that it is still ticking when the cable is cut
    r = start_two_host_run(procs, lab3, tmp_path, "part", robots=robots, max_ticks=max_ticks,
                           coordinator=True, lockstep_timeout=timeout,
                           router_lease_ms=int((cut_s * 2 + 40) * 1000), link_fault=FaultSpec(delay=0.05))
    on_c = {i for i in range(robots) if i % 2 == 1}  # robots 1, 3 live on host C
    time.sleep(6.0)
    assert r.world.poll() is None, "the run ended before the partition"
    t_cut = time.monotonic()
    lab3.cut(lab3.hosts[2], True)
    try:
        time.sleep(cut_s)
    finally:
        lab3.cut(lab3.hosts[2], False)
    res = finish(r, tmp_path)
    wall = time.monotonic() - t_cut
    rt = res["runtime"]
    print("partition", cut_s, "s:", {k: rt[k] for k in ("missed_cmds", "missed_ticks", "missed_by_robot", "missed_acks",
                                                         "late_cmds", "resends", "resent_frames", "drop_latency_s")},
          res["timing"], "wall from cut", round(wall, 1))
    assert res["metrics"]["tick"] == max_ticks and res["ok"] is True
    assert res["metrics"]["failed"] == 0 and rt["drop_latency_s"] == {}  # nobody lost its token
    assert rt["missed_acks"] == 0  # the coordinator (host A) acknowledged every tick
    missed = {int(k): v for k, v in rt["missed_by_robot"].items()}
    assert set(missed) == on_c, missed  # only host C's robots missed commands
    for rid in on_c:
        # C was silent for at least the cut (one 1 s timeout a tick) ...
        assert missed[rid] >= 0.8 * cut_s / timeout, missed
        # ... and answered again afterwards: had it stayed silent, it would have missed
        # every tick from the cut to the end (> max_ticks - 100 here)
        assert missed[rid] < max_ticks - 100, missed
    assert rt["missed_ticks"] == max(missed.values())  # both of C's robots missed the same ticks
    assert rt["missed_cmds"] == sum(missed.values())


@pytest.mark.slow  # ~15-20 min: 3 400 ticks, each crossing a 100 ms link twice
@pytest.mark.timeout(3600)
def test_coverage_quick_over_lossy_delayed_link_same_result(procs, lab, tmp_path):
    """Issue acceptance: 10 % loss and 100 ± 20 ms delay on the agent host's link.

    Zenoh runs over TCP, so a lost segment on a real link is a retransmission stall, not
    a lost message: the link emulator between the two hosts' routers holds a chunk (and
    everything behind it) back by a 200 ms RTO with probability 0.1. The lockstep
    protocol must ride it out without one missed command or ack; then the run is the
    fault-free run, which the one-host reference checks (same final-state digest).
    """
    sc = load_scenario("coverage-quick")
    fault = FaultSpec(loss=0.10, delay=0.100, jitter=0.020, seed=5)
    t0 = time.monotonic()
    r = start_two_host_run(procs, lab, tmp_path, "cqlossy", robots=sc["robots"]["count"],
                           max_ticks=sc["run"]["max_ticks"], coordinator=True, scenario="coverage-quick",
                           link_fault=fault, lockstep_timeout=20.0, router_lease_ms=10000)
    # the fault-free reference runs alongside, so that both load the same code
    one = start_one_host(procs, tmp_path, "cqlossy")
    res = finish(r, tmp_path, timeout=3300)
    wall = time.monotonic() - t0
    stats = proxy_stats(tmp_path)
    rt = res["runtime"]
    print("lossy coverage-quick:", res["metrics"]["tick"], "ticks", res["timing"], "wall", round(wall, 1),
          "coverage", res["metrics"]["coverage"], "proxy", stats,
          {k: rt[k] for k in ("missed_cmds", "missed_acks", "late_cmds", "resends", "resent_frames", "rtt_cmd", "rtt_ack")},
          "resent tasks", res["coordinator"].get("resent_tasks"))
    assert res["ok"] is True and res["mission_done"] is True
    assert res["metrics"]["coverage"] >= 0.99
    assert rt["missed_cmds"] == 0 and rt["missed_acks"] == 0 and res["metrics"]["failed"] == 0
    # the faults were really there: every tick crossed the link at least twice (≥ 2 × 80 ms),
    # and about a tenth of the relayed chunks were stalled
    ticks = res["metrics"]["tick"]
    assert res["timing"]["wall_s"] >= ticks * 2 * 0.080, res["timing"]
    assert stats and 0.05 <= stats["stalled"] / stats["chunks"] <= 0.15, stats
    ref = one_host_result(one, tmp_path, "cqlossy", timeout=900)
    assert ref["metrics"]["tick"] == ticks and ref["metrics"]["coverage"] == res["metrics"]["coverage"]
    assert ref["state_digest"] == res["state_digest"]
