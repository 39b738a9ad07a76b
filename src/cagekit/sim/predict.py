"""What the energy model predicts for one actuation input and start pose, for comparison with the
physics (docs: The model, The energy forward model: the object moves along -grad U and settles in a minimum).

Everything is evaluated on demand for the *contact shape* of the simulation (the object inflated
by the link radius, :func:`cagekit.sim.contact.contact_shape`), in the field's metric (x, y, rho beta),
rho the contact shape's radius, so that distances in all three coordinates are lengths.  Energies
are the fast engine's (:func:`cagekit.energy.fast.finger_energy`) *polished* where a finger of a
fully actuated hand touches the object (tendon-driven fingers have their own engine, exact to
1e-9 against its reference, and are used as they are): a local
SLSQP (the reference solver's method, :mod:`cagekit.energy.reference`) from the engine's displaced
configuration, kept when it stays collision-free and is joined to the engine's configuration by a
path that penetrates the object by less than ``PATH_TOL`` finger lengths (sliding along the
contact, not passing through the object).  The fast engine alone leaves energies up to ~0.03
(0.3 % of U_max, inside its stated tolerance) too high at about one contact pose in ten, which is
harmless on a field's grid but turns finite differences at steps of 0.002 into noise.

* :meth:`EnergyProbe.force`: w = -grad U at a pose, by central differences of step ``h``;
* :func:`descend`: the local minimum reached from a pose by following -grad U (the overdamped
  motion the model assumes): steps of length h along w, accepted when the energy drops; otherwise
  the best of the 8 (26 for non-circular objects) lattice directions; otherwise h is halved, from
  0.01 down to 0.001 finger lengths.  Poses where the object overlaps the palm or an open finger
  are walls.
* :func:`is_distinct`: whether that minimum is a distinct point rather than a plateau (a loose cage
  with U = 0 over a region, or a flat valley): moving ``radius`` away from it in any of the
  lattice directions raises the energy by more than ``tie`` (or hits a wall).
* :func:`global_minimum`: the deepest minimum where the hand holds the object
  (:func:`cagekit.energy.basins.settle` on the default pose grid), refined by :func:`descend`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from cagekit.constants import TOL_CONTACT
from cagekit.energy.cspace import config_gap, link_gaps
from cagekit.energy.fast import finger_energy
from cagekit.geometry.distance import shape_min_y
from cagekit.geometry.shapes import Shape
from cagekit.kinematics.model import Hand

#: Largest penetration (finger lengths) allowed on the straight joint path from the fast engine's
#: configuration to the polished one: sliding along a curved contact cuts it slightly.
PATH_TOL = 1e-3

__all__ = ["EnergyProbe", "polish_finger", "Descent", "descend", "is_distinct", "global_minimum", "coarse_field",
           "pose_distance", "stencil_force"]


def pose_distance(a, b, rho: float, period: float) -> np.ndarray:
    """Distance between poses (..., 3) in (x, y, rho beta), beta compared modulo the symmetry period
    (``inf`` for circles: beta ignored)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d2 = (a[..., 0] - b[..., 0]) ** 2 + (a[..., 1] - b[..., 1]) ** 2
    if math.isfinite(period):
        db = np.mod(a[..., 2] - b[..., 2] + period / 2, period) - period / 2
        d2 = d2 + (rho * db) ** 2
    return np.sqrt(d2)


def _serial_finger_energy(finger, shape, poses, setpoints):
    """:func:`finger_energy` on one thread: the probes ask for a few poses at a time, and a parallel
    launch for so few costs far more than it saves (about 15 ms against 0.3 ms per call on a busy
    two-core machine)."""
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        # 12 bisection steps (the default is 8): the probe's finite differences and polish start from
        # contacts exact to ~1e-7 of a grid step.
        return finger_energy(finger, shape, poses, setpoints, iters=12)
    finally:
        numba.set_num_threads(n)


def polish_finger(finger, shape: Shape, pose, theta, alpha0, path_tol: float) -> np.ndarray:
    """Local optimum of max w . alpha (alpha <= theta, no link overlapping the object) from the
    admissible ``alpha0`` (see the module docstring); ``alpha0`` when it cannot be improved.

    A first-order optimality test (w in the cone of the active constraints' normals, by
    non-negative least squares) skips the optimiser where ``alpha0`` is already optimal, as it
    is at about nine poses in ten.
    """
    k = finger.kernel_arrays()
    sk = shape.kernel_arrays
    px, py = float(pose[0]), float(pose[1])
    c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
    w, lo = finger.weights, finger.lo
    buf = np.empty(finger.n_joints)

    def gaps(a):
        link_gaps(np.asarray(a, dtype=float), *k, *sk, px, py, c, s, buf)
        return buf.copy()

    if _first_order_optimal(gaps, np.asarray(alpha0, dtype=float), np.asarray(theta, dtype=float), lo, w):
        return alpha0

    res = optimize.minimize(lambda a: -float(a @ w), alpha0, jac=lambda a: -w, method="SLSQP",
                            bounds=list(zip(lo, theta)), constraints=[{"type": "ineq", "fun": gaps}],
                            options={"ftol": 1e-12, "maxiter": 50})
    a = np.clip(res.x, lo, theta)
    if not float(a @ w) > float(alpha0 @ w) or config_gap(a, *k, *sk, px, py, c, s) < -1e-7:
        return alpha0
    for t in np.linspace(0.0, 1.0, 17)[1:-1]:
        if config_gap(alpha0 + t * (a - alpha0), *k, *sk, px, py, c, s) < -path_tol:
            return alpha0
    return a


def _first_order_optimal(gaps, a, theta, lo, w, gap_tol: float = 1e-6, eps: float = 1e-7) -> bool:
    """KKT test of max w . a s.t. gaps(a) >= 0, lo <= a <= theta: w = sum of non-negative multiples
    of the active constraints' outward normals (-grad gap of touching links, +e_j at theta_j, -e_j
    at lo_j), to a relative residual of 1e-6."""
    n = len(a)
    g0 = gaps(a)
    cols = []
    active = np.flatnonzero(g0 < gap_tol)
    if len(active):
        J = np.empty((len(g0), n))
        for j in range(n):
            da = a.copy()
            da[j] -= eps  # backward: the closing direction is the one that runs into the object
            J[:, j] = (g0 - gaps(da)) / eps
        cols += [-J[i] for i in active]
    cols += [np.eye(n)[j] for j in range(n) if a[j] >= theta[j] - 1e-9]
    cols += [-np.eye(n)[j] for j in range(n) if a[j] <= lo[j] + 1e-9]
    if not cols:
        return False
    _, res = optimize.nnls(np.array(cols).T, w)
    return bool(res <= 1e-6 * np.linalg.norm(w))


def stencil_force(E: np.ndarray, n_axes: int, h: float, size: int) -> np.ndarray:
    """w = -grad U (size,) from energies at a pose and its stencil, E = [U(q), U(q + h e_0),
    U(q - h e_0), U(q + h e_1), ...] (1 + 2 n_axes,): central differences of step ``h``, one-sided where
    one neighbour is undefined (a wall), 0 where both are; components past ``n_axes`` are 0."""
    w = np.zeros(size)
    for a in range(n_axes):
        up, dn = E[1 + 2 * a], E[2 + 2 * a]
        if np.isfinite(up) and np.isfinite(dn):
            w[a] = -(up - dn) / (2 * h)
        elif np.isfinite(up):
            w[a] = -(up - E[0]) / h
        elif np.isfinite(dn):
            w[a] = -(E[0] - dn) / h
    return w


class EnergyProbe:
    """U*(theta, q) of one hand input at arbitrary poses (NaN where the pose is undefined).

    Parameters
    ----------
    hand : Hand
    shape : Shape
        The object as the energy model sees it (the simulation's :attr:`HandSim.contact`).
    setpoint : (n_actuators,) float
    """

    def __init__(self, hand: Hand, shape: Shape, setpoint):
        self.hand, self.shape = hand, shape
        self.setpoint = np.asarray(setpoint, dtype=float)
        self.parts = hand.split_inputs(self.setpoint)
        self.rho = shape.radius
        self.rotational = shape.rotational
        self.path_tol = PATH_TOL * max(sum(j.length for j in f.joints) for f in hand.fingers)
        self.evaluations = 0

    def finger_energies(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Per-finger energies (n_fingers, n) and displaced configurations (n, n_actuators), polished."""
        P = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
        E = np.zeros((len(self.parts), len(P)))
        D = []
        for k, (f, sp) in enumerate(zip(self.hand.fingers, self.parts)):
            e, d = _serial_finger_energy(f, self.shape, P, sp[None, :])
            e, d = e[0].copy(), d[0].copy()
            # Tendon-driven fingers have their own engine, exact to 1e-9 against its reference.
            for i in np.flatnonzero(e > 0.0) if f.coupling is None else ():
                a = polish_finger(f, self.shape, P[i], sp, d[i], self.path_tol)
                d[i] = a
                e[i] = max(0.0, float(f.weights @ (sp - a)))
            E[k] = e
            D.append(d)
        self.evaluations += len(P)
        return E, np.concatenate(D, axis=1)

    def energy(self, poses) -> np.ndarray:
        """Hand energy at poses (n, 3) -> (n,); NaN where the object overlaps the palm or an open finger."""
        P = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
        E = self.finger_energies(P)[0].sum(axis=0)
        E[shape_min_y(self.shape, P) < -TOL_CONTACT] = np.nan
        return E

    def contact(self, pose) -> np.ndarray:
        """(n_fingers,) bool: each finger touches the object at ``pose`` for this input (U_k > 0)."""
        return self.finger_energies(pose)[0][:, 0] > 0.0

    def displaced(self, pose) -> np.ndarray:
        """(n_actuators,) the model's displaced finger configuration at ``pose``."""
        return self.finger_energies(pose)[1][0]

    def metric_step(self, h: float) -> np.ndarray:
        """Pose increments (3,) of one step h in (x, y, rho beta)."""
        return np.array([h, h, h / self.rho if self.rotational else 0.0])

    def force(self, pose, h: float = 0.002) -> np.ndarray:
        """w = -grad U at ``pose`` in (x, y, rho beta) (force, and torque / rho), central differences
        of step ``h`` (one-sided next to a wall; NaN when the pose itself is undefined)."""
        pose = np.asarray(pose, dtype=float)
        axes = 3 if self.rotational else 2
        step = self.metric_step(h)
        pts = [pose]
        for a in range(axes):
            for s in (1, -1):
                q = pose.copy()
                q[a] += s * step[a]
                pts.append(q)
        E = self.energy(np.array(pts))
        if not np.isfinite(E[0]):
            return np.full(3, np.nan)
        return stencil_force(E, axes, h, 3)


@dataclass(frozen=True)
class Descent:
    """Result of :func:`descend`: the end pose, its energy and the path (poses (m, 3))."""

    pose: np.ndarray
    energy: float
    path: np.ndarray


def _offsets(rotational: bool) -> np.ndarray:
    dims = 3 if rotational else 2
    offs = [o for o in itertools.product((-1, 0, 1), repeat=dims) if any(o)]
    out = np.zeros((len(offs), 3))
    out[:, :dims] = offs
    return out


def descend(probe: EnergyProbe, start, L: float = 1.0, h0: float = 0.01, h_min: float = 0.001,
            max_steps: int = 1000, tol: float | None = None) -> Descent:
    """The local minimum reached from ``start`` by following -grad U (see the module docstring).

    Step lengths ``h0`` and ``h_min`` are in finger lengths ``L``; a move needs an energy decrease
    above ``tol`` (default 1e-9 U_max).
    """
    tol = 1e-9 * max(probe.hand.u_max, 1e-12) if tol is None else tol
    q = np.asarray(start, dtype=float)
    E = float(probe.energy(q[None, :])[0])
    if not np.isfinite(E):
        return Descent(q, math.nan, q[None, :])
    offs = _offsets(probe.rotational)
    offs = offs / np.linalg.norm(offs, axis=1, keepdims=True)
    unit = probe.metric_step(1.0)  # pose change per unit metric length
    h = h0 * L
    path = [q]
    for _ in range(max_steps):
        w = probe.force(q, h=min(0.002 * L, 0.5 * h))
        n = float(np.linalg.norm(w))
        moved = False
        if np.isfinite(n) and n > 0:
            q1 = q + h * (w / n) * unit
            E1 = float(probe.energy(q1[None, :])[0])
            if np.isfinite(E1) and E1 < E - tol:
                q, E, moved = q1, E1, True
        if not moved:
            nb = q + h * offs * unit
            En = probe.energy(nb)
            En = np.where(np.isfinite(En), En, np.inf)
            k = int(np.argmin(En))
            if En[k] < E - tol:
                q, E, moved = nb[k], float(En[k]), True
        if moved:
            path.append(q)
            h = min(2 * h, h0 * L)
        else:
            h *= 0.5
            if h < h_min * L:
                break
    return Descent(q, E, np.array(path))


def is_distinct(probe: EnergyProbe, pose, energy: float, L: float = 1.0, radius: float = 0.03,
                tie: float | None = None) -> bool:
    """True when the minimum at ``pose`` is a distinct point: moving ``radius`` L from it along any
    of the 8 (26) lattice directions raises the energy by more than ``tie`` (default 1e-3 U_max),
    or hits a wall (an undefined pose)."""
    tie = 1e-3 * probe.hand.u_max if tie is None else tie
    if not np.isfinite(energy):
        return False
    offs = _offsets(probe.rotational)
    offs = offs / np.linalg.norm(offs, axis=1, keepdims=True)
    pts = np.asarray(pose, dtype=float) + radius * L * offs * probe.metric_step(1.0)
    E = probe.energy(pts)
    return bool(np.all(~np.isfinite(E) | (E > energy + tie)))


def coarse_field(hand: Hand, shape: Shape, setpoint, nx: int = 24, ny: int = 12, nbeta: int = 6, per_joint: int = 3):
    """The energy field of ``setpoint`` on the default pose grid, with the valid-pose mask of a
    library (reachability by the per-finger ``per_joint`` set-point grid plus the set point).

    Returns ``(field, input_index)``.
    """
    from cagekit.energy.field import PoseGrid, compute_field, finger_setpoint_grid

    grid = PoseGrid.default(hand, shape, nx, ny, nbeta)
    parts = hand.split_inputs(np.asarray(setpoint, dtype=float))
    sps = [np.vstack([p[None, :], finger_setpoint_grid(f, per_joint)]) for f, p in zip(hand.fingers, parts)]
    field = compute_field(hand, shape, grid, finger_setpoints=sps)
    return field, 0  # index 0 is the Cartesian product's first element: the set point on every finger


def global_minimum(probe: EnergyProbe, field, input_index: int, L: float = 1.0) -> tuple[Descent | None, bool]:
    """The deepest held minimum (:func:`cagekit.energy.basins.settle` on ``field``) refined by
    :func:`descend`; returns ``(descent or None, held)``."""
    from cagekit.energy.basins import settle

    st = settle(field, input_index)
    if st.pose is None:
        return None, False
    return descend(probe, np.array(st.pose), L), st.held
