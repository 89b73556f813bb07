"""Saving and loading a built landmark complex with its bearing lookup table (BLT).

The saved form is JSON: ``{"format": "landmark-complex", "version": 1, "free_simplices":
[[ids]...], "blt": [{"ids": [...], "bearings": [...]}...]}`` (bearings in radians, world
frame). Loading replays the BLT rows through Algorithm 8 (``add_observation``), which
rebuilds the complex (the closure of the free simplices) and its BLT from the observations
alone; exploitation (Fig 5.12) then plans on it.

:func:`complex_to_dict` / :func:`complex_from_dict` are pure; :func:`save_complex` and
:func:`load_complex` are the only functions here that touch files.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Callable, Mapping

__all__ = [
    "ComplexFileError",
    "FORMAT",
    "free_simplices",
    "complex_to_dict",
    "complex_from_dict",
    "save_complex",
    "load_complex",
]

FORMAT = "landmark-complex"


class ComplexFileError(ValueError):
    """A saved landmark complex that cannot be read (names the file and the bad field)."""


def free_simplices(lc: Any) -> list[frozenset]:
    """The free simplices of a landmark complex, sorted for determinism."""
    return sorted((frozenset(s) for s in lc.free_simplices()), key=lambda s: (len(s), sorted(s)))


def complex_to_dict(lc: Any, free_only: bool = True) -> dict[str, Any]:
    """JSON-ready dict of a landmark complex: free simplices and BLT (world-frame bearings).

    With ``free_only`` (default) the BLT keeps the rows of the free simplices only: they span
    the complex (every simplex is a face of one) and are the nodes of the navigation graph, so
    exploitation needs nothing else, and the document stays small enough to publish.
    """
    blt_all = lc.blt
    keys = free_simplices(lc) if free_only else sorted(blt_all, key=lambda s: (len(s), sorted(s)))
    blt = []
    for ids in keys:
        bear = blt_all[ids]
        row = sorted(int(k) for k in bear)
        blt.append({"ids": row, "bearings": [round(float(bear[k]), 6) for k in row]})
    return {
        "format": FORMAT,
        "version": 1,
        "free_simplices": [sorted(int(i) for i in s) for s in free_simplices(lc)],
        "blt": blt,
    }


def complex_from_dict(d: Mapping[str, Any], factory: Callable[[], Any], source: str = "<dict>") -> Any:
    """Rebuild a landmark complex by replaying the saved BLT (Algorithm 8).

    Raises
    ------
    ComplexFileError
        When ``format`` or the BLT entries are malformed.
    """
    if d.get("format") != FORMAT:
        raise ComplexFileError(f"{source}: field 'format' is {d.get('format')!r}, expected {FORMAT!r}")
    blt = d.get("blt")
    if not isinstance(blt, list) or not blt:
        raise ComplexFileError(f"{source}: field 'blt' must be a non-empty list of observations")
    lc = factory()
    for i, e in enumerate(blt):
        try:
            ids = [int(x) for x in e["ids"]]
            bear = [float(x) for x in e["bearings"]]
        except (KeyError, TypeError, ValueError) as exc:
            raise ComplexFileError(f"{source}: blt[{i}] needs integer 'ids' and numeric 'bearings' ({exc})") from None
        if len(ids) != len(bear) or not ids or not all(math.isfinite(b) for b in bear):
            raise ComplexFileError(f"{source}: blt[{i}] has {len(ids)} ids and {len(bear)} bearings (must match, finite)")
        lc.add_observation(dict(zip(ids, bear)))
    return lc


def save_complex(path: str | Path, lc_or_dict: Any) -> None:
    """Write a complex (or the dict of :func:`complex_to_dict`) as JSON, atomically."""
    d = lc_or_dict if isinstance(lc_or_dict, Mapping) else complex_to_dict(lc_or_dict)
    p = Path(path)
    tmp = p.with_suffix(p.suffix + ".tmp")
    tmp.write_text(json.dumps(d))
    tmp.replace(p)


def load_complex(path: str | Path, factory: Callable[[], Any] | None = None) -> Any:
    """Read a saved complex and rebuild it (default: ``LandmarkComplex``).

    Raises
    ------
    ComplexFileError
        Missing file, not JSON, or malformed content.
    """
    p = Path(path)
    try:
        d = json.loads(p.read_text())
    except FileNotFoundError:
        raise ComplexFileError(f"{p}: no such file; pass the JSON saved by an exploration run") from None
    except (OSError, ValueError) as exc:
        raise ComplexFileError(f"{p}: not a JSON landmark complex ({exc})") from None
    if not isinstance(d, Mapping):
        raise ComplexFileError(f"{p}: top level must be an object with 'format' and 'blt'")
    if factory is None:
        from coordinator.topology.landmark_complex import LandmarkComplex

        factory = LandmarkComplex
    return complex_from_dict(d, factory, str(p))
