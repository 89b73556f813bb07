"""The sensing contract is enforced in the code: who may import what (DESIGN §2, §7)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PURE = ["coordinator/topology", "coordinator/coverage", "coordinator/mapping", "coordinator/exploration",
        "coordinator/pursuit", "swarm_agents/controllers", "swarm_agents/behaviours", "swarm_msgs", "swarm_maps"]


def imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def files(*dirs: str) -> list[Path]:
    return [p for d in dirs for p in (ROOT / d).rglob("*.py")]


@pytest.mark.parametrize("path", files("coordinator", "swarm_agents"), ids=lambda p: str(p.relative_to(ROOT)))
def test_agents_and_coordinator_never_import_the_world(path):
    bad = {m for m in imports(path) if m == "world_server" or m.startswith("world_server.")}
    assert not bad, f"{path} imports {bad}: ground truth must not reach agents or the coordinator"


@pytest.mark.parametrize("path", [p for p in files(*PURE) if p.name not in ("cli.py", "__main__.py")],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_pure_modules_do_no_io(path):
    """Command-line entry points (cli.py, __main__.py) are the only I/O in these packages."""
    bad = {m for m in imports(path) if m.split(".")[0] in ("zenoh", "rerun", "swarm_runtime", "subprocess", "socket")}
    assert not bad, f"{path} imports {bad}: keep I/O in node modules"


def _key_literals(path: Path) -> list[int]:
    """Lines of string literals (not docstrings) that spell a key starting with ``swarm/``."""
    tree = ast.parse(path.read_text())
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                docs.add(id(first.value))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            if node.value.startswith("swarm/"):
                out.append(node.lineno)
        elif isinstance(node, ast.JoinedStr) and node.values:
            v = node.values[0]
            if isinstance(v, ast.Constant) and isinstance(v.value, str) and v.value.startswith("swarm/"):
                out.append(node.lineno)
    return out


def test_keys_are_built_in_one_place():
    offenders = {}
    for p in files("swarm_runtime", "world_server", "swarm_agents", "coordinator"):
        lines = _key_literals(p)
        if lines:
            offenders[str(p.relative_to(ROOT))] = lines
    assert offenders == {}, f"build keys with swarm_msgs.Keys: {offenders}"
