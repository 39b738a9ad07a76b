"""Fast engine, planar model: U*(theta, q) for all set points and poses of one finger at once.

The algorithm (gap grid, reachability by closing from the open configuration, prefix maximum of
w . alpha, continuous contact refinement) lives in :mod:`cagekit.energy.engine` and is shared with
the spatial models (:mod:`cagekit.spatial.engine`); the planar chain's hooks are in
:mod:`cagekit.energy.planar`.  Tendon-coupled fingers go to :func:`cagekit.energy.tendon.finger_energy`.

Per pose the cost is prod(sizes) link tests for the grid and O(S * n * iterations) for the
refinement of S set points; poses run in parallel (Numba ``prange``).  Accuracy against the
reference solver is stated in :mod:`cagekit.constants` (FAST_TOL_P99, FAST_TOL_MAX).
"""

from __future__ import annotations

from cagekit.energy import cspace
from cagekit.energy.engine import batch_arrays, solve_batch
from cagekit.energy.planar import PlanarChain, default_sizes, planar_chain  # noqa: F401
from cagekit.energy.tendon import finger_energy as tendon_energy
from cagekit.kinematics.model import Finger

__all__ = ["finger_energy", "default_sizes", "PlanarChain"]


def finger_energy(finger: Finger, shape, poses, setpoints, *, sizes=None, iters: int = 8, independent: bool = False):
    """Energy and displaced configuration of one finger for every (set point, pose) pair.

    Parameters
    ----------
    finger : Finger
    shape : Shape
    poses : (P, 3) float
        Object poses (x, y, beta), hand frame.
    setpoints : (S, n_joints) float
        Commanded set points, inside the joint ranges.
    sizes : sequence of int, optional
        Joint-grid resolution; default :func:`default_sizes`.
    iters : int
        Bisection steps of the contact refinement (each halves a sub-step of the grid).
    independent : bool
        U* of each set point a function of that set point and the pose only, not of the other set points
        in ``setpoints`` (no set point inserted into the joint axes, no result shared between set points:
        :mod:`cagekit.energy.engine`, "The batch and the answer").  For adaptive refinement of the inputs;
        a set point between grid values may then miss a corridor narrower than a grid step just below
        it.  Default False (the batch-dependent mode, unchanged).

    Returns
    -------
    energy : (S, P) float
        U* per pair; NaN where the open finger overlaps the object (an invalid pose).
    displaced : (S, P, n_joints) float
        The minimum-energy configuration alpha (NaN at invalid poses).

    Examples
    --------
    Both fingers of the T42-like hand at the pose of :func:`cagekit.energy.reference.solve_hand`'s
    example (the reference solver gives 0.4588):

    >>> import numpy as np
    >>> from cagekit import circle, load_hand
    >>> hand = load_hand("builtin:t42f")
    >>> U = [finger_energy(f, circle(0.15), [(0.0, 0.45, 0.0)], [(2.0, 1.5)])[0][0, 0] for f in hand.fingers]
    >>> round(float(np.sum(U)), 4)
    0.4588
    """
    if finger.coupling is not None:  # tendon-driven (under-actuated) finger: its own engine
        return tendon_energy(finger, shape, poses, setpoints, sizes=sizes, independent=independent)
    poses, theta, sizes = batch_arrays(poses, setpoints, 3, finger.n_joints, sizes, default_sizes, finger)
    return solve_batch(planar_chain(finger), shape.kernel_arrays, finger.lo, finger.hi, finger.weights, poses,
                       theta, sizes, cspace.chain_levers(finger), iters, independent=independent)
