"""The general-chain form of a finger in a spatial hand file (:mod:`cagekit.spatial.chain`).

A finger whose joints have a ``frame`` or an ``axis`` (instead of the DH keys a, alpha, d, theta) is a
general chain::

    - name: index
      base: {origin: [0, 0, 0], x: [1, 0, 0], z: [0, 0, 1]}   # as for DH fingers (default identity)
      link_radius: 0.01            # default capsule radius of its links
      tip: [0, 0, 0.029]           # fingertip in the last body frame (required)
      joints:
        - type: R                  # R or P
          frame: {origin: [0, 0, 0.0164], x: [1, 0, 0], z: [0, 0, 1]}  # in the previous body frame
          axis: [0, 1, 0]          # in the joint frame (default [0, 0, 1])
          range: [-0.196, 1.61]    # required
          torque: 1.0              # default 1; transmission default 1
          link: [[0, 0, 0], [0, 0, 0.054]]   # optional polyline in the body frame (default: to the next joint)
          radius: 0.0118           # optional capsule radius of this link
          slider: false            # P only: the slider segment is part of the link
          collide: true
          name: ffj1               # optional
          follows: {joint: 1, ratio: 1.0, offset: 0}  # optional: no motor, q = offset + ratio q_joint

Numbers as in DH fingers (expressions of pi allowed).  A P joint's range may be negative (the joint frame
fixes where q = 0 is).  Mixing DH and general joints in one finger is refused.  ``follows`` couples a joint
rigidly to an earlier motorised joint of the finger (index in the finger's joint list): the finger's set
points and configurations are then those of its motorised joints (:mod:`cagekit.spatial.chain`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cagekit.errors import UserError
from cagekit.kinematics.filefields import check_keys, flag, joint_type, nonnegative

__all__ = ["is_chain_finger", "chain_finger_from_dict", "CHAIN_JOINT_KEYS"]

CHAIN_JOINT_KEYS = {"type", "frame", "axis", "range", "torque", "transmission", "link", "radius", "slider",
                    "collide", "name", "follows"}
_DH_KEYS = {"a", "alpha", "d", "theta", "pinion_radius"}


def is_chain_finger(fd: Any) -> bool:
    """A finger mapping whose joints use the general form (a ``frame``, ``axis`` or ``link`` key)."""
    js = fd.get("joints") if isinstance(fd, dict) else None
    return isinstance(js, list) and any(isinstance(j, dict) and ({"frame", "axis", "link"} & set(j)) for j in js)


def chain_finger_from_dict(fd: dict, index: int, link_radius: float, source: str, number, vec, base_frame):
    """Build the :class:`~cagekit.spatial.chain.ChainFinger` of finger ``index`` (``number``, ``vec`` and
    ``base_frame`` are the DH reader's field parsers, so messages read the same)."""
    from cagekit.spatial.chain import ChainFinger, ChainJoint

    field = f"fingers[{index}]"
    joints = []
    for k, jd in enumerate(fd["joints"]):
        jf = f"{field}.joints[{k}]"
        if isinstance(jd, dict) and _DH_KEYS & set(jd):
            raise UserError(f"mixes DH keys ({', '.join(sorted(_DH_KEYS & set(jd)))}) into a general-chain finger "
                            "(joints with frame/axis); write every joint of a finger one way", source=source,
                            field=jf)
        jd = check_keys(jd, CHAIN_JOINT_KEYS, source, jf)
        jt = joint_type(jd, source, jf)
        frame = base_frame(jd.get("frame", {}), source, f"{jf}.frame")
        axis = vec(jd.get("axis", [0, 0, 1]), 3, source, f"{jf}.axis")
        if not np.linalg.norm(axis) > 0:
            raise UserError("must be a non-zero vector", source=source, field=f"{jf}.axis")
        if "range" not in jd:
            raise UserError("is required for a general-chain joint: [lo, hi]", source=source, field=f"{jf}.range")
        rng = jd["range"]
        if not isinstance(rng, (list, tuple)) or len(rng) != 2:
            raise UserError(f"must be [lo, hi], got {rng!r}", source=source, field=f"{jf}.range")
        lo, hi = number(rng[0], source, f"{jf}.range[0]"), number(rng[1], source, f"{jf}.range[1]")
        if not lo < hi:
            raise UserError(f"needs lo < hi, got [{lo}, {hi}]", source=source, field=f"{jf}.range")
        if jt == "R" and hi - lo > 2 * np.pi + 1e-9:
            raise UserError(f"a revolute joint's range can span at most 2*pi, got [{lo:.6g}, {hi:.6g}]",
                            source=source, field=f"{jf}.range")
        torque = number(jd.get("torque", 1.0), source, f"{jf}.torque", positive=True)
        trans = number(jd.get("transmission", 1.0), source, f"{jf}.transmission", positive=True)
        pts = None
        if "link" in jd:
            lk = jd["link"]
            if not isinstance(lk, list) or len(lk) < 2:
                raise UserError("must be a list of at least two points [x, y, z]", source=source, field=f"{jf}.link")
            pts = np.array([vec(p, 3, source, f"{jf}.link[{m}]") for m, p in enumerate(lk)])
        radius = nonnegative(jd["radius"], number, source, f"{jf}.radius") if "radius" in jd else None
        flags = {key: flag(jd, key, default, source, jf) for key, default in (("slider", False), ("collide", True))}
        if flags["slider"] and jt != "P":
            raise UserError("'slider' applies to prismatic joints only", source=source, field=f"{jf}.slider")
        follows = None
        if "follows" in jd:
            fw = check_keys(jd["follows"], {"joint", "ratio", "offset"}, source, f"{jf}.follows")
            k0 = fw.get("joint")
            if isinstance(k0, bool) or not isinstance(k0, int) or not 0 <= k0 < k or joints[k0].follows is not None:
                raise UserError(f"must name an earlier joint of the finger with its own motor (0..{k - 1}), got "
                                f"{k0!r}", source=source, field=f"{jf}.follows.joint")
            ratio = number(fw.get("ratio", 1.0), source, f"{jf}.follows.ratio")
            if ratio == 0:
                raise UserError("must be non-zero", source=source, field=f"{jf}.follows.ratio")
            follows = (k0, ratio, number(fw.get("offset", 0.0), source, f"{jf}.follows.offset"))
        joints.append(ChainJoint(jt, frame, axis, (lo, hi), torque, trans, pts, radius, flags["slider"],
                                 flags["collide"], str(jd.get("name", "")), follows=follows))
    if "coupling" in fd:
        raise UserError("tendon coupling is supported for DH fingers only", source=source, field=f"{field}.coupling")
    if "tip" not in fd:
        raise UserError("is required for a general-chain finger: the fingertip [x, y, z] in the last body frame",
                        source=source, field=f"{field}.tip")
    tip = vec(fd["tip"], 3, source, f"{field}.tip")
    mirror = flag(fd, "mirror", False, source, field)
    r = nonnegative(fd.get("link_radius", link_radius), number, source, f"{field}.link_radius")
    try:
        finger = ChainFinger(tuple(joints), tip, base_frame(fd.get("base", {}), source, f"{field}.base"), mirror, r,
                             str(fd.get("name", f"finger {index + 1}")))
    except ValueError as exc:
        raise UserError(str(exc), source=source, field=f"{field}.joints") from None
    if all(np.linalg.norm(b - a) == 0 for i in range(finger.n_chain)
           for a, b in zip(finger.link_points(i)[:-1], finger.link_points(i)[1:])) \
            and not any(j.slider for j in joints):
        raise UserError("every link of the finger has zero length: give a tip or link points away from the joints",
                        source=source, field=f"{field}.joints")
    return finger
