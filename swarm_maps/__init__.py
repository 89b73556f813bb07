"""Geometry of robot environments: the free-space model, built-in maps, loaders, rendering.

Used by the world (physics and sensing), by the coordinator (pursuit–evasion on a given map,
dissertation §6.1.1) and by the ``swarm maps`` CLI. No simulation here.
"""

from swarm_maps.catalogue import CATALOGUE
from swarm_maps.errors import MapError
from swarm_maps.loaders import load_map
from swarm_maps.model import WorldMap, base_spot
from swarm_maps.render import render_png

__all__ = ["CATALOGUE", "MapError", "WorldMap", "base_spot", "load_map", "render_png"]
