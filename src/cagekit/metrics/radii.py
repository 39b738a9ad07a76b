"""The radii r(q) and r_cage(q) of the design scores at selected poses of a field (docs: The model, The metrics).

The per-finger gradient vectors and displaced joint points at the poses, the plain radius from the
Minkowski sum of the fingers' sets, and the caging radius from the compiled cage-scaled sets
(:mod:`cagekit.metrics.cagesets`), a chunk of poses at a time; the definitions are in
:mod:`cagekit.metrics.scores`.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.errors import UserError
from cagekit.metrics.ball import MAXIT, TOL_BALL, inscribed_ball_radius, minkowski_ball_radius_batch
# CHUNK_BYTES: the bound on the working buffer of the caging radius (a chunk of poses x (n_inputs + 1) x d floats).
from cagekit.metrics.memory import CHUNK_BYTES

__all__ = ["CHUNK_BYTES", "gradient_dims", "valid_pose_indices", "pose_vector_sets"]


def gradient_dims(shape, grid) -> int:
    """3 for a rotational object on a grid with several orientations, else 2 (see module docstring)."""
    return 3 if (shape.rotational and len(grid.beta) > 1) else 2


def valid_pose_indices(field) -> np.ndarray:
    """Flat (C-order) indices of the valid poses of ``field``."""
    return np.flatnonzero(field.valid.ravel())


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


def _plain_radius(field, vecs: list[np.ndarray], product: bool | None = None) -> np.ndarray:
    """r(q) at the selected poses, from the per-finger vectors (S_k, Q, d); ``product``: whether the hand's
    inputs are every combination of the fingers' set points (default: :func:`_is_product`)."""
    Q = vecs[0].shape[1]
    if Q == 0:
        return np.zeros(0)
    if _is_product(field) if product is None else product:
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
