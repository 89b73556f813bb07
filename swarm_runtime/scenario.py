"""Scenario files (TOML): loading, validation with field names, defaults, and saving.

A scenario names a map, the sensing parameters, the robots, the mission and its
parameters, the seed and the time mode. Built-in scenarios live in
``swarm_runtime/scenarios/<name>.toml``; ``swarm run NAME`` or ``swarm run path.toml``.

>>> s = resolve({"run": {"mission": "disperse"}, "map": {"name": "quick-room"}})
>>> s["robots"]["count"], s["sensing"]["n_touch"]
(20, 8)
>>> resolve({"run": {"mission": "disperse"}, "map": {"name": "x"}, "robots": {"count": -1}})
Traceback (most recent call last):
...
swarm_runtime.scenario.ScenarioError: robots.count: must be an integer in [1, 4095], got -1
"""

from __future__ import annotations

import copy
import math
import os
import tomllib
from pathlib import Path
from typing import Any, Mapping

__all__ = ["ScenarioError", "load_scenario", "resolve", "dump_toml", "builtin_names", "DEFAULTS"]

SCENARIO_DIR = Path(__file__).with_name("scenarios")


class ScenarioError(ValueError):
    """A scenario that cannot run; the message names the field and the fix."""


DEFAULTS: dict[str, dict[str, Any]] = {
    "run": {
        "name": "",
        "mission": "disperse",
        "seed": 1,
        "max_ticks": 2000,
        "dt": 0.1,
        "realtime": False,
        "lockstep_timeout": 5.0,
        "startup_timeout": 60.0,
        "coordinator": True,
        "truth_every": 10,
    },
    "map": {"name": "", "file": "", "params": {}},
    "robots": {"count": 20, "radius": 0.05, "max_speed": 0.3, "initial": "depot", "rest_mass": 1.0},  # or cluster, scatter
    "sensing": {
        "r_v": 1.0,
        "sigma": math.pi / 72,
        "n_touch": 8,
        "compass": False,
        "landmark_range": 1.0,
        "landmark_delta": 0.0,
        "p_miss": 0.0,
        "p_confuse": 0.0,
    },
    "mission": {},
}

_TYPES: dict[str, dict[str, tuple[type | tuple[type, ...], Any]]] = {
    "run": {
        "name": (str, None),
        "mission": (str, None),
        "seed": (int, (0, 2**63 - 1)),
        "max_ticks": (int, (1, 10**9)),
        "dt": ((int, float), (1e-4, 10.0)),
        "realtime": (bool, None),
        "lockstep_timeout": ((int, float), (0.01, 600.0)),
        "startup_timeout": ((int, float), (1.0, 3600.0)),
        "coordinator": (bool, None),
        "truth_every": (int, (1, 10**6)),
    },
    "map": {"name": (str, None), "file": (str, None), "params": (dict, None)},
    "robots": {
        "count": (int, (1, 4095)),
        "radius": ((int, float), (1e-3, 10.0)),
        "max_speed": ((int, float), (1e-4, 100.0)),
        "initial": (str, ("depot", "cluster", "scatter")),
        "rest_mass": ((int, float), (1.0, 1e6)),
    },
    "sensing": {
        "r_v": ((int, float), (1e-3, 1e3)),
        "sigma": ((int, float), (0.0, 1.0)),
        "n_touch": (int, (1, 256)),
        "compass": (bool, None),
        "landmark_range": ((int, float), (1e-3, 1e3)),
        "landmark_delta": ((int, float), (0.0, 1e3)),
        "p_miss": ((int, float), (0.0, 1.0)),
        "p_confuse": ((int, float), (0.0, 1.0)),
    },
}


def builtin_names() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def _check(section: str, key: str, value: Any) -> Any:
    typ, rng = _TYPES[section][key]
    what = f"{section}.{key}"
    if isinstance(value, bool) and typ is not bool and bool not in (typ if isinstance(typ, tuple) else (typ,)):
        raise ScenarioError(f"{what}: expected {_tname(typ)}, got a boolean")
    if not isinstance(value, typ):
        raise ScenarioError(f"{what}: expected {_tname(typ)}, got {type(value).__name__} {value!r}")
    if isinstance(rng, tuple) and len(rng) == 2 and all(isinstance(x, (int, float)) for x in rng):
        lo, hi = rng
        if isinstance(value, float) and not math.isfinite(value) or not lo <= value <= hi:
            kind = "an integer" if typ is int else "a number"
            raise ScenarioError(f"{what}: must be {kind} in [{lo}, {hi}], got {value!r}")
    elif isinstance(rng, tuple) and value not in rng:
        raise ScenarioError(f"{what}: must be one of {', '.join(rng)}, got {value!r}")
    return float(value) if typ == (int, float) else value


def _tname(typ: type | tuple[type, ...]) -> str:
    if typ == (int, float):
        return "a number"
    return {int: "an integer", str: "a string", bool: "true/false", dict: "a table"}.get(typ, str(typ))  # type: ignore[arg-type]


def resolve(raw: Mapping[str, Any], overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Validate a scenario mapping and fill in defaults.

    Parameters
    ----------
    raw : Mapping
        Parsed TOML.
    overrides : Mapping, optional
        ``"section.key" -> value`` applied after parsing (command-line flags).

    Raises
    ------
    ScenarioError
        Naming the first bad field.
    """
    if not isinstance(raw, Mapping):
        raise ScenarioError("scenario: expected a table at the top level")
    unknown = set(raw) - set(DEFAULTS)
    if unknown:
        raise ScenarioError(f"{sorted(unknown)[0]}: unknown section (expected one of {', '.join(DEFAULTS)})")
    out = copy.deepcopy(DEFAULTS)
    for section, values in raw.items():
        if not isinstance(values, Mapping):
            raise ScenarioError(f"{section}: expected a table")
        if section == "mission":
            out["mission"] = dict(values)
            continue
        for key, value in values.items():
            if key not in _TYPES[section]:
                raise ScenarioError(f"{section}.{key}: unknown field (known: {', '.join(_TYPES[section])})")
            out[section][key] = _check(section, key, value)
    for dotted, value in (overrides or {}).items():
        section, key = dotted.split(".", 1)
        if section == "mission":
            out["mission"][key] = value
        else:
            out[section][key] = _check(section, key, value)
    if not out["map"]["name"] and not out["map"]["file"]:
        raise ScenarioError("map: give map.name (a catalogue map, see `swarm maps list`) or map.file")
    if not out["run"]["mission"]:
        raise ScenarioError("run.mission: missing")
    return out


def load_scenario(spec: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Load a built-in scenario by name or a TOML file by path, validated and resolved.

    Relative ``map.file`` paths are resolved against the scenario file's folder.
    """
    path = Path(spec)
    if not path.suffix and (SCENARIO_DIR / f"{spec}.toml").exists():
        path = SCENARIO_DIR / f"{spec}.toml"
    if not path.exists():
        names = ", ".join(builtin_names())
        raise ScenarioError(f"{spec}: no such scenario file or built-in scenario (built-ins: {names})")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read ({exc.strerror})") from None
    out = resolve(raw, overrides)
    if not out["run"]["name"]:
        out["run"]["name"] = path.stem
    f = out["map"]["file"]
    if f and not os.path.isabs(f):
        out["map"]["file"] = str((path.parent / f).resolve())
    return out


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf") if not math.isnan(v) else "nan"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else _toml_value(k)


def dump_toml(scenario: Mapping[str, Mapping[str, Any]]) -> str:
    """Write a resolved scenario as TOML (round-trips through :func:`tomllib.loads`)."""
    lines: list[str] = []
    for section, values in scenario.items():
        lines.append(f"[{section}]")
        for k, v in values.items():
            lines.append(f"{_key(k)} = {_toml_value(v)}")
        lines.append("")
    return "\n".join(lines)
