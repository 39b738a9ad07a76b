"""Cage geometry on hand-checkable configurations, against brute force, and its invariants.

Reference values are analytic (stated next to each case) or brute force (a dense grid of candidate
centres for the inscribed circle, with the Lipschitz bound of the distance function as tolerance).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path
from numpy.testing import assert_allclose

from cagekit.caging import (cage_geometry, cage_quality, cage_strength, crossed, grasp_polygon, hand_cage_points,
                            inscribed_circle, is_caged, min_opening, point_in_polygon)
from cagekit.geometry import circle, square
from tests.common import t42f

PI = math.pi


def straight(base_x: float, height: float = 1.0, n_links: int = 2) -> np.ndarray:
    """A straight vertical finger of total length ``height`` from (base_x, 0)."""
    ys = np.linspace(0.0, height, n_links + 1)
    return np.stack([np.full_like(ys, base_x), ys], axis=-1)


def regular_polygon(n: int, r: float = 1.0, centre=(0.0, 0.0), phase: float = 0.3) -> np.ndarray:
    t = phase + 2 * PI * np.arange(n) / n
    return np.stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)], axis=-1)


def brute_inscribed(poly: np.ndarray, n: int = 161) -> tuple[float, float]:
    """max over grid points inside ``poly`` of the distance to its boundary; returns (value, tolerance).

    The distance is 1-Lipschitz, so the true maximum exceeds the grid maximum by at most the grid's
    covering radius h / sqrt(2); a second grid around the best point tightens it.
    """
    def best_on(xs, ys):
        X, Y = np.meshgrid(xs, ys)
        P = np.stack([X.ravel(), Y.ravel()], axis=-1)
        inside = Path(poly).contains_points(P)
        P = P[inside]
        if not len(P):
            return 0.0, None
        a = poly
        b = np.roll(poly, -1, axis=0)
        e = b - a
        den = np.maximum((e**2).sum(-1), 1e-300)
        t = np.clip(((P[:, None, :] - a) * e).sum(-1) / den, 0.0, 1.0)
        d = np.linalg.norm(P[:, None, :] - (a + t[..., None] * e), axis=-1).min(axis=1)
        k = np.argmax(d)
        return float(d[k]), P[k]

    lo, hi = poly.min(axis=0), poly.max(axis=0)
    xs, ys = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    v, p = best_on(xs, ys)
    h = max(xs[1] - xs[0], ys[1] - ys[0])
    if p is None:
        return 0.0, h
    xs2 = np.linspace(p[0] - 2 * h, p[0] + 2 * h, n)
    ys2 = np.linspace(p[1] - 2 * h, p[1] + 2 * h, n)
    v2, _ = best_on(xs2, ys2)
    # The global maximum may lie near another local maximum: keep the coarse tolerance as the bound.
    return max(v, v2), h / math.sqrt(2) + 1e-12


# --- hand-checkable configurations -------------------------------------------------------------
@pytest.mark.parametrize("gap", [0.05, 0.2, 0.5, 0.9])
def test_parallel_straight_fingers_opening_is_the_gap(gap):
    # Two straight parallel fingers at x = +-gap/2: every escape route is gap wide (tip to tip and
    # tip to the opposing link at the same height).  Exact up to rounding (atol 1e-12).
    A, B = straight(gap / 2), straight(-gap / 2)
    assert_allclose(min_opening(A, B), gap, atol=1e-12)
    poly = grasp_polygon(A, B)
    assert_allclose(poly, [[gap / 2, 0], [gap / 2, 0.5], [gap / 2, 1], [-gap / 2, 1], [-gap / 2, 0.5],
                           [-gap / 2, 0]], atol=1e-15)
    # The grasp polygon is a gap x 1 rectangle: its largest inscribed circle has diameter min(gap, 1).
    g = cage_geometry(A, B)
    assert_allclose(g.l_obj, min(gap, 1.0), atol=1e-12)
    assert not g.crossed


def test_t42f_fingers_straight_up():
    # builtin:t42f with theta_1 = pi/2, theta_2 = 0: fingers vertical at x = +-0.25, length 1.
    hand = t42f()
    A, B = hand_cage_points(hand, [PI / 2, 0.0, PI / 2, 0.0])
    assert_allclose(min_opening(A, B), 0.5, atol=1e-12)
    assert_allclose(cage_geometry(A, B).radius, 0.25, atol=1e-12)


def test_fingertip_to_opposing_link_is_perpendicular():
    # A vertical at x = 0.25 (height 1); B rises to (-0.25, 0.5) then runs horizontally to
    # (0.15, 0.5): its tip is 0.1 from A's proximal link (perpendicular foot at (0.25, 0.5)), much
    # less than tip to tip (sqrt(0.1^2 + 0.5^2)).
    A = straight(0.25)
    B = np.array([[-0.25, 0.0], [-0.25, 0.5], [0.15, 0.5]])
    assert_allclose(min_opening(A, B), 0.1, atol=1e-12)
    assert_allclose(min_opening(B, A), 0.1, atol=1e-12)


def test_tip_to_link_distance_uses_the_closest_point_of_the_link():
    # A vertical at x = 0.25 (height 1).  B: (-0.25, 0) -> (0.3, 1.3) -> (1.0, 1.3), passing above A's
    # tip without crossing.  A's tip (0.25, 1) is nearest to B's proximal link, with its foot inside
    # the link: distance |(0.5, 1) x (0.55, 1.3)| / |(0.55, 1.3)|.  B's tip is nearest to A's tip.
    A = straight(0.25)
    B = np.array([[-0.25, 0.0], [0.3, 1.3], [1.0, 1.3]])
    perp = abs(0.5 * 1.3 - 1.0 * 0.55) / math.hypot(0.55, 1.3)
    assert not crossed(A, B)
    assert_allclose(min_opening(A, B), min(perp, math.hypot(0.75, 0.3)), atol=1e-12)
    assert_allclose(min_opening(A, B), perp, atol=1e-12)


def test_crossing_fingers_have_zero_opening():
    # Two one-link fingers from (+-0.15, 0) to (-+0.3, 1) cross at (0, 1/3).
    A = np.array([[0.15, 0.0], [-0.3, 1.0]])
    B = np.array([[-0.15, 0.0], [0.3, 1.0]])
    assert min_opening(A, B) == 0.0
    poly, cr = grasp_polygon(A, B, return_crossed=True)
    assert cr
    # Truncated at the crossing: the triangle (0.15, 0), (0, 1/3), (-0.15, 0), padded with a copy.
    assert_allclose(poly, [[0.15, 0], [0, 1 / 3], [0, 1 / 3], [-0.15, 0]], atol=1e-12)
    # Its inscribed circle: r = area / semi-perimeter.
    side = math.hypot(0.15, 1 / 3)
    r = (0.5 * 0.3 * (1 / 3)) / ((0.3 + 2 * side) / 2)
    assert_allclose(cage_geometry(A, B).radius, r, atol=1e-12)


def test_interdigitated_two_link_fingers_cross():
    # A's distal link passes between B's links: A (0.2, 0) -> (0.2, 0.6) -> (-0.4, 0.5);
    # B (-0.2, 0) -> (-0.2, 0.6) -> (0.4, 0.7).  They cross twice; the opening is 0.
    A = np.array([[0.2, 0.0], [0.2, 0.6], [-0.4, 0.5]])
    B = np.array([[-0.2, 0.0], [-0.2, 0.6], [0.4, 0.7]])
    assert crossed(A, B)
    assert min_opening(A, B) == 0.0


def test_roots_touching_on_the_palm_are_not_a_crossing():
    # Zero palm width: both fingers start at the origin.  Not a crossing; the opening is tip to tip.
    A = np.array([[0.0, 0.0], [0.3, 0.6], [0.1, 1.0]])
    B = np.array([[0.0, 0.0], [-0.3, 0.6], [-0.1, 1.0]])
    assert not crossed(A, B)
    assert_allclose(min_opening(A, B), 0.2, atol=1e-12)


def test_touching_tips_close_the_cage():
    A = np.array([[0.25, 0.0], [0.25, 0.6], [0.0, 0.8]])
    B = np.array([[-0.25, 0.0], [-0.25, 0.6], [0.0, 0.8]])
    assert min_opening(A, B) == 0.0
    assert_allclose(cage_strength(min_opening(A, B), 0.3), 1.0)


# --- largest inscribed circle ----------------------------------------------------------------------
@pytest.mark.parametrize("side,centre,phi", [(1.0, (0.5, 0.5), 0.0), (0.3, (0.2, -1.0), 0.7), (2.0, (0, 0), 2.0)])
def test_square_inscribed_circle_is_half_the_side(side, centre, phi):
    sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * side / 2
    R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    poly = sq @ R.T + np.array(centre)
    c, r = inscribed_circle(poly)
    assert_allclose(r, side / 2, atol=1e-12)
    assert_allclose(c, centre, atol=1e-9)
    c2, r2 = inscribed_circle(poly[::-1])  # orientation does not matter
    assert_allclose(r2, side / 2, atol=1e-12)


@pytest.mark.parametrize("n", [3, 5, 6, 8, 12])
def test_regular_polygon_inscribed_circle_is_the_apothem(n):
    _, r = inscribed_circle(regular_polygon(n, 0.7, (0.1, 0.2)))
    assert_allclose(r, 0.7 * math.cos(PI / n), atol=1e-12)


def test_rectangle_and_triangle():
    _, r = inscribed_circle(np.array([[0, 0], [3, 0], [3, 1], [0, 1.0]]))
    assert_allclose(r, 0.5, atol=1e-12)
    tri = np.array([[0, 0], [4, 0], [0, 3.0]])  # 3-4-5 triangle: r = area / s = 6 / 6
    c, r = inscribed_circle(tri)
    assert_allclose(r, 1.0, atol=1e-12)
    assert_allclose(c, [1.0, 1.0], atol=1e-12)


def test_nonconvex_polygon_with_reflex_vertex_matches_brute_force():
    # An L shape: the largest circle sits in the corner and touches the reflex vertex, which circles
    # tangent to three edge lines cannot find.
    L = np.array([[0, 0], [4, 0], [4, 2], [2, 2], [2, 4], [0, 4.0]])
    _, r = inscribed_circle(L)
    ref, tol = brute_inscribed(L)
    assert ref - 1e-12 <= r <= ref + tol
    # Touching the reflex vertex (2, 2): a circle tangent to x = 0, y = 0 and through (2, 2) has
    # r = 2 (2 - sqrt 2) (solve (2 - r)^2 + (2 - r)^2 = r^2); it fits, so that is the answer.
    assert_allclose(r, 2 * (2 - math.sqrt(2)), atol=1e-12)


def test_random_star_polygons_match_brute_force():
    rng = np.random.default_rng(7)
    for _ in range(25):
        n = int(rng.integers(4, 9))
        ang = np.sort(rng.uniform(0, 2 * PI, n))
        rad = rng.uniform(0.3, 1.0, n)
        poly = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=-1)
        _, r = inscribed_circle(poly)
        ref, tol = brute_inscribed(poly, n=121)
        assert ref - 1e-12 <= r <= ref + tol, (poly, r, ref, tol)


def test_grasp_polygons_of_random_t42f_configurations_match_brute_force():
    rng = np.random.default_rng(3)
    hand = t42f()
    cfg = rng.uniform(hand.lo, hand.hi, size=(30, 4))
    A, B = hand_cage_points(hand, cfg)
    g = cage_geometry(A, B)
    for k in range(len(cfg)):
        ref, tol = brute_inscribed(g.polygon[k], n=101)
        assert ref - 1e-12 <= g.radius[k] <= ref + tol


def test_degenerate_polygons_give_defined_answers():
    flat = np.array([[0, 0], [1, 0], [2, 0], [0.5, 0.0]])
    c, r = inscribed_circle(flat)
    assert r == 0.0 and np.all(np.isfinite(c))
    point = np.zeros((5, 2))
    assert inscribed_circle(point)[1] == 0.0
    # Copies of vertices (zero-length edges) change nothing.
    sq = np.array([[0, 0], [0, 0], [1, 0], [1, 1], [1, 1], [1, 1], [0, 1.0]])
    assert_allclose(inscribed_circle(sq)[1], 0.5, atol=1e-12)
    # A bow tie (self-intersecting): even-odd reading, finite, no larger than either lobe's circle.
    bow = np.array([[0, 0], [2, 2], [2, 0], [0, 2.0]])
    r = inscribed_circle(bow)[1]
    lobe = inscribed_circle(np.array([[0, 0], [1, 1], [0, 2.0]]))[1]
    assert np.isfinite(r) and 0.0 <= r <= lobe + 1e-12
    # Fingers lying flat along the palm over each other: their overlap is on the palm, so not a
    # crossing; the polygon is flat, so nothing fits (L_obj = 0) and nothing is caged.
    A = np.array([[0.2, 0.0], [-0.4, 0.0]])
    B = np.array([[-0.2, 0.0], [0.4, 0.0]])
    g = cage_geometry(A, B)
    assert g.l_obj == 0.0 and np.isfinite(g.l_open) and not g.crossed
    assert not is_caged(A, B, circle(0.01))


def test_collinear_overlapping_links_cross_at_the_shared_point_nearest_the_bases():
    # Distal links on the line y = 0.5, overlapping between x = -0.2 and 0.2: a crossing (off the
    # palm); the polygon is cut at (0.2, 0.5) and is the 0.4 x 0.5 rectangle.
    A = np.array([[0.2, 0.0], [0.2, 0.5], [-0.3, 0.5]])
    B = np.array([[-0.2, 0.0], [-0.2, 0.5], [0.3, 0.5]])
    g = cage_geometry(A, B)
    assert g.crossed and g.l_open == 0.0
    assert_allclose(g.l_obj, 0.4, atol=1e-12)


# --- caged test, strength and quality --------------------------------------------------------------
def _box_hand(gap: float):
    """Fingers up to height 0.6 at x = +-0.25, distal links inward to a tip gap of ``gap``."""
    A = np.array([[0.25, 0.0], [0.25, 0.6], [gap / 2, 0.6]])
    B = np.array([[-0.25, 0.0], [-0.25, 0.6], [-gap / 2, 0.6]])
    return A, B


def test_caged_test_on_a_closed_box():
    # Grasp polygon: the 0.5 x 0.6 rectangle (tip segment on top), L_obj = 0.5, L_open = 0.1.
    A, B = _box_hand(0.1)
    g = cage_geometry(A, B)
    assert_allclose(g.l_open, 0.1, atol=1e-12)
    assert_allclose(g.l_obj, 0.5, atol=1e-12)
    assert is_caged(A, B, circle(0.2))  # fits (0.4 <= 0.5), cannot pass (0.1 < 0.4)
    assert not is_caged(A, B, circle(0.3))  # does not fit
    assert not is_caged(A, B, circle(0.04))  # slips through the 0.1 gap
    assert is_caged(A, B, square(0.3))  # diameter 0.424 fits, min width 0.3 > 0.1
    # With a pose: inside the polygon, or outside the hand.
    assert is_caged(A, B, circle(0.2), poses=(0.0, 0.3, 0.0))
    assert not is_caged(A, B, circle(0.2), poses=(0.0, 0.9, 0.0))


def test_cage_strength_and_quality_values():
    assert_allclose(cage_strength([0.0, 0.1, 0.3, 0.6], 0.3), [1.0, 2 / 3, 0.0, 0.0], atol=1e-15)
    assert_allclose(cage_quality([0.0, 0.15, 0.6], 0.3), [0.0, 0.5, 2.0], atol=1e-15)
    A, B = _box_hand(0.1)
    g = cage_geometry(A, B)
    sq = square(0.3)
    # The gap rule divides by the size that must pass the gap, the square's side (not its diagonal).
    assert_allclose(sq.min_width, 0.3, atol=1e-12)
    assert_allclose(g.strength(sq), 1 - 0.1 / 0.3, atol=1e-12)
    assert_allclose(g.quality(sq), 0.1 / sq.diameter, atol=1e-12)


def test_batches_equal_single_configurations():
    rng = np.random.default_rng(11)
    hand = t42f()
    cfg = rng.uniform(hand.lo, hand.hi, size=(4, 5, 4))
    A, B = hand_cage_points(hand, cfg)
    g = cage_geometry(A, B)
    assert g.l_open.shape == (4, 5) and g.polygon.shape == (4, 5, 6, 2)
    for i in range(4):
        for j in range(5):
            gi = cage_geometry(A[i, j], B[i, j])
            assert gi.l_open == g.l_open[i, j] and gi.l_obj == g.l_obj[i, j]
            assert_allclose(gi.polygon, g.polygon[i, j], atol=0)
    # Broadcasting: one configuration of A against many of B.
    assert_allclose(min_opening(A[0, 0], B[0]), [min_opening(A[0, 0], b) for b in B[0]], atol=0)


def test_point_in_polygon_even_odd():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    assert_allclose(point_in_polygon(sq, [[0.5, 0.5], [1.5, 0.5], [-0.1, 0.2]]), [True, False, False])


# --- invariants (hypothesis) ------------------------------------------------------------------------
angles = st.lists(st.floats(0.0, PI), min_size=4, max_size=4)
HAND = t42f()


def _cfg(a):
    hand = HAND
    c = np.array(a) * (hand.hi - hand.lo) / PI + hand.lo
    return hand_cage_points(hand, c)


@settings(max_examples=150, deadline=None)
@given(a=angles)
def test_opening_is_symmetric_in_the_fingers(a):
    A, B = _cfg(a)
    assert min_opening(A, B) == pytest.approx(min_opening(B, A), abs=1e-12)
    assert crossed(A, B) == crossed(B, A)
    _, r1 = inscribed_circle(grasp_polygon(A, B))
    _, r2 = inscribed_circle(grasp_polygon(B, A))
    assert r1 == pytest.approx(r2, abs=1e-9)


@settings(max_examples=150, deadline=None)
@given(a=angles, phi=st.floats(-PI, PI), t=st.tuples(st.floats(-1, 1), st.floats(-1, 1)))
def test_cage_geometry_is_invariant_under_rigid_motions_and_mirroring(a, phi, t):
    A, B = _cfg(a)
    R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    g = cage_geometry(A, B)
    g2 = cage_geometry(A @ R.T + t, B @ R.T + t)
    M = np.array([-1.0, 1.0])
    g3 = cage_geometry(B * M, A * M)  # the mirror image about the y axis (fingers swap sides)
    for h in (g2, g3):
        assert h.l_open == pytest.approx(float(g.l_open), abs=1e-9)
        assert h.l_obj == pytest.approx(float(g.l_obj), abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(g1=st.floats(0.0, 1.0), g2=st.floats(0.0, 1.0), d=st.floats(0.05, 0.8))
def test_cage_strength_decreases_with_the_gap(g1, g2, d):
    # Parallel straight fingers: L_open = gap, so s = clip(1 - gap / d) is non-increasing in the gap.
    lo, hi = sorted((g1, g2))
    s_lo = cage_strength(min_opening(straight(lo / 2), straight(-lo / 2)), d)
    s_hi = cage_strength(min_opening(straight(hi / 2), straight(-hi / 2)), d)
    assert 0.0 <= s_hi <= s_lo <= 1.0
    # Gaps within TOL_CONTACT (1e-9) count as contact (s = 1), so s may exceed 1 - gap / d by TOL_CONTACT / d.
    from cagekit.constants import TOL_CONTACT

    assert s_lo == pytest.approx(max(0.0, 1.0 - lo / d), abs=TOL_CONTACT / d * (1 + 1e-6))
