"""Two emulated hosts (network namespaces): world + coordinator side and agents side.

Host A runs a router, the world and (optionally) the coordinator; host B runs its own router,
linked to A's over mutual TLS, and the agents, which talk only to B's router. Links between
the hosts can be hurt: delay, jitter and loss (kernel netem where the kernel has it, else the
TCP link emulator of swarm_runtime.netem between the routers), and a partition that heals
(host B's cable unplugged, then plugged back).
"""

from __future__ import annotations

import json
import os
import signal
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
    a, b = lab.hosts
    sec = generate_secrets(tmp / "secrets", run, range(robots), tls=True,
                           hosts=["127.0.0.1", "localhost", a.addr, b.addr])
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
    uplink = ep_a
    if link_fault is not None:
        if tc_netem_available(b.netns):
            apply_tc_netem(b.netns, b.dev, link_fault)
        else:  # no sch_netem in this kernel: the TCP link emulator between the routers
            procs.start(a.argv([sys.executable, "-m", "swarm_runtime.netem", "proxy", "--listen",
                                f"{a.addr}:{PROXY_PORT}", "--target", f"{a.addr}:{PORT}",
                                "--fault", link_fault.to_spec()]), stdout=subprocess.DEVNULL,
                        stderr=open(tmp / "proxy.log", "wb"))
            uplink = sec.endpoint(a.addr, PROXY_PORT)
    quiet = ["--log-level", "WARNING"]
    procs.start(swarm_argv(a, "router", "--listen", ep_a, "--zenoh-config", str(rcfg), *quiet),
                stdout=subprocess.DEVNULL, stderr=open(tmp / "router-a.log", "wb"))
    procs.start(swarm_argv(b, "router", "--listen", sec.endpoint(b.addr, PORT), "--listen", sec.endpoint("127.0.0.1", PORT),
                           "--connect", uplink,
                           "--zenoh-config", str(rcfg), *quiet),
                stdout=subprocess.DEVNULL, stderr=open(tmp / "router-b.log", "wb"))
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
    ep_b = sec.endpoint("127.0.0.1", PORT)
    for i in range(robots):
        procs.start(swarm_argv(b, "agent", "--run", run, "--robot-id", str(i), "--connect", ep_b,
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


def test_disperse_agents_on_another_host_over_mtls(procs, lab, tmp_path):
    r = start_two_host_run(procs, lab, tmp_path, "nets", robots=6, max_ticks=120, coordinator=True)
    res = finish(r, tmp_path)
    assert res["ok"] is True, res.get("reason")
    assert res["metrics"]["tick"] == 120
    assert res["metrics"]["failed"] == 0
    rt = res["runtime"]
    assert rt["missed_cmds"] == 0 and rt["missed_acks"] == 0 and rt["bad_samples_total"] == 0
    # the same run on one host gives the same result: the two-host transport changes nothing
    one = subprocess.run([sys.executable, "-m", "swarm_runtime", "run", str(tmp_path / "scenario.toml"), "--out",
                          str(tmp_path / "one"), "--run-id", "nets", "--quiet", "--no-record", "--secure"],
                         capture_output=True, text=True, timeout=240)
    ref = json.loads((tmp_path / "one" / "nets" / "result.json").read_text())
    assert ref["ok"] is True, one.stderr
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


@pytest.mark.slow  # ~50 s (8 s cut) and ~90 s (30 s cut); test_netns_faults.py has a quick in-process one
@pytest.mark.parametrize("cut_s", [pytest.param(8.0, id="8s"), pytest.param(30.0, id="30s")])
def test_partition_of_agent_host_heals(procs, lab, tmp_path, cut_s):
    """Host B is unplugged for cut_s; the routers' lease outlasts it, so the world counts
    missed commands (lockstep timeouts) instead of failed robots, and the run resumes."""
    robots = 3
    # a 50 ms link paces the run at <= 10 ticks/s, so that it is still ticking when the cable is cut
    r = start_two_host_run(procs, lab, tmp_path, "part", robots=robots, max_ticks=200, lockstep_timeout=1.0,
                           router_lease_ms=int((cut_s * 2 + 40) * 1000), link_fault=FaultSpec(delay=0.05))
    # wait until the run ticks, then cut host B off
    time.sleep(6.0)
    assert r.world.poll() is None, "the run ended before the partition"
    lab.cut(lab.hosts[1], True)
    try:
        time.sleep(cut_s)
    finally:
        lab.cut(lab.hosts[1], False)
    res = finish(r, tmp_path)
    assert res["metrics"]["tick"] == 200 and res["ok"] is True
    assert res["metrics"]["failed"] == 0
    rt = res["runtime"]
    # the world waited out ~cut_s of lockstep timeouts, robot by robot
    assert rt["missed_cmds"] >= robots * int(cut_s / 1.0 * 0.5), rt
    assert rt["drop_latency_s"] == {}
    print("partition", cut_s, "s:", rt, res["timing"])
