"""The planar design study of the documentation (Planar design study): configuration, objects, pose grid and the scorer.

Objects: five circles and five squares whose *radius* (a circle's radius, a square's half-side) runs
from 15% to 40% of the finger length, as the dissertation says ("each shape's radius was varied over
five sizes, from 15% to 40% of the total finger length"); squares at six orientations over their
quarter-turn symmetry period.  (Before 2026-12 the sizes were diameters and sides, half as large.)
Poses: a fixed 24 x 12 grid of positions in front of the hand, x in [-1, 1], y in [1/12, 1] (finger
length 1), the same for every design so that scores compare; poses whose object intersects the
palm are excluded.  Scores divide by the workspace size (the palm-free poses, the same for every design;
unreachable poses count 0); the per-valid-pose normalisation is stored beside it.  The cage strength
follows the dissertation's gap rule (no containment test) unless ``containment`` is set.  Actuation inputs: ``per_joint`` set points over each
joint's range, Cartesian product (the screening); then the refinement stage re-scores each
topology's best screened designs with finer inputs (:mod:`cagekit.design.refine`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from cagekit.design.refine import DEFAULT_LEVELS, DEFAULT_TOP, check_levels, per_joint_for, refine_config
from cagekit.design.store import DesignResult
from cagekit.design.topologies import D_VALUES, P_VALUES, PHI_VALUES, TOPOLOGIES, PlanarDesign, planar_designs
from cagekit.constants import NBETA_MESSAGE
from cagekit.errors import UserError

__all__ = ["PlanarConfig", "default_objects", "score_planar_batch", "load_planar_config", "check_engine_sizes",
           "PHI_TOLERANCE"]


def default_objects() -> list[str]:
    """The study's ten objects (docs: Planar design study), as spec strings: five circles and five squares whose
    radii (circle radius, square half-side) run from 0.15 to 0.40 of the finger length in equal steps.

    >>> default_objects()[:2], default_objects()[-1]
    (['circle:radius=0.15', 'circle:radius=0.2125'], 'square:side=0.8')
    """
    radii = np.linspace(0.15, 0.40, 5)
    return [f"circle:radius={r:.6g}" for r in radii] + [f"square:side={2 * r:.6g}" for r in radii]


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
    #: Also require the object inside the grasp polygon for a non-zero cage strength (False: the
    #: dissertation's gap rule).
    containment: bool = False
    #: What H is ranked by: "workspace" (divide by the palm-free grid poses) or "per_valid_pose" (by the
    #: design's own valid poses, the definition before 2026-12).  Both are stored.
    normalisation: str = "workspace"
    #: The score definition: 2 since the 2026-12 fidelity changes (radii, workspace Q, gap rule).  Part of
    #: the hash, so stores of the earlier definition are never resumed with this one.
    score_definition: int = 2
    #: The refinement stage (:mod:`cagekit.design.refine`): the ``refine_top`` best screened designs
    #: of each topology re-scored with ``refine_levels`` set points per joint (by joints per finger);
    #: 0 skips it.  Symmetric sweeps only.
    refine_top: int = DEFAULT_TOP
    refine_levels: dict = field(default_factory=lambda: dict(DEFAULT_LEVELS))
    #: Score every design with inputs refined per pose to this relative tolerance
    #: (:func:`cagekit.metrics.adaptive.refined_scores`, the deciding inputs verified), storing H_err and each
    #: object's H_O_err; None: the uniform ``per_joint`` grid.  Hashed only when set, so stores of uniform
    #: sweeps keep their hash.
    tol: float | None = None
    #: Score the refinement stage's candidates (the ``refine_top`` best screened designs of each topology) with
    #: inputs refined per pose to this relative tolerance instead of ``refine_levels``: the screening prunes,
    #: the refinement ranks with errors (issue 17 item 4).  None: the uniform ``refine_levels``.
    refine_tol: float | None = None

    def to_dict(self) -> dict:
        """The screening configuration (hashed into the store; the refinement stage has its own)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()
                if k not in ("refine_top", "refine_levels", "refine_tol") and not (k == "tol" and v is None)}

    def refine_dict(self) -> dict:
        """The configuration of the refinement stage (with ``refine_tol``: the screening's, ``tol`` set to it and
        ``refine_top``; no levels)."""
        if self.refine_tol is not None:
            return {**self.to_dict(), "tol": float(self.refine_tol), "refine_top": int(self.refine_top)}
        return refine_config(self.to_dict(), self.refine_levels, self.refine_top)

    def __hash__(self) -> int:
        return hash(json.dumps(self.refine_dict(), sort_keys=True))

    def designs(self) -> list[PlanarDesign]:
        return planar_designs(self.topologies, self.p_values, self.d_values, self.phi_values)


#: The command-line option each override of :func:`load_planar_config` comes from (named in errors).
_OPTIONS = {"topologies": "--topologies", "per_joint": "--per-joint", "asymmetric": "--asymmetric",
            "refine_top": "--refine-top", "normalisation": "--per-valid-pose", "containment": "--containment",
            "tol": "--tol", "refine_tol": "--refine-tol"}
#: Numeric ranges of the design parameters (docs: Planar design study), as (low, high) closed bounds.
_P_RANGE = (0.0, 0.5)
_PHI_RANGE = (0.0, math.pi / 2)
_EPS = 1e-12
#: How far outside [0, pi/2] a phi value may lie (the 3-decimal rounding of design ids, e.g. phi1.571) before
#: it is rejected; such values are clipped into the range.
PHI_TOLERANCE = 1e-3


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_engine_sizes(sizes, source: str, field: str = "engine_sizes") -> dict:
    """``sizes`` as {"1": [n1], "2": [n1, n2], "3": [n1, n2, n3]}: fast-engine joint-grid points per joint
    (integers >= 2), by joints per finger."""
    example = '{"1": [257], "2": [49, 25], "3": [25, 13, 13]}'
    if not isinstance(sizes, Mapping):
        raise UserError(f"must be a mapping of joints per finger (1, 2, 3) to a list of that many joint-grid "
                        f"sizes (integers >= 2), e.g. {example}; got {sizes!r}", source=source, field=field)
    extra = sorted(str(k) for k in sizes if str(k) not in ("1", "2", "3"))
    if extra:
        raise UserError(f"unknown joint count(s) {', '.join(extra)}; allowed: 1, 2, 3", source=source, field=field)
    out = {}
    for n in (1, 2, 3):
        k = str(n)
        v = sizes.get(k, sizes.get(n))
        if (not isinstance(v, (list, tuple)) or len(v) != n
                or not all(_is_int(s) and s >= 2 for s in v)):
            raise UserError(f"needs a list of {n} integer(s) >= 2 for {n}-joint fingers (one joint-grid size per "
                            f"joint), got {v!r}; e.g. {example}", source=source, field=field)
        out[k] = [int(s) for s in v]
    return out


def load_planar_config(path: str | None, **overrides) -> PlanarConfig:
    """Read a YAML sweep configuration (keys: the fields of :class:`PlanarConfig`), checking every field.

    ``phi_values`` may lie up to :data:`PHI_TOLERANCE` outside [0, pi/2] (ids round them: phi1.571) and
    are clipped into the range; ``nbeta`` must be 1 or at least 3 (:data:`cagekit.constants.NBETA_MESSAGE`).

    ``overrides`` (not None) replace the file's values; they come from the command line, so errors in
    them name the option (:data:`_OPTIONS`) instead of the file.
    """
    from cagekit.design.config import read_settings

    data = read_settings(path, set(PlanarConfig.__dataclass_fields__))
    file_src = str(path) if path else "--config"
    given = {k: v for k, v in overrides.items() if v is not None}
    data.update(given)

    def src(k: str) -> str:
        return _OPTIONS.get(k, "--" + k.replace("_", "-")) if k in given else file_src

    def fail(k: str, message: str):
        # A command-line option is its own field: name it once.
        raise UserError(message, source=src(k), field=None if k in given else k)

    for k in ("p_values", "d_values", "phi_values", "objects", "topologies"):
        if k in data:
            if not isinstance(data[k], (list, tuple)) or not data[k]:
                fail(k, f"must be a non-empty list, got {data[k]!r}")
            data[k] = tuple(data[k])
    for t in data.get("topologies", ()):
        if not isinstance(t, str) or t not in TOPOLOGIES:
            fail("topologies", f"unknown topology {t!r}; allowed: {', '.join(TOPOLOGIES)}")
    if len(set(data.get("topologies", ()))) != len(data.get("topologies", ())):
        fail("topologies", f"each topology may be given once, got {', '.join(data['topologies'])}")
    minimum = {"nx": 2, "ny": 2, "nbeta": 1, "per_joint": 2}
    for k, lo in minimum.items():
        if k in data and (not _is_int(data[k]) or data[k] < lo):
            why = {"nx": " (the gradient needs two positions)", "ny": " (the gradient needs two positions)",
                   "per_joint": " (set points per joint: at least the two ends of each range)"}.get(k, "")
            fail(k, f"must be an integer >= {lo}{why}, got {data[k]!r}")
    if data.get("nbeta") == 2:
        fail("nbeta", NBETA_MESSAGE)
    for k in ("asymmetric", "containment"):
        if k in data and not isinstance(data[k], bool):
            fail(k, f"must be true or false, got {data[k]!r}")
    if "normalisation" in data and data["normalisation"] not in ("workspace", "per_valid_pose"):
        fail("normalisation", f"must be 'workspace' or 'per_valid_pose', got {data['normalisation']!r}")
    if "score_definition" in data and data["score_definition"] != 2:
        fail("score_definition", f"only score definition 2 (2026-12) is computed, got {data['score_definition']!r}")
    for k in ("tol", "refine_tol"):
        if data.get(k) is not None and not (_is_number(data[k]) and 0 < data[k] < 1):
            fail(k, f"must be a relative tolerance between 0 and 1 (e.g. 0.01), got {data[k]!r}")
    if data.get("tol") is not None and data.get("refine_tol") is not None:
        fail("refine_tol", "refines the refinement stage's candidates, which a sweep refined throughout (tol) does "
                           "not have: give tol or refine_tol, not both")
    if "refine_top" in data and (not _is_int(data["refine_top"]) or data["refine_top"] < 0):
        fail("refine_top", f"must be an integer >= 0 (0: no refinement stage), got {data['refine_top']!r}")
    if "refine_levels" in data:
        data["refine_levels"] = check_levels(data["refine_levels"], src("refine_levels"))
    if "engine_sizes" in data:
        data["engine_sizes"] = check_engine_sizes(data["engine_sizes"], src("engine_sizes"))
    for k in ("p_values", "d_values", "phi_values"):
        for v in data.get(k, ()):
            if not _is_number(v):
                fail(k, f"values must be finite numbers, got {v!r}")
        if k in data:
            ids = [f"{v:.3f}" for v in data[k]]
            if len(set(ids)) != len(ids):
                fail(k, f"values must be distinct (design ids round them to 3 decimals), got {list(data[k])}")
    for v in data.get("p_values", ()):
        if not _P_RANGE[0] - _EPS <= v <= _P_RANGE[1] + _EPS:
            fail("p_values", f"p (half the palm width) must be in [0, 0.5], got {v!r}")
    for v in data.get("d_values", ()):
        if not v > 0:
            fail("d_values", f"d (the distal link length) must be > 0, got {v!r}")
    for v in data.get("phi_values", ()):
        if not _PHI_RANGE[0] - PHI_TOLERANCE <= v <= _PHI_RANGE[1] + PHI_TOLERANCE:
            fail("phi_values", f"phi (the prismatic direction, rad) must be in [0, pi/2] = [0, {math.pi / 2:.6g}] "
                               f"(up to {PHI_TOLERANCE:g} outside, clipped), got {v!r}")
    if "phi_values" in data:
        # Design ids round phi to 3 decimals (pi/2 -> "phi1.571"): values that far outside the range are
        # the rounding, and are clipped into it.
        data["phi_values"] = tuple(min(max(float(v), _PHI_RANGE[0]), _PHI_RANGE[1]) for v in data["phi_values"])
    topologies = data.get("topologies", TOPOLOGIES)
    if any(len(t) > 1 for t in topologies):
        ps, ds = data.get("p_values", P_VALUES), data.get("d_values", D_VALUES)
        bad = [(p, d) for p in ps for d in ds if not p + d < 1.0]
        if bad:
            p, d = bad[0]
            k = "d_values" if "d_values" in data else "p_values"
            fail(k, f"p + d must be < 1 for every (p, d) pair, so that fingers of more than one joint keep "
                    f"links of length l = 1 - p - d > 0; got p = {p:g}, d = {d:g} (l = {1 - p - d:g})")
    from cagekit.geometry.shapes import parse_object

    for o in data.get("objects", ()):
        if not isinstance(o, str):
            fail("objects", f"each object must be a spec string such as 'circle:radius=0.1', got {o!r}")
        parse_object(o, source=f"{src('objects')}: objects")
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
    from cagekit.metrics.results import normalised_sum
    from cagekit.metrics.scores import field_scores

    objs = [parse_object(o) for o in config["objects"]]
    sizes = [tuple(config["engine_sizes"][str(f.n_joints)]) for f in hand.fingers]
    scores = []
    containment = bool(config.get("containment", True))
    norm = config.get("normalisation", "per_valid_pose")
    if config.get("tol") is not None:
        from cagekit.design.planar_refined import score_refined

        grids = [study_grid(o, config["nx"], config["ny"], config["nbeta"]) for o in objs]
        return score_refined(design_id, params, hand, objs, grids, sizes, config)
    sps = setpoint_grid(hand, per_joint_for(config["per_joint"], hand))
    for o in objs:
        g = study_grid(o, config["nx"], config["ny"], config["nbeta"])
        fld = compute_field(hand, o, g, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False)
        scores.append(field_scores(fld, containment=containment, normalisation="workspace"))
    U = float(hand.u_max)

    def mean(values) -> float:
        return float(np.mean(list(values)))

    # Both normalisations, from the same sums: workspace (Q = palm-free poses) and per valid pose.
    both = {"workspace": {"H": mean(r.H_O_workspace for r in scores),
                          "M_avg": mean(r.mean_radius for r in scores),
                          "H_free": mean(r.mean_radius / U for r in scores)},
            "per_valid_pose": {"H": mean(r.H_O_per_valid for r in scores),
                               "M_avg": mean(normalised_sum(r.mean_radius * r.Q, r.Q_valid) for r in scores),
                               "H_free": mean(normalised_sum(r.mean_radius * r.Q, r.Q_valid) / U for r in scores)}}
    items = {o.spec: {"H_O": r.H_O_workspace if norm == "workspace" else r.H_O_per_valid, "Q": r.Q_workspace,
                      "Q_valid": r.Q_valid, "H_O_workspace": r.H_O_workspace, "H_O_per_valid": r.H_O_per_valid,
                      "mean_radius": r.mean_radius, "mean_cage_radius": r.mean_cage_radius}
             for o, r in zip(objs, scores)}
    main, other = both[norm], both["per_valid_pose" if norm == "workspace" else "workspace"]
    suffix = "_per_valid" if norm == "workspace" else "_workspace"
    extras = {"M_avg": main["M_avg"], "H_free": main["H_free"], "U_max": U, "normalisation": norm}
    extras.update({k + suffix: v for k, v in other.items()})
    return DesignResult(design_id, params, main["H"], items, extras)


def score_planar_batch(batch, config: dict) -> list[DesignResult]:
    """Top-level (picklable) batch scorer for :func:`cagekit.design.sweep.run_sweep`."""
    return [score_planar_design(PlanarDesign.from_params(params), config) for _, params in batch]
