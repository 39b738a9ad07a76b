"""Physics validation in MuJoCo (docs: The model, Physics validation): MJCF export of planar hands, settling
experiments against the energy model, and a physics plant for closed-loop planning.

MuJoCo is the optional extra ``cagekit[sim]``.  Exporting MJCF text needs nothing but NumPy
(:func:`hand_mjcf`); everything that runs the physics calls :func:`require_mujoco`, which fails
with a message naming the extra instead of falling back silently.

Modules
-------
mjcf
    :class:`SimParams` and the MJCF writer; :func:`contact_shape`, the object the energy model must
    use to see the same contact geometry as the thick links of the export.
engine
    :class:`HandSim`: one MuJoCo model of a hand and an object, with the closing and release
    protocol of the experiments.
predict
    What the energy model predicts for one input and start pose (first-motion force, local and
    global minimum), evaluated with the fast engine on demand.
experiment
    The settling experiments behind ``cagekit validate``.
plant
    :class:`MujocoPlant`, the ``mujoco`` plant of ``cagekit plan run``.
"""

from __future__ import annotations

from cagekit.errors import UserError

__all__ = ["require_mujoco", "SimParams", "hand_mjcf", "contact_shape", "finger_length"]


def require_mujoco():
    """Import and return the ``mujoco`` module, or raise a :class:`UserError` naming the extra."""
    try:
        import mujoco
    except ImportError:
        raise UserError("MuJoCo is not installed; install the simulation extra: pip install 'cagekit[sim]'",
                        source="mujoco") from None
    return mujoco


def __getattr__(name):  # light imports: the MJCF writer needs only NumPy
    home = {"SimParams": "params", "hand_mjcf": "mjcf", "contact_shape": "contact", "finger_length": "scales"}
    if name in home:
        import importlib

        return getattr(importlib.import_module(f"cagekit.sim.{home[name]}"), name)
    raise AttributeError(name)
