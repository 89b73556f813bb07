"""docker/: the compose file is well formed and every service runs a command the CLI accepts.

Each service's command (after the image's ``swarm`` entry point) is handed to that role's
own argparse parser, stopped right after parsing, so nothing starts; the files it names
inside the container are mapped back to the repository and loaded (scenario, Zenoh config).
``docker compose config`` / ``docker-compose config`` also run where installed.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import tomllib
from pathlib import Path
from typing import Any, Callable
from unittest import mock

import pytest

yaml = pytest.importorskip("yaml", reason="PyYAML parses the compose file")

ROOT = Path(__file__).resolve().parents[2]
DOCKER = ROOT / "docker"
COMPOSE = DOCKER / "compose.yaml"
ZENOH_DIR_IN_IMAGE = "/etc/swarm/zenoh"


class _Parsed(Exception):
    pass


def parse_only(main: Callable[[list[str]], int], argv: list[str]) -> argparse.Namespace:
    """Run ``main(argv)`` only as far as its argument parsing; raise SystemExit on bad argv."""
    orig = argparse.ArgumentParser.parse_args

    def parse_and_stop(self: argparse.ArgumentParser, args: Any = None, namespace: Any = None) -> Any:
        raise _Parsed(orig(self, args, namespace))

    with mock.patch.object(argparse.ArgumentParser, "parse_args", parse_and_stop):
        try:
            main(argv)
        except _Parsed as p:
            return p.args[0]
    raise AssertionError("main() returned without parsing its arguments")


@pytest.fixture(scope="module")
def compose() -> dict[str, Any]:
    return yaml.safe_load(COMPOSE.read_text())


def host_path(compose: dict[str, Any], service: dict[str, Any], path: str) -> Path:
    """Where a file the container sees lives in the repository (bind mounts and image COPYs)."""
    if path.startswith(ZENOH_DIR_IN_IMAGE + "/"):
        return DOCKER / "zenoh" / path[len(ZENOH_DIR_IN_IMAGE) + 1:]
    for v in service.get("volumes", []):
        src, dst = v.split(":")[:2]
        if src.startswith(".") and path == dst:
            return (COMPOSE.parent / src).resolve()
    raise AssertionError(f"{path} is neither copied into the image nor bind-mounted")


def test_compose_structure(compose):
    services = compose["services"]
    assert {"router", "world", "coordinator", "agent"} <= set(services)
    named_volumes = set(compose.get("volumes", {}))
    for name, s in services.items():
        assert "image" in s or "build" in s, name
        assert isinstance(s.get("command"), list) and s["command"], name
        for v in s.get("volumes", []):
            src = v.split(":")[0]
            assert src.startswith((".", "/")) or src in named_volumes, (name, v)
            if src.startswith("."):
                assert (COMPOSE.parent / src).exists(), (name, v)
        for dep in s.get("depends_on", []):
            assert dep in services, (name, dep)
    assert services["agent"]["deploy"]["replicas"] >= 1
    assert "runs" in named_volumes
    # every run process writes into the shared runs volume
    assert any(v.startswith("runs:/runs") for v in services["world"]["volumes"])


def test_every_service_command_is_accepted_by_the_cli(compose):
    from swarm_runtime.bus import bus_config_from_args, zenoh_config
    from swarm_runtime.cli import ROLES
    from swarm_runtime.scenario import load_scenario

    services = compose["services"]
    router_cmd = services["router"]["command"]
    listen = router_cmd[router_cmd.index("--listen") + 1]
    port = re.fullmatch(r"tcp/0\.0\.0\.0:(\d+)", listen)
    assert port, listen
    for name, s in services.items():
        role, *argv = s["command"]
        assert role in ROLES, (name, role)
        mod = __import__(ROLES[role][0], fromlist=["main"])
        ns = parse_only(mod.main, argv)
        mode = "router" if role == "router" else "client"
        for ep in ns.connect:  # clients reach the router service by its name
            assert ep == f"tcp/router:{port.group(1)}", (name, ep)
        if getattr(ns, "zenoh_config", ""):
            ns.zenoh_config = str(host_path(compose, s, ns.zenoh_config))
        zenoh_config(bus_config_from_args(ns, mode=mode))  # zenoh accepts every key
        if getattr(ns, "scenario", None):
            sc = load_scenario(str(host_path(compose, s, ns.scenario)))
            if role == "world":
                assert sc["robots"]["count"] == services["agent"]["deploy"]["replicas"]
                assert sc["run"]["coordinator"] is True  # the coordinator service takes part
        if role == "agent":
            assert ns.robot_id == -1  # replicas take their IDs from the world's register queryable
        if role in ("world", "coordinator", "agent"):
            assert ns.run == "compose"


def test_a_bad_command_is_caught():
    from swarm_agents.node import main

    with pytest.raises(SystemExit):
        parse_only(main, ["--run", "compose", "--no-such-flag"])
    with pytest.raises(SystemExit):
        parse_only(main, [])  # --run is required


def test_dockerfile_builds_one_image_for_every_role():
    text = (DOCKER / "Dockerfile").read_text()
    assert re.search(r"^FROM python:3\.11-slim$", text, re.M)
    assert re.search(r'^ENTRYPOINT \["swarm"\]$', text, re.M)
    packages = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]["find"]["include"]
    for pkg in (p.rstrip("*") for p in packages):
        assert re.search(rf"^COPY {pkg} \./{pkg}$", text, re.M), f"{pkg} is not copied into the image"
    assert "COPY docker/zenoh /etc/swarm/zenoh" in text


def test_zenoh_config_files_are_json_zenoh_accepts():
    from swarm_runtime.bus import BusConfig, zenoh_config

    files = sorted((DOCKER / "zenoh").glob("*.json"))
    assert files
    for f in files:
        json.loads(f.read_text())
        zenoh_config(BusConfig(mode="router" if f.name.startswith("router") else "client", config_file=str(f)))


@pytest.mark.parametrize("cmd", [["docker", "compose"], ["docker-compose"]], ids=["compose-v2", "compose-v1"])
def test_compose_config_validates(cmd):
    if shutil.which(cmd[0]) is None:
        pytest.skip(f"{cmd[0]} is not installed")
    if cmd == ["docker", "compose"]:
        probe = subprocess.run(cmd + ["version"], capture_output=True, text=True, timeout=30)
        if probe.returncode != 0:
            pytest.skip("the docker compose plugin is not installed")
    p = subprocess.run(cmd + ["-f", str(COMPOSE), "config", "--quiet"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
