"""Passive caging: how often does simply closing a tendon hand cage a circle?  (Docs: The model, Under-actuated fingers and passive caging.)

The hand has two identical coupled fingers (:func:`~cagekit.underactuated.tendon.tendon_hand`),
bases at x = +-p_w (the study's default, ``palm="half"``: p_w is the distance from the palm centre to
each finger base, as chapter 7 reads "the palm width p, one half of the palm is considered to be part
of each finger") or at x = +-p_w / 2 (``palm="full"``, p_w the whole palm, cagekit before 2026-12),
closing along their free-swing path.  The kernels below take the whole palm width; the study's p_w is
converted by :data:`PALM_READINGS`.  Why "half": on the same fixed grid of starting positions, it is
the reading under which the best c_T peaks at an interior palm size (p_w = 0.41 of 0.05..0.70), as the
dissertation reports ("a palm size that is 'just right'", because "when the palm grows too large, fixed
length fingers can no longer reach objects on the far ends of the grid"), while under "full" it rises
monotonically to the widest palm (``benchmarks/passive_palm_readings.py``, ``docs/reproduction.md``).  A circle of radius r is held fixed at a
starting position; each finger closes until it first touches it (the search of
:mod:`cagekit.underactuated.closing`, specialised to circles) or reaches its proximal stop.  Then:

* **Cage quality** c_q = L_open / (2 r), with L_open the minimum opening of the resulting grasp
  polygon (:func:`cagekit.caging.grasp.min_opening`: tip-to-link distances, 0 when the fingers
  cross).
* **Caged** when c_q <= 1 *and* the circle's centre lies inside the **cage region**: the part of the
  grasp polygon cut off by the minimum opening, i.e. bounded by the palm, the fingers and the
  segment from the fingertip that realises L_open to its closest point on the other finger (when
  the fingers cross, the grasp polygon up to their first crossing,
  :func:`cagekit.caging.grasp.grasp_polygon`).  The whole grasp polygon is not enough: a circle
  the fingers touch beyond the bottleneck (say, held from below by one finger while the other's
  tip nears that finger's base) lies inside it but escapes freely.
* **A finger that reaches its stop without touching** (it swept past the whole circle) gives no
  cage at that point: the documentation (The model, Under-actuated fingers and passive caging) scores the configuration "at the moment both fingers touch",
  and there is none.  The variant that scores the final configuration anyway
  (``require_contact=False``: the finger stays at its stop, same test) was considered, but a finger
  at its proximal stop lies along the palm with its distal link below it, so it cannot help enclose
  a circle above the palm; on a 405-design sample the variant gives exactly the same scores.
* A starting position where the circle overlaps the palm (y < r) is not a starting position.

**Grid of starting positions** (:class:`PassiveGrid`, default spacing h = 0.05 finger lengths):
``x_i = (i + 1/2) h`` for i < nx = 20 and ``y_j = (j + 1/2) h`` for j < ny = 20, i.e. the right half
(0, 1) x (0, 1) of the area in front of the hand, staggered so that no point lies on the symmetry
axis.  The hand is mirror-symmetric, so the point (-x, y) scores exactly as (x, y): each grid point
stands for itself and its mirror image, and c_T is the sum over the half grid (half the full-grid
sum).  Nothing outside can be caged: the centre of a caged circle lies inside the cage region, and
with unit-length fingers a closing finger never encloses points at y >= 1 or, as the tests check
by brute force on a wider grid, at x >= 1.

**Total cage score**  c_T = (1 / n_o) sum over radii and grid points with a cage of (1 - c_q).

**Contact search**: the compiled kernels of :mod:`cagekit.underactuated.passive_contact` (the
search and its guarantees are stated there); the cage test and the scoring loops are in
:mod:`cagekit.underactuated.passive_cage`; the design table, grid and configuration in
:mod:`cagekit.underactuated.passive_space`.

**Speed.**  About 4 ms of one core per design (10 radii, 800 centres: the 400 grid points and their
mirror images) on the 2-core development machine; designs run in parallel with ``parallel=True``
(Numba ``prange``) or one per worker process.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.underactuated.passive_cage import (_qualities, _score_batch, _score_from_contacts,
                                                _score_serial)
from cagekit.underactuated.passive_contact import (_COARSE, _GRAZE, _PROX_STOP, _coarse_pass, _design_contacts,
                                                   _design_table, _point_contacts)
from cagekit.underactuated.passive_space import (DEFAULT_RADII, N_TABLE, PALM_READINGS, PASSIVE_TABLE,  # noqa: F401
                                                 PassiveDesign, PassiveGrid, palm_width, passive_config,
                                                 passive_design_space, passive_designs)

__all__ = ["PassiveGrid", "PassiveDesign", "PASSIVE_TABLE", "DEFAULT_RADII", "passive_design_space",
           "passive_designs", "passive_config", "passive_cage_score", "passive_cage_scores", "score_passive",
           "score_passive_many", "passive_contact_times", "passive_cage_quality", "passive_cage_map", "PALM_READINGS",
           "palm_width"]


# --- Python fronts ---------------------------------------------------------------------------------
_TRIG: dict = {}


def _trig(n: int = N_TABLE) -> np.ndarray:
    """cos and sin of the table's proximal angles (2, n + 1), computed once per process."""
    if n not in _TRIG:
        t = np.linspace(0.0, _PROX_STOP, n + 1)
        _TRIG[n] = np.ascontiguousarray(np.stack([np.cos(t), np.sin(t)]))
    return _TRIG[n]


def _prep(radii, grid):
    g = PassiveGrid() if grid is None else grid
    r = np.asarray(radii, dtype=float).reshape(-1)
    if r.size == 0 or np.any(~np.isfinite(r)) or np.any(r <= 0):
        raise ValueError("radii must be positive finite numbers")
    order = np.argsort(-r, kind="stable")
    return g, np.ascontiguousarray(r[order]), order


def _unsort(a, order):
    inv = np.empty_like(order)
    inv[order] = np.arange(len(order))
    return a[..., inv]


def passive_cage_scores(designs, radii=DEFAULT_RADII, grid: PassiveGrid | None = None, *,
                        require_contact: bool = True, parallel: bool = True) -> tuple[np.ndarray, np.ndarray,
                                                                                       np.ndarray]:
    """Batched passive-caging scores.

    Parameters
    ----------
    designs : (n, 7) float
        Rows (r_p, r_d, k_p, k_d, l_p, l_d, p_w).
    radii : (n_o,) float
        Circle radii (the score averages over them).
    grid : PassiveGrid, optional
    require_contact : bool
        A point cages only if both fingers touch the circle (default, the documented rule); False also scores a
        closing in which a finger reached its stop untouched (module docstring).
    parallel : bool
        Spread the designs over Numba's threads (set False inside a process pool of one thread per
        worker).

    Returns
    -------
    c_T : (n,) float
        Total cage score.
    parts : (n, n_o) float
        Per radius (in the order given), the sum over caging grid points of (1 - c_q).
    counts : (n, n_o) int
        Per radius, the number of caging grid points.
    """
    g, r_desc, order = _prep(radii, grid)
    P = np.ascontiguousarray(np.atleast_2d(np.asarray(designs, dtype=float)))
    if P.shape[-1] != 7:
        raise ValueError("designs must have 7 columns (r_p, r_d, k_p, k_d, l_p, l_d, p_w)")
    if np.any(~np.isfinite(P)) or np.any(P[:, [0, 1, 2, 3, 4, 5]] <= 0) or np.any(P[:, 6] < 0):
        raise ValueError("design parameters must be finite, positive (palm width >= 0)")
    parts = np.zeros((len(P), len(r_desc)))
    counts = np.zeros((len(P), len(r_desc)), dtype=np.int64)
    fn = _score_batch if parallel else _score_serial
    fn(P, r_desc, np.ascontiguousarray(g.x), np.ascontiguousarray(g.y), _GRAZE, bool(require_contact), _trig(),
       parts, counts)
    parts = _unsort(parts, order)
    counts = _unsort(counts, order)
    return parts.mean(axis=1), parts, counts


def passive_cage_score(r_p: float, r_d: float, k_p: float, k_d: float, l_p: float, l_d: float, p_w: float,
                       radii=DEFAULT_RADII, grid: PassiveGrid | None = None, *, require_contact: bool = True) -> float:
    """Total cage score c_T of one design (module docstring); a pure function of its arguments."""
    c_T, _, _ = passive_cage_scores([[r_p, r_d, k_p, k_d, l_p, l_d, p_w]], radii, grid,
                                    require_contact=require_contact, parallel=False)
    return float(c_T[0])


def score_passive(design, config: dict | None = None) -> dict:
    """Score one design for the sweep framework.

    Parameters
    ----------
    design : PassiveDesign, dict of parameters, or (id, params)
    config : dict, optional
        :func:`passive_config` (radii, grid, require_contact); default the study's.

    Returns
    -------
    dict
        ``{"c_T": float, "radii": [...], "parts": [...], "counts": [...], "caged_points": int}``:
        per radius, the sum of (1 - c_q) and the number of caging grid points.
    """
    return score_passive_many([design], config)[0]


def score_passive_many(designs, config: dict | None = None, *, parallel: bool = False) -> list[dict]:
    """:func:`score_passive` for a batch (one compiled call; ``parallel`` spreads it over threads)."""
    cfg = passive_config() if config is None else config
    g = PassiveGrid(**cfg["grid"])
    rows = []
    for d in designs:
        if isinstance(d, PassiveDesign):
            p = d.params()
        elif isinstance(d, tuple) and len(d) == 2 and isinstance(d[1], dict):
            p = d[1]
        else:
            p = d
        rows.append([p["r_p"], p["r_d"], p["k_p"], p["k_d"], p["l_p"], p["l_d"], palm_width(p["p_w"], cfg)])
    c_T, parts, counts = passive_cage_scores(rows, cfg["radii"], g, require_contact=cfg["require_contact"],
                                             parallel=parallel)
    return [{"c_T": float(c_T[k]), "radii": [float(r) for r in cfg["radii"]],
             "parts": [float(v) for v in parts[k]], "counts": [int(v) for v in counts[k]],
             "caged_points": int(counts[k].sum())} for k in range(len(rows))]


def _raw_contacts(r_p, r_d, k_p, k_d, l_p, l_d, p_w, C, r_desc):
    c = (k_p * r_d) / (k_d * r_p)
    trig = _trig()
    n = trig.shape[1] - 1
    nc = n // _COARSE
    dp, tab, v2c = _design_table(l_p, l_d, p_w, c, trig)
    ox, oy = np.ascontiguousarray(C[:, 0]), np.ascontiguousarray(C[:, 1])
    cd1, cd2 = np.empty((nc + 1, len(C))), np.empty((nc + 1, len(C)))
    _coarse_pass(ox, oy, tab, dp, cd1, cd2)
    sti = np.empty((64, 2), dtype=np.int64)
    stc = np.empty((64 + 16 + 128, 6))
    out = np.empty((len(C), len(r_desc)))
    cfg = np.empty((len(C), len(r_desc), 4))
    cache = np.empty((2, n + 1))
    stamp = np.full(n + 1, -1, dtype=np.int64)
    for m in range(len(C)):
        _point_contacts(m, ox[m], oy[m], tab, dp, v2c, cd1, cd2, r_desc, _GRAZE, out[m], cfg[m], sti, stc, cache,
                        stamp)
    return out, cfg


def passive_cage_quality(r_p, r_d, k_p, k_d, l_p, l_d, p_w, centres, radii, *,
                         require_contact: bool = True) -> np.ndarray:
    """Cage quality c_q of closing a design on circles at arbitrary ``centres`` (m, 2).

    The scorer's test (module docstring) at any starting positions: (m, n_o) with NaN where the
    circle overlaps the palm (or, with ``require_contact``, a finger does not touch it), inf where
    the centre lies outside the cage region; a cage where c_q <= 1.
    """
    _, r_desc, order = _prep(radii, None)
    C = np.ascontiguousarray(np.asarray(centres, dtype=float).reshape(-1, 2))
    M = np.ascontiguousarray(C * np.array([-1.0, 1.0]))
    t_r, c_r = _raw_contacts(r_p, r_d, k_p, k_d, l_p, l_d, p_w, C, r_desc)
    t_l, c_l = _raw_contacts(r_p, r_d, k_p, k_d, l_p, l_d, p_w, M, r_desc)
    out = np.empty((len(C), len(r_desc)))
    _qualities(float(p_w), np.ascontiguousarray(C[:, 0]), np.ascontiguousarray(C[:, 1]), r_desc, t_r, c_r, t_l, c_l,
               bool(require_contact), out)
    return _unsort(out, order)


def passive_contact_times(r_p, r_d, k_p, k_d, l_p, l_d, p_w, centres, radii) -> tuple[np.ndarray, np.ndarray]:
    """Where the *right* finger of a design stops on circles at ``centres`` (m, 2), every radius.

    The scorer's kernel, exposed for tests and figures.

    Returns
    -------
    theta_p : (m, n_o) float
        Proximal contact angle; ``inf`` when the finger reaches its stop untouched; NaN when the
        circle overlaps the palm (y < r).
    config : (m, n_o, 4) float
        Joint and fingertip (jx, jy, tx, ty) where the finger stops.
    """
    _, r_desc, order = _prep(radii, None)
    C = np.ascontiguousarray(np.asarray(centres, dtype=float).reshape(-1, 2))
    out, cfg = _raw_contacts(r_p, r_d, k_p, k_d, l_p, l_d, p_w, C, r_desc)
    out = _unsort(out, order)
    cfg = np.moveaxis(_unsort(np.moveaxis(cfg, -1, 0), order), 0, -1)
    return np.where(out == -2.0, np.nan, np.where(out == -1.0, np.inf, out)), cfg


def passive_cage_map(r_p, r_d, k_p, k_d, l_p, l_d, p_w, radius: float, grid: PassiveGrid | None = None, *,
                     require_contact: bool = True) -> dict:
    """Per grid point, the closing result of one design on one circle (for figures and checks).

    Returns a dict: ``x`` (nx,), ``y`` (ny,) and (nx, ny) arrays ``theta_right``, ``theta_left``
    (where each finger stops: the contact angle, or pi at its stop), ``touched_right``,
    ``touched_left``, ``c_q`` (NaN off the starting positions or where a finger did not touch it,
    inf when the centre lies outside the cage region), ``caged``; the right finger's stop
    configuration ``right`` and the left's ``left`` (nx, ny, 3, 2) joint points; and ``c_T_part``,
    the sum of (1 - c_q) over the cages.
    """
    g = PassiveGrid() if grid is None else grid
    radii = np.array([float(radius)])
    c = (k_p * r_d) / (k_d * r_p)
    xs, ys = np.ascontiguousarray(g.x), np.ascontiguousarray(g.y)
    tc = np.empty((2, g.nx, g.ny, 1))
    cfg = np.empty((2, g.nx, g.ny, 1, 4))
    _design_contacts(l_p, l_d, p_w, c, radii, xs, ys, _GRAZE, _trig(), tc, cfg)
    cq = np.empty((g.nx, g.ny, 1))
    parts = np.zeros(1)
    counts = np.zeros(1, dtype=np.int64)
    _score_from_contacts(p_w, radii, xs, ys, tc, cfg, bool(require_contact), parts, counts, cq)
    tr, tl = tc[0, :, :, 0], tc[1, :, :, 0]
    q = cq[:, :, 0]
    bx = 0.5 * p_w

    def pts(k, sgn):
        q4 = cfg[k, :, :, 0]
        base = np.broadcast_to(np.array([sgn * bx, 0.0]), q4.shape[:2] + (2,))
        return np.stack([base, np.stack([sgn * q4[..., 0], q4[..., 1]], -1), np.stack([sgn * q4[..., 2], q4[..., 3]],
                                                                                      -1)], axis=-2)

    return {"x": g.x, "y": g.y, "theta_right": np.where(tr >= 0, tr, math.pi),
            "theta_left": np.where(tl >= 0, tl, math.pi), "touched_right": tr >= 0, "touched_left": tl >= 0,
            "c_q": q, "caged": np.isfinite(q) & (q <= 1.0), "right": pts(0, 1.0), "left": pts(1, -1.0),
            "c_T_part": float(parts[0])}
