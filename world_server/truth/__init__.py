"""Ground truth of a run (DESIGN §9): coverage, packing count, holes, medial axis, contamination.

Only the world process uses these; they see true positions and the map.
"""

from world_server.truth.contamination import ContaminationTracker
from world_server.truth.coverage import VisibilityRaster, coverage_fraction, covered_mask
from world_server.truth.hexpack import hex_lattice, hex_packing_count
from world_server.truth.holes import betti_numbers, free_components, hole_count
from world_server.truth.medial_axis import MedialAxis, distance_to_medial_axis, medial_axis, medial_axis_points

__all__ = [
    "ContaminationTracker",
    "VisibilityRaster",
    "coverage_fraction",
    "covered_mask",
    "hex_lattice",
    "hex_packing_count",
    "betti_numbers",
    "free_components",
    "hole_count",
    "MedialAxis",
    "distance_to_medial_axis",
    "medial_axis",
    "medial_axis_points",
]
