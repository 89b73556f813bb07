"""Exceptions raised by the topology package on bad input.

Every public entry point of :mod:`coordinator.topology` validates its arguments and raises
:class:`InvalidInput` (a :class:`ValueError`) with a one-line message naming the offending
value and the fix; :class:`LandmarkFileError` is the loader's flavour of it.
"""

from __future__ import annotations

__all__ = ["InvalidInput", "LandmarkFileError"]


class InvalidInput(ValueError):
    """A simplex, fence, point array or parameter that the algorithm cannot accept."""


class LandmarkFileError(InvalidInput):
    """A landmark-complex JSON document with a missing or malformed field."""
