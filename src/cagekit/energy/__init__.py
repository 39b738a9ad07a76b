"""The energy forward model: reference solver, fast engine and energy fields (docs: The model, The energy forward model)."""

from cagekit.energy.fast import finger_energy
from cagekit.energy.field import (EnergyField, PoseGrid, check_setpoints, compute_field, finger_setpoint_grid,
                                  load_field, setpoint_grid)
from cagekit.energy.reference import FingerSolution, HandSolution, solve_finger, solve_hand

__all__ = ["finger_energy", "EnergyField", "PoseGrid", "compute_field", "setpoint_grid", "finger_setpoint_grid",
           "load_field", "check_setpoints", "solve_finger", "solve_hand", "FingerSolution", "HandSolution"]
