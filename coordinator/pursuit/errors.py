"""Exceptions of the pursuit–evasion package (dissertation ch. 6).

``PursuitInputError`` is raised for malformed user input (a graph file, a map, a strategy);
it is a ``ValueError`` so callers may catch either. CLIs turn it into exit status 2.
"""

from __future__ import annotations

__all__ = ["PursuitInputError"]


class PursuitInputError(ValueError):
    """Malformed pursuit–evasion input; the message names the field or file and the fix."""
