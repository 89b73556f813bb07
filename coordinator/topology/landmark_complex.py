"""Landmark complex, bearing look-up table and navigation graph (Algorithm 8, §5.2.2).

Dissertation §2.1.3, §5.2.2 and Algorithm 8 (R. Ramaithitima, after Ghrist et al.): every
observation S_i (the set of landmarks a robot sees) inserts the simplex S_i and all its
faces into the landmark complex L, and the bearing look-up table BLT keeps a snapshot of the
bearings theta_i measured when S_i was seen. The free simplices (observed sets that are a
face of no other observed set) are the vertices of the navigation graph; two of them are
joined when they share at least n_l landmarks, with weight W = 1 / (|S_i ∩ S_j| - 1)
(eq. 5.1). The observation complex is the Dowker dual: observations are its vertices and a
set of observations spans a simplex when they share a landmark.

Bearings are world-frame angles in radians (a compass is assumed in chapter 5), wrapped to
[-pi, pi). Several sightings of the same set are averaged on the circle by default (the
text allows "the average of multiple measurements to reduce the noise").

>>> lc = LandmarkComplex()
>>> lc.add_observation({1: 0.0, 2: 1.0, 3: 2.0})
frozenset({1, 2, 3})
>>> lc.add_observation({3: -2.0, 4: -1.0})
frozenset({3, 4})
>>> lc.complex.f_vector(), len(lc.free_simplices())
([4, 4, 1], 2)
"""

from __future__ import annotations

import json
import logging
import math
import numbers
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from typing import Any

import networkx as nx

from .complex import SimplicialComplex
from .errors import InvalidInput, LandmarkFileError

__all__ = ["LandmarkComplex", "wrap_angle"]

logger = logging.getLogger(__name__)

FORMAT = "landmark_complex"
VERSION = 1
POLICIES = ("mean", "first", "last")


def wrap_angle(a: float) -> float:
    """Wrap an angle [rad] to [-pi, pi) (the §5.1 bearing range)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _json_id(robot: Hashable) -> int | str:
    """A robot ID as JSON can hold it (numpy integers become int)."""
    return int(robot) if isinstance(robot, numbers.Integral) else str(robot)


@dataclass
class _Entry:
    """BLT row: per-landmark bearing state of one observed simplex."""

    cos: dict[int, float] = field(default_factory=dict)
    sin: dict[int, float] = field(default_factory=dict)
    count: int = 0
    observers: list[Hashable] = field(default_factory=list)


class LandmarkComplex:
    """Landmark complex L built from observations, with its BLT (Algorithm 8).

    Parameters
    ----------
    max_dim : int or None, optional
        Dimension at which ``complex`` is truncated (default 2: enough for beta_0 and
        beta_1, and a robot seeing 12 landmarks would otherwise add 4095 simplices). The
        observed simplices themselves are kept whole for the BLT and the free simplices.
    blt_policy : {"mean", "first", "last"}, optional
        Which bearings the BLT keeps for a set seen several times: the circular mean
        (default), the first or the last snapshot.

    References
    ----------
    .. [1] R. Ramaithitima, dissertation §2.1.3, §5.2.2, Algorithm 8 and eq. 5.1.

    Examples
    --------
    >>> lc = LandmarkComplex()
    >>> _ = lc.add_observation({1: 0.1, 2: 0.2}, robot=7)
    >>> _ = lc.add_observation({1: 0.3, 2: 0.2}, robot=8)
    >>> round(lc.blt[frozenset({1, 2})][1], 6)
    0.2
    >>> lc.observers(frozenset({1, 2}))
    [7, 8]
    """

    def __init__(self, max_dim: int | None = 2, blt_policy: str = "mean") -> None:
        if blt_policy not in POLICIES:
            raise InvalidInput(f"blt_policy={blt_policy!r}: use one of {POLICIES}")
        self.max_dim = max_dim
        self.blt_policy = blt_policy
        self._complex = SimplicialComplex(max_dim=max_dim)
        self._obs: dict[frozenset[int], _Entry] = {}
        self._free: list[frozenset[int]] | None = None

    # ------------------------------------------------------------------ Algorithm 8
    def add_observation(self, bearings: Mapping[int, float], robot: Hashable | None = None) -> frozenset[int] | None:
        """UpdateLC(S_i, theta_i): insert the observed simplex and record its bearings.

        Parameters
        ----------
        bearings : Mapping[int, float]
            Landmark ID -> world-frame bearing [rad] of one snapshot; the keys are S_i.
        robot : hashable, optional
            ID of the observing robot (kept as provenance).

        Returns
        -------
        frozenset or None
            The simplex S_i, or None for an empty observation (nothing is inserted).

        Raises
        ------
        InvalidInput
            If a landmark ID is not an int or a bearing is not a finite number.
        """
        if not isinstance(bearings, Mapping):
            raise InvalidInput(f"bearings must map landmark ID -> bearing [rad], got {type(bearings).__name__}")
        clean: dict[int, float] = {}
        for lid, b in bearings.items():
            if isinstance(lid, bool) or not isinstance(lid, numbers.Integral):
                raise InvalidInput(f"landmark ID {lid!r} is not an integer")
            if isinstance(b, bool) or not isinstance(b, numbers.Real) or not math.isfinite(b):
                raise InvalidInput(f"bearing {b!r} of landmark {lid} is not a finite angle [rad]")
            clean[int(lid)] = wrap_angle(float(b))
        if not clean:
            return None
        s = frozenset(clean)
        entry = self._obs.get(s)
        if entry is None:
            entry = self._obs[s] = _Entry()
            self._complex.add(sorted(s))
            self._free = None
        if self.blt_policy == "mean":
            for lid, b in clean.items():
                entry.cos[lid] = entry.cos.get(lid, 0.0) + math.cos(b)
                entry.sin[lid] = entry.sin.get(lid, 0.0) + math.sin(b)
        elif self.blt_policy == "last" or entry.count == 0:
            entry.cos = {lid: math.cos(b) for lid, b in clean.items()}
            entry.sin = {lid: math.sin(b) for lid, b in clean.items()}
        entry.count += 1
        if robot is not None and robot not in entry.observers:
            entry.observers.append(robot)
        return s

    @property
    def complex(self) -> SimplicialComplex:
        """The landmark complex L (vertices = landmark IDs), truncated at ``max_dim``."""
        return self._complex

    @property
    def blt(self) -> dict[frozenset[int], dict[int, float]]:
        """Bearing look-up table: observed simplex -> {landmark ID: bearing [rad]}."""
        return {
            s: {lid: wrap_angle(math.atan2(e.sin[lid], e.cos[lid])) for lid in sorted(s)} for s, e in self._obs.items()
        }

    def observed_simplices(self) -> list[frozenset[int]]:
        """Every distinct observed set S_i, in first-seen order."""
        return list(self._obs)

    def observation_count(self, simplex: frozenset[int]) -> int:
        """How many snapshots of exactly ``simplex`` were recorded (0 if never)."""
        e = self._obs.get(frozenset(simplex))
        return e.count if e else 0

    def observers(self, simplex: frozenset[int]) -> list[Hashable]:
        """Robots that observed exactly ``simplex``, in first-seen order."""
        e = self._obs.get(frozenset(simplex))
        return list(e.observers) if e else []

    # ------------------------------------------------------------------ §5.2.2
    def free_simplices(self) -> list[frozenset[int]]:
        """Free simplices: observed sets that are a face of no other simplex of L.

        Returns
        -------
        list of frozenset
            V_G of §5.2.2, in first-seen order.

        Examples
        --------
        >>> lc = LandmarkComplex()
        >>> for obs in ({1: 0.0, 2: 0.0}, {1: 0.0, 2: 0.0, 3: 0.0}, {3: 0.0, 4: 0.0}):
        ...     _ = lc.add_observation(obs)
        >>> [sorted(s) for s in lc.free_simplices()]
        [[1, 2, 3], [3, 4]]
        """
        if self._free is None:
            by_landmark: dict[int, list[frozenset[int]]] = {}
            for s in self._obs:
                for lid in s:
                    by_landmark.setdefault(lid, []).append(s)
            free = []
            for s in self._obs:
                rare = min(s, key=lambda lid: len(by_landmark[lid]))
                if not any(len(t) > len(s) and s < t for t in by_landmark[rare]):
                    free.append(s)
            self._free = free
        return list(self._free)

    def navigation_graph(self, n_l: int = 2) -> nx.Graph:
        """Navigation graph G of §5.2.2 over the free simplices.

        Parameters
        ----------
        n_l : int, optional
            Landmarks two observations must share for an edge (default 2, holonomic robots).

        Returns
        -------
        networkx.Graph
            Nodes: free simplices (attribute ``bearings``: their BLT row). Edges between free
            simplices with ``|S_i ∩ S_j| >= n_l``, with attributes ``weight`` =
            1 / (|S_i ∩ S_j| - 1) (eq. 5.1), ``shared`` (the frozenset of common landmarks)
            and ``n_shared`` (its size).

        Raises
        ------
        InvalidInput
            If ``n_l < 2`` (eq. 5.1 is undefined for a single shared landmark).

        Examples
        --------
        >>> lc = LandmarkComplex()
        >>> _ = lc.add_observation({1: 0.0, 2: 0.5, 3: 1.0})
        >>> _ = lc.add_observation({2: 0.0, 3: 0.5, 4: 1.0})
        >>> G = lc.navigation_graph()
        >>> [(d["n_shared"], d["weight"]) for _, _, d in G.edges(data=True)]
        [(2, 1.0)]
        """
        if isinstance(n_l, bool) or not isinstance(n_l, int) or n_l < 2:
            raise InvalidInput(f"n_l={n_l!r}: use an integer >= 2 (eq. 5.1 needs |Si ∩ Sj| >= 2)")
        free = self.free_simplices()
        blt = self.blt
        G = nx.Graph()
        for s in free:
            G.add_node(s, bearings=blt[s])
        by_landmark: dict[int, list[int]] = {}
        for i, s in enumerate(free):
            for lid in s:
                by_landmark.setdefault(lid, []).append(i)
        shared: dict[tuple[int, int], int] = {}
        for members in by_landmark.values():
            for x in range(len(members)):
                for y in range(x + 1, len(members)):
                    key = (members[x], members[y])
                    shared[key] = shared.get(key, 0) + 1
        for (i, j), k in shared.items():
            if k >= n_l:
                common = free[i] & free[j]
                G.add_edge(free[i], free[j], weight=1.0 / (k - 1), shared=common, n_shared=k)
        return G

    def observation_complex(self, max_dim: int | None = 2, free_only: bool = True) -> SimplicialComplex:
        """Observation complex (Dowker dual of L, §2.1.3).

        Parameters
        ----------
        max_dim : int or None, optional
            Truncation dimension (default 2).
        free_only : bool, optional
            Use only the free simplices as observations (default True; dropping an
            observation contained in another one leaves the homotopy type unchanged).

        Returns
        -------
        SimplicialComplex
            Vertices are observations (frozensets of landmark IDs); for every landmark the
            observations that contain it span a simplex.

        Examples
        --------
        >>> lc = LandmarkComplex()
        >>> for obs in ({1: 0.0, 2: 0.0}, {2: 0.0, 3: 0.0}, {3: 0.0, 1: 0.0}):
        ...     _ = lc.add_observation(obs)
        >>> lc.observation_complex().f_vector()
        [3, 3]
        """
        obs = self.free_simplices() if free_only else self.observed_simplices()
        K = SimplicialComplex(max_dim=max_dim)
        by_landmark: dict[int, list[frozenset[int]]] = {}
        for s in obs:
            K.add([s])
            for lid in sorted(s):
                by_landmark.setdefault(lid, []).append(s)
        for members in by_landmark.values():
            K.add(members)
        return K

    # ------------------------------------------------------------------ JSON
    def to_json(self) -> str:
        """JSON document with every observed simplex, its BLT row, count and observers."""
        rows = []
        for s, e in self._obs.items():
            ids = sorted(s)
            rows.append(
                {
                    "landmarks": ids,
                    "cos": [e.cos[i] for i in ids],
                    "sin": [e.sin[i] for i in ids],
                    "count": e.count,
                    "observers": [_json_id(o) for o in e.observers if isinstance(o, (numbers.Integral, str))],
                }
            )
        doc = {"format": FORMAT, "version": VERSION, "max_dim": self.max_dim, "blt_policy": self.blt_policy}
        doc["observations"] = rows
        return json.dumps(doc)

    @classmethod
    def from_json(cls, text: str) -> LandmarkComplex:
        """Rebuild a landmark complex written by :meth:`to_json`.

        Raises
        ------
        LandmarkFileError
            If the text is not JSON or a field is missing or malformed.

        Examples
        --------
        >>> lc = LandmarkComplex()
        >>> _ = lc.add_observation({5: 1.0, 6: -1.0}, robot=1)
        >>> back = LandmarkComplex.from_json(lc.to_json())
        >>> back.blt == lc.blt, back.complex == lc.complex
        (True, True)
        """
        try:
            doc = json.loads(text)
        except (TypeError, ValueError) as exc:
            raise LandmarkFileError(f"landmark complex: not a JSON document ({exc}); pass to_json() output") from exc
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise LandmarkFileError(f"landmark complex: field 'format' must be {FORMAT!r}")
        if doc.get("version") != VERSION:
            raise LandmarkFileError(f"landmark complex: field 'version' must be {VERSION}, got {doc.get('version')!r}")
        max_dim = doc.get("max_dim")
        if max_dim is not None and (not isinstance(max_dim, int) or max_dim < 0):
            raise LandmarkFileError(f"landmark complex: field 'max_dim' must be null or an int >= 0, got {max_dim!r}")
        policy = doc.get("blt_policy")
        if policy not in POLICIES:
            raise LandmarkFileError(f"landmark complex: field 'blt_policy' must be one of {POLICIES}, got {policy!r}")
        rows = doc.get("observations")
        if not isinstance(rows, list):
            raise LandmarkFileError("landmark complex: field 'observations' must be a list")
        lc = cls(max_dim=max_dim, blt_policy=policy)
        for n, row in enumerate(rows):
            lc._load_row(n, row)
        return lc

    def _load_row(self, n: int, row: Any) -> None:
        where = f"landmark complex: observations[{n}]"
        if not isinstance(row, dict):
            raise LandmarkFileError(f"{where} must be an object")
        ids, cs, ss = row.get("landmarks"), row.get("cos"), row.get("sin")
        count, observers = row.get("count"), row.get("observers", [])
        if not isinstance(ids, list) or not ids or not all(isinstance(i, int) and not isinstance(i, bool) for i in ids):
            raise LandmarkFileError(f"{where}.landmarks must be a non-empty list of int landmark IDs")
        if len(set(ids)) != len(ids) or frozenset(ids) in self._obs:
            raise LandmarkFileError(f"{where}.landmarks repeats a landmark or an earlier observation")
        for name, vals in (("cos", cs), ("sin", ss)):
            if not isinstance(vals, list) or len(vals) != len(ids):
                raise LandmarkFileError(f"{where}.{name} must be a list as long as landmarks")
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in vals):
                raise LandmarkFileError(f"{where}.{name} must hold finite numbers")
        if not isinstance(count, int) or isinstance(count, bool) or count < 1:
            raise LandmarkFileError(f"{where}.count must be an int >= 1")
        if not isinstance(observers, list):
            raise LandmarkFileError(f"{where}.observers must be a list of robot IDs")
        s = frozenset(ids)
        self._obs[s] = _Entry(dict(zip(ids, map(float, cs))), dict(zip(ids, map(float, ss))), count, list(observers))
        self._complex.add(sorted(s))
        self._free = None
