"""The planar design study of SPEC section 7: configuration, objects, pose grid and the scorer.

Objects: five circles and five squares whose size (circle diameter, square side) runs from 15% to
40% of the finger length; squares at six orientations over their quarter-turn symmetry period.
Poses: a fixed 24 x 12 grid of positions in front of the hand, x in [-1, 1], y in [1/12, 1] (finger
length 1), the same for every design so that scores compare; poses whose object intersects the
palm (or an open finger) are excluded.  Actuation inputs: ``per_joint`` set points over each
joint's range, Cartesian product (the screening); then the refinement stage re-scores each
topology's best screened designs with finer inputs (:mod:`cagekit.design.refine`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from cagekit.design.refine import DEFAULT_LEVELS, DEFAULT_TOP, check_levels, per_joint_for, refine_config
from cagekit.design.store import DesignResult
from cagekit.design.topologies import D_VALUES, P_VALUES, PHI_VALUES, TOPOLOGIES, PlanarDesign, planar_designs
from cagekit.errors import UserError

__all__ = ["PlanarConfig", "default_objects", "score_planar_batch", "load_planar_config"]


def default_objects() -> list[str]:
    sizes = np.linspace(0.15, 0.40, 5)
    return [f"circle:radius={s / 2:.6g}" for s in sizes] + [f"square:side={s:.6g}" for s in sizes]


@dataclass(frozen=True)
class PlanarConfig:
    """Everything a planar sweep's scores depend on besides the design (hashed into the store)."""

    topologies: tuple[str, ...] = TOPOLOGIES
    p_values: tuple[float, ...] = P_VALUES
    d_values: tuple[float, ...] = D_VALUES
    phi_values: tuple[float, ...] = PHI_VALUES
    objects: tuple[str, ...] = field(default_factory=lambda: tuple(default_objects()))
    nx: int = 24
    ny: int = 12
    nbeta: int = 6
    per_joint: int = 4
    asymmetric: bool = False
    #: Fast-engine joint-grid resolution by joints per finger ("1", "2", "3").  Coarser than the
    #: interactive default for three-joint fingers; the sizes put the default set points (4 per
    #: joint) on grid values.  docs/design.md checks that the ranking does not change with finer
    #: grids and more set points.
    engine_sizes: dict = field(default_factory=lambda: {"1": [257], "2": [49, 25], "3": [25, 13, 13]})
    #: The refinement stage (:mod:`cagekit.design.refine`): the ``refine_top`` best screened designs
    #: of each topology re-scored with ``refine_levels`` set points per joint (by joints per finger);
    #: 0 skips it.  Symmetric sweeps only.
    refine_top: int = DEFAULT_TOP
    refine_levels: dict = field(default_factory=lambda: dict(DEFAULT_LEVELS))

    def to_dict(self) -> dict:
        """The screening configuration (hashed into the store; the refinement stage has its own)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()
                if k not in ("refine_top", "refine_levels")}

    def refine_dict(self) -> dict:
        """The configuration of the refinement stage."""
        return refine_config(self.to_dict(), self.refine_levels, self.refine_top)

    def __hash__(self) -> int:
        return hash(json.dumps(self.refine_dict(), sort_keys=True))

    def designs(self) -> list[PlanarDesign]:
        return planar_designs(self.topologies, self.p_values, self.d_values, self.phi_values)


def load_planar_config(path: str | None, **overrides) -> PlanarConfig:
    """Read a YAML sweep configuration (keys: the fields of :class:`PlanarConfig`)."""
    from cagekit.design.config import read_settings

    data = read_settings(path, set(PlanarConfig.__dataclass_fields__))
    data.update({k: v for k, v in overrides.items() if v is not None})
    src = str(path) if path else "--config"
    for k in ("p_values", "d_values", "phi_values", "objects", "topologies"):
        if k in data:
            if not isinstance(data[k], (list, tuple)) or not data[k]:
                raise UserError("must be a non-empty list", source=src, field=k)
            data[k] = tuple(data[k])
    for t in data.get("topologies", ()):
        if t not in TOPOLOGIES:
            raise UserError(f"unknown topology {t!r}; allowed: {', '.join(TOPOLOGIES)}", source=src, field="topologies")
    for k in ("nx", "ny", "nbeta", "per_joint"):
        if k in data and (not isinstance(data[k], int) or isinstance(data[k], bool) or data[k] < 1):
            raise UserError(f"must be a positive integer, got {data[k]!r}", source=src, field=k)
    if "refine_top" in data and (not isinstance(data["refine_top"], int) or isinstance(data["refine_top"], bool)
                                 or data["refine_top"] < 0):
        raise UserError(f"must be an integer >= 0 (0: no refinement stage), got {data['refine_top']!r}", source=src,
                        field="refine_top")
    if "refine_levels" in data:
        data["refine_levels"] = check_levels(data["refine_levels"], src)
    for k in ("p_values", "d_values", "phi_values"):
        for v in data.get(k, ()):
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise UserError(f"values must be finite numbers, got {v!r}", source=src, field=k)
    from cagekit.geometry.shapes import parse_object

    for o in data.get("objects", ()):
        parse_object(o, source=f"{src}: objects")
    return PlanarConfig(**data)


def study_grid(shape, nx: int = 24, ny: int = 12, nbeta: int = 6):
    from cagekit.energy.field import PoseGrid

    x = np.linspace(-1.0, 1.0, nx)
    y = np.linspace(1.0 / ny, 1.0, ny)
    beta = np.linspace(0.0, shape.period, nbeta, endpoint=False) if shape.rotational and nbeta > 1 else np.zeros(1)
    return PoseGrid(x, y, beta)


def score_planar_design(design: PlanarDesign, config: dict) -> DesignResult:
    """Score one design: H (caging manipulability) and M_avg over the study's objects."""
    return score_hand(design.id, design.params(), design.hand(), config)


def score_hand(design_id: str, params: dict, hand, config: dict) -> DesignResult:
    """H and M_avg of ``hand`` over the study's objects and grids, as a stored result."""
    from cagekit.energy.field import compute_field, setpoint_grid
    from cagekit.geometry.shapes import parse_object
    from cagekit.metrics.scores import field_scores

    objs = [parse_object(o) for o in config["objects"]]
    sizes = [tuple(config["engine_sizes"][str(f.n_joints)]) for f in hand.fingers]
    sps = setpoint_grid(hand, per_joint_for(config["per_joint"], hand))
    scores = []
    for o in objs:
        g = study_grid(o, config["nx"], config["ny"], config["nbeta"])
        fld = compute_field(hand, o, g, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False)
        scores.append(field_scores(fld))
    H = float(np.mean([r.H_O for r in scores]))
    M = float(np.mean([r.mean_radius for r in scores]))
    items = {o.spec: {"H_O": r.H_O, "Q": r.Q, "mean_radius": r.mean_radius, "mean_cage_radius": r.mean_cage_radius}
             for o, r in zip(objs, scores)}
    # The no-caging analogue of H: the same normalisation without the cage-strength weights.
    h_free = float(np.mean([r.mean_radius / hand.u_max if r.Q else 0.0 for r in scores]))
    return DesignResult(design_id, params, H, items, {"M_avg": M, "H_free": h_free, "U_max": float(hand.u_max)})


def score_planar_batch(batch, config: dict) -> list[DesignResult]:
    """Top-level (picklable) batch scorer for :func:`cagekit.design.sweep.run_sweep`."""
    return [score_planar_design(PlanarDesign.from_params(params), config) for _, params in batch]
