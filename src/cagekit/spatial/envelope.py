"""Exact contact forces of spatial fingers at one pose: the engine's configuration polished to the continuous
optimum, and -grad U* from its contact multipliers (the envelope theorem), instead of central differences of U*
over a stencil of poses.

For a fully actuated finger, set point theta and object pose x, U*(theta, x) = w . theta - V(x) with

    V(x) = max_alpha w . alpha  s.t.  g_i(alpha, x) >= 0 (one signed gap per coordinate),  lo <= alpha <= theta,

the program of :mod:`cagekit.spatial.reference` near the engine's answer.  Where the maximiser alpha* is a regular
KKT point with multipliers lambda_i >= 0 (w + sum_i lambda_i d g_i / d alpha = 0 on the active set), the envelope
theorem gives dV/dx = sum_i lambda_i d g_i / d x at fixed alpha*, so the force on the object is

    F = -dU*/dx = sum_i lambda_i d g_i(alpha*, x) / d x,

in the coordinates of the spatial stencil (:func:`cagekit.spatial.field.stencil_poses`: x, y, z, then rotations
about the hand axes scaled by rho), the convention of :func:`cagekit.energy.gradients.gradient6`.  The gaps'
pose derivatives are central differences at fixed alpha* with step :data:`POSE_STEP` (the gaps are smooth in the
pose where the witness points are unique; the error is O(step^2)), so no difference of U* between poses enters:
where U* jumps between neighbouring poses (the object entering the sweep of a closing finger), a stencil
difference is no force the hand applies at x, and the force here is the one of the contact state the finger is
in at x.

The local solver is the planar polish's compiled SQP (:func:`cagekit.energy.local_sqp.max_linear`, through the
models' ``link_gaps`` hooks) from the engine's configuration, which it may only improve; the result counts when it
is collision-free (:data:`FREE_TOL`), its straight path from the engine's configuration or from the open
configuration (as the planar polish's) is free at :data:`PATH_SAMPLES` points (a sampled check, not a proof: the
planar polish's bound-based path test has no spatial counterpart yet), and the multipliers at it solve the KKT
system (:func:`cagekit.energy.local_sqp.multipliers`: the quadratic subproblem there moves by at most
:data:`KKT_STEP`).  Where any of these fails the input has no defined force (``ok`` False).  It is a local polish:
another contact basin the engine's closing moves missed is not searched for (the planar polish's coarse
component seeds are not ported).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.energy.hooks import config_free, link_gaps
from cagekit.energy.local_sqp import active_sets, max_linear, multipliers

__all__ = ["envelope_forces", "POSE_STEP", "KKT_STEP"]

#: Pose step (normalised length; rotations POSE_STEP / rho) of the gaps' central differences.
POSE_STEP = 1e-6
#: The largest step (max norm) of the KKT subproblem at an accepted optimum (the SQP stops on its objective's change,
#: leaving steps of 1e-8 to 1e-6 at ~5% of 4-joint Allegro inputs; the energy is then within |w| KKT_STEP).
KKT_STEP = 1e-6
#: Overlap tolerated at an accepted optimum (normalised length).
FREE_TOL = 1e-9
#: Points of a straight path (from the engine's or the open configuration) checked collision-free.
PATH_SAMPLES = 16


@nb.njit(cache=True)
def _path_free(a, b, y, model, scene, ctx) -> bool:
    """The straight motion from a to b is free at PATH_SAMPLES - 1 interior points (y: a buffer)."""
    for t in range(1, PATH_SAMPLES):
        f = t / PATH_SAMPLES
        for j in range(a.shape[0]):
            y[j] = a[j] + f * (b[j] - a[j])
        if not config_free(y, model, scene, ctx):
            return False
    return True


@nb.njit(cache=True)
def _envelope(A0, TH, E0, w, lo, model, scene, ctxs, step, masks, maxiter, energy, force, why):
    S, n = A0.shape
    lam = np.zeros(3 * n)
    g = np.empty(n)
    gu = np.empty(n)
    gd = np.empty(n)
    y = np.empty(n)
    ctx = ctxs[0]
    for s in range(S):
        for k in range(6):
            force[s, k] = 0.0
        if E0[s] != E0[s]:  # NaN: the open finger overlaps the object
            energy[s] = E0[s]
            why[s] = 1
            continue
        th = TH[s]
        wth = 0.0
        for j in range(n):
            wth += w[j] * th[j]
        energy[s] = E0[s]
        why[s] = 0
        if E0[s] <= 0.0:  # at its set point: no contact force
            continue
        x0 = A0[s]
        x, status = max_linear(x0, w, lo, th, model, scene, ctx, maxiter, 1e-13, masks)
        v0 = 0.0
        v = 0.0
        for j in range(n):
            v0 += w[j] * x0[j]
            v += w[j] * x[j]
        link_gaps(x, model, scene, ctx, g)
        if status != 0:
            why[s] = 2
        elif v < v0 - 1e-13 * (1.0 + abs(v0)) or np.min(g) < -FREE_TOL:
            why[s] = 3
        elif not (_path_free(x0, x, y, model, scene, ctx) or _path_free(lo, x, y, model, scene, ctx)):
            why[s] = 4
        if why[s] == 0 and multipliers(x, w, lo, th, model, scene, ctx, masks, lam) > KKT_STEP:
            why[s] = 5
        if why[s] != 0:
            continue
        energy[s] = max(0.0, wth - v)
        for k in range(6):
            link_gaps(x, model, scene, ctxs[1 + 2 * k], gu)
            link_gaps(x, model, scene, ctxs[2 + 2 * k], gd)
            fk = 0.0
            for i in range(n):
                if lam[i] > 0.0:
                    fk += lam[i] * (gu[i] - gd[i]) / (2.0 * step)
            force[s, k] = fk


def envelope_forces(finger, solid, pose, setpoints, *, sizes=None, maxiter: int = 100, return_reason: bool = False
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polished U* and exact forces -grad U* of a fully actuated spatial finger (DH or general chain) at one pose.

    Parameters
    ----------
    finger : SpatialFinger or ChainFinger
    solid : Solid
    pose : (6,) float
        (x, y, z, rotation vector), hand frame.
    setpoints : (S, n) float
    sizes : joint-grid sizes of the engine (default its own).

    Returns
    -------
    energy : (S,) float
        U* at the polished configuration (at most the engine's; the engine's where ``ok`` is False).
    force : (S, 6) float
        -grad U* in the stencil's coordinates (module docstring); 0 where U* = 0 or ``ok`` is False.
    ok : (S,) bool
        The force is defined: the polish converged to an admissible KKT point (False also where U* is NaN).
        With ``return_reason``, instead (S,) int: 0 defined, 1 U* NaN, 2 the SQP did not converge, 3 its answer
        overlaps the object or is worse than the engine's, 4 neither its path from the engine's configuration nor
        that from the open one is free, 5 no KKT point there.
    """
    from cagekit.spatial.chain import ChainFinger
    from cagekit.spatial.chainengine import joint_chain
    from cagekit.spatial.engine import dh_chain, finger_energy
    from cagekit.spatial.field import stencil_poses
    from cagekit.spatial.kernels import rotation_ctx

    if getattr(finger, "coupling", None) is not None:
        raise ValueError("envelope_forces: tendon-coupled fingers have another program (use the stencil)")
    pose = np.asarray(pose, dtype=float).reshape(6)
    theta = np.ascontiguousarray(np.atleast_2d(np.asarray(setpoints, dtype=float)))
    E, D = finger_energy(finger, solid, pose[None], theta, sizes=sizes, independent=True)
    model = joint_chain(finger) if isinstance(finger, ChainFinger) else dh_chain(finger)
    stencil = stencil_poses(pose[None], POSE_STEP, solid.radius)[0]
    ctxs = tuple(rotation_ctx(p, solid.params, float(model.radius)) for p in stencil)
    S, n = theta.shape
    energy, force, why = np.empty(S), np.empty((S, 6)), np.empty(S, dtype=np.int64)
    _envelope(np.ascontiguousarray(D[:, 0, :]), theta, np.ascontiguousarray(E[:, 0]),
              np.asarray(finger.weights, dtype=float), np.asarray(finger.lo, dtype=float), model, solid.params, ctxs,
              POSE_STEP, active_sets(n), int(maxiter), energy, force, why)
    if return_reason:
        return energy, force, why
    return energy, force, why == 0

