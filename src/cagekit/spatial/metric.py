"""The 6-D manipulability radius, M_avg and the ranking of spatial hands (docs: The model, The metrics; Spatial hands).

At a valid workspace pose q each hand input gives one generalised force w (6-D: three forces and three
torques over rho, :mod:`cagekit.spatial.field`).  The fingers are independent, so the hand's set is the
Minkowski sum P = S_1 + ... + S_m of the fingers' sets, and the manipulability r(q) is the radius of the
largest origin-centred ball inside conv(P) (0 when the origin is not strictly inside, or P is flat).
M_avg (per object) is "the average radius over entire workspace" (docs: The model, The metrics): the sum of r over the
workspace poses divided by the number Q of poses where the object does not intersect the palm, r = 0
where the hand cannot reach or push the object in every direction, or where the object overlaps an open
finger.  The workspace is the same for every hand (:meth:`~cagekit.spatial.field.Workspace.study`,
centred on the palm), and the objects are three cubes whose half-sides run over the planar study's radii
(0.15, 0.275, 0.40: sides 0.3, 0.55, 0.8); a hand's M_avg is the mean over the objects.  The definition
before 2026-12 (one cube of side 0.3, a workspace sized to each hand's palm, the mean over the poses
where the object overlaps neither the palm nor an open finger) is ``workspace="palm"`` with
``objects=["cube:side=0.3"]`` and :attr:`ObjectResult.m_avg_defined`.

**Coupled joints** (:attr:`~cagekit.spatial.model.SpatialHand.shared_inputs`, the Model B's two spread
joints driven by one servo): one actuator commands the same set point to every joint of a group; the
fingers still settle independently for a given command.  The hand's set is then the Minkowski sum of the
uncoupled fingers' sets and, for each coupled group, the union over the shared set point v of the sum of
its fingers' sets at v (formed explicitly).

**Radius of a Minkowski sum in 6-D**: :mod:`cagekit.spatial.minkowski`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from cagekit.spatial.minkowski import coupled_sets, field_radii, minkowski_radius, pose_sets

__all__ = ["minkowski_radius", "pose_sets", "coupled_sets", "field_radii", "ObjectResult", "HandResult",
           "rank_hands", "hand_m_avg", "check_spatial_memory", "DEFAULT_OBJECTS", "WORKSPACES"]

#: The objects of the ranking: three cubes (docs: The model, Spatial hands) of half-side 0.15, 0.275, 0.40 (the planar
#: study's radii) of the normalised finger length.
DEFAULT_OBJECTS = ("cube:side=0.3", "cube:side=0.55", "cube:side=0.8")
#: The workspace choices: "fixed" (the same for every hand, the default) or "palm" (sized to the hand's palm).
WORKSPACES = ("fixed", "palm")


@dataclass(frozen=True, eq=False)
class ObjectResult:
    """M_avg of one hand and one object (:func:`hand_m_avg`).

    Attributes
    ----------
    object : str
        The solid's canonical spec.
    Q : int
        Workspace poses where the object does not intersect the palm: the poses averaged over (the same for
        every hand on the same workspace).
    m_avg : float
        Sum of the radii over the workspace / Q (normalised force units; 0 when Q = 0).
    radius : (P,) float
        Radius at every workspace pose (flat, C order of :attr:`Workspace.poses`); NaN where undefined.
    energy_s, metric_s : float
        Wall time (s) of the energy field and of the radii.
    reached : int
        Defined poses some finger reaches (:attr:`SpatialField.valid`).
    all_reach : int
        Defined poses every finger reaches (:attr:`SpatialField.all_reach`).
    positive : int
        Poses with a radius > 0.
    defined : int
        Poses where the object overlaps neither the palm nor an open finger.
    m_avg_defined : float
        Mean radius over the ``defined`` poses (the definition before 2026-12).
    m_avg_err : float or None
        With ``tol`` (:func:`hand_m_avg`): the error estimate of the refined M_avg
        (:func:`cagekit.spatial.refine.refined_object`); None for the uniform grid.
    refined : dict or None
        With ``tol``: the refinement's summary (:meth:`~cagekit.spatial.refine.RefinedObject.to_dict`).
    """

    object: str
    Q: int
    m_avg: float
    radius: np.ndarray = field(repr=False)
    energy_s: float = 0.0
    metric_s: float = 0.0
    reached: int = 0
    all_reach: int = 0
    positive: int = 0
    defined: int = 0
    m_avg_defined: float = 0.0
    m_avg_err: float | None = None
    refined: dict | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary (without the radius array); ``M_avg_err`` and ``refined`` with ``tol``."""
        d = {"object": self.object, "poses": self.Q, "defined_poses": self.defined, "reached_poses": self.reached,
             "all_fingers_reach": self.all_reach, "positive_radius": self.positive, "M_avg": self.m_avg,
             "M_avg_defined": self.m_avg_defined,
             "energy_s": round(self.energy_s, 3), "metric_s": round(self.metric_s, 3)}
        if self.m_avg_err is not None:
            d["M_avg_err"] = self.m_avg_err
            d["refined"] = self.refined
        return d


@dataclass(frozen=True, eq=False)
class HandResult:
    """M_avg of one spatial hand over the objects (:func:`hand_m_avg`).

    Attributes
    ----------
    name : str
        The hand's name.
    actuators : int
        Its number of actuators (inputs).
    m_avg : float
        Mean of the objects' :attr:`ObjectResult.m_avg`.
    objects : tuple of ObjectResult
    elapsed_s : float
        Wall time (s) of the whole evaluation.
    settings : dict
        The resolution used (preset and overrides, stencil step ``h``, joint grids, objects).
    u_max : float
        The hand's U_max (the most energy its motors can store).
    m_avg_err : float or None
        With ``tol``: the mean of the objects' error estimates (the errors add, then divide); None otherwise.
    converged : bool or None
        With ``tol``: every pose of every object met its stopping rule.
    """

    name: str
    actuators: int
    m_avg: float
    objects: tuple
    elapsed_s: float
    settings: dict = field(default_factory=dict)
    u_max: float = float("nan")
    m_avg_err: float | None = None
    converged: bool | None = None

    def to_dict(self, detail: bool = False) -> dict:
        """JSON-ready summary; ``detail`` adds U_max, timings, the objects and the settings; ``M_avg_err`` and
        ``converged`` with ``tol``."""
        d = {"name": self.name, "actuators": self.actuators, "M_avg": self.m_avg}
        if self.m_avg_err is not None:
            d.update({"M_avg_err": self.m_avg_err, "converged": self.converged})
        if detail:
            d.update({"U_max": self.u_max, "elapsed_s": round(self.elapsed_s, 3),
                      "objects": [o.to_dict() for o in self.objects], "settings": self.settings})
        return d


#: Resolution presets of the ranking: (positions nx, ny, nz; orientations; inputs per joint; tendon inputs;
#: joint-grid cell budget per finger).  "standard" is the default and the benchmark setting (the library in
#: ~9 min, the Allegro in ~2.5 min on two cores); "fast" a few minutes; "fine" adds a workspace layer and
#: doubles the joint grids.  M_avg depends on the resolution, mostly through the inputs per joint (more
#: inputs, larger hulls): see benchmarks/bench_spatial.py and the module docstring.
PRESETS = {
    "test": dict(n=(3, 3, 2), n_orient=2, per_joint=3, tendon_inputs=4, budget=1500),
    "fast": dict(n=(5, 5, 3), n_orient=3, per_joint=4, tendon_inputs=8, budget=6000),
    "standard": dict(n=(7, 7, 3), n_orient=4, per_joint=5, tendon_inputs=8, budget=10000),
    "fine": dict(n=(7, 7, 4), n_orient=4, per_joint=5, tendon_inputs=10, budget=20000),
}


def spatial_inputs(finger, per_joint: int, tendon_inputs: int | None) -> int:
    """Inputs of one finger at ``per_joint`` set points per lead joint (:func:`cagekit.spatial.field.finger_inputs`),
    counted without building them."""
    n = int(per_joint) ** int(finger.n_lead)
    return n * int(tendon_inputs or 2 * per_joint) if finger.coupling is not None else n


def check_spatial_memory(hand, cfg: dict, sizes=None, *, preset: str = "standard", source: str = "preset") -> int:
    """UserError, before anything is computed, when :func:`hand_m_avg` of ``hand`` at the resolution ``cfg``
    (a :data:`PRESETS` entry with its overrides) and joint grids ``sizes`` would need more memory than is
    available (:func:`cagekit.metrics.memory.spatial_run_bytes`; ``sizes`` default: the engine's for the
    preset's budget); returns the estimate in bytes."""
    import math

    from cagekit.metrics.memory import FingerSize, check_memory, kernel_threads, spatial_run_bytes

    if sizes is None:
        from cagekit.spatial.engine import default_sizes

        sizes = [default_sizes(f, cfg["budget"]) for f in hand.fingers]
    per, tin = int(cfg["per_joint"]), cfg.get("tendon_inputs")
    ins = min(per, 16)
    fingers = [FingerSize(spatial_inputs(f, per, tin), int(f.n_joints), math.prod(int(s) + ins for s in sz))
               for f, sz in zip(hand.fingers, sizes)]
    coupled = 0
    for group in getattr(hand, "shared_inputs", ()):
        coupled += per * math.prod(max(1, fingers[k].S // per) for k, _ in group)
    nx, ny, nz = cfg["n"]
    poses = int(nx) * int(ny) * int(nz) * int(cfg["n_orient"])
    need = spatial_run_bytes(fingers, poses, threads=kernel_threads(), coupled=coupled)
    what = (f"the M_avg of {hand.name} ({poses} workspace poses, {' x '.join(str(f.S) for f in fingers)} inputs "
            "per finger)")
    return check_memory(need, what=what, lower=f"the preset (now {preset!r}: its inputs per joint and workspace)",
                        source=source)


def hand_m_avg(hand, objects=DEFAULT_OBJECTS, *, preset: str = "standard", h: float = 0.025, progress=None,
               workspace: str = "fixed", tol: float | None = None, start_per_joint: int = 3,
               max_rounds: int | None = None, **overrides) -> HandResult:
    """M_avg of one spatial hand over the workspace and the objects (module docstring).

    Parameters
    ----------
    hand : SpatialHand or str
        A spatial hand, or a reference for :func:`cagekit.spatial.handfile.load_spatial_hand`
        (``spatial:NAME``, a YAML path).
    objects : Solid, spec string, or a sequence of them
        Default :data:`DEFAULT_OBJECTS` (three cubes, sides 0.3, 0.55, 0.8).
    workspace : {"fixed", "palm"}
        The workspace: the same for every hand (default) or sized to the hand's palm (before 2026-12).
    preset : str
        A key of :data:`PRESETS` (``test``, ``fast``, ``standard``, ``fine``).
    h : float
        Translational stencil step (normalised length).
    progress : callable(hand_name, object_spec), optional
    tol : float, optional
        Refine the inputs per pose until each radius is within this relative tolerance and report
        ``M_avg_err`` (:func:`cagekit.spatial.refine.refined_object`, from ``start_per_joint`` inputs per actuator,
        at most ``max_rounds`` rounds per start, default :data:`cagekit.spatial.refine.MAX_ROUNDS`; the preset's
        ``per_joint`` and ``tendon_inputs`` are then not used).
        Default None: the preset's uniform inputs.
    **overrides
        Replace entries of the preset (``n``, ``n_orient``, ``per_joint``, ``tendon_inputs``, ``budget``).

    Returns
    -------
    HandResult
    """
    from cagekit.errors import UserError
    from cagekit.spatial.engine import default_sizes
    from cagekit.spatial.field import Workspace, compute_spatial_field
    from cagekit.spatial.handfile import load_spatial_hand
    from cagekit.spatial.objects import Solid, parse_solid

    if preset not in PRESETS:
        raise UserError(f"unknown preset {preset!r}; allowed: {', '.join(PRESETS)}", source="preset")
    if workspace not in WORKSPACES:
        raise UserError(f"unknown workspace {workspace!r}; allowed: {', '.join(WORKSPACES)}", source="workspace")
    hand = load_spatial_hand(hand)
    if isinstance(objects, (str, Solid)):
        objects = [objects]
    objects = [o.spec if isinstance(o, Solid) else o for o in objects]
    cfg = dict(PRESETS[preset])
    cfg.update(overrides)
    if tol is not None:
        import math

        if not (math.isfinite(tol) and 0 < tol < 1):
            raise UserError(f"must be a relative tolerance between 0 and 1 (e.g. 0.02), got {tol}", source="--tol")
        cfg.update(per_joint=int(start_per_joint), tendon_inputs=int(start_per_joint))
    t0 = time.perf_counter()
    res = []
    if tol is not None and max_rounds is None:
        from cagekit.spatial.refine import MAX_ROUNDS

        max_rounds = MAX_ROUNDS
    sizes = [default_sizes(f, cfg["budget"]) for f in hand.fingers]
    check_spatial_memory(hand, cfg, sizes, preset=preset)
    for spec in objects:
        solid = parse_solid(spec)
        ws = (Workspace.study(solid, n=cfg["n"], n_orient=cfg["n_orient"]) if workspace == "fixed"
              else Workspace.for_hand(hand, solid, n=cfg["n"], n_orient=cfg["n_orient"]))
        t1 = time.perf_counter()
        if tol is not None:
            res.append(_refined_result(hand, solid, ws, tol, cfg, h, sizes, max_rounds))
            if progress is not None:
                progress(hand.name, solid.spec)
            continue
        fld = compute_spatial_field(hand, solid, ws, per_joint=cfg["per_joint"], tendon_inputs=cfg["tendon_inputs"],
                                    h=h, sizes=sizes)
        t2 = time.perf_counter()
        r = field_radii(fld)
        t3 = time.perf_counter()
        q_def = int(np.sum(fld.defined[:, 0]))
        q = int(np.sum(fld.palm_ok[:, 0]))
        m = float(np.nansum(r[fld.palm_ok[:, 0]]) / q) if q else 0.0
        m_def = float(np.nanmean(r)) if q_def else 0.0
        res.append(ObjectResult(solid.spec, q, m, r, t2 - t1, t3 - t2, int(np.sum(fld.valid)),
                                int(np.sum(fld.all_reach)), int(np.sum(r > 0)), q_def, m_def))
        del fld  # one object's field at a time
        if progress is not None:
            progress(hand.name, solid.spec)
    m_avg = float(np.mean([o.m_avg for o in res]))
    settings = {"preset": preset, "workspace": workspace, **{k: (list(v) if isinstance(v, tuple) else v) for k, v in cfg.items()}, "h": h,
                "joint_grids": [list(s) for s in sizes], "objects": list(objects)}
    err = conv = None
    if tol is not None:
        settings.update(tol=tol, start_per_joint=int(start_per_joint), max_rounds=int(max_rounds))
        err = float(np.mean([o.m_avg_err for o in res]))
        conv = all(o.refined["converged"] for o in res)
    return HandResult(hand.name, hand.n_actuators, m_avg, tuple(res), time.perf_counter() - t0, settings,
                      hand.u_max, err, conv)


def _refined_result(hand, solid, ws, tol, cfg, h, sizes, max_rounds) -> ObjectResult:
    """One object's :class:`ObjectResult` from :func:`cagekit.spatial.refine.refined_object`."""
    from cagekit.spatial.refine import refined_object

    ref = refined_object(hand, solid, ws, tol=tol, per_joint=cfg["per_joint"], h=h, sizes=sizes,
                         max_rounds=max_rounds)
    r = ref.radius
    defined = np.isfinite(r)
    return ObjectResult(solid.spec, ref.Q, ref.m_avg, r, 0.0, ref.seconds, ref.reached, ref.all_reach,
                        int(np.sum(r > 0)), ref.defined,
                        float(np.nanmean(r)) if defined.any() else 0.0, ref.m_avg_err, ref.to_dict())


def rank_hands(hands, objects=DEFAULT_OBJECTS, *, preset: str = "standard", progress=None, workspace: str = "fixed",
               **overrides):
    """:func:`hand_m_avg` of each hand; returns the results in the order given."""
    return [hand_m_avg(h, objects, preset=preset, progress=progress, workspace=workspace, **overrides)
            for h in hands]
