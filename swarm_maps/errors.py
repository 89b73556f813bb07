"""Errors of the map package.

Every problem with a map the user supplied (a catalogue name, a parameter, a ROS map, a polygon
file) raises :class:`MapError` with one line that names the problem and how to fix it. CLIs catch
it, print the line and return 2.
"""

from __future__ import annotations

__all__ = ["MapError"]


class MapError(ValueError):
    """A map could not be built or loaded; the message names the culprit and the fix."""
