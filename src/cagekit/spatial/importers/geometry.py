"""The geometry of the import rules (:mod:`.tree`): link capsule radii (rule 5), fingertips (rule 6), a chain's
forward kinematics and the hand frame (rule 7)."""

from __future__ import annotations

import numpy as np

from cagekit.spatial.importers.warning import _warn


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _cross_radius(g, d: np.ndarray) -> float:
    if g.kind in ("sphere", "capsule", "cylinder"):
        return float(g.size[0])
    R = g.T[:3, :3]
    align = np.abs(R.T @ d) if np.linalg.norm(d) > 0 else np.array([0.0, 0.0, 1.0])
    k = int(np.argmax(align))
    return float(np.mean([g.size[i] for i in range(3) if i != k]))


def _axis_points(g, d: np.ndarray) -> np.ndarray:
    c, R = g.T[:3, 3], g.T[:3, :3]
    if g.kind == "sphere":
        return c[None]
    if g.kind in ("capsule", "cylinder"):
        return np.array([c - g.size[1] * R[:, 2], c + g.size[1] * R[:, 2]])
    align = np.abs(R.T @ d) if np.linalg.norm(d) > 0 else np.array([0.0, 0.0, 1.0])
    k = int(np.argmax(align))
    return np.array([c - g.size[k] * R[:, k], c + g.size[k] * R[:, k]])


def _leaf_tip(chain, links, source: str) -> np.ndarray:
    leaf = links[chain[-1].child]
    gs = [g for g in leaf.geoms]
    if not gs:
        _warn(f"finger {chain[-1].child!r}: the leaf link has no primitive collision geoms; the fingertip is "
              "its joint anchor", source)
        return np.zeros(3)
    c = np.mean([g.T[:3, 3] for g in gs], axis=0)
    d = c / np.linalg.norm(c) if np.linalg.norm(c) > 0 else np.array([0.0, 0.0, 1.0])
    pts = np.concatenate([_axis_points(g, d) for g in gs])
    return pts[int(np.argmax(np.linalg.norm(pts, axis=1)))]


def _chain_fk(chain, q) -> list:
    """Link frames (4x4, palm-link frame) of a chain at joint values q."""
    from cagekit.spatial.chain import axis_rotation

    T = np.eye(4)
    out = []
    for j, v in zip(chain, q):
        M = np.eye(4)
        if j.type == "R":
            M[:3, :3] = axis_rotation(_unit(j.axis), v)
        else:
            M[:3, 3] = v * _unit(j.axis)
        T = T @ j.origin @ M
        out.append(T)
    return out


def _hand_frame(palm_link, chains, tips, source: str):
    """(4x4 hand frame in the palm-link frame, palm half-extents (x, y)) (rule 7)."""
    bases = np.array([c[0].origin[:3, 3] for c in chains])
    closed = []
    for c, tip in zip(chains, tips):
        hi = [j.range[1] for j in c]
        T = _chain_fk(c, hi)[-1]
        closed.append(T[:3, :3] @ tip + T[:3, 3])
    closed = np.array(closed)
    boxes = [g for g in palm_link.geoms if g.kind == "box"]
    if boxes:
        g = max(boxes, key=lambda g: np.prod(g.size))
        R, c, h = g.T[:3, :3], g.T[:3, 3], np.asarray(g.size, dtype=float)
        k = int(np.argmin(h))
        z = R[:, k]
        if np.mean((closed - c) @ z) < 0:
            z = -z
        origin = c + h[k] * z
        inplane = [i for i in range(3) if i != k]
        m = np.mean(bases, axis=0) - origin
        m = m - (m @ z) * z
        if np.linalg.norm(m) < 1e-9:
            x = R[:, inplane[int(np.argmax(h[inplane]))]]
        else:  # the box's in-plane axis nearest the direction to the mean finger base
            i = inplane[int(np.argmax([abs(R[:, i] @ m) for i in inplane]))]
            x = R[:, i] * np.sign(R[:, i] @ m)
        y = np.cross(z, x)
        half = (float(max(abs(h[i] * (R[:, i] @ x)) for i in inplane)),
                float(max(abs(h[i] * (R[:, i] @ y)) for i in inplane)))
    else:
        _warn(f"the palm link {palm_link.name!r} has no collision box; the hand frame is the palm link's frame "
              "(z: its z axis) and the palm half-extents span the finger bases", source)
        origin, x, z = np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
        y = np.cross(z, x)
        ext = np.abs(bases[:, :2]).max(axis=0) if len(bases) else np.array([0.05, 0.05])
        half = (float(max(ext[0], 1e-3)), float(max(ext[1], 1e-3)))
    H = np.eye(4)
    H[:3, 0], H[:3, 1], H[:3, 2], H[:3, 3] = x, y, z, origin
    return H, half
