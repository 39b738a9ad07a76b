"""Design scores (docs: The model, The metrics): manipulability, caging manipulability, H_O, H and M_avg.

At a valid pose q of a field, each hand input theta gives one generalised force
w_q,theta = -grad_q U*(theta, q) (:attr:`EnergyField.finger_gradients`, summed over the fingers).

* **Manipulability radius** r(q): the inscribed-ball radius of conv { w_q,theta } (:mod:`.ball`).
  The fingers are independent, so the set is the Minkowski sum of the fingers' sets and r(q) is
  computed from the per-finger sets (S_1 + S_2 vectors, not S_1 * S_2).
* **Caging-manipulability radius** r_cage(q): the same with each vector scaled by the cage strength
  s of the displaced hand configuration of its input at q (:mod:`cagekit.caging`).  s depends on the
  *pair* of finger configurations, so the pairs are visited, but not all of them: where the hand inputs
  are every pair of finger set points, the set points that give a finger the same state at q (equal force
  and displaced configuration) are merged, and of a zero-force set point's pairs only the strongest is
  kept (exact: the same hull; 1.15x / 1.6x / 1.9x faster at 4 / 7 / 13 set points per joint,
  ``benchmarks/bench_cage_merge.py``, ``docs/bench_cage_merge.json``).  The poses are scored a chunk at a
  time (:func:`cagekit.metrics.memory.pose_chunk`: the per-finger vectors and joint points of at most
  ``CHUNK_BYTES`` = 32 MiB of poses), and the compiled kernel computes the scaled sets for a sub-chunk of
  those (poses in parallel; at most ``CHUNK_BYTES``, (n_inputs + 1) * d * 8 bytes per pose: 0.24 MB for
  10^4 inputs in 3-D), never an n_inputs x n_poses array; each pose's radii depend on that pose alone, so
  the chunking changes no value.  :func:`hand_scores` refuses up front a run whose estimated peak memory
  (:mod:`cagekit.metrics.memory`) exceeds what the machine has available.  Its cost is one cage-strength
  evaluation per evaluated pair and pose (tens of ns each: per-finger
  tables, bounding-box rejections); the origin stands for all inputs of zero strength, so the
  radius step sees only the points of non-zero strength.
* H_O = sum_q r_cage(q) / (U_max * Q) with Q the **workspace size** of object O: the number of grid
  poses at which the object does not intersect the palm, the same for every design on the same grid.
  A pose the design cannot reach (not :attr:`~cagekit.energy.field.EnergyField.valid`) contributes
  r_cage = 0; it is not dropped (the dissertation: scores "normalized by workspace size", not skewed
  "towards hands with small reachable workspaces").  H = mean of H_O over the objects; M_avg = mean over
  the objects of sum_q r(q) / Q.  ``normalisation="per_valid_pose"`` divides by each design's own count
  of valid poses instead (the behaviour before 2026-12; it rewards hands that reach little); every
  :class:`ObjectScore` carries both (``H_O`` and ``H_O_per_valid``, ``Q`` and ``Q_valid``).

Conventions (where the dissertation is silent):

* Gradient space.  Non-circular objects (a rotational shape on a grid with several orientations) use
  3-D vectors (-dU/dx, -dU/dy, -(1 / rho) dU/dbeta): the third component is the torque as a force at
  the object's rim (rho = :attr:`Shape.radius`), the field's own scaling.  Circles (and grids with one
  orientation) use 2-D (dx, dy): their beta component is identically zero and a 3-D hull would be flat.
* A valid pose whose gradient is undefined along an axis (no defined neighbour on that axis) has a flat
  vector set there and radius 0; it still counts in Q.
* U_max is :attr:`Hand.u_max`, the largest energy the hand can store, sum over joints of
  tau_i K_i (hi_i - lo_i).  H has units of 1 / length (a force over an energy); M_avg is a force in
  the field's units (not normalised, so compare it between hands of equal torques).
* Cage strength s = 1 - L_open / w, clipped to [0, 1], with w the object's **smallest width**
  (:attr:`Shape.min_width`: a circle's diameter, a square's side), the size that must pass the gap:
  the dissertation's gap rule, the default (``containment=False``).  With ``containment=True`` an input
  also needs the object's reference point inside the grasp polygon of its displaced configuration (an
  object pushed from below by curled fingertips, outside the hand, is then not caged however small the
  gap between the tips): a stricter option, the default before 2026-12.
* A mirror-symmetric field (symmetric hand, object and grid) is scored on one pose of each mirror pair
  and copied to the other (:func:`mirror_partner`; exact).
* An object with no valid pose has H_O = mean radii = 0; it still counts in the means over objects
  (the design cannot handle it).  An object that fits nowhere on the grid (Q = 0) scores 0.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.errors import UserError
from cagekit.metrics.memory import FingerSize, pose_chunk
from cagekit.metrics.radii import (CHUNK_BYTES, _cage_radius, _check_two_fingers, _finger_points,  # noqa: F401
                                   _finger_vectors, _is_product, _plain_radius, gradient_dims, pose_vector_sets,
                                   valid_pose_indices)
from cagekit.metrics.results import (NORMALISATIONS, MetricResult, ObjectScore, check_normalisation,  # noqa: F401
                                     normalised_sum)

__all__ = ["ObjectScore", "MetricResult", "hand_scores", "check_hand_memory", "field_scores", "gradient_dims",
           "pose_vector_sets", "valid_pose_indices", "mirror_partner", "workspace_size", "NORMALISATIONS"]


def workspace_size(shape, grid) -> int:
    """Q of the documentation (The model, The metrics): the number of poses of ``grid`` at which ``shape`` does not intersect the palm
    (y <= 0).  It depends on the object and the grid only, never on the hand."""
    from cagekit.geometry.distance import shape_min_y

    return int(np.count_nonzero(shape_min_y(shape, grid.poses) >= -1e-9))


def mirror_partner(field) -> np.ndarray | None:
    """Flat index of each grid pose's mirror image (-x, y, -beta), when the field is mirror-symmetric.

    Symmetric means: two fingers, the second the mirror image of the first with the same set points
    (a full product of inputs), an object equal to its mirror image, a grid symmetric in x and beta,
    and finger energies that agree pose for mirrored pose (so the data, not only the model, is
    symmetric).  Then an input (i, j) at q and the input (j, i) at the mirror pose have mirrored forces
    (dx and dbeta change sign) and mirrored configurations, hence equal cage strengths and radii.
    Returns None otherwise.
    """
    from cagekit.energy.field import _mirror_map

    hand = field.hand
    if len(hand.fingers) != 2 or hand.fingers[1] != hand.fingers[0].mirrored() or not _is_product(field):
        return None
    sp0, sp1 = field.finger_setpoints
    if sp0.shape != sp1.shape or not np.array_equal(sp0, sp1):
        return None
    mm = _mirror_map(field.grid, field.shape)
    if mm is None:
        return None
    ix, ib = mm
    nx, ny, nb = field.grid.shape
    I, J, K = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nb), indexing="ij")
    partner = np.ravel_multi_index((ix[I], J, ib[K]), field.grid.shape).ravel()
    if not np.array_equal(field.valid.ravel(), field.valid.ravel()[partner]):
        return None
    e0 = field.finger_energy[0].reshape(len(sp0), -1)
    e1 = field.finger_energy[1].reshape(len(sp1), -1)
    tol = 1e-12 * max(hand.u_max, 1.0)
    if not np.allclose(e0, e1[:, partner], rtol=0.0, atol=tol, equal_nan=True):
        return None
    return partner


def field_scores(field, *, containment: bool = False, u_max: float | None = None,
                 symmetry: bool = True, normalisation: str = "workspace", rotation: str = "rho") -> ObjectScore:
    """Manipulability and caging-manipulability radii over the valid poses of one field.

    Parameters
    ----------
    field : EnergyField
        Of a two-finger hand, computed with ``displaced=True``.
    containment : bool
        Also require the object inside the grasp polygon for a non-zero cage strength (default: the
        dissertation's gap rule alone).
    normalisation : {"workspace", "per_valid_pose"}
        Divide the sums by the workspace size (default) or by the design's own count of valid poses.
    rotation : {"rho", "raw"}
        The rotational component of the force vectors: the torque over the object's characteristic
        length rho (default, the field's scaling) or the raw torque -dU/dbeta (the dissertation does not
        say which it used; ``docs/reproduction.md`` shows the effect).
    u_max : float, optional
        Normalisation of H_O (default ``field.hand.u_max``).
    symmetry : bool
        For a mirror-symmetric field (:func:`mirror_partner`) compute one pose of each mirror pair and
        copy it to the other (exact; about half the work).
    """
    _check_two_fingers(field.hand)
    check_normalisation(normalisation)
    if rotation not in ("rho", "raw"):
        raise UserError(f"unknown rotation scale {rotation!r}; allowed: rho, raw", source="rotation")
    grid = field.grid
    d = gradient_dims(field.shape, grid)
    idx = valid_pose_indices(field)
    Q = len(idx)
    partner = mirror_partner(field) if symmetry else None
    todo = idx if partner is None else idx[idx <= partner[idx]]
    U = float(field.hand.u_max if u_max is None else u_max)
    radius = np.full(grid.size, np.nan)
    cage = np.full(grid.size, np.nan)
    product = _is_product(field)
    flat = grid.flat
    # A chunk of poses at a time (each pose's radii depend on that pose alone: the same values as all at once),
    # so the per-finger vectors and joint points never exist for every pose together (cagekit.metrics.memory).
    sizes = [FingerSize(len(sp), f.n_joints) for sp, f in zip(field.finger_setpoints, field.hand.fingers)]
    step = pose_chunk(sizes, d, len(todo))
    for c0 in range(0, len(todo), step):
        sub = todo[c0:c0 + step]
        vecs = _finger_vectors(field, sub, d, rotation)
        r = _plain_radius(field, vecs, product)
        radius[sub] = r
        # s <= 1 puts the scaled set inside conv({0} and the unscaled set), so r_cage <= r: r = 0 gives 0.
        cage[sub] = 0.0
        live = np.flatnonzero(r > 0.0)
        if len(live):
            cage[sub[live]] = _cage_radius(field, [v[:, live] for v in vecs], _finger_points(field, sub[live]),
                                           flat[sub[live]], containment, merge=product)
        del vecs
    if partner is not None:
        radius[partner[todo]] = radius[todo]
        cage[partner[todo]] = cage[todo]
    sr = float(radius[idx].sum())
    src = float(cage[idx].sum())
    Q_ws = workspace_size(field.shape, grid)

    h_valid = normalised_sum(src, Q) / U if U > 0 else 0.0
    h_ws = normalised_sum(src, Q_ws) / U if U > 0 else 0.0
    n = Q_ws if normalisation == "workspace" else Q
    return ObjectScore(field.shape.spec, n, h_ws if normalisation == "workspace" else h_valid, normalised_sum(sr, n),
                       normalised_sum(src, n), radius.reshape(grid.shape), cage.reshape(grid.shape), d, grid,
                       Q_valid=Q, Q_workspace=Q_ws, H_O_per_valid=h_valid, H_O_workspace=h_ws,
                       normalisation=normalisation)


def check_hand_memory(hand, shapes, grids, per_joint: int, *, source: str | None = None,
                      lower: str = "per_joint (the set points per joint) or the pose grid (nx, ny, nbeta)") -> int:
    """UserError, before anything is computed, when :func:`hand_scores` of ``hand`` over ``shapes`` on
    ``grids`` (PoseGrids or their (nx, ny, nb) shapes) at ``per_joint`` set points per joint would need more
    memory than is available (:mod:`cagekit.metrics.memory`); returns the estimate in bytes."""
    from cagekit.metrics.memory import check_memory, planar_hand_bytes

    need = planar_hand_bytes(hand, shapes, grids, per_joint)
    shapes_ = [g.shape if hasattr(g, "shape") else tuple(g) for g in grids]
    big = max(shapes_, key=lambda t: int(t[0]) * int(t[1]) * int(t[2]))
    S = " x ".join(str(int(per_joint) ** f.n_actuators) for f in hand.fingers)
    what = (f"scoring {hand.name} ({big[0]} x {big[1]} x {big[2]} poses, {S} set points per finger, "
            f"{math.prod(int(per_joint) ** f.n_actuators for f in hand.fingers):.3g} input pairs)")
    return check_memory(need, what=what, lower=lower, source=source)


def hand_scores(hand, objects, *, grids=None, nx: int = 24, ny: int = 12, nbeta: int = 6, per_joint: int = 10,
                containment: bool = False, engine: str = "fast", keep_fields: list | None = None,
                normalisation: str = "workspace") -> MetricResult:
    """H, M_avg and per-object scores of ``hand`` over ``objects``.

    Parameters
    ----------
    hand : Hand or str
        A two-finger hand, or a reference for :func:`cagekit.kinematics.handfile.load_hand`
        (``builtin:t42f``, a YAML path).
    objects : Shape, spec string, or a sequence of them
    grids : sequence of PoseGrid, optional
        One per object; default :meth:`PoseGrid.default` with ``nx``, ``ny``, ``nbeta``.
    per_joint : int
        Set points per joint (each finger: the Cartesian product; the hand: all finger combinations).
    containment : bool
        See the module docstring.
    normalisation : {"workspace", "per_valid_pose"}
        See the module docstring.
    keep_fields : list, optional
        If given, the computed fields are appended to it (for figures).

    Examples
    --------
    The T42-like hand and one circle on a coarse grid (3 set points per joint); Q counts the 24 poses
    clear of the palm, of which the hand reaches 18:

    >>> from cagekit import load_hand
    >>> r = hand_scores(load_hand("builtin:t42f"), ["circle:radius=0.15"], nx=6, ny=4, nbeta=1, per_joint=3)
    >>> r.objects[0].Q, r.objects[0].Q_valid, round(r.H, 5), round(r.M_avg, 4)
    (24, 18, 0.00256, 0.261)
    """
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
    from cagekit.geometry.shapes import Shape, parse_object
    from cagekit.kinematics.handfile import load_hand

    hand = load_hand(hand)
    _check_two_fingers(hand)
    if isinstance(objects, (str, Shape)):
        objects = [objects]
    shapes = [parse_object(o) for o in objects]
    if not shapes:
        raise UserError("give at least one object", source="--object")
    if grids is None:
        grids = [PoseGrid.default(hand, s, nx, ny, nbeta) for s in shapes]
    check_hand_memory(hand, shapes, grids, per_joint)
    sps = setpoint_grid(hand, per_joint)
    items = []
    for s, g in zip(shapes, grids):
        f = compute_field(hand, s, g, finger_setpoints=sps, engine=engine, displaced=True)
        if keep_fields is not None:
            keep_fields.append(f)
        items.append(field_scores(f, containment=containment, normalisation=normalisation))
        del f  # one object's field at a time (the next is computed without this one held)
    H = float(np.mean([o.H_O for o in items]))
    M = float(np.mean([o.mean_radius for o in items]))
    return MetricResult(hand.name, float(hand.u_max), H, M, tuple(items), per_joint, containment, normalisation)
