"""Passive caging: the design space, c_q and c_T on hand-checkable configurations, the kernel
against brute force, the grid's symmetry and extent.

Hand-checkable configurations use "straight" fingers: with a very stiff distal spring the
free-swing ratio vanishes and each finger is one link of length L = l_p + l_d, whose first contact
with a circle is closed form (tests/underactuated/test_closing.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit.caging import grasp_polygon, min_opening, point_in_polygon
from cagekit.underactuated.passive import (DEFAULT_RADII, PASSIVE_TABLE, PassiveGrid, passive_cage_map,
                                           passive_cage_quality, passive_cage_score, passive_cage_scores,
                                           passive_config, passive_contact_times, passive_design_space,
                                           passive_designs, score_passive, score_passive_many)
from tests.underactuated.test_closing import analytic_one_link

PI = math.pi
STRAIGHT = dict(r_p=0.1, r_d=0.1, k_p=0.025, k_d=1e12, l_p=0.5, l_d=0.5)


def test_design_space_is_the_spec_table():
    ds = passive_design_space()
    assert len(ds) == 40000 and len({d.id for d in ds}) == 40000
    assert [d.index for d in ds] == list(range(40000))
    assert PASSIVE_TABLE["r_p"] == (0.10,) and PASSIVE_TABLE["k_p"] == (0.025,)
    for key, lo, hi, n in [("r_d", 0.075, 0.15, 10), ("k_d", 0.01, 0.10, 20), ("l_p", 0.10, 0.90, 20),
                           ("p_w", 0.05, 0.70, 10)]:
        v = PASSIVE_TABLE[key]
        assert len(v) == n and v[0] == pytest.approx(lo, abs=1e-15) and v[-1] == pytest.approx(hi, abs=1e-15)
        assert_allclose(np.diff(v), (hi - lo) / (n - 1), atol=1e-15)
    assert_allclose(DEFAULT_RADII, np.linspace(0.15, 0.30, 10), atol=1e-15)
    # Order: r_d, k_d, l_p, p_w nested (p_w fastest); the id spells the indices.
    d = ds[((3 * 20 + 12) * 20 + 7) * 10 + 9]
    assert d.id == "rp0-rd3-kp0-kd12-lp7-pw9"
    assert (d.r_d, d.k_d, d.l_p, d.p_w) == (PASSIVE_TABLE["r_d"][3], PASSIVE_TABLE["k_d"][12], PASSIVE_TABLE["l_p"][7],
                                            PASSIVE_TABLE["p_w"][9])
    assert all(abs(x.l_p + x.l_d - 1.0) < 1e-15 for x in ds[:500])
    assert passive_designs()[123] == (ds[123].id, ds[123].params())


def test_cage_quality_hand_computed():
    # Straight fingers (L = 1) with bases at +-0.3, circle r = 0.2 on the axis at (0, 0.6).  By
    # symmetry both touch it tangentially (tangent point sqrt(0.45 - 0.04) = 0.64 < 1 along the link) at
    #   theta = atan2(0.6, -0.3) - asin(0.2 / sqrt(0.45)) = 2.034444 - 0.302746 = 1.731698 rad,
    # tips at (+-(0.3 + cos theta), sin theta) = (+-0.139792, 0.987083).  The fingers converge, so the
    # nearest point of the other finger to a tip is its tip: L_open = 2 * 0.139792, and
    # c_q = L_open / 0.4 = 0.698959.  The centre is below the tips: inside, a cage.
    th = math.atan2(0.6, -0.3) - math.asin(0.2 / math.sqrt(0.45))
    assert th == pytest.approx(1.731698, abs=1e-6)
    want = 2 * (0.3 + math.cos(th)) / 0.4
    assert want == pytest.approx(0.698959, abs=1e-6)
    q = passive_cage_quality(**STRAIGHT, p_w=0.6, centres=[(0.0, 0.6)], radii=[0.2])
    assert q[0, 0] == pytest.approx(want, abs=1e-9)


def test_untouched_and_invalid_points():
    # (1.0, 0.5): the left finger (base -0.3, reach 1) never touches a circle of radius 0.15 there
    # (distance 1.393 > 1.15): no cage (NaN).  (0, 0.1): the circle overlaps the palm (NaN).
    q = passive_cage_quality(**STRAIGHT, p_w=0.6, centres=[(1.0, 0.5), (0.0, 0.1)], radii=[0.15])
    assert np.isnan(q).all()


def _cage_region_contains(A, B, c):
    """Independent (NumPy) cage-region test for non-crossing fingers (see passive's docstring)."""
    best = (np.inf, None)
    for side, (P, Q) in enumerate(((A, B), (B, A))):
        tip = Q[-1]
        for k in range(len(P) - 1):
            e = P[k + 1] - P[k]
            t = np.clip(np.dot(tip - P[k], e) / np.dot(e, e), 0, 1)
            foot = P[k] + t * e
            d = np.linalg.norm(tip - foot)
            if d < best[0]:
                best = (d, (side, k, foot))
    side, k, foot = best[1]
    if side == 0:
        poly = np.vstack([A[:k + 1], foot, B[::-1]])
    else:
        poly = np.vstack([A, foot, B[:k + 1][::-1]])
    from matplotlib.path import Path

    return Path(poly).contains_point(c), best[0]


@pytest.mark.parametrize("p_w", [0.6, 0.9])
def test_total_score_matches_closed_form(p_w):
    # c_T on a small grid, every contact in closed form and the opening from the fingers' points.
    grid = PassiveGrid(spacing=0.1, nx=8, ny=10)
    radii = [0.15, 0.25]
    cT, parts, counts = passive_cage_scores([[STRAIGHT["r_p"], STRAIGHT["r_d"], STRAIGHT["k_p"], STRAIGHT["k_d"],
                                              STRAIGHT["l_p"], STRAIGHT["l_d"], p_w]], radii, grid)
    b = p_w / 2
    want = np.zeros(len(radii))
    n = np.zeros(len(radii), dtype=int)
    for ir, r in enumerate(radii):
        for x in grid.x:
            for y in grid.y:
                if y < r:
                    continue
                tr = analytic_one_link((b, 0.0), 1.0, [(x, y)], r)[0]
                tl = analytic_one_link((b, 0.0), 1.0, [(-x, y)], r)[0]
                if not (np.isfinite(tr) and np.isfinite(tl)):
                    continue
                er, el = np.array([math.cos(tr), math.sin(tr)]), np.array([math.cos(tl), math.sin(tl)])
                A = np.array([[b, 0.0], [b, 0.0] + 0.5 * er, [b, 0.0] + er])
                B = np.array([[-b, 0.0], [-b, 0.0] + 0.5 * el * [-1, 1], [-b, 0.0] + el * [-1, 1]])
                lo = float(min_opening(A, B))
                if lo > 2 * r:
                    continue
                if lo == 0.0:  # crossing fingers: the grasp polygon up to the first crossing
                    inside = bool(point_in_polygon(grasp_polygon(A, B), np.array([x, y])))
                else:
                    inside, d = _cage_region_contains(A, B, np.array([x, y]))
                    assert d == pytest.approx(lo, abs=1e-12)
                if inside:
                    want[ir] += 1 - lo / (2 * r)
                    n[ir] += 1
    assert n.sum() > 10  # the test exercises cages
    assert_allclose(parts[0], want, atol=1e-8)
    assert_allclose(counts[0], n)
    assert cT[0] == pytest.approx(want.mean(), abs=1e-8)


def test_half_grid_weighting():
    # Each half-grid point stands for its mirror image: the full-grid sum is twice c_T.
    des = dict(r_p=0.1, r_d=0.125, k_p=0.025, k_d=0.03, l_p=0.6, l_d=0.4, p_w=0.4)
    g = PassiveGrid(spacing=0.1, nx=10, ny=10)
    X, Y = np.meshgrid(np.concatenate([-g.x, g.x]), g.y, indexing="ij")
    q = passive_cage_quality(**des, centres=np.stack([X.ravel(), Y.ravel()], -1), radii=DEFAULT_RADII)
    full = np.where(q <= 1.0, 1.0 - q, 0.0).sum(axis=0)
    cT, parts, _ = passive_cage_scores([list(des.values())], DEFAULT_RADII, g)
    assert_allclose(full, 2 * parts[0], atol=1e-9)
    assert cT[0] == pytest.approx(full.mean() / 2, abs=1e-9)


def _dense_contacts(des, centres, radii, n=200001):
    c = des["k_p"] * des["r_d"] / (des["k_d"] * des["r_p"])
    t = np.linspace(0, PI, n)
    b = np.array([des["p_w"] / 2, 0.0])
    J = b + des["l_p"] * np.stack([np.cos(t), np.sin(t)], -1)
    a2 = t + np.minimum(c * t, PI / 2)
    T = J + des["l_d"] * np.stack([np.cos(a2), np.sin(a2)], -1)

    def psd(O, P, Q):
        e = Q - P
        u = np.clip(((O - P) * e).sum(-1) / (e * e).sum(-1), 0, 1)
        return np.linalg.norm(O - P - u[:, None] * e, axis=-1)

    out = np.full((len(centres), len(radii)), np.inf)
    for m, O in enumerate(centres):
        D = np.minimum(psd(O, b[None], J), psd(O, J, T))
        for ir, r in enumerate(radii):
            hit = np.flatnonzero(D <= r)
            out[m, ir] = np.nan if O[1] < r else (t[hit[0]] if len(hit) else np.inf)
    return out


@pytest.mark.parametrize("index", [4321, 27119, 39990])
def test_kernel_contacts_match_brute_force(index):
    d = passive_design_space()[index]
    rng = np.random.default_rng(index)
    C = np.stack([rng.uniform(-1, 1, 25), rng.uniform(0, 1.1, 25)], -1)
    t, _ = passive_contact_times(*d.values, C, DEFAULT_RADII)
    want = _dense_contacts(d.params(), C, DEFAULT_RADII)
    assert_allclose(np.isnan(t), np.isnan(want))
    assert_allclose(np.isinf(t), np.isinf(want))
    ok = np.isfinite(want)
    assert_allclose(t[ok], want[ok], atol=2 * PI / 200000)


@pytest.mark.parametrize("index", [0, 9, 19999, 39999])
def test_grid_extent_holds_every_cage(index):
    # No cage beyond x, y = 1 (module docstring): a wider grid scores the same.
    d = passive_design_space()[index]
    a = passive_cage_score(*d.values)
    b = passive_cage_score(*d.values, grid=PassiveGrid(nx=28, ny=28))
    assert b == pytest.approx(a, abs=1e-12)


def test_strict_and_stop_rules():
    des = passive_design_space()[12345]
    strict = passive_cage_score(*des.values)
    loose = passive_cage_score(*des.values, require_contact=False)
    assert loose >= strict - 1e-12


def test_score_passive_front():
    d = passive_design_space()[12345]
    res = score_passive(d)
    assert set(res) == {"c_T", "radii", "parts", "counts", "caged_points"}
    # The study reads p_w as the palm centre to each finger base: the kernels' whole palm is 2 p_w.
    v = list(d.values)
    v[6] = 2 * v[6]
    assert res["c_T"] == pytest.approx(passive_cage_score(*v), abs=1e-12)
    full = score_passive(d, passive_config(palm="full"))
    assert full["c_T"] == pytest.approx(passive_cage_score(*d.values), abs=1e-12)
    assert res["c_T"] == pytest.approx(np.mean(res["parts"]), abs=1e-12)
    assert res["caged_points"] == sum(res["counts"]) > 0
    assert score_passive((d.id, d.params()), passive_config()) == res
    many = score_passive_many(passive_design_space()[12340:12346], parallel=True)
    assert many[5] == res
    # A pure function: the same inputs give the same score.
    assert passive_cage_score(*d.values) == passive_cage_score(*d.values)


def test_cage_map_is_consistent_with_the_score():
    d = passive_design_space()[12345]
    r = DEFAULT_RADII[3]
    m = passive_cage_map(*d.values, r)
    _, parts, counts = passive_cage_scores([d.values], [r])
    assert m["caged"].sum() == counts[0, 0]
    assert m["c_T_part"] == pytest.approx(parts[0, 0], abs=1e-12)
    assert (m["touched_right"] & m["touched_left"])[m["caged"]].all()
