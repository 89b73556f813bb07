"""msgpack codec with strict validation (DESIGN §4).

Each message encodes to a msgpack map ``{"v": SCHEMA_VERSION, "t": <type name>, ...fields}``.
:func:`decode` checks the version, the type, every field's type, finiteness of floats,
``|bearing| ≤ π``, ID ranges and list sizes, and raises :class:`DecodeError` — and nothing
else — on any violation.

>>> from swarm_msgs.messages import Command
>>> decode(encode(Command(robot_id=3, tick=7, vx=0.1)), Command)
Command(robot_id=3, tick=7, vx=0.1, vy=0.0)
>>> decode(b"\\xc1", Command)
Traceback (most recent call last):
...
swarm_msgs.codec.DecodeError: Command: not msgpack (FormatError)
"""

from __future__ import annotations

import math
from dataclasses import MISSING, fields
from typing import Any, Callable, TypeVar

import msgpack

from . import messages as m

__all__ = ["DecodeError", "encode", "decode", "decode_any", "MAX_BYTES"]

T = TypeVar("T")
MAX_BYTES = 4 * 1024 * 1024
_MAX_STR = 256
_MAX_BLOB_DEPTH = 8
_MAX_BLOB_ITEMS = 200_000
PI_TOL = math.pi + 1e-9


class DecodeError(ValueError):
    """A payload that is not a valid message of the expected type."""


# ----------------------------------------------------------------------------- checkers
Check = Callable[[str, Any], Any]


def _int(lo: int, hi: int) -> Check:
    def chk(name: str, v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise DecodeError(f"{name}: expected int, got {type(v).__name__}")
        if not lo <= v <= hi:
            raise DecodeError(f"{name}: {v} outside [{lo}, {hi}]")
        return v

    return chk


def _float(lo: float = -math.inf, hi: float = math.inf) -> Check:
    def chk(name: str, v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise DecodeError(f"{name}: expected number, got {type(v).__name__}")
        v = float(v)
        if not math.isfinite(v):
            raise DecodeError(f"{name}: not finite")
        if not lo <= v <= hi:
            raise DecodeError(f"{name}: {v} outside [{lo}, {hi}]")
        return v

    return chk


def _bool(name: str, v: Any) -> bool:
    if not isinstance(v, bool):
        raise DecodeError(f"{name}: expected bool")
    return v


def _str(choices: tuple[str, ...] | None = None) -> Check:
    def chk(name: str, v: Any) -> str:
        if not isinstance(v, str) or len(v) > _MAX_STR:
            raise DecodeError(f"{name}: expected a string of at most {_MAX_STR} chars")
        if choices is not None and v not in choices:
            raise DecodeError(f"{name}: {v!r} not one of {choices}")
        return v

    return chk


def _opt(inner: Check) -> Check:
    def chk(name: str, v: Any) -> Any:
        return None if v is None else inner(name, v)

    return chk


def _list(inner: Check, cap: int = m.MAX_LIST) -> Check:
    def chk(name: str, v: Any) -> tuple:
        if not isinstance(v, (list, tuple)):
            raise DecodeError(f"{name}: expected list")
        if len(v) > cap:
            raise DecodeError(f"{name}: {len(v)} items > cap {cap}")
        if inner is _bool:  # hot path (touch sectors): one type test per item, no labels
            if all(type(x) is bool for x in v):
                return tuple(v)
        return tuple(inner(f"{name}[{i}]", x) for i, x in enumerate(v))

    return chk


def _pair(a: Check, b: Check) -> Check:
    def chk(name: str, v: Any) -> tuple:
        if not isinstance(v, (list, tuple)) or len(v) != 2:
            raise DecodeError(f"{name}: expected a pair")
        return (a(name, v[0]), b(name, v[1]))

    return chk


def _num_dict(name: str, v: Any) -> dict[str, float]:
    if not isinstance(v, dict) or len(v) > 64:
        raise DecodeError(f"{name}: expected a map of at most 64 numbers")
    out = {}
    for k, x in v.items():
        if not isinstance(k, str) or len(k) > 64:
            raise DecodeError(f"{name}: bad key")
        out[k] = _float()(f"{name}.{k}", x)
    return out


def _blob_value(name: str, v: Any, depth: int = 0, budget: list[int] | None = None) -> Any:
    """JSON-like values only: no NaN/inf, bounded depth and item count."""
    budget = budget if budget is not None else [_MAX_BLOB_ITEMS]
    budget[0] -= 1
    if budget[0] < 0:
        raise DecodeError(f"{name}: more than {_MAX_BLOB_ITEMS} items")
    if depth > _MAX_BLOB_DEPTH:
        raise DecodeError(f"{name}: nested deeper than {_MAX_BLOB_DEPTH}")
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, int):
        return v
    if isinstance(v, float):
        if not math.isfinite(v):
            raise DecodeError(f"{name}: not finite")
        return v
    if isinstance(v, (list, tuple)):
        return [_blob_value(name, x, depth + 1, budget) for x in v]
    if isinstance(v, dict):
        out = {}
        for k, x in v.items():
            if not isinstance(k, (str, int)):
                raise DecodeError(f"{name}: map key of type {type(k).__name__}")
            out[k] = _blob_value(name, x, depth + 1, budget)
        return out
    raise DecodeError(f"{name}: unsupported value of type {type(v).__name__}")


def _blob_dict(name: str, v: Any) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise DecodeError(f"{name}: expected map")
    return _blob_value(name, v)


def _id_bearing_list(lo: int, hi: int, cap: int = m.MAX_LIST) -> Check:
    """Fast checker for ``[(id, bearing), ...]``: the hot path of every sensor frame."""

    def chk(name: str, v: Any) -> tuple:
        if not isinstance(v, (list, tuple)):
            raise DecodeError(f"{name}: expected list")
        if len(v) > cap:
            raise DecodeError(f"{name}: {len(v)} items > cap {cap}")
        out = []
        for k, p in enumerate(v):
            try:
                i, b = p
            except (TypeError, ValueError):
                raise DecodeError(f"{name}[{k}]: expected a pair") from None
            if type(i) is not int or not lo <= i <= hi:
                raise DecodeError(f"{name}[{k}]: id {i!r} outside [{lo}, {hi}]")
            tb = type(b)
            if tb is int:
                b = float(b)
            elif tb is not float:
                raise DecodeError(f"{name}[{k}]: expected number")
            if not -PI_TOL <= b <= PI_TOL:  # also false for NaN
                raise DecodeError(f"{name}[{k}]: bearing {b!r} outside [-pi, pi] or not finite")
            out.append((i, b))
        return tuple(out)

    return chk


_ID = _int(0, m.MAX_ROBOTS - 1)
_SEEN_ID = _int(0, m.MAX_ROBOTS)  # robots plus the base beacon
_LM_ID = _int(0, m.MAX_LANDMARKS)
_TICK = _int(0, 2**62)
_BEARING = _float(-PI_TOL, PI_TOL)
_NEIGHBOURS = _id_bearing_list(0, m.MAX_ROBOTS)
_LANDMARKS = _id_bearing_list(0, m.MAX_LANDMARKS)
_TOUCH = _list(_bool, 256)
_WAYPOINT = _id_bearing_list(0, m.MAX_LANDMARKS)

SPECS: dict[type, dict[str, Check]] = {
    m.Clock: {
        "tick": _TICK,
        "time": _float(0.0),
        "dt": _float(1e-6, 10.0),
        "live": _list(_ID),
        "realtime": _bool,
    },
    m.SensorFrame: {
        "robot_id": _ID,
        "tick": _TICK,
        "time": _float(0.0),
        "neighbours": _NEIGHBOURS,
        "touch": _TOUCH,
        "landmarks": _LANDMARKS,
        "compass": _opt(_BEARING),
        "deployed": _bool,
        "task_seq": _int(0, 2**62),
    },
    m.Command: {
        "robot_id": _ID,
        "tick": _TICK,
        "vx": _float(-100.0, 100.0),
        "vy": _float(-100.0, 100.0),
    },
    m.Observation: {
        "robot_id": _ID,
        "tick": _TICK,
        "neighbours": _NEIGHBOURS,
        "touch": _TOUCH,
        "landmarks": _LANDMARKS,
        "status": _str(m.STATUSES),
        "task_seq": _int(0, 2**62),
        "compass": _opt(_BEARING),
        "info": _num_dict,
    },
    m.Task: {
        "robot_id": _ID,
        "seq": _int(1, 2**62),
        "kind": _str(m.TASK_KINDS),
        "waypoints": _list(_WAYPOINT, 1024),
        "ids": _list(_int(0, m.MAX_LANDMARKS)),
        "params": _num_dict,
    },
    m.CoordAck: {
        "tick": _TICK,
        "seqs": _list(_pair(_ID, _int(1, 2**62))),
        "release": _list(_ID),
        "done": _bool,
        "success": _bool,
        "progress": _float(0.0, 1.0),
    },
    m.Blob: {"kind": _str(), "tick": _TICK, "data": _blob_dict},
    m.RegisterRequest: {"wanted": _int(-1, m.MAX_ROBOTS - 1), "host": _str()},
    m.RegisterReply: {
        "robot_id": _int(-1, m.MAX_ROBOTS - 1),
        "config": _blob_dict,
        "reason": _str(),
    },
}
_NAMES = {cls: cls.__name__ for cls in SPECS}
_BY_NAME = {cls.__name__: cls for cls in SPECS}
_FIELD_NAMES = {cls: [f.name for f in fields(cls)] for cls in SPECS}
_REQUIRED = {
    cls: [f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING]
    for cls in SPECS
}
# per type: (field, checker, label) with the labels formatted once, the allowed keys, and
# the defaults of optional fields (factories called per message)
_PLAN = {cls: tuple((f, chk, f"{_NAMES[cls]}.{f}") for f, chk in SPECS[cls].items()) for cls in SPECS}
_ALLOWED = {cls: frozenset(SPECS[cls]) | {"v", "t"} for cls in SPECS}
_DEFAULTS = {
    cls: [(f.name, f.default, f.default_factory) for f in fields(cls)
          if f.default is not MISSING or f.default_factory is not MISSING]
    for cls in SPECS
}
_PLAIN = {cls: not hasattr(cls, "__post_init__") and not hasattr(cls, "__slots__") for cls in SPECS}


def _np_default(v: Any) -> Any:
    """msgpack fallback for numpy scalars and arrays that slip into a message."""
    if hasattr(v, "tolist"):
        return v.tolist()
    raise TypeError(f"cannot encode {type(v).__name__}")


def encode(msg: Any) -> bytes:
    """Encode a message dataclass to msgpack bytes (with version and type tag)."""
    cls = type(msg)
    if cls not in SPECS:
        raise TypeError(f"not a wire message: {cls.__name__}")
    d: dict[str, Any] = {"v": m.SCHEMA_VERSION, "t": _NAMES[cls]}
    for name in _FIELD_NAMES[cls]:
        d[name] = getattr(msg, name)  # msgpack writes tuples as arrays
    return msgpack.packb(d, use_bin_type=True, default=_np_default)


def _unpack(data: Any, what: str) -> dict:
    if isinstance(data, memoryview):
        data = bytes(data)
    if not isinstance(data, (bytes, bytearray)):
        raise DecodeError(f"{what}: payload is not bytes")
    if len(data) > MAX_BYTES:
        raise DecodeError(f"{what}: payload of {len(data)} bytes > {MAX_BYTES}")
    try:
        obj = msgpack.unpackb(data, raw=False, strict_map_key=False)
    except Exception as exc:  # msgpack raises many types; all mean "malformed"
        raise DecodeError(f"{what}: not msgpack ({type(exc).__name__})") from None
    if not isinstance(obj, dict):
        raise DecodeError(f"{what}: not a msgpack map")
    if obj.get("v") != m.SCHEMA_VERSION:
        raise DecodeError(f"{what}: schema version {obj.get('v')!r} != {m.SCHEMA_VERSION}")
    return obj


def _build(cls: type[T], obj: dict) -> T:
    name = _NAMES[cls]
    if obj.get("t") != name:
        raise DecodeError(f"{name}: message type {obj.get('t')!r}")
    if not obj.keys() <= _ALLOWED[cls]:
        extra = set(obj) - _ALLOWED[cls]
        raise DecodeError(f"{name}: unknown fields {sorted(map(str, extra))[:5]}")
    kwargs = {}
    for fname, chk, label in _PLAN[cls]:
        if fname in obj:
            kwargs[fname] = chk(label, obj[fname])
    for f in _REQUIRED[cls]:
        if f not in kwargs:
            raise DecodeError(f"{name}: missing field {f!r}")
    if _PLAIN[cls]:
        # every field is validated above, so fill the frozen instance's __dict__ directly:
        # the same object the generated __init__ builds, at a third of its cost (the hot
        # path of every sensor frame and command)
        inst = object.__new__(cls)
        d = inst.__dict__
        for fname, default, factory in _DEFAULTS[cls]:
            if fname not in kwargs:
                d[fname] = default if factory is MISSING else factory()
        d.update(kwargs)
        return inst
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise DecodeError(f"{name}: {exc}") from None


def decode(data: Any, cls: type[T]) -> T:
    """Decode ``data`` as a message of type ``cls`` or raise :class:`DecodeError`."""
    if cls not in SPECS:
        raise TypeError(f"not a wire message: {cls!r}")
    try:
        return _build(cls, _unpack(data, _NAMES[cls]))
    except DecodeError:
        raise
    except Exception as exc:  # defensive: validation must never leak another type
        raise DecodeError(f"{_NAMES[cls]}: {type(exc).__name__}: {exc}") from None


def decode_any(data: Any) -> Any:
    """Decode a message whose type is given by its own tag."""
    obj = _unpack(data, "message")
    cls = _BY_NAME.get(obj.get("t"))  # type: ignore[arg-type]
    if cls is None:
        raise DecodeError(f"message: unknown type {obj.get('t')!r}")
    try:
        return _build(cls, obj)
    except DecodeError:
        raise
    except Exception as exc:
        raise DecodeError(f"{cls.__name__}: {type(exc).__name__}: {exc}") from None
