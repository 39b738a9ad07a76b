"""Planar finger topologies and the parameterised symmetric two-finger designs of the documentation (Planar design study).

A design is ``(topology, p, d, phi)``: ``p`` half the palm width, ``d`` the distal-most link
length, ``phi`` one fixed direction per prismatic joint.  Finger length including half the palm is
1.  Link lengths:

* single-joint fingers: one link of length ``1 - p`` (``d`` is unused);
* otherwise the distal-most link has length ``d`` and the other links share ``l = 1 - p - d``
  equally, except that a proximal prismatic joint is part of the palm: its link is ``p`` and it
  takes no share of ``l``.  When no link is left to take ``l`` (topologies PR and PP), the distal
  link takes it too (length ``1 - p``), so the finger keeps unit length; those designs do not depend
  on ``d`` (they are kept, with their own ids, so every topology has the same (p, d) table).

Ranges (docs: The model, Fingers, joints and set points): first revolute joint [0, pi], later revolute joints [0, pi/2], prismatic
[l/2, l], proximal prismatic [0, p].  Torque 1; transmission 1 (R) or 1 / 0.15 (P, pinion radius
0.15).  The right finger's base is at (p, 0); the left finger is its mirror image.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from cagekit.constants import DEFAULT_PINION_RADIUS
from cagekit.kinematics.model import Finger, Hand, Joint

__all__ = ["TOPOLOGIES", "PlanarDesign", "planar_designs", "P_VALUES", "D_VALUES", "PHI_VALUES"]

#: The 14 serial-chain topologies of up to three R/P joints (docs: Planar design study).
TOPOLOGIES = ("R", "P", "RR", "PP", "RP", "PR", "RRR", "PPP", "RRP", "PPR", "RPR", "PRP", "RPP", "PRR")

P_VALUES = tuple(float(v) for v in np.linspace(0.0, 0.5, 5))
D_VALUES = tuple(float(v) for v in np.linspace(0.0625, 0.4, 5))
#: Five directions per prismatic joint, which gives the dissertation's ~6,250 designs (6,330).
PHI_VALUES = tuple(float(v) for v in np.linspace(0.0, math.pi / 2, 5))


@dataclass(frozen=True)
class PlanarDesign:
    """A symmetric two-finger planar hand design (plain data, stable id)."""

    topology: str
    p: float
    d: float
    phi: tuple[float, ...] = ()

    @property
    def id(self) -> str:
        """Stable id, e.g. ``RPR-p0.250-d0.147-phi0.785``; sorts by topology then parameters."""
        s = f"{self.topology}-p{self.p:.3f}-d{self.d:.3f}"
        if self.phi:
            s += "-phi" + "_".join(f"{v:.3f}" for v in self.phi)
        return s

    def params(self) -> dict:
        """Plain data (JSON) of the design; :meth:`from_params` inverts it."""
        return {"topology": self.topology, "p": self.p, "d": self.d, "phi": list(self.phi)}

    @staticmethod
    def from_params(d: dict) -> "PlanarDesign":
        """The design of :meth:`params` ``d``."""
        return PlanarDesign(d["topology"], float(d["p"]), float(d["d"]), tuple(float(v) for v in d.get("phi", ())))

    def link_lengths(self) -> list[float]:
        """Link lengths of one finger, proximal to distal (normalised: finger plus half palm = 1).

        The rules of the module docstring: ``[1 - p]`` for one joint; otherwise the distal link is
        ``d``, a proximal prismatic link is ``p`` and the other links share ``1 - p - d`` equally (PR,
        PP: the distal link is ``1 - p``).
        """
        t, p, d = self.topology, self.p, self.d
        n = len(t)
        if n == 1:
            return [1.0 - p]
        lengths: list[float | None] = [None] * n
        if t[0] == "P":
            lengths[0] = p
        lengths[-1] = d
        share = [i for i in range(n) if lengths[i] is None]
        l_rest = 1.0 - p - d
        if share:
            for i in share:
                lengths[i] = l_rest / len(share)
        else:
            lengths[-1] = 1.0 - p
        return [float(v) for v in lengths]

    def finger(self) -> Finger:
        """The right finger (base at (p, 0))."""
        lengths = self.link_lengths()
        joints, seen_r, k = [], False, 0
        for i, (jt, ln) in enumerate(zip(self.topology, lengths)):
            if jt == "R":
                rng = (0.0, math.pi) if not seen_r else (0.0, math.pi / 2)
                joints.append(Joint("R", ln, rng, 1.0, 1.0))
                seen_r = True
            else:
                rng = (0.0, ln) if i == 0 else (ln / 2, ln)
                joints.append(Joint("P", ln, rng, 1.0, 1.0 / DEFAULT_PINION_RADIUS, self.phi[k]))
                k += 1
        return Finger(tuple(joints), (self.p, 0.0), "right")

    def hand(self) -> Hand:
        """The symmetric two-finger hand: :meth:`finger` and its mirror image, palm width 2 p."""
        right = self.finger()
        return Hand(self.id, (right, right.mirrored()), palm_width=2 * self.p)


def planar_designs(topologies=TOPOLOGIES, p_values=P_VALUES, d_values=D_VALUES,
                   phi_values=PHI_VALUES) -> list[PlanarDesign]:
    """All designs of the given topologies in a stable order (topology order, then p, d, phi).

    Examples
    --------
    >>> designs = planar_designs()
    >>> len(designs), designs[0].id
    (6330, 'R-p0.000-d0.062')
    >>> [d.id for d in planar_designs(["RP"], p_values=[0.25], d_values=[0.4], phi_values=[0.0, 1.5707963267948966])]
    ['RP-p0.250-d0.400-phi0.000', 'RP-p0.250-d0.400-phi1.571']
    """
    out = []
    for t in topologies:
        n_p = t.count("P")
        ds = d_values if len(t) > 1 else (d_values[0],)
        for p, d in itertools.product(p_values, ds):
            for phi in itertools.product(phi_values, repeat=n_p):
                out.append(PlanarDesign(t, float(p), float(d), tuple(phi)))
    return out
