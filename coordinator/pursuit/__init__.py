"""Pursuit–evasion on a graph of a known map or of the landmark complex (dissertation ch. 6).

One algorithm per module:

=====================  =====================================================================
``graph``              G = (V, E) with §6.2.1 blockers (bitmask adjacency)
``map_graph``          §6.1.1: representative points, Čech-complex graph, paths τ, blockers
``landmark``           §6.1.2: the landmark complex's navigation graph as G
``loaders``            GraphML / JSON edge lists / landmark-complex JSON
``configuration``      configuration space of N interchangeable pursuers (multisets), Adjacent
``transition``         CC function, transition relation ρ (Definition 9), bijection test
``partition``          Algorithm 9 as written (forward search with conflict merging)
``partition_grouped``  the same partition computed per rest of N − 1 pursuers (fast engine)
``abstraction``        γ, labelled frames, monodromy, adjacency M
``planning``           abstract belief-space search (§6.3.1, eq. 6.1–6.2)
``refinement``         abstract plan → pursuer strategy (§6.3.2)
``synthesis``          Algorithm 10 (minimum N by incrementing)
``baseline``           §6.1.3 brute-force belief-space planner
``checker``            independent replay of a strategy
``strategy``           per-pursuer trajectories, JSON with waypoints
``draw``               snapshots of a strategy as an image
``cli``                ``swarm pursuit plan``
=====================  =====================================================================

Observation model everywhere: a pursuer observes the vertex it stands on; the evader graph
is G minus occupied vertices and their edges minus the §6.2.1 blocked edges; an unobserved
vertex reachable through unobserved vertices from a contaminated one is contaminated.
"""

from .abstraction import Abstraction
from .baseline import BaselineResult, baseline_min_pursuers, baseline_plan
from .checker import CheckReport, check_strategy
from .configuration import ConfigurationSpace, adjacent
from .errors import PursuitInputError
from .graph import PursuitGraph
from .landmark import graph_from_landmark_complex
from .loaders import load_graph
from .map_graph import MapGraph, graph_from_map
from .partition import forward_search, partition_forward_search
from .partition_grouped import partition_grouped
from .planning import AbstractPlan, plan_abstract
from .refinement import refine
from .strategy import Strategy
from .synthesis import SynthesisResult, synthesize
from .transition import evader_components, match_components, transition_relation

__all__ = [
    "AbstractPlan",
    "Abstraction",
    "BaselineResult",
    "CheckReport",
    "ConfigurationSpace",
    "MapGraph",
    "PursuitGraph",
    "PursuitInputError",
    "Strategy",
    "SynthesisResult",
    "adjacent",
    "baseline_min_pursuers",
    "baseline_plan",
    "check_strategy",
    "evader_components",
    "forward_search",
    "graph_from_landmark_complex",
    "graph_from_map",
    "load_graph",
    "match_components",
    "partition_forward_search",
    "partition_grouped",
    "plan_abstract",
    "refine",
    "synthesize",
    "transition_relation",
]
