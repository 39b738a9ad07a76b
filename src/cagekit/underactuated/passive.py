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

**Contact search** (the method of :mod:`cagekit.underactuated.closing`, specialised to circles).
Per design the free-swing path is tabulated once, 2048 steps of theta_p over [0, pi] (h = pi / 2048;
no trigonometry inside the search: angles within a step are turned by Taylor series, exact in
double precision).  For each centre the distance d(t) to the links is sampled on 64 coarse
intervals; an interval is searched only if the Lipschitz bound (d(a) + d(b)) / 2 - V (b - a) / 2,
per link, does not exclude a contact (V: the fastest point of the link, l_p for the proximal one,
``|l_p e'(t) + L e'(a_d)|`` at the tip for the distal one); searched intervals are split on the
table, left half first, and a table step with no sign change is split continuously until
V w / 2 < 1e-9.  In the first table step whose end touches, the crossing is taken as the step's only
one and found by regula falsi to |d - r| < 1e-10.  So a contact is missed only if it is shallower
than 1e-9, or if the circle is entered and left again within that one step before the contact found
(a graze shallower than about (V h)^2 / (8 r) < 5e-5).  The radii are searched from the largest down,
each starting where the last one touched (a larger circle is touched first).  Tests hold the kernel
to dense sampling of the path.

**Speed.**  About 4 ms of one core per design (10 radii, 800 centres: the 400 grid points and their
mirror images) on the 2-core development machine; designs run in parallel with ``parallel=True``
(Numba ``prange``) or one per worker process.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from cagekit.caging.grasp import first_crossing, grasp_polygon, min_opening
from cagekit.caging.polygon import point_in_polygon
from cagekit.constants import TOL_CONTACT
from cagekit.underactuated.bracket import (falsi_point, illinois_update, pop_interval, push_interval,
                                           split_interval)

__all__ = ["PassiveGrid", "PassiveDesign", "PASSIVE_TABLE", "DEFAULT_RADII", "passive_design_space",
           "passive_designs", "passive_config", "passive_cage_score", "passive_cage_scores", "score_passive",
           "score_passive_many", "passive_contact_times", "passive_cage_quality", "passive_cage_map", "PALM_READINGS",
           "palm_width"]

#: The design sweep of the documentation (The model, Under-actuated fingers and passive caging) (normalised to unit finger length; l_d = 1 - l_p).
PASSIVE_TABLE = {
    "r_p": (0.10,),
    "r_d": tuple(float(v) for v in np.linspace(0.075, 0.15, 10)),
    "k_p": (0.025,),
    "k_d": tuple(float(v) for v in np.linspace(0.01, 0.10, 20)),
    "l_p": tuple(float(v) for v in np.linspace(0.10, 0.90, 20)),
    "p_w": tuple(float(v) for v in np.linspace(0.05, 0.70, 10)),
}
#: Readings of the study's palm parameter p_w: the factor that turns it into the whole palm width the
#: kernels take (finger bases at +-p_w * factor / 2).  "half" is the default (module docstring).
PALM_READINGS = {"half": 2.0, "full": 1.0}
#: Object radii r_o of the study: 10 circles from 0.15 to 0.30.
DEFAULT_RADII = tuple(float(v) for v in np.linspace(0.15, 0.30, 10))

_N_TABLE = 2048  # theta_p steps of the tabulated free-swing path
_COARSE = 32  # table steps per coarse interval (64 coarse intervals)
_PROX_STOP = math.pi
_DIST_STOP = math.pi / 2


@dataclass(frozen=True)
class PassiveGrid:
    """Starting positions of the passive study: the staggered right half-grid (module docstring).

    ``x = (i + 1/2) spacing``, i < nx; ``y = (j + 1/2) spacing``, j < ny; each point also stands
    for its mirror image (-x, y).
    """

    spacing: float = 0.05
    nx: int = 20
    ny: int = 20

    @property
    def x(self) -> np.ndarray:
        return (np.arange(self.nx) + 0.5) * self.spacing

    @property
    def y(self) -> np.ndarray:
        return (np.arange(self.ny) + 0.5) * self.spacing

    def to_dict(self) -> dict:
        return {"spacing": self.spacing, "nx": self.nx, "ny": self.ny}


@dataclass(frozen=True)
class PassiveDesign:
    """One design of the passive sweep, with its stable id (see :func:`passive_design_space`)."""

    id: str
    index: int
    r_p: float
    r_d: float
    k_p: float
    k_d: float
    l_p: float
    l_d: float
    p_w: float

    def params(self) -> dict:
        """The design parameters as plain data (JSON-serialisable)."""
        return {"r_p": self.r_p, "r_d": self.r_d, "k_p": self.k_p, "k_d": self.k_d, "l_p": self.l_p,
                "l_d": self.l_d, "p_w": self.p_w}

    @property
    def values(self) -> tuple[float, ...]:
        """(r_p, r_d, k_p, k_d, l_p, l_d, p_w), the argument order of :func:`passive_cage_score`."""
        return (self.r_p, self.r_d, self.k_p, self.k_d, self.l_p, self.l_d, self.p_w)


def passive_design_space(table: dict | None = None) -> list[PassiveDesign]:
    """The 40,000 designs of the dissertation's table (docs: The model, Under-actuated fingers and passive caging), in a stable order with stable ids.

    Order: nested loops in the table's order, the last fastest: r_p, r_d, k_p, k_d, l_p, p_w (so
    index = ((i_rd * 20 + i_kd) * 20 + i_lp) * 10 + i_pw for the default table).  The id spells
    the indices: ``rp0-rd3-kp0-kd12-lp7-pw9``; it does not depend on floating-point formatting.
    l_d = 1 - l_p.
    """
    t = PASSIVE_TABLE if table is None else table
    keys = ("r_p", "r_d", "k_p", "k_d", "l_p", "p_w")
    tags = ("rp", "rd", "kp", "kd", "lp", "pw")
    out = []
    ranges = [range(len(t[k])) for k in keys]
    for n, idx in enumerate(itertools.product(*ranges)):
        v = {k: float(t[k][i]) for k, i in zip(keys, idx)}
        did = "-".join(f"{tag}{i}" for tag, i in zip(tags, idx))
        out.append(PassiveDesign(did, n, v["r_p"], v["r_d"], v["k_p"], v["k_d"], v["l_p"], 1.0 - v["l_p"], v["p_w"]))
    return out


def passive_designs(table: dict | None = None) -> list[tuple[str, dict]]:
    """``(id, params)`` pairs of :func:`passive_design_space`, the form the sweep framework takes."""
    return [(d.id, d.params()) for d in passive_design_space(table)]


def passive_config(radii=DEFAULT_RADII, grid: PassiveGrid | None = None, require_contact: bool = True,
                   palm: str = "half") -> dict:
    """Everything besides the design that the score depends on (plain data, for the sweep store)."""
    if palm not in PALM_READINGS:
        raise ValueError(f"palm must be one of {', '.join(PALM_READINGS)}, got {palm!r}")
    g = PassiveGrid() if grid is None else grid
    return {"radii": [float(r) for r in radii], "grid": g.to_dict(), "require_contact": bool(require_contact),
            "table_steps": _N_TABLE, "palm": palm,
            "rule": "both fingers touch, c_q = L_open / (2 r) <= 1, centre inside the cage region"}


def palm_width(p_w: float, config: dict | None = None) -> float:
    """The whole palm width of a study design with palm parameter ``p_w`` under ``config["palm"]``
    (stores written before 2026-12 have no key: the "full" reading)."""
    palm = "half" if config is None else config.get("palm", "full")
    return float(p_w) * PALM_READINGS[palm]


# --- compiled kernels ------------------------------------------------------------------------------
# Design constants travel in one vector ``dp``: base x, link lengths, free-swing ratio, the links'
# inverse squared lengths, the table step, where the distal joint reaches its stop, and the
# Lipschitz constant of the proximal link's distance.
_BX, _LP, _LD, _C, _INV1, _INV2, _H, _TSTOP, _V1 = range(9)
_NDP = 9
#: A contact is found when the distance is within this of the radius (touching: |gap| < 1e-10).
_TOL_G = 1e-10


@nb.njit(cache=True, inline="always")
def _psd(px, py, ax, ay, ex, ey, inv):
    """Distance from p to the segment a -> a + e, with inv = 1 / |e|^2 (no division)."""
    t = ((px - ax) * ex + (py - ay) * ey) * inv
    t = min(max(t, 0.0), 1.0)
    dx = px - ax - t * ex
    dy = py - ay - t * ey
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def _table_d(ox, oy, tab, k, dp):
    """Distances from O to the proximal and distal links at table step k (no trigonometry)."""
    bx = dp[_BX]
    jx = tab[0, k]
    jy = tab[1, k]
    return (_psd(ox, oy, bx, 0.0, jx - bx, jy, dp[_INV1]),
            _psd(ox, oy, jx, jy, tab[2, k], tab[3, k], dp[_INV2]))


@nb.njit(cache=True, inline="always")
def _cached_d(ox, oy, tab, k, dp, cache, stamp, pid):
    """:func:`_table_d` remembered per point (``stamp[k] == pid``): the radii revisit the same steps."""
    if stamp[k] == pid:
        return cache[0, k], cache[1, k]
    d1, d2 = _table_d(ox, oy, tab, k, dp)
    cache[0, k] = d1
    cache[1, k] = d2
    stamp[k] = pid
    return d1, d2


@nb.njit(cache=True, inline="always")
def _rot(cs, sn, d):
    """(cos, sin) of an angle turned by a small d (|d| < 0.01): Taylor series, exact in double."""
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))))
    return cs * cd - sn * sd, sn * cd + cs * sd


@nb.njit(cache=True, inline="always")
def _distal_angle(t, c):
    return t + min(c * t, _DIST_STOP)


@nb.njit(cache=True, inline="always")
def _pose_local(t, ka, tab, dp):
    """Joint (jx, jy) and distal link vector (ex, ey) at t within table step ka: no trigonometry."""
    ta = ka * dp[_H]
    c1, s1 = _rot(tab[4, ka], tab[5, ka], t - ta)
    c2, s2 = _rot(tab[6, ka], tab[7, ka], _distal_angle(t, dp[_C]) - _distal_angle(ta, dp[_C]))
    return dp[_BX] + dp[_LP] * c1, dp[_LP] * s1, dp[_LD] * c2, dp[_LD] * s2


@nb.njit(cache=True, inline="always")
def _local_d(t, ka, ox, oy, tab, dp):
    jx, jy, ex, ey = _pose_local(t, ka, tab, dp)
    bx = dp[_BX]
    return _psd(ox, oy, bx, 0.0, jx - bx, jy, dp[_INV1]), _psd(ox, oy, jx, jy, ex, ey, dp[_INV2])


@nb.njit(cache=True)
def _illinois(a, b, ga, gb, r, ox, oy, ka, tab, dp):
    """Root of g = (min-link distance - r) in [a, b] (ga > 0 >= gb) within table step ka.

    Regula falsi with the Illinois modification; stops when |g| < :data:`_TOL_G` (touching, well
    inside TOL_CONTACT) or the bracket is narrower than 1e-12 rad, and returns that parameter.
    """
    side = 0
    for _ in range(60):
        m = falsi_point(a, b, ga, gb)
        d1, d2 = _local_d(m, ka, ox, oy, tab, dp)
        gm = min(d1, d2) - r
        if abs(gm) < _TOL_G:
            return m
        a, b, ga, gb, side = illinois_update(a, b, ga, gb, m, gm, side)
        if b - a <= 1e-12:
            break
    return a


@nb.njit(cache=True)
def _continuous(a, b, d1a, d2a, d1b, d2b, r, ox, oy, ka, tab, dp, v2, graze, st):
    """First contact in [a, b] (one table step) by Lipschitz-certified bisection; -1 if none.

    ``st`` (cap, 6): the stack, rows (a, b, d1a, d2a, d1b, d2b) (:mod:`cagekit.underactuated.bracket`).
    """
    v1 = dp[_V1]
    dists = st[:, 2:]
    top = push_interval(st, dists, 0, a, b, d1a, d2a, d1b, d2b)
    while top > 0:
        top, a, b, d1a, d2a, d1b, d2b = pop_interval(st, dists, top)
        w = b - a
        if min(d1b, d2b) <= r:
            # Within one table step the first crossing is the only one (module docstring).
            return _illinois(a, b, min(d1a, d2a) - r, min(d1b, d2b) - r, r, ox, oy, ka, tab, dp)
        lb = min(0.5 * (d1a + d1b) - 0.5 * v1 * w, 0.5 * (d2a + d2b) - 0.5 * v2 * w)
        if lb > r or 0.5 * max(v1, v2) * w <= graze or top + 2 > st.shape[0]:
            continue
        m = 0.5 * (a + b)
        e1, e2 = _local_d(m, ka, ox, oy, tab, dp)
        top = split_interval(st, dists, top, a, m, b, d1a, d2a, e1, e2, d1b, d2b, min(e1, e2) <= r)
    return -1.0


@nb.njit(cache=True)
def _search_table(ia, ib, d1a, d2a, d1b, d2b, r, ox, oy, tab, dp, v2, graze, sti, stc, cache, stamp, pid):
    """First contact within table steps [ia, ib] (one coarse interval): (t, step) or (-1, 0).

    The stack is ``sti`` (step indices) with ``stc`` (distances); ``_continuous`` stacks on
    ``stc[16:]``.
    """
    v1 = dp[_V1]
    h = dp[_H]
    top = push_interval(sti, stc, 0, ia, ib, d1a, d2a, d1b, d2b)
    while top > 0:
        top, ia, ib, d1a, d2a, d1b, d2b = pop_interval(sti, stc, top)
        w = (ib - ia) * h
        if min(d1b, d2b) > r:
            lb = min(0.5 * (d1a + d1b) - 0.5 * v1 * w, 0.5 * (d2a + d2b) - 0.5 * v2 * w)
            if lb > r:
                continue
        if ib - ia == 1:
            t = _continuous(ia * h, ib * h, d1a, d2a, d1b, d2b, r, ox, oy, ia, tab, dp, v2, graze, stc[16:])
            if t >= 0.0:
                return t, ia
            continue
        im = (ia + ib) // 2
        e1, e2 = _cached_d(ox, oy, tab, im, dp, cache, stamp, pid)
        top = split_interval(sti, stc, top, ia, im, ib, d1a, d2a, e1, e2, d1b, d2b, min(e1, e2) <= r)
    return -1.0, ia


@nb.njit(cache=True)
def _point_contacts(p, ox, oy, tab, dp, v2c, cd1, cd2, radii, graze, out, cfg, sti, stc, cache, stamp):
    """Contacts of the right finger with circles centred at O = point p, every radius (descending).

    ``out[ir]``: contact parameter, -1 when the finger reaches its stop untouched, -2 when the
    circle overlaps the palm; ``cfg[ir]``: (jx, jy, tx, ty) where the finger stops.  ``cd1``,
    ``cd2`` (nc + 1, n_points) hold the distances at the coarse samples.
    """
    n = tab.shape[1] - 1
    nc = cd1.shape[0] - 1
    kc = 0
    for ir in range(radii.shape[0]):
        r = radii[ir]
        cfg[ir, 0] = tab[0, n]
        cfg[ir, 1] = tab[1, n]
        cfg[ir, 2] = tab[0, n] + tab[2, n]
        cfg[ir, 3] = tab[1, n] + tab[3, n]
        if oy < r:
            out[ir] = -2.0
            continue
        found = -1.0
        if kc == 0 and min(cd1[0, p], cd2[0, p]) <= r:
            found = 0.0
            cfg[ir, 0] = tab[0, 0]
            cfg[ir, 1] = tab[1, 0]
            cfg[ir, 2] = tab[0, 0] + tab[2, 0]
            cfg[ir, 3] = tab[1, 0] + tab[3, 0]
            out[ir] = found
            continue
        while kc < nc:
            a1 = cd1[kc, p]
            a2 = cd2[kc, p]
            b1 = cd1[kc + 1, p]
            b2 = cd2[kc + 1, p]
            w = _COARSE * dp[_H]
            v2 = v2c[kc]
            if min(b1, b2) <= r or min(0.5 * (a1 + b1) - 0.5 * dp[_V1] * w, 0.5 * (a2 + b2) - 0.5 * v2 * w) <= r:
                t, ka = _search_table(kc * _COARSE, (kc + 1) * _COARSE, a1, a2, b1, b2, r, ox, oy, tab, dp, v2,
                                      graze, sti, stc, cache, stamp, p)
                if t >= 0.0:
                    found = t
                    jx, jy, ex, ey = _pose_local(t, ka, tab, dp)
                    cfg[ir, 0] = jx
                    cfg[ir, 1] = jy
                    cfg[ir, 2] = jx + ex
                    cfg[ir, 3] = jy + ey
                    break
            kc += 1
        out[ir] = found


@nb.njit(cache=True)
def _tabulate(dp, trig, tab, v2c):
    """Fill tab (8, n + 1) -- joint (x, y), distal link vector (x, y), (cos, sin) of the proximal
    and distal angles -- and v2c (nc,), the distal link's Lipschitz constant per coarse interval.

    ``trig`` (2, n + 1) holds cos and sin of the table's proximal angles (design independent); the
    distal angles are turned step by step (:func:`_rot`), re-anchored with trigonometry every 64
    steps so that rounding cannot accumulate.
    """
    n = tab.shape[1] - 1
    h = dp[_H]
    bx, lp, ld, c = dp[_BX], dp[_LP], dp[_LD], dp[_C]
    cs = 1.0
    sn = 0.0
    for k in range(n + 1):
        t = k * h
        if k % 64 == 0:
            a2 = _distal_angle(t, c)
            cs = math.cos(a2)
            sn = math.sin(a2)
        else:
            cs, sn = _rot(cs, sn, _distal_angle(t, c) - _distal_angle(t - h, c))
        tab[0, k] = bx + lp * trig[0, k]
        tab[1, k] = lp * trig[1, k]
        tab[2, k] = ld * cs
        tab[3, k] = ld * sn
        tab[4, k] = trig[0, k]
        tab[5, k] = trig[1, k]
        tab[6, k] = cs
        tab[7, k] = sn
    # A distal point at distance u from the joint moves at |l_p e'(t) + u w e'(a2)|, w = 1 + c before
    # the distal stop and 1 after; over the link the largest is at the tip, sqrt(l_p^2 + L^2 +
    # 2 l_p L cos x_d) with L = w l_d, largest where the distal closing x_d is smallest.
    for kc in range(v2c.shape[0]):
        ta = kc * _COARSE * h
        L = ld * (1.0 + c) if ta < dp[_TSTOP] else ld
        xd = min(c * ta, _DIST_STOP)
        v2c[kc] = math.sqrt(lp * lp + L * L + 2.0 * lp * L * math.cos(xd)) * (1.0 + 1e-12)


@nb.njit(cache=True, fastmath=True)
def _coarse_pass(ox, oy, tab, dp, cd1, cd2):
    """Distances at every coarse sample for every point (vectorisable: points innermost)."""
    bx = dp[_BX]
    i1 = dp[_INV1]
    i2 = dp[_INV2]
    for kc in range(cd1.shape[0]):
        k = kc * _COARSE
        jx = tab[0, k]
        jy = tab[1, k]
        ex = tab[2, k]
        ey = tab[3, k]
        for p in range(ox.shape[0]):
            cd1[kc, p] = _psd(ox[p], oy[p], bx, 0.0, jx - bx, jy, i1)
            cd2[kc, p] = _psd(ox[p], oy[p], jx, jy, ex, ey, i2)


@nb.njit(cache=True)
def _design_constants(lp, ld, pw, c, n):
    dp = np.empty(_NDP)
    dp[_BX] = 0.5 * pw
    dp[_LP] = lp
    dp[_LD] = ld
    dp[_C] = c
    dp[_INV1] = 1.0 / (lp * lp)
    dp[_INV2] = 1.0 / (ld * ld)
    dp[_H] = _PROX_STOP / n
    dp[_TSTOP] = _DIST_STOP / c
    dp[_V1] = lp * (1.0 + 1e-12)
    return dp


@nb.njit(cache=True)
def _design_table(lp, ld, pw, c, trig):
    """Per-design search data: (dp, tab, v2c).

    dp (_NDP,): :func:`_design_constants`; tab (8, n + 1) and v2c (nc,): :func:`_tabulate`, with
    n = trig.shape[1] - 1 table steps and nc = n // _COARSE coarse intervals.  Lengths in finger
    lengths, c the free-swing ratio (distal / proximal closing), trig (2, n + 1) from :func:`_trig`.
    """
    n = trig.shape[1] - 1
    dp = _design_constants(lp, ld, pw, c, n)
    tab = np.empty((8, n + 1))
    v2c = np.empty(n // _COARSE)
    _tabulate(dp, trig, tab, v2c)
    return dp, tab, v2c


@nb.njit(cache=True)
def _design_contacts(lp, ld, pw, c, radii, xs, ys, graze, trig, tc, cfg):
    """tc (2, nx, ny, nr), cfg (2, nx, ny, nr, 4): the right finger on centres (+-x_i, y_j)."""
    n = trig.shape[1] - 1
    nc = n // _COARSE
    dp, tab, v2c = _design_table(lp, ld, pw, c, trig)
    nx = xs.shape[0]
    ny = ys.shape[0]
    r_min = radii[radii.shape[0] - 1]
    j0 = 0
    while j0 < ny and ys[j0] < r_min:
        j0 += 1
    m = ny - j0
    ox = np.empty(2 * nx * m)
    oy = np.empty(2 * nx * m)
    for s in range(2):
        sg = 1.0 if s == 0 else -1.0
        for i in range(nx):
            for j in range(m):
                q = (s * nx + i) * m + j
                ox[q] = sg * xs[i]
                oy[q] = ys[j0 + j]
    cd1 = np.empty((nc + 1, ox.shape[0]))
    cd2 = np.empty((nc + 1, ox.shape[0]))
    _coarse_pass(ox, oy, tab, dp, cd1, cd2)
    sti = np.empty((64, 2), dtype=np.int64)
    stc = np.empty((64 + 16 + 128, 6))
    cache = np.empty((2, n + 1))
    stamp = np.full(n + 1, -1, dtype=np.int64)
    for s in range(2):
        for i in range(nx):
            for j in range(j0):
                for ir in range(radii.shape[0]):
                    tc[s, i, j, ir] = -2.0
                    for q in range(4):
                        cfg[s, i, j, ir, q] = np.nan
            for j in range(m):
                q = (s * nx + i) * m + j
                _point_contacts(q, ox[q], oy[q], tab, dp, v2c, cd1, cd2, radii, graze, tc[s, i, j0 + j],
                                cfg[s, i, j0 + j], sti, stc, cache, stamp)


@nb.njit(cache=True)
def _cage_region(A, B, tol, poly, xbuf):
    """The cage region of a two-finger configuration in ``poly``; returns its vertex count.

    When the fingers cross, the grasp polygon truncated at their first crossing
    (:func:`cagekit.caging.grasp.grasp_polygon`).  Otherwise the part of the grasp polygon cut off
    by the minimum opening: the segment from the fingertip that realises L_open to its closest
    point on the other finger (tip-to-tip is the case where that point is the other tip).
    """
    na = A.shape[0] - 1
    nb_ = B.shape[0] - 1
    i, _ = first_crossing(A, B, tol, xbuf)
    if i >= 0:
        grasp_polygon(A, B, tol, poly)
        return na + nb_ + 2
    best = np.inf
    which = 0  # 0: tip of B to a link of A; 1: tip of A to a link of B
    link = 0
    px = 0.0
    py = 0.0
    for side in range(2):
        P = A if side == 0 else B
        Q = B if side == 0 else A
        nq = nb_ if side == 0 else na
        np_ = na if side == 0 else nb_
        tx = Q[nq, 0]
        ty = Q[nq, 1]
        for k in range(np_):
            ax = P[k, 0]
            ay = P[k, 1]
            ex = P[k + 1, 0] - ax
            ey = P[k + 1, 1] - ay
            den = ex * ex + ey * ey
            t = 0.0 if den <= 0.0 else min(max(((tx - ax) * ex + (ty - ay) * ey) / den, 0.0), 1.0)
            cx = ax + t * ex
            cy = ay + t * ey
            d = (tx - cx) ** 2 + (ty - cy) ** 2
            if d < best:
                best = d
                which = side
                link = k
                px = cx
                py = cy
    # A0..A_ka, foot, B_kb..B0: B's tip to A's link `link` (A0..A_link, foot, B_tip..B0) or A's tip
    # to B's link `link` (A0..A_tip, foot, B_link..B0).
    ka = link if which == 0 else na
    kb = nb_ if which == 0 else link
    m = 0
    for v in range(ka + 1):
        poly[m, 0] = A[v, 0]
        poly[m, 1] = A[v, 1]
        m += 1
    poly[m, 0] = px
    poly[m, 1] = py
    m += 1
    for v in range(kb, -1, -1):
        poly[m, 0] = B[v, 0]
        poly[m, 1] = B[v, 1]
        m += 1
    return m


@nb.njit(cache=True)
def _pair_quality(bx, ox, oy, r, tr, tl, cr, cl, require_contact, A, B, poly, xbuf):
    """c_q of one starting position from both fingers' stops (right: ``tr``, ``cr``; left: the
    right finger's on the mirrored centre, ``tl``, ``cl``).  NaN: not a starting position (or, with
    ``require_contact``, a finger untouched); inf: the centre lies outside the cage region."""
    if tr == -2.0 or tl == -2.0:
        return np.nan  # the circle overlaps the palm: not a starting position
    if require_contact and (tr < 0.0 or tl < 0.0):
        return np.nan
    A[0, 0] = bx
    A[0, 1] = 0.0
    A[1, 0] = cr[0]
    A[1, 1] = cr[1]
    A[2, 0] = cr[2]
    A[2, 1] = cr[3]
    # The left finger on (x, y) is the mirror image of the right finger on (-x, y).
    B[0, 0] = -bx
    B[0, 1] = 0.0
    B[1, 0] = -cl[0]
    B[1, 1] = cl[1]
    B[2, 0] = -cl[2]
    B[2, 1] = cl[3]
    cq = min_opening(A, B, TOL_CONTACT) / (2.0 * r)
    if cq > 1.0:
        return cq
    m = _cage_region(A, B, TOL_CONTACT, poly, xbuf)
    if not point_in_polygon(ox, oy, poly[:m]):
        return np.inf  # beyond the opening (or touched from outside): no cage
    return cq


@nb.njit(cache=True)
def _score_from_contacts(pw, radii, xs, ys, tc, cfg, require_contact, parts, counts, cq_out):
    bx = 0.5 * pw
    A = np.empty((3, 2))
    B = np.empty((3, 2))
    poly = np.empty((6, 2))
    xbuf = np.empty(2)
    for ir in range(radii.shape[0]):
        parts[ir] = 0.0
        counts[ir] = 0
    for i in range(xs.shape[0]):
        for j in range(ys.shape[0]):
            for ir in range(radii.shape[0]):
                cq = _pair_quality(bx, xs[i], ys[j], radii[ir], tc[0, i, j, ir], tc[1, i, j, ir], cfg[0, i, j, ir],
                                   cfg[1, i, j, ir], require_contact, A, B, poly, xbuf)
                cq_out[i, j, ir] = cq
                if cq <= 1.0:
                    parts[ir] += 1.0 - cq
                    counts[ir] += 1


@nb.njit(cache=True)
def _qualities(pw, ox, oy, radii, t_r, c_r, t_l, c_l, require_contact, out):
    A = np.empty((3, 2))
    B = np.empty((3, 2))
    poly = np.empty((6, 2))
    xbuf = np.empty(2)
    for m in range(ox.shape[0]):
        for ir in range(radii.shape[0]):
            out[m, ir] = _pair_quality(0.5 * pw, ox[m], oy[m], radii[ir], t_r[m, ir], t_l[m, ir], c_r[m, ir],
                                       c_l[m, ir], require_contact, A, B, poly, xbuf)


@nb.njit(cache=True)
def _score_one(lp, ld, pw, c, radii, xs, ys, graze, require_contact, trig, parts, counts):
    nx = xs.shape[0]
    ny = ys.shape[0]
    nr = radii.shape[0]
    tc = np.empty((2, nx, ny, nr))
    cfg = np.empty((2, nx, ny, nr, 4))
    cq = np.empty((nx, ny, nr))
    _design_contacts(lp, ld, pw, c, radii, xs, ys, graze, trig, tc, cfg)
    _score_from_contacts(pw, radii, xs, ys, tc, cfg, require_contact, parts, counts, cq)


@nb.njit(cache=True, parallel=True)
def _score_batch(P, radii, xs, ys, graze, require_contact, trig, parts, counts):
    """P (n, 7) designs (r_p, r_d, k_p, k_d, l_p, l_d, p_w); parts / counts (n, nr), radii descending."""
    for k in nb.prange(P.shape[0]):
        c = (P[k, 2] * P[k, 1]) / (P[k, 3] * P[k, 0])
        _score_one(P[k, 4], P[k, 5], P[k, 6], c, radii, xs, ys, graze, require_contact, trig, parts[k], counts[k])


@nb.njit(cache=True)
def _score_serial(P, radii, xs, ys, graze, require_contact, trig, parts, counts):
    for k in range(P.shape[0]):
        c = (P[k, 2] * P[k, 1]) / (P[k, 3] * P[k, 0])
        _score_one(P[k, 4], P[k, 5], P[k, 6], c, radii, xs, ys, graze, require_contact, trig, parts[k], counts[k])


# --- Python fronts ---------------------------------------------------------------------------------
_GRAZE = 1e-9
_TRIG: dict = {}


def _trig(n: int = _N_TABLE) -> np.ndarray:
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
