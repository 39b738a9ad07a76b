"""Energy-gradient graph planning and closed-loop within-hand manipulation (docs: The model, Planning).

* :mod:`~cagekit.planning.library`: libraries of energy maps, one per actuation input;
* :mod:`~cagekit.planning.graph`: the graphs over the reachable grid positions (settle and gradient edges);
* :mod:`~cagekit.planning.analysis`: strongly connected components and summed distances;
* :mod:`~cagekit.planning.planner`: snap (KNN), search, select: Algorithm 1 on gradient edges, a search
  checked by the model on settle edges;
* :mod:`~cagekit.planning.plant`: the simulated plants (the energy model with noise);
* :mod:`~cagekit.planning.loop`: the receding-horizon closed loop and random-goal experiments;
* :mod:`~cagekit.planning.example`: the dissertation's T42 setting.
"""

from cagekit.planning.analysis import Components, graph_summary, strong_components, summed_distances
from cagekit.planning.graph import (DEFAULT_EDGES, EDGE_KINDS, MIN_FORCE_FRACTION, EnergyGraph, build_graph,
                                   default_min_force, settle_graph)
from cagekit.planning.library import build_library, input_family, library_grid, load_library
from cagekit.planning.loop import Experiment, Trial, default_eta, run_closed_loop, run_trials
from cagekit.planning.plant import PLANTS, ModelPlant, make_plant
from cagekit.planning.planner import Planner, PlanStep, bfs_path, select_input

__all__ = ["Components", "graph_summary", "strong_components", "summed_distances", "MIN_FORCE_FRACTION",
           "DEFAULT_EDGES", "EDGE_KINDS", "EnergyGraph", "build_graph", "default_min_force", "settle_graph",
           "build_library", "input_family", "library_grid",
           "load_library", "Experiment", "Trial", "default_eta", "run_closed_loop", "run_trials", "PLANTS",
           "ModelPlant", "make_plant", "Planner", "PlanStep", "bfs_path", "select_input"]
