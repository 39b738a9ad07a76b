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
  ``benchmarks/bench_cage_merge.py``, ``docs/bench_cage_merge.json``).  The compiled kernel computes the scaled sets for a chunk of
  poses at a time (poses in parallel; at most ``CHUNK_BYTES`` = 32 MiB,
  (n_inputs + 1) * d * 8 bytes per pose: 0.24 MB for 10^4 inputs in 3-D), never an n_inputs x n_poses
  array.  Its cost is one cage-strength evaluation per evaluated pair and pose (tens of ns each: per-finger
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
from dataclasses import dataclass, field

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.errors import UserError
from cagekit.metrics.ball import MAXIT, TOL_BALL, inscribed_ball_radius, minkowski_ball_radius_batch

#: Bound on the working buffer of the caging radius (a chunk of poses x (n_inputs + 1) x d floats).
CHUNK_BYTES = 32 * 2**20

__all__ = ["ObjectScore", "MetricResult", "hand_scores", "field_scores", "gradient_dims", "pose_vector_sets",
           "valid_pose_indices", "mirror_partner", "workspace_size", "NORMALISATIONS"]

#: Score normalisations: divide by the workspace size (default) or by the design's own valid poses.
NORMALISATIONS = ("workspace", "per_valid_pose")


@dataclass(frozen=True, eq=False)
class ObjectScore:
    """Scores of one object over its pose grid.

    Attributes
    ----------
    object : str
        The object's spec string.
    Q : int
        The normalising count of ``normalisation``: the workspace size (grid poses free of the palm) or,
        ``per_valid_pose``, the number of valid poses.
    H_O : float
        sum_q r_cage(q) / (U_max * Q).
    mean_radius, mean_cage_radius : float
        sum_q r(q) / Q and sum_q r_cage(q) / Q (0 at unreachable poses).
    radius, cage_radius : (nx, ny, nb) float
        r(q) and r_cage(q) on the grid; NaN at invalid poses.
    dims : int
        Dimension of the gradient vectors (2 for circles, 3 otherwise).
    Q_valid, Q_workspace : int
        Valid poses (reached by every finger) and palm-free poses of the grid.
    H_O_per_valid, H_O_workspace : float
        H_O under each normalisation (one of them equals ``H_O``).
    normalisation : str
        ``"workspace"`` or ``"per_valid_pose"``.
    """

    object: str
    Q: int
    H_O: float
    mean_radius: float
    mean_cage_radius: float
    radius: np.ndarray = field(repr=False)
    cage_radius: np.ndarray = field(repr=False)
    dims: int = 3
    grid: object = field(default=None, repr=False)
    Q_valid: int = 0
    Q_workspace: int = 0
    H_O_per_valid: float = 0.0
    H_O_workspace: float = 0.0
    normalisation: str = "workspace"

    def to_dict(self, spec: str | None = None) -> dict:
        """The JSON item ``{"object", "H_O", "Q", "mean_radius", "mean_cage_radius", "Q_valid", "Q_workspace",
        "H_O_per_valid", "H_O_workspace", "normalisation"}``."""
        return {"object": self.object if spec is None else spec, "H_O": float(self.H_O), "Q": int(self.Q),
                "mean_radius": float(self.mean_radius), "mean_cage_radius": float(self.mean_cage_radius),
                "Q_valid": int(self.Q_valid), "Q_workspace": int(self.Q_workspace),
                "H_O_per_valid": float(self.H_O_per_valid), "H_O_workspace": float(self.H_O_workspace),
                "normalisation": self.normalisation}


@dataclass(frozen=True, eq=False)
class MetricResult:
    """Scores of a hand over a set of objects (see the module docstring)."""

    hand: str
    U_max: float
    H: float
    M_avg: float
    objects: tuple
    per_joint: int | None = None
    containment: bool = False
    normalisation: str = "workspace"

    def to_dict(self, specs=None) -> dict:
        """The ``cagekit metric --json`` contract; ``specs`` replaces the object strings (e.g. as typed)."""
        specs = [None] * len(self.objects) if specs is None else list(specs)
        return {"H": float(self.H), "M_avg": float(self.M_avg), "U_max": float(self.U_max),
                "normalisation": self.normalisation, "containment": bool(self.containment),
                "objects": [o.to_dict(s) for o, s in zip(self.objects, specs)]}


def gradient_dims(shape, grid) -> int:
    """3 for a rotational object on a grid with several orientations, else 2 (see module docstring)."""
    return 3 if (shape.rotational and len(grid.beta) > 1) else 2


def valid_pose_indices(field) -> np.ndarray:
    """Flat (C-order) indices of the valid poses of ``field``."""
    return np.flatnonzero(field.valid.ravel())


def workspace_size(shape, grid) -> int:
    """Q of the documentation (The model, The metrics): the number of poses of ``grid`` at which ``shape`` does not intersect the palm
    (y <= 0).  It depends on the object and the grid only, never on the hand."""
    from cagekit.geometry.distance import shape_min_y

    return int(np.count_nonzero(shape_min_y(shape, grid.poses) >= -1e-9))


def check_normalisation(normalisation: str) -> str:
    """``normalisation`` if it is one of :data:`NORMALISATIONS`, else a :class:`UserError`."""
    if normalisation not in NORMALISATIONS:
        raise UserError(f"unknown normalisation {normalisation!r}; allowed: {', '.join(NORMALISATIONS)}",
                        source="normalisation")
    return normalisation


def _finger_vectors(field, idx: np.ndarray, d: int, rotation: str = "rho") -> list[np.ndarray]:
    """Per finger (S_k, Q, d) gradient vectors at the poses ``idx``; NaN -> 0 (flat, radius 0).

    ``rotation="raw"`` makes the third component the raw torque -dU/dbeta (the field stores it over rho).
    """
    out = []
    for g in field.finger_gradients:
        v = g.reshape(g.shape[0], -1, 3)[:, idx, :d]
        v = np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
        if rotation == "raw" and d == 3:
            v = v.copy()
            v[..., 2] *= field.shape.radius
        out.append(np.ascontiguousarray(v))
    return out


def _finger_points(field, idx: np.ndarray) -> list[np.ndarray]:
    """Per finger (S_k, Q, n_k + 1, 2) displaced joint points at the poses ``idx``."""
    from cagekit.kinematics.fk import finger_points

    if field.finger_displaced is None:
        raise ValueError("the caging radius needs the displaced configurations: compute_field(..., displaced=True)")
    out = []
    for f, disp in zip(field.hand.fingers, field.finger_displaced):
        a = disp.reshape(disp.shape[0], -1, f.n_joints)[:, idx]
        out.append(np.ascontiguousarray(finger_points(f, a)))
    return out


def _is_product(field) -> bool:
    """Whether the hand inputs are every combination of the fingers' set points, each once."""
    sizes = [len(s) for s in field.finger_setpoints]
    n = math.prod(sizes)
    idx = field.index
    if len(idx) != n or np.any(idx < 0) or np.any(idx >= np.array(sizes)):
        return False
    # a mixed-radix code per row: all n codes distinct <=> all rows distinct (O(n), no sort)
    code = np.ravel_multi_index(tuple(idx.T), sizes)
    return bool(np.all(np.bincount(code, minlength=n) == 1))


def _plain_radius(field, vecs: list[np.ndarray]) -> np.ndarray:
    """r(q) at the selected poses, from the per-finger vectors (S_k, Q, d)."""
    Q = vecs[0].shape[1]
    if Q == 0:
        return np.zeros(0)
    if _is_product(field):
        return minkowski_ball_radius_batch([np.swapaxes(v, 0, 1) for v in vecs])
    from cagekit.metrics.ball import inscribed_ball_radius_batch

    out = np.empty(Q)
    step = max(1, 2_000_000 // max(1, field.n_inputs))  # bound the (chunk, n_inputs, d) buffer
    for q0 in range(0, Q, step):
        sl = slice(q0, q0 + step)
        pts = sum(v[field.index[:, k], sl] for k, v in enumerate(vecs))  # (n, chunk, d)
        out[sl] = inscribed_ball_radius_batch(np.swapaxes(pts, 0, 1))
    return out


def _check_two_fingers(hand):
    if len(hand.fingers) != 2:
        raise UserError(f"the caging manipulability needs a two-finger hand (the grasp polygon is defined for two "
                        f"fingers); {hand.name!r} has {len(hand.fingers)}")


def _cage_radius(field, vecs, pts, poses, containment: bool, merge: bool | None = None) -> np.ndarray:
    """r_cage at the selected poses: compiled cage-scaled sets, a chunk of poses at a time, then radii.

    ``merge`` (default: for hands whose inputs are every pair of finger set points): evaluate one pair per
    pair of finger-state classes (:func:`cagekit.metrics.cagesets.cage_points_product_kernel`), the same
    hull as every pair.
    """
    from cagekit.metrics import cagesets
    from cagekit.metrics.kernels import batch_radius

    if merge is None:
        merge = _is_product(field)

    Q = poses.shape[0]
    out = np.empty(Q)
    if Q == 0:
        return out
    index = np.ascontiguousarray(field.index, dtype=np.int64)
    n, d = len(index), vecs[0].shape[2]
    chunk = int(max(1, min(Q, CHUNK_BYTES // ((n + 1) * d * 8))))
    buf = np.empty((chunk, 1, n + 1, d))
    counts = np.empty((chunk, 1), dtype=np.int64)
    poses = np.ascontiguousarray(poses)
    status = np.empty(chunk, dtype=np.int64)
    for q0 in range(0, Q, chunk):
        m = min(chunk, Q - q0)
        if merge:
            cagesets.cage_points_product_kernel(vecs[0], vecs[1], pts[0], pts[1], poses, q0, float(field.shape.min_width),
                                               bool(containment), TOL_CONTACT, buf[:m], counts[:m])
        else:
            cagesets.cage_points_kernel(vecs[0], vecs[1], pts[0], pts[1], index, poses, q0,
                                       float(field.shape.min_width), bool(containment), TOL_CONTACT, buf[:m],
                                       counts[:m])
        batch_radius(buf[:m], counts[:m], TOL_BALL, MAXIT, out[q0:q0 + m], status[:m])
        for k in np.flatnonzero(status[:m] != 0):  # rare: the refinement gave up; qhull on the same set
            out[q0 + k] = inscribed_ball_radius(buf[k, 0, :counts[k, 0]])
    return out


def _explicit_sets(field, vecs, pts, poses, q: int, containment: bool):
    """(plain (n, d), scaled (n, d), strengths (n,)) at the q-th selected pose."""
    from cagekit.metrics.strength import cage_strength_kernel

    index = np.ascontiguousarray(field.index, dtype=np.int64)
    s = np.empty((len(index), 1))
    cage_strength_kernel(np.ascontiguousarray(pts[0][:, q:q + 1]), np.ascontiguousarray(pts[1][:, q:q + 1]),
                                 index, np.ascontiguousarray(poses[q:q + 1]), float(field.shape.min_width),
                                 bool(containment), TOL_CONTACT, s)
    plain = vecs[0][index[:, 0], q] + vecs[1][index[:, 1], q]
    return plain, s[:, 0:1] * plain, s[:, 0]


def pose_vector_sets(field, pose_index, containment: bool = False):
    """The vector sets at one grid pose, for figures and checks.

    Parameters
    ----------
    field : EnergyField
        Computed with ``displaced=True``.
    pose_index : (int, int, int)
        Grid index (ix, iy, ib) of a valid pose.

    Returns
    -------
    plain : (n_inputs, d) float
        w_theta = -grad U for every hand input.
    scaled : (n_inputs, d) float
        s_theta * w_theta.
    strength : (n_inputs,) float
        Cage strength s_theta of each input's displaced configuration.
    """
    _check_two_fingers(field.hand)
    flat = int(np.ravel_multi_index(tuple(int(i) for i in pose_index), field.grid.shape))
    if not field.valid.ravel()[flat]:
        raise ValueError(f"pose {tuple(pose_index)} is not a valid pose of this field")
    d = gradient_dims(field.shape, field.grid)
    idx = np.array([flat])
    vecs = _finger_vectors(field, idx, d)
    pts = _finger_points(field, idx)
    poses = field.grid.flat[idx]
    return _explicit_sets(field, vecs, pts, poses, 0, containment)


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
    vecs = _finger_vectors(field, todo, d, rotation)
    pts = _finger_points(field, todo)
    poses = grid.flat[todo]
    U = float(field.hand.u_max if u_max is None else u_max)
    radius = np.full(grid.size, np.nan)
    cage = np.full(grid.size, np.nan)
    radius[todo] = _plain_radius(field, vecs)
    # s <= 1 puts the scaled set inside conv({0} and the unscaled set), so r_cage <= r: r = 0 gives 0.
    cage[todo] = 0.0
    live = np.flatnonzero(radius[todo] > 0.0)
    cage[todo[live]] = _cage_radius(field, [v[:, live] for v in vecs], [p[:, live] for p in pts], poses[live],
                                    containment)
    if partner is not None:
        radius[partner[todo]] = radius[todo]
        cage[partner[todo]] = cage[todo]
    sr = float(radius[idx].sum())
    src = float(cage[idx].sum())
    Q_ws = workspace_size(field.shape, grid)

    def per(total: float, n: int) -> float:
        return total / n if n else 0.0

    h_valid = per(src, Q) / U if U > 0 else 0.0
    h_ws = per(src, Q_ws) / U if U > 0 else 0.0
    n = Q_ws if normalisation == "workspace" else Q
    return ObjectScore(field.shape.spec, n, h_ws if normalisation == "workspace" else h_valid, per(sr, n),
                       per(src, n), radius.reshape(grid.shape), cage.reshape(grid.shape), d, grid,
                       Q_valid=Q, Q_workspace=Q_ws, H_O_per_valid=h_valid, H_O_workspace=h_ws,
                       normalisation=normalisation)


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
    sps = setpoint_grid(hand, per_joint)
    items = []
    for s, g in zip(shapes, grids):
        f = compute_field(hand, s, g, finger_setpoints=sps, engine=engine, displaced=True)
        if keep_fields is not None:
            keep_fields.append(f)
        items.append(field_scores(f, containment=containment, normalisation=normalisation))
    H = float(np.mean([o.H_O for o in items]))
    M = float(np.mean([o.mean_radius for o in items]))
    return MetricResult(hand.name, float(hand.u_max), H, M, tuple(items), per_joint, containment, normalisation)
