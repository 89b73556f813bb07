"""A minimal reader for the flat YAML of ROS map_server map files.

ROS map files are one ``key: value`` per line with scalars and flow lists
(``origin: [-10.0, -10.0, 0.0]``). This reader handles exactly that, plus flow mappings
(``spots: {source: [1, 2]}``), quoted strings and ``#`` comments, so the project needs no
YAML dependency. Nested block mappings are not supported.

>>> parse_flat_yaml("image: map.pgm\\nresolution: 0.05  # m\\norigin: [-1, 2.5, 0.0]\\nnegate: 0")
{'image': 'map.pgm', 'resolution': 0.05, 'origin': [-1, 2.5, 0.0], 'negate': 0}
>>> parse_flat_yaml("spots: {source: [1, 2], base: [0.5, 2]}")
{'spots': {'source': [1, 2], 'base': [0.5, 2]}}
"""

from __future__ import annotations

from typing import Any

__all__ = ["parse_flat_yaml"]


def _strip_comment(line: str) -> str:
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i]
    return line


def _split_top(text: str) -> list[str]:
    parts, depth, quote, cur = [], 0, "", []
    for ch in text:
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append("".join(cur))
            cur = []
            continue
        cur.append(ch)
    if "".join(cur).strip():
        parts.append("".join(cur))
    return parts


def _scalar(text: str) -> Any:
    t = text.strip()
    if len(t) >= 2 and t[0] == t[-1] and t[0] in "'\"":
        return t[1:-1]
    low = t.lower()
    if low in ("true", "yes", "on"):
        return True
    if low in ("false", "no", "off"):
        return False
    if low in ("null", "~", ""):
        return None
    for cast in (int, float):
        try:
            return cast(t)
        except ValueError:
            pass
    return t


def _value(text: str) -> Any:
    t = text.strip()
    if t.startswith("["):
        if not t.endswith("]"):
            raise ValueError(f"unclosed list {t!r}")
        return [_value(p) for p in _split_top(t[1:-1])]
    if t.startswith("{"):
        if not t.endswith("}"):
            raise ValueError(f"unclosed mapping {t!r}")
        out = {}
        for item in _split_top(t[1:-1]):
            key, sep, val = item.partition(":")
            if not sep:
                raise ValueError(f"mapping item {item.strip()!r} has no ':'")
            out[str(_scalar(key))] = _value(val)
        return out
    return _scalar(t)


def parse_flat_yaml(text: str) -> dict[str, Any]:
    """Parse ``key: value`` lines into a dict.

    Raises
    ------
    ValueError
        On a line that is not ``key: value`` or an unclosed list or mapping.
    """
    out: dict[str, Any] = {}
    for n, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).rstrip()
        if not line.strip() or line.strip() in ("---", "..."):
            continue
        if line[0].isspace():
            raise ValueError(f"line {n}: nested YAML is not supported ({raw.strip()!r}); use flow style")
        key, sep, val = line.partition(":")
        if not sep or not key.strip():
            raise ValueError(f"line {n} is not 'key: value' ({raw.strip()!r})")
        out[str(_scalar(key))] = _value(val)
    return out
