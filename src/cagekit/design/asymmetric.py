"""Asymmetric planar designs: a right finger of one topology opposite a left finger of another.

The dissertation tried such pairs and found them worse than symmetric hands.  The full pair space
(6,330 squared) is far too large, so the asymmetric study pairs every two *different* topologies
at the same palm half-width ``p`` and distal length ``d``, with each prismatic direction phi at
the middle of its range (pi/4): 91 topology pairs x 25 (p, d) = 2,275 designs by default.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from cagekit.design.store import DesignResult
from cagekit.design.topologies import PlanarDesign
from cagekit.kinematics.model import Hand

__all__ = ["AsymmetricDesign", "asymmetric_designs", "score_asymmetric_batch"]


@dataclass(frozen=True)
class AsymmetricDesign:
    """A planar hand whose right finger is ``right``'s and whose left finger is the mirror of ``left``'s."""

    right: PlanarDesign
    left: PlanarDesign

    @property
    def id(self) -> str:
        """Stable id ``RIGHT_ID|LEFT_ID``."""
        return f"{self.right.id}|{self.left.id}"

    def params(self) -> dict:
        """Plain data (JSON) of the design; :meth:`from_params` inverts it."""
        return {"pair": f"{self.right.topology}|{self.left.topology}", "right": self.right.params(),
                "left": self.left.params(), "p": self.right.p, "d": self.right.d}

    @staticmethod
    def from_params(d: dict) -> "AsymmetricDesign":
        """The design of :meth:`params` ``d``."""
        return AsymmetricDesign(PlanarDesign.from_params(d["right"]), PlanarDesign.from_params(d["left"]))

    def hand(self) -> Hand:
        """The two-finger hand (palm width 2 p of the right design)."""
        return Hand(self.id, (self.right.finger(), self.left.finger().mirrored()), palm_width=2 * self.right.p)


def asymmetric_designs(config) -> list[AsymmetricDesign]:
    """Every pair of two different topologies of ``config`` (a :class:`~cagekit.design.planar.PlanarConfig`)
    at each (p, d) of its ``p_values`` x ``d_values``, prismatic directions pi/4 (module docstring).

    Single-joint topologies take the first ``d`` value (d is unused for them).  Stable order: topology
    pairs in ``config.topologies`` order, then p, then d.
    """
    mid = math.pi / 4
    out = []
    for a, b in itertools.combinations(config.topologies, 2):
        for p, d in itertools.product(config.p_values, config.d_values):
            ra = PlanarDesign(a, p, d if len(a) > 1 else config.d_values[0], (mid,) * a.count("P"))
            lb = PlanarDesign(b, p, d if len(b) > 1 else config.d_values[0], (mid,) * b.count("P"))
            out.append(AsymmetricDesign(ra, lb))
    return out


def score_asymmetric_batch(batch, config: dict) -> list[DesignResult]:
    """Top-level (picklable) batch scorer for :func:`cagekit.design.sweep.run_sweep`.

    ``batch`` is a list of ``(id, params)`` of :meth:`AsymmetricDesign.params`; each design is scored as
    the planar study scores a hand (:func:`cagekit.design.planar.score_hand`: H and M_avg over
    ``config["objects"]``).
    """
    from cagekit.design.planar import score_hand

    out = []
    for did, params in batch:
        design = AsymmetricDesign.from_params(params)
        out.append(score_hand(did, params, design.hand(), config))
    return out
